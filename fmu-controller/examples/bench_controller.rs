//! `cargo run --release -p fmu-controller --example bench_controller`
//!
//! Cost of one 1 ms communication step per law, called as a Gauss–Seidel master does:
//! set the 8 inputs, read the outputs (`update_outputs`), `do_step`. Plain Rust calls (no
//! FMI C boundary). Also `do_step` alone (inputs changing, no read in between). Then the
//! same through the real C ABI of the built library (`fmi2SetReal` of the 8 inputs +
//! `fmi2DoStep`, and `fmi2DoStep` alone), and last every law's `fmi2SetReal` (8 inputs) +
//! `fmi2DoStep` beside the same calls of the `PassiveController` (the least a controller
//! FMU costs through the ABI), timed in interleaved rounds of the same run; the Fuzzy
//! law's absolute target (issue 14) is 150 ns.
//!
//! Inputs: 1 000 sensor vectors are computed once into a table before anything is timed,
//! and every timed loop (plain Rust, C ABI, figure and bound alike) cycles through it, so
//! no libm `sin`/`cos` of the harness is counted in a figure or hides in the bound.

use fmi_cs::{Describe, Model};
use fmi_cs_testing::{built_library, cost_beside_bound, vr, Instance, Library};
use fmu_controller::controller::{Controller, Law, Sensors, INPUT_NAMES};
use fmu_controller::laws::*;
use std::hint::black_box;
use std::time::Instant;

fn inputs(i: usize) -> Sensors {
    let t = i as f64 * 1e-3;
    let w = std::f64::consts::TAU * 1.7;
    Sensors {
        deflection: 0.02 * (w * t).sin(),
        v_rel: 0.02 * w * (w * t).cos() + if i.is_multiple_of(2) { 0.002 } else { -0.002 },
        v_body: 0.1 * (w * t + 0.7).sin(),
        a_body: -0.1 * w * (w * t + 0.7).cos(),
        v_wheel: 0.2 * (2.0 * w * t).cos(),
        a_wheel: 3.0 * (2.0 * w * t).sin(),
        f_spring: -20000.0 * 0.02 * (w * t).sin(),
        f_tyre_dyn: 500.0 * (w * t).cos(),
    }
}

fn bench<L: Law>(name: &str, configure: impl Fn(&mut Controller<L>))
where
    Controller<L>: Describe,
{
    const N: usize = 200_000;
    let table: Vec<Sensors> = (0..1000).map(inputs).collect();
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        let mut c = Controller::<L>::default();
        configure(&mut c);
        c.initialize(0.0).unwrap();
        let h = 1e-3;
        let start = Instant::now();
        for n in 0..N {
            c.u = table[n % 1000];
            c.update_outputs();
            black_box(c.force_demand);
            c.do_step(n as f64 * h, h).unwrap();
        }
        let cycle = start.elapsed().as_secs_f64() * 1e9 / N as f64;
        let mut c = Controller::<L>::default();
        configure(&mut c);
        c.initialize(0.0).unwrap();
        let start = Instant::now();
        for n in 0..N {
            c.u = table[n % 1000];
            c.do_step(n as f64 * h, h).unwrap();
        }
        black_box(c.force_demand);
        let step = start.elapsed().as_secs_f64() * 1e9 / N as f64;
        best = (best.0.min(cycle), best.1.min(step));
    }
    println!(
        "{name:<34} {:>8.1} ns/cycle   {:>8.1} ns/do_step",
        best.0, best.1
    );
}

fn bench_abi<M: Model>(lib: &Library, name: &str) {
    const N: usize = 200_000;
    let guid = fmi_cs::model_description::guid::<M>();
    let vrs: Vec<u32> = INPUT_NAMES.iter().map(|n| vr::<M>(n)).collect();
    let table: Vec<[f64; 8]> = (0..1000).map(|i| inputs(i).to_array()).collect();
    let h = 1e-3;
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let inst = Instance::new(lib, &guid);
        inst.initialize();
        let start = Instant::now();
        for n in 0..N {
            inst.set_reals(&vrs, &table[n % 1000]);
            assert_eq!(inst.step(n as f64 * h, h), 0);
        }
        let with_set = start.elapsed().as_secs_f64() * 1e9 / N as f64;
        let inst = Instance::new(lib, &guid);
        inst.initialize();
        inst.set_reals(&vrs, &table[7]);
        let start = Instant::now();
        for n in 0..N {
            assert_eq!(inst.step(n as f64 * h, h), 0);
        }
        let alone = start.elapsed().as_secs_f64() * 1e9 / N as f64;
        best = (best.0.min(with_set), best.1.min(alone));
    }
    println!(
        "{name:<34} {:>8.1} ns/(SetReal+DoStep) {:>8.1} ns/fmi2DoStep",
        best.0, best.1
    );
}

