//! The FMI conformance suite of `fmi-cs`, run on every controller model through the real C
//! ABI of the built library (one cdylib carries all eleven).

use fmi_cs::Model;
use fmi_cs_testing::{built_library, conformance, load_unload_cycles, Fixture, InputSignal};
use fmi_cs_testing::{Library, Value};
use fmu_controller::*;

fn fixture() -> Fixture {
    Fixture {
        // Accepted by the declared range (min 0), refused by initialize (must be > 0).
        refused_by_initialize: Some(("sample_period", Value::Real(0.0))),
        setup: vec![("noise_std.v_rel", Value::Real(0.001))],
        inputs: INPUTS.to_vec(),
    }
}

/// The eight measurements every law reads, as signals of time (one body and wheel motion).
const INPUTS: [(&str, InputSignal); 8] = [
    ("deflection", |t| 0.02 * (6.0 * t).sin()),
    ("v_rel", |t| 0.12 * (6.0 * t).cos()),
    ("v_body", |t| 0.1 * (5.0 * t + 0.5).sin()),
    ("a_body", |t| 0.5 * (5.0 * t + 0.5).cos()),
    ("v_wheel", |t| 0.2 * (11.0 * t).cos()),
    ("a_wheel", |t| -2.2 * (11.0 * t).sin()),
    ("f_spring", |t| -400.0 * (6.0 * t).sin()),
    ("f_tyre_dyn", |t| 300.0 * (11.0 * t).cos()),
];

/// [`INPUTS`] by the index among `M`'s Real inputs that the output comparison passes.
fn input_of<M: Model>(k: usize, t: f64) -> f64 {
    let name = M::VARIABLES[fmi_cs_testing::real_inputs::<M>()[k] as usize].name;
    let (_, signal) = INPUTS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no signal for the input '{name}'"));
    signal(t)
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
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_controller")) };
    fn compare<M: Model + Clone>(lib: &Library) {
        fmi_cs_testing::outputs_through_the_c_abi_are_the_models::<M>(
            lib,
            input_of::<M>,
            1e-3,
            400,
        );
    }
    compare::<PassiveController>(&lib);
    compare::<SkyhookOnOffController>(&lib);
    compare::<SkyhookContinuousController>(&lib);
    compare::<GroundhookController>(&lib);
    compare::<HybridSkyGroundController>(&lib);
    compare::<AddController>(&lib);
    compare::<SkyhookAddController>(&lib);
    compare::<BalanceController>(&lib);
    compare::<HybridBalanceController>(&lib);
    compare::<FuzzyController>(&lib);
    compare::<FuzzyVscController>(&lib);
}
