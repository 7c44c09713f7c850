//! `fmi2DoStep` cost per device: the model's `update_outputs` + `do_step` at h = 1 ms, as
//! the FMI layer calls them after new inputs, on a 22 mm / 1 Hz stroke with a varying
//! demand (so the inverse models and the lag are exercised every step).
//!
//! Then one co-simulation exchange through the C ABI of the built library, as a fast master
//! does it: `fmi2SetReal(v_rel, deflection, force_demand)` + `fmi2DoStep` (1 ms) +
//! `fmi2GetReal` (every Real output), on the same stroke, beside the same exchange of the
//! `ViscousDamper` (the least a damper FMU costs through the ABI), measured in interleaved
//! rounds of the same run; MRDamperSpencer's absolute target (issue 14) is 300 ns.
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

fn bench<M: Ports>(name: &str, mut m: M) {
    m.initialize(0.0).unwrap();
    let w = 2.0 * std::f64::consts::PI;
    // inputs precomputed: the timing is the model's only
    let inputs: Vec<(f64, f64, f64)> = (0..STEPS)
        .map(|k| {
            let t = k as f64 * H;
            (
                0.022 * w * (w * t).cos(),
                0.022 * (w * t).sin(),
                -3000.0 * (w * t + 0.3).cos(),
            )
        })
        .collect();
    let mut sum = 0.0;
    let start = Instant::now();
    for (k, &(v, x, f)) in inputs.iter().enumerate() {
        m.set_ports(v, x, f);
        m.update_outputs();
        m.do_step(k as f64 * H, H).unwrap();
        sum += m.output_force();
    }
    let ns = start.elapsed().as_nanos() as f64 / STEPS as f64;
    black_box(sum);
    println!("{name:<22} {ns:8.1} ns per 1 ms step (update_outputs + do_step)");
}

fn main() {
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

/// The stroke of [`bench`] as the C-ABI inputs `v_rel`, `deflection`, `force_demand`.
fn stroke(k: usize, t: f64) -> f64 {
    let w = std::f64::consts::TAU;
    match k {
        0 => 0.022 * w * (w * t).cos(),
        1 => 0.022 * (w * t).sin(),
        _ => -3000.0 * (w * t + 0.3).cos(),
    }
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
