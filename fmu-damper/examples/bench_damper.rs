//! `fmi2DoStep` cost per device: the model's `update_outputs` + `check_step` + `do_step`
//! at h = 1 ms, as the FMI layer calls them after new inputs and a read of the outputs, and
//! `check_step` + `do_step` alone (an exchange without a read in between, what the C-ABI
//! figure below asks of the model), on a 22 mm / 1 Hz stroke with a varying demand (so the
//! inverse models and the lag are exercised every step); the fastest of five rounds of
//! 200 000 steps.
//!
//! Then one co-simulation exchange through the C ABI of the built library, as a fast master
//! does it: `fmi2SetReal(v_rel, deflection, force_demand)` + `fmi2DoStep` (1 ms) +
//! `fmi2GetReal` (every Real output), on the same stroke, beside the same exchange of the
//! `ViscousDamper` (the least a damper FMU costs through the ABI), measured in interleaved
//! rounds of the same run; MRDamperSpencer's absolute target (issue 14) is 300 ns.
//!
//! Inputs: one period of the stroke (1 000 steps of 1 ms) is computed once into a table
//! before anything is timed, and every timed loop (in-process, figure and bound alike)
//! reads its inputs from it, so no libm `sin`/`cos` of the harness (three per step, some
//! 50 ns) is counted as the device's cost or hides in the bound.
//!
//! `nice cargo run --release -p fmu-damper --example bench_damper`

use fmi_cs::model_description::guid;
use fmi_cs_testing::{built_library, cost_beside_bound, real_inputs, real_outputs};
use fmi_cs_testing::{Exchange, Instance, Library};
use fmu_damper::{
    FrictionDamper, IdealVariableDamper, MRDamper, MRDamperSpencer, Model, Ports, ViscousDamper,
};
use std::hint::black_box;
use std::time::Instant;

const H: f64 = 1e-3;
const STEPS: usize = 200_000;
/// Steps per period of the 1 Hz stroke.
const PERIOD: usize = 1000;

/// `(v_rel, deflection, force_demand)` at step `k` of one period of the stroke.
fn stroke_at(k: usize) -> [f64; 3] {
    let w = std::f64::consts::TAU;
    let t = k as f64 * H;
    [
        0.022 * w * (w * t).cos(),
        0.022 * (w * t).sin(),
        -3000.0 * (w * t + 0.3).cos(),
    ]
}

/// One period of the stroke, computed once before any timing.
fn table() -> &'static [[f64; 3]; PERIOD] {
    static TABLE: std::sync::OnceLock<[[f64; 3]; PERIOD]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(stroke_at))
}

/// Fastest of five rounds: new inputs, then `update_outputs` (a master reading the outputs
/// first) and `do_step`, and (what one C-ABI exchange asks of the model) `do_step` alone.
fn bench<M: Ports>(name: &str, m: M) {
    let table = table();
    let round = |read: bool| {
        let mut m = m.clone();
        m.initialize(0.0).unwrap();
        let mut sum = 0.0;
        let start = Instant::now();
        for k in 0..STEPS {
            let [v, x, f] = table[k % PERIOD];
            m.set_ports(v, x, f);
            if read {
                m.update_outputs();
            }
            m.check_step(H).unwrap();
            m.do_step(k as f64 * H, H).unwrap();
            sum += m.output_force();
        }
        black_box(sum);
        start.elapsed().as_nanos() as f64 / STEPS as f64
    };
    let (mut cycle, mut step) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        cycle = cycle.min(round(true));
        step = step.min(round(false));
    }
    println!("{name:<22} {cycle:8.1} ns update_outputs + do_step {step:8.1} ns do_step");
}

fn main() {
    println!("{}\n", fmi_cs_testing::host_line());
    bench("ViscousDamper", ViscousDamper::default());
    bench("IdealVariableDamper", IdealVariableDamper::default());
    let mut ideal = IdealVariableDamper::default();
    ideal.delay = 0.02;
    bench("IdealVariable +20ms", ideal);
    bench("FrictionDamper", FrictionDamper::default());
    bench("MRDamper", MRDamper::default());
    let mut mr = MRDamper::default();
    mr.delay = 0.02;
    bench("MRDamper +20ms delay", mr);
    bench("MRDamperSpencer", MRDamperSpencer::default());

    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_damper")) };
    println!();
    println!("| FMU | C-ABI exchange | ns per 1 ms step | ViscousDamper bound [ns] | ratio |");
    println!("|---|---|---|---|---|");
    exchange::<ViscousDamper>(&lib);
    exchange::<IdealVariableDamper>(&lib);
    exchange::<FrictionDamper>(&lib);
    exchange::<MRDamper>(&lib);
    exchange::<MRDamperSpencer>(&lib);
    println!("(MRDamperSpencer target: 300 ns)");
}

/// The stroke of [`bench`] as the C-ABI inputs `v_rel`, `deflection`, `force_demand`: the
/// table's entry of the step at `t` (the exchange advances `t` by `H` from 0).
fn stroke(k: usize, t: f64) -> f64 {
    table()[(t * (1.0 / H) + 0.5) as usize % PERIOD][k]
}

fn exchange<M: Model>(lib: &Library) {
    let open = |guid: &str| {
        let inst = Instance::new(lib, guid);
        inst.initialize();
        inst
    };
    let (inst, viscous) = (open(&guid::<M>()), open(&guid::<ViscousDamper>()));
    let mut ex = Exchange::new(&inst, real_inputs::<M>(), real_outputs::<M>(), stroke, H);
    let mut bound = Exchange::new(
        &viscous,
        real_inputs::<ViscousDamper>(),
        real_outputs::<ViscousDamper>(),
        stroke,
        H,
    );
    let (ni, no) = (ex.inputs.len(), ex.outputs.len());
    let (figure, bound) = cost_beside_bound(|| ex.step(), || bound.step(), 20_000, 5);
    println!(
        "| {:<19} | {ni} in, {no} out | {figure:>6.0} | {bound:>6.0} | {:>5.2} |",
        M::MODEL_IDENTIFIER,
        figure / bound
    );
}
