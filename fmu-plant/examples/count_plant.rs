//! A fixed run for instruction counts (wall-clock on the shared machine is noisy; an
//! instruction count is not): `STEPS` C-ABI exchanges of one vehicle FMU exactly as
//! `bench_plant` times them (fmi2SetReal of every Real input, fmi2DoStep of 1 ms,
//! fmi2GetReal of every Real output), nothing timed. Run under callgrind, collecting only
//! the three FMI calls:
//!
//! `valgrind --tool=callgrind --toggle-collect=fmi2SetReal --toggle-collect=fmi2DoStep
//! --toggle-collect=fmi2GetReal target/release/examples/count_plant HalfTruck 2000`
//!
//! and divide the total by the step count.

use fmi_cs::Model;
use fmi_cs_testing::{built_library, real_inputs, real_outputs, Exchange, Instance, Library};
use fmu_plant::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};

/// The input signal of `bench_plant` (a slow small triangle wave, phase by input).
fn input(k: usize, t: f64) -> f64 {
    let phase = 1.5 * t + 0.16 * k as f64;
    1e-3 * (4.0 * (phase - (phase + 0.5).floor()).abs() - 1.0)
}

fn run<M: Model>(lib: &Library, steps: usize) {
    let inst = Instance::new(lib, &fmi_cs::model_description::guid::<M>());
    inst.initialize();
    let mut ex = Exchange::new(&inst, real_inputs::<M>(), real_outputs::<M>(), input, 1e-3);
    for _ in 0..steps {
        ex.step();
    }
    println!(
        "{}: {steps} steps, last output {:e}",
        M::MODEL_IDENTIFIER,
        ex.outputs()[0]
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "HalfTruck".into());
    let steps = args.next().map_or(2000, |s| s.parse().expect("step count"));
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_plant")) };
    match name.as_str() {
        "QuarterCar" => run::<QuarterCar>(&lib, steps),
        "HalfCar" => run::<HalfCar>(&lib, steps),
        "Motorcycle" => run::<Motorcycle>(&lib, steps),
        "FullCar" => run::<FullCar>(&lib, steps),
        "HalfTruck" => run::<HalfTruck>(&lib, steps),
        "Seat" => run::<Seat>(&lib, steps),
        other => panic!("unknown plant {other}"),
    }
}
