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

/// `fmi2GetReal` after a step copies the outputs the step's guard read; everything that
/// changes the model must drop that copy. Through the C ABI beside the same model driven in
/// plain Rust, bit for bit at every read: after steps, after inputs set between steps
/// (feedthrough: the outputs are recomputed), after a read of a mix of outputs and
/// inputs, after a state restored, after a reset.
#[test]
fn outputs_read_after_every_change_are_the_models() {
    use fmi_cs::model_description::{guid, Access};
    use fmi_cs::{Describe, Model};
    use fmi_cs_testing::{real_inputs, real_outputs, Instance};
    type M = MRDamperSpencer;
    let lib = library();
    let inst = Instance::new(&lib, &guid::<M>());
    inst.initialize();
    let (ins, outs) = (real_inputs::<M>(), real_outputs::<M>());
    let read = |m: &M, vrs: &[u32]| -> Vec<u64> {
        vrs.iter()
            .map(|&r| match M::VARIABLES[r as usize].access {
                Access::Real(get, _) => get(m).to_bits(),
                _ => unreachable!(),
            })
            .collect()
    };
    let bits = |vrs: &[u32]| -> Vec<u64> {
        let (status, y) = inst.get_reals(vrs);
        assert_eq!(status, 0, "{}", inst.log.texts());
        y.iter().map(|x| x.to_bits()).collect()
    };
    let set = |m: &mut M, t: f64| {
        let x = [v_rel(t), deflection(t), demand(t)];
        assert_eq!(inst.set_reals(&ins, &x), 0);
        for (&r, &x) in ins.iter().zip(&x) {
            if let Access::Real(_, Some(set)) = M::VARIABLES[r as usize].access {
                set(m, x);
            }
        }
        m.update_outputs();
    };
    let mut m = M::default();
    m.initialize(0.0).unwrap();
    let h = 1e-3;
    let mut mixed = outs.clone();
    mixed.insert(1, ins[0]);
    let mut saved = None;
    for k in 0..400 {
        let t = k as f64 * h;
        set(&mut m, t);
        assert_eq!(bits(&outs), read(&m, &outs), "after the set at step {k}");
        assert_eq!(inst.step(t, h), 0, "{}", inst.log.texts());
        m.do_step(t, h).unwrap();
        assert_eq!(bits(&outs), read(&m, &outs), "after step {k}");
        assert_eq!(
            bits(&mixed),
            read(&m, &mixed),
            "outputs and an input, step {k}"
        );
        if k == 150 {
            saved = Some((inst.get_state(), m.clone()));
        }
    }
    // A state from before: what it holds, not the copy the last step left.
    let (state, then) = saved.unwrap();
    assert_eq!(inst.set_state(state), 0, "{}", inst.log.texts());
    assert_ne!(read(&then, &outs), read(&m, &outs));
    assert_eq!(bits(&outs), read(&then, &outs), "after fmi2SetFMUstate");
    inst.free_state(state);
    // Reset: the defaults again (read in initialization mode, as the model initializes).
    assert_eq!(inst.reset(), 0);
    assert_eq!(inst.enter_init(), 0);
    let mut fresh = M::default();
    fresh.initialize(0.0).unwrap();
    fresh.update_outputs();
    assert_eq!(bits(&outs), read(&fresh, &outs), "after fmi2Reset");
}

/// The outputs the FMI layer reads at their fields' offsets ([`fmi_cs::Var::at`]): the
/// places are fields, and through the C ABI every output is the Rust model's, bit for bit,
/// over 400 steps of the stroke and demand above and after a restored state.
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
