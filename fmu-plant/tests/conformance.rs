//! The FMI conformance suite of `fmi-cs`, run on every plant model through the real C ABI
//! of the built library.

use fmi_cs_testing::outputs_read_at_their_places;
use fmi_cs_testing::{built_library, conformance, load_unload_cycles, Fixture, Library, Value};
use fmu_plant::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};

fn bump(t: f64) -> f64 {
    0.01 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
}
fn bump_rate(t: f64) -> f64 {
    0.01 * 2.0 * std::f64::consts::PI * 2.0 * (2.0 * std::f64::consts::PI * 2.0 * t).cos()
}
fn push(t: f64) -> f64 {
    100.0 * (7.0 * t).sin()
}

/// Every single parameter inside its declared range is accepted on its own, so the
/// refusal the suite needs is the stiffness cross-check: suspension friction `friction` of
/// 2000 N (200 N on the 6 kg seat frame) with `v_eps` = 1e-6 m/s is a slope of 2e9 N.s/m,
/// too fast for RK4 within 10 000 sub-steps per 1 ms step on any of these wheels.
fn fixture(friction: &'static str, corner: &'static str) -> Fixture {
    let f_r = if corner == "seat" { 200.0 } else { 2000.0 };
    let (refuse, refuse_value) = ("v_eps", 1e-6);
    let z: &'static str = Box::leak(format!("{corner}.z_road").into_boxed_str());
    let dz: &'static str = Box::leak(format!("{corner}.dz_road").into_boxed_str());
    let fd: &'static str = Box::leak(format!("{corner}.f_damper").into_boxed_str());
    Fixture {
        refused_by_initialize: Some((refuse, Value::Real(refuse_value))),
        setup: vec![
            ("metrics_start", Value::Real(0.0)),
            (friction, Value::Real(f_r)),
        ],
        inputs: vec![(z, bump), (dz, bump_rate), (fd, push)],
    }
}

fn lib() -> Library {
    // SAFETY: the library built from this crate.
    unsafe { Library::load(&built_library("fmu_plant")) }
}

#[test]
fn quarter_car_conforms() {
    conformance::<QuarterCar>(&lib(), &fixture("F_r", "front"));
}

#[test]
fn half_car_conforms() {
    conformance::<HalfCar>(&lib(), &fixture("front.F_r", "front"));
}

#[test]
fn motorcycle_conforms() {
    conformance::<Motorcycle>(&lib(), &fixture("rear.F_r", "rear"));
}

#[test]
fn full_car_conforms() {
    conformance::<FullCar>(&lib(), &fixture("front.F_r", "fl"));
}

#[test]
fn half_truck_conforms() {
    conformance::<HalfTruck>(&lib(), &fixture("drive.F_r", "drive"));
}

#[test]
fn seat_conforms() {
    conformance::<Seat>(&lib(), &fixture("seat.F_r", "seat"));
}

#[test]
fn plant_survives_load_unload_cycles() {
    load_unload_cycles::<HalfTruck>(
        &built_library("fmu_plant"),
        &fixture("drive.F_r", "drive"),
        200,
    );
}

/// The outputs the FMI layer reads at their fields' offsets ([`fmi_cs::Var::at`]): the
/// places are fields, and through the C ABI every output is the Rust model's, bit for bit,
/// over 400 steps with moving inputs (sub-stepped and, for the friction-free defaults after
/// 3 steps, by the composition): after each set and step, in a read mixing outputs and an
/// input, after a restored state and after a reset.
#[test]
fn outputs_are_read_at_their_places() {
    fn input(k: usize, t: f64) -> f64 {
        match k % 3 {
            0 => bump(t + 0.01 * k as f64),
            1 => bump_rate(t + 0.01 * k as f64),
            _ => push(t),
        }
    }
    let lib = lib();
    outputs_read_at_their_places::<QuarterCar>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<HalfCar>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<Motorcycle>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<FullCar>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<HalfTruck>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<Seat>(&lib, input, 1e-3, 400);
}
