//! The FMI conformance suite of `fmi-cs`, run on every damper FMU through the real C ABI
//! of the built library (one library, five models picked by GUID).

use fmi_cs_testing::{built_library, conformance, load_unload_cycles, Fixture, Library, Value};
use fmu_damper::{FrictionDamper, IdealVariableDamper, MRDamper, MRDamperSpencer, ViscousDamper};

fn v_rel(t: f64) -> f64 {
    0.138 * (2.0 * std::f64::consts::PI * t).cos()
}
fn deflection(t: f64) -> f64 {
    0.022 * (2.0 * std::f64::consts::PI * t).sin()
}
fn demand(t: f64) -> f64 {
    -3000.0 * (2.0 * std::f64::consts::PI * t).cos()
}

fn fixture(refused: Option<(&'static str, f64)>) -> Fixture {
    Fixture {
        refused_by_initialize: refused.map(|(name, x)| (name, Value::Real(x))),
        setup: vec![],
        inputs: vec![
            ("v_rel", v_rel),
            ("deflection", deflection),
            ("force_demand", demand),
        ],
    }
}

fn library() -> Library {
    // SAFETY: the library built from this crate.
    unsafe { Library::load(&built_library("fmu_damper")) }
}

#[test]
fn viscous_conforms() {
    conformance::<ViscousDamper>(&library(), &fixture(None));
    // (its only parameter check, c >= 0, is a declared minimum: refused already at set)
}

#[test]
fn ideal_variable_conforms() {
    conformance::<IdealVariableDamper>(&library(), &fixture(Some(("c_min", 20000.0))));
}

#[test]
fn friction_conforms() {
    conformance::<FrictionDamper>(&library(), &fixture(Some(("mu", 0.0))));
}

#[test]
fn mr_bouc_wen_conforms() {
    conformance::<MRDamper>(&library(), &fixture(Some(("gamma", 10.0))));
}

#[test]
fn mr_spencer_conforms() {
    conformance::<MRDamperSpencer>(&library(), &fixture(Some(("gamma", 1e6))));
}

#[test]
fn survives_load_unload_cycles() {
    load_unload_cycles::<MRDamper>(
        &built_library("fmu_damper"),
        &fixture(Some(("gamma", 10.0))),
        200,
    );
}

/// The outputs the FMI layer reads at their fields' offsets ([`fmi_cs::Var::at`]): the
/// places are fields, and through the C ABI every output is the Rust model's, bit for bit,
/// over 400 steps of the stroke and demand above: after each set (feedthrough: the outputs
/// are recomputed) and step, in a read mixing outputs and an input, after a restored state
/// and after a reset (everything that changes the model drops the step's copied outputs).
#[test]
fn outputs_are_read_at_their_places() {
    use fmi_cs_testing::outputs_read_at_their_places;
    fn input(k: usize, t: f64) -> f64 {
        [v_rel, deflection, demand][k % 3](t)
    }
    let lib = library();
    outputs_read_at_their_places::<ViscousDamper>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<IdealVariableDamper>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<FrictionDamper>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<MRDamper>(&lib, input, 1e-3, 400);
    outputs_read_at_their_places::<MRDamperSpencer>(&lib, input, 1e-3, 400);
}
