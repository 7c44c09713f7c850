//! `fmi2DoStep` cost per device: the model's `update_outputs` + `do_step` at h = 1 ms, as
//! the FMI layer calls them after new inputs, on a 22 mm / 1 Hz stroke with a varying
//! demand (so the inverse models and the lag are exercised every step).
//!
//! `cargo run --release -p fmu-damper --example bench_damper`

use fmu_damper::{
    FrictionDamper, IdealVariableDamper, MRDamper, MRDamperSpencer, Model, ViscousDamper,
};
use std::hint::black_box;
use std::time::Instant;

const H: f64 = 1e-3;
const STEPS: usize = 200_000;

trait Ports {
    fn set(&mut self, v: f64, x: f64, f: f64);
    fn out(&self) -> f64;
}
macro_rules! ports {
    ($($t:ty),*) => {$(
        impl Ports for $t {
            fn set(&mut self, v: f64, x: f64, f: f64) {
                self.v_rel = v;
                self.deflection = x;
                self.force_demand = f;
            }
            fn out(&self) -> f64 {
                self.force
            }
        }
    )*};
}
ports!(
    ViscousDamper,
    IdealVariableDamper,
    FrictionDamper,
    MRDamper,
    MRDamperSpencer
);

fn bench<M: Model + Ports>(name: &str, mut m: M) {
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
        m.set(v, x, f);
        m.update_outputs();
        m.do_step(k as f64 * H, H).unwrap();
        sum += m.out();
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

    use fmi_cs_testing::{built_library, report_c_abi_cost, Library};
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_damper")) };
    report_c_abi_cost::<ViscousDamper>(&lib);
    report_c_abi_cost::<IdealVariableDamper>(&lib);
    report_c_abi_cost::<FrictionDamper>(&lib);
    report_c_abi_cost::<MRDamper>(&lib);
    report_c_abi_cost::<MRDamperSpencer>(&lib);
}
