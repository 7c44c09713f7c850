//! A fixed number of `fmi2SetReal` (8 inputs) + `fmi2DoStep` (1 ms) exchanges through the C
//! ABI of the built library, for counting instructions where wall-clock time is unreliable
//! (a shared machine): `valgrind --tool=callgrind --toggle-collect='fmi2*'` counts only
//! what the FMU does, the same count on every run. Untimed on purpose.
//!
//! `cargo run --release -p fmu-controller --example calls_controller -- Fuzzy 10000`
//! (law: Passive, Fuzzy, FuzzyVSC, Balance, SkyhookOnOff; default Fuzzy, 10 000 steps)

use fmi_cs::Model;
use fmi_cs_testing::{built_library, vr, Instance, Library};
use fmu_controller::controller::INPUT_NAMES;
use fmu_controller::*;

fn run<M: Model>(lib: &Library, steps: usize) {
    let inst = Instance::new(lib, &fmi_cs::model_description::guid::<M>());
    inst.initialize();
    let vrs: Vec<u32> = INPUT_NAMES.iter().map(|n| vr::<M>(n)).collect();
    let h = 1e-3;
    for n in 0..steps {
        // inputs that change every step (no libm: cheap and outside the counted calls)
        let x = (n % 100) as f64 * 1e-3 - 0.05;
        let values = [x, -x, 0.5 * x, 2.0 * x, -x, 3.0 * x, -1e4 * x, 1e3 * x];
        assert_eq!(inst.set_reals(&vrs, &values), 0);
        assert_eq!(inst.step(n as f64 * h, h), 0);
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let law = args.next().unwrap_or_else(|| "Fuzzy".into());
    let steps = args
        .next()
        .map_or(10_000, |s| s.parse().expect("step count"));
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_controller")) };
    match law.as_str() {
        "Passive" => run::<PassiveController>(&lib, steps),
        "Fuzzy" => run::<FuzzyController>(&lib, steps),
        "FuzzyVSC" => run::<FuzzyVscController>(&lib, steps),
        "Balance" => run::<BalanceController>(&lib, steps),
        "SkyhookOnOff" => run::<SkyhookOnOffController>(&lib, steps),
        other => panic!("unknown law {other}"),
    }
}
