//! The FMI conformance suite of `fmi-cs`, run on the Road FMU through its real C ABI.

use fmi_cs::testing::{built_library, conformance, load_unload_cycles, Fixture, Library, Value};
use fmu_road::Road;

fn fixture() -> Fixture {
    Fixture {
        // A profile that is no item is refused by fmi2SetInteger already (the suite checks
        // every selector); a parameter of the chosen profile is checked at initialization.
        refused_by_initialize: Some(("sine.frequency", Value::Real(0.0))),
        setup: vec![("profile", Value::Integer(fmu_road::profile("sine")))],
        inputs: vec![],
    }
}

#[test]
fn road_conforms_to_fmi2_cs() {
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_road")) };
    conformance::<Road>(&lib, &fixture());
}

#[test]
fn road_survives_a_thousand_load_unload_cycles() {
    load_unload_cycles::<Road>(&built_library("fmu_road"), &fixture(), 1000);
}
