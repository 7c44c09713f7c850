//! The FMI conformance suite of `fmi-cs`, run on the Road FMU through its real C ABI.

use fmi_cs_testing::{built_library, conformance, load_unload_cycles, Fixture, Library, Value};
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

/// Every profile (not only the fixture's sine) stays bounded for any step size down to
/// 1e-12 s; the forming filter's dz_road was a finite difference over the step before.
#[test]
fn every_profile_takes_any_step_size() {
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_road")) };
    for item in fmu_road::PROFILE.items {
        let fixture = Fixture {
            refused_by_initialize: None,
            setup: vec![
                ("profile", Value::Integer(fmu_road::profile(item.name))),
                ("offset", Value::Real(-3.0)),
                ("bump.start", Value::Real(0.2)),
            ],
            inputs: vec![],
        };
        fmi_cs_testing::any_step_size::<Road>(&lib, &fixture);
    }
}

/// The outputs the FMI layer reads at their fields' offsets ([`fmi_cs::Var::at`]): the
/// places are fields, and through the C ABI every output is the Rust model's, bit for bit,
/// over 400 steps of the default road, after a restored state and after a reset.
#[test]
fn outputs_are_read_at_their_places() {
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_road")) };
    fmi_cs_testing::outputs_read_at_their_places::<Road>(&lib, |_, _| 0.0, 1e-3, 400);
}
