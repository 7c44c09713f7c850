//! A fixed number of co-simulation exchanges through the C ABI of the built library
//! (`fmi2SetReal` of the inputs + `fmi2DoStep` (1 ms) + `fmi2GetReal` of every Real output),
//! for counting instructions where wall-clock time is unreliable (a shared machine):
//! `valgrind --tool=callgrind --toggle-collect='fmi2*'` counts only what the FMU does, the
//! same count on every run. Untimed on purpose.
//!
//! `cargo run --release -p fmu-damper --example calls_damper -- MRDamperSpencer 10000`

use fmi_cs::model_description::guid;
use fmi_cs_testing::{built_library, real_inputs, real_outputs, Exchange, Instance, Library};
use fmu_damper::{
    FrictionDamper, IdealVariableDamper, MRDamper, MRDamperSpencer, Model, ViscousDamper,
};

/// The 22 mm / 1 Hz stroke of `bench_damper` with a varying demand: (v_rel, deflection,
/// force_demand) at time t.
fn stroke(k: usize, t: f64) -> f64 {
    let w = std::f64::consts::TAU;
    match k {
        0 => 0.022 * w * (w * t).cos(),
        1 => 0.022 * (w * t).sin(),
        _ => -3000.0 * (w * t + 0.3).cos(),
    }
}

fn run<M: Model>(lib: &Library, steps: usize) {
    let inst = Instance::new(lib, &guid::<M>());
    inst.initialize();
    let mut ex = Exchange::new(&inst, real_inputs::<M>(), real_outputs::<M>(), stroke, 1e-3);
    for _ in 0..steps {
        ex.step();
    }
    println!(
        "{} outputs at the end: {:?}",
        M::MODEL_IDENTIFIER,
        ex.outputs()
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "MRDamperSpencer".into());
    let steps = args
        .next()
        .map_or(10_000, |s| s.parse().expect("step count"));
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_damper")) };
    match name.as_str() {
        "ViscousDamper" => run::<ViscousDamper>(&lib, steps),
        "IdealVariableDamper" => run::<IdealVariableDamper>(&lib, steps),
        "FrictionDamper" => run::<FrictionDamper>(&lib, steps),
        "MRDamper" => run::<MRDamper>(&lib, steps),
        "MRDamperSpencer" => run::<MRDamperSpencer>(&lib, steps),
        other => panic!("unknown damper {other}"),
    }
}