/// `fmi2SetReal` (8 inputs) + `fmi2DoStep` of `M` beside the same of the passive controller.
fn beside_passive<M: Model>(lib: &Library, name: &str) {
    let vrs: Vec<u32> = INPUT_NAMES.iter().map(|n| vr::<M>(n)).collect();
    let vrs_passive: Vec<u32> = INPUT_NAMES
        .iter()
        .map(|n| vr::<fmu_controller::PassiveController>(n))
        .collect();
    let table: Vec<[f64; 8]> = (0..1000).map(|i| inputs(i).to_array()).collect();
    let open = |guid: &str| {
        let inst = Instance::new(lib, guid);
        inst.initialize();
        inst
    };
    let inst = open(&fmi_cs::model_description::guid::<M>());
    let passive = open(&fmi_cs::model_description::guid::<
        fmu_controller::PassiveController,
    >());
    let h = 1e-3;
    let (mut n, mut m) = (0usize, 0usize);
    let (figure, bound) = cost_beside_bound(
        || {
            inst.set_reals(&vrs, &table[n % 1000]);
            assert_eq!(inst.step(n as f64 * h, h), 0);
            n += 1;
        },
        || {
            passive.set_reals(&vrs_passive, &table[m % 1000]);
            assert_eq!(passive.step(m as f64 * h, h), 0);
            m += 1;
        },
        50_000,
        5,
    );
    println!(
        "| {name:<18} | {figure:>6.0} | {bound:>6.0} | {:>5.2} |",
        figure / bound
    );
}

fn main() {
    println!("{}\n", fmi_cs_testing::host_line());
    println!("law (1 ms step)                    set+get+do_step      do_step alone");
    bench::<Passive>("PassiveController", |_| {});
    bench::<SkyhookOnOff>("SkyhookOnOff", |_| {});
    bench::<SkyhookContinuous>("SkyhookContinuous", |_| {});
    bench::<Groundhook>("Groundhook", |_| {});
    bench::<HybridSkyGround>("HybridSkyGround", |_| {});
    bench::<Add>("ADD", |_| {});
    bench::<SkyhookAdd>("SkyhookADD", |_| {});
    bench::<Balance>("Balance", |_| {});
    bench::<Balance>("Balance + chatter removal", |c| c.chatter_removal = true);
    bench::<Balance>("Balance + noise on 8 inputs", |c| {
        c.noise_std = Sensors::from_array([1e-3, 1e-2, 1e-2, 0.1, 1e-2, 0.1, 10.0, 10.0])
    });
    bench::<HybridBalance>("HybridBalance", |_| {});
    bench::<Fuzzy>("Fuzzy", |_| {});
    bench::<FuzzyVsc>("FuzzyVSC", |_| {});
    bench::<Balance>("Balance, sample_period 10 ms", |c| c.sample_period = 10e-3);

    println!();
    println!("through the C ABI of the built library (1 ms step)");
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_controller")) };
    use fmu_controller::*;
    bench_abi::<PassiveController>(&lib, "PassiveController");
    bench_abi::<SkyhookOnOffController>(&lib, "SkyhookOnOff");
    bench_abi::<SkyhookContinuousController>(&lib, "SkyhookContinuous");
    bench_abi::<GroundhookController>(&lib, "Groundhook");
    bench_abi::<HybridSkyGroundController>(&lib, "HybridSkyGround");
    bench_abi::<AddController>(&lib, "ADD");
    bench_abi::<SkyhookAddController>(&lib, "SkyhookADD");
    bench_abi::<BalanceController>(&lib, "Balance");
    bench_abi::<HybridBalanceController>(&lib, "HybridBalance");
    bench_abi::<FuzzyController>(&lib, "Fuzzy");
    bench_abi::<FuzzyVscController>(&lib, "FuzzyVSC");

    println!();
    println!("| law | fmi2SetReal(8) + fmi2DoStep [ns] | PassiveController bound [ns] | ratio |");
    println!("|---|---|---|---|");
    beside_passive::<SkyhookOnOffController>(&lib, "SkyhookOnOff");
    beside_passive::<BalanceController>(&lib, "Balance");
    beside_passive::<FuzzyController>(&lib, "Fuzzy");
    beside_passive::<FuzzyVscController>(&lib, "FuzzyVSC");
    println!("(Fuzzy target: 150 ns)");
}
