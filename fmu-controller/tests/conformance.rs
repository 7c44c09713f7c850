//! The FMI conformance suite of `fmi-cs`, run on every controller model through the real C
//! ABI of the built library (one cdylib carries all eleven).

use fmi_cs::Model;
use fmi_cs_testing::{built_library, conformance, load_unload_cycles, Fixture, Library, Value};
use fmu_controller::*;

fn fixture() -> Fixture {
    Fixture {
        // Accepted by the declared range (min 0), refused by initialize (must be > 0).
        refused_by_initialize: Some(("sample_period", Value::Real(0.0))),
        setup: vec![("noise_std.v_rel", Value::Real(0.001))],
        inputs: vec![
            ("deflection", |t| 0.02 * (6.0 * t).sin()),
            ("v_rel", |t| 0.12 * (6.0 * t).cos()),
            ("v_body", |t| 0.1 * (5.0 * t + 0.5).sin()),
            ("a_body", |t| 0.5 * (5.0 * t + 0.5).cos()),
            ("v_wheel", |t| 0.2 * (11.0 * t).cos()),
            ("a_wheel", |t| -2.2 * (11.0 * t).sin()),
            ("f_spring", |t| -400.0 * (6.0 * t).sin()),
            ("f_tyre_dyn", |t| 300.0 * (11.0 * t).cos()),
        ],
    }
}

fn check<M: Model>(lib: &Library) {
    conformance::<M>(lib, &fixture());
}

#[test]
fn every_controller_conforms_to_fmi2_cs() {
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_controller")) };
    check::<PassiveController>(&lib);
    check::<SkyhookOnOffController>(&lib);
    check::<SkyhookContinuousController>(&lib);
    check::<GroundhookController>(&lib);
    check::<HybridSkyGroundController>(&lib);
    check::<AddController>(&lib);
    check::<SkyhookAddController>(&lib);
    check::<BalanceController>(&lib);
    check::<HybridBalanceController>(&lib);
    check::<FuzzyController>(&lib);
    check::<FuzzyVscController>(&lib);
}

#[test]
fn controller_survives_load_unload_cycles() {
    load_unload_cycles::<BalanceController>(&built_library("fmu_controller"), &fixture(), 300);
}

/// Every output read through the C ABI is the Rust law's, bit for bit: after the sets, the
/// steps, a mixed read, a restored state and a reset (the FMI layer's cached values, the
/// refresh after a set and the getters all agree with the model).
#[test]
fn outputs_through_the_c_abi_are_the_laws() {
    use fmi_cs_testing::outputs_through_the_c_abi_are_the_models as check;
    // Each input its own slow wave, in phase by input, of a size the laws switch on.
    fn input(k: usize, t: f64) -> f64 {
        let (amplitude, rate) = [
            (0.02, 6.0),
            (0.12, 6.0),
            (0.1, 5.0),
            (0.5, 5.0),
            (0.2, 11.0),
            (2.2, 11.0),
            (400.0, 6.0),
            (300.0, 11.0),
        ][k % 8];
        amplitude * (rate * t + 0.7 * k as f64).sin()
    }
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_controller")) };
    let (h, steps) = (1e-3, 400);
    check::<PassiveController>(&lib, input, h, steps);
    check::<SkyhookOnOffController>(&lib, input, h, steps);
    check::<SkyhookContinuousController>(&lib, input, h, steps);
    check::<GroundhookController>(&lib, input, h, steps);
    check::<HybridSkyGroundController>(&lib, input, h, steps);
    check::<AddController>(&lib, input, h, steps);
    check::<SkyhookAddController>(&lib, input, h, steps);
    check::<BalanceController>(&lib, input, h, steps);
    check::<HybridBalanceController>(&lib, input, h, steps);
    check::<FuzzyController>(&lib, input, h, steps);
    check::<FuzzyVscController>(&lib, input, h, steps);
}
