//! `cargo run --release -p fmu-road --example bench_road`: ns per `do_step` (+ reading the
//! outputs) at a 1 ms communication step, for each profile. Plain Rust calls on the model,
//! i.e. the cost inside `fmi2DoStep` without the C-ABI dispatch; then the same through the
//! built library's C ABI (`fmi2DoStep` + `fmi2GetReal` of the outputs).

use fmi_cs::Model;
use fmu_road::Road;
use std::hint::black_box;

/// CPU time of this thread [s]: the machine is shared, and wall-clock time would count the
/// time slices other processes get. Linux `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` from the
/// C library std already links; elsewhere wall-clock time.
#[cfg(target_os = "linux")]
fn cpu_time() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: valid pointer to a properly laid out timespec (64-bit Linux).
    unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.sec as f64 + ts.nsec as f64 * 1e-9
}

#[cfg(not(target_os = "linux"))]
fn cpu_time() -> f64 {
    use std::sync::OnceLock;
    static T0: OnceLock<std::time::Instant> = OnceLock::new();
    T0.get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
}

fn bench(label: &str, mut r: Road) {
    r.initialize(0.0).unwrap();
    let h = 1e-3;
    let steps = 100_000usize;
    // warm-up
    for k in 0..1000 {
        r.do_step(k as f64 * h, h).unwrap();
    }
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    for _ in 0..3 {
        let t0 = cpu_time();
        for k in 0..steps {
            r.do_step(black_box(k as f64 * h), h).unwrap();
            acc += black_box(r.z_road) + black_box(r.dz_road);
        }
        best = best.min((cpu_time() - t0) * 1e9 / steps as f64);
    }
    black_box(acc);
    println!("{label:<40} {best:>10.1} ns/step");
}

/// The harmonic sum's kernel: `sin_cos_turns` against libm's `sin_cos` (ns per call).
fn kernel() {
    let args: Vec<f64> = (0..1000).map(|i| 0.37 * i as f64 + 1234.5678).collect();
    for (label, libm) in [
        ("sin_cos_turns (ours)", false),
        ("f64::sin_cos (libm)", true),
    ] {
        let mut best = f64::INFINITY;
        let mut acc = 0.0;
        for _ in 0..5 {
            let t0 = cpu_time();
            for _ in 0..2000 {
                for &a in &args {
                    let a = black_box(a);
                    let (s, c) = if libm {
                        (std::f64::consts::TAU * a).sin_cos()
                    } else {
                        fmu_road::spectral::sin_cos_turns(a)
                    };
                    acc += s + c;
                }
            }
            best = best.min((cpu_time() - t0) * 1e9 / 2e6);
        }
        black_box(acc);
        println!("{label:<40} {best:>10.1} ns/call");
    }
}

fn main() {
    println!("{}\n", fmi_cs_testing::host_line());
    kernel();
    let p = |name: &str| Road {
        profile: fmu_road::profile(name),
        ..Road::default()
    };
    bench("iso8608 (400 harmonics, default)", p("iso8608"));
    for n in [100, 1000] {
        bench(
            &format!("iso8608 ({n} harmonics)"),
            Road {
                harmonics: n,
                ..p("iso8608")
            },
        );
    }
    bench("wong (400 harmonics)", p("wong"));
    bench("iso8608_filter", p("iso8608_filter"));
    bench("double_bump", p("double_bump"));
    bench("bump", p("bump"));
    bench("sine", p("sine"));
    bench("sweep (log)", p("sweep"));
    bench("pulse", p("pulse"));
    bench("noise (400 harmonics)", p("noise"));
    bench("flat", p("flat"));
    c_abi();
}

/// The least a harmonic road of `n` lines can cost per step: advance `n` phasors by a
/// complex rotation and sum `A·sin` and `A·ω·cos` (what the recurrence must do at least).
struct RotationBound {
    sin: Vec<f64>,
    cos: Vec<f64>,
    rot_sin: Vec<f64>,
    rot_cos: Vec<f64>,
    amp: Vec<f64>,
    amp_w: Vec<f64>,
}

impl RotationBound {
    fn new(n: usize) -> Self {
        let angle = |i: usize, k: f64| (0.37 * i as f64 * k).sin_cos();
        RotationBound {
            sin: (0..n).map(|i| angle(i, 1.0).0).collect(),
            cos: (0..n).map(|i| angle(i, 1.0).1).collect(),
            rot_sin: (0..n).map(|i| angle(i, 1e-3).0).collect(),
            rot_cos: (0..n).map(|i| angle(i, 1e-3).1).collect(),
            amp: vec![1e-3; n],
            amp_w: vec![2e-3; n],
        }
    }

    fn step(&mut self) -> (f64, f64) {
        let (mut z, mut dz) = (0.0, 0.0);
        for i in 0..self.sin.len() {
            let (s, c) = (self.sin[i], self.cos[i]);
            let s1 = s * self.rot_cos[i] + c * self.rot_sin[i];
            let c1 = c * self.rot_cos[i] - s * self.rot_sin[i];
            self.sin[i] = s1;
            self.cos[i] = c1;
            z += self.amp[i] * s1;
            dz += self.amp_w[i] * c1;
        }
        black_box((z, dz))
    }
}

/// Through the C ABI: `fmi2DoStep` (1 ms) + `fmi2GetReal(z_road, dz_road)`, beside the
/// rotation bound of the same number of harmonics, measured in the same run.
fn c_abi() {
    use fmi_cs_testing::{built_library, cost_beside_bound, vr, Exchange, Instance, Library};
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_road")) };
    let guid = fmi_cs::model_description::guid::<Road>();
    let outputs = vec![vr::<Road>("z_road"), vr::<Road>("dz_road")];
    // An initialized Road of this profile, number of harmonics and offset [m].
    let road = |profile: &str, n: i32, offset: f64| {
        let inst = Instance::new(&lib, &guid);
        assert_eq!(
            inst.set_integers(&[vr::<Road>("profile")], &[fmu_road::profile(profile)]),
            0
        );
        assert_eq!(
            inst.set_integers(&[vr::<Road>("random.harmonics")], &[n]),
            0
        );
        assert_eq!(inst.set_reals(&[vr::<Road>("offset")], &[offset]), 0);
        inst.initialize();
        inst
    };
    // One table row: `step` (one exchange) beside the rotation bound of `n` harmonics.
    fn row(label: &str, n: i32, step: impl FnMut()) {
        let mut bound = RotationBound::new(n as usize);
        let (figure, bound) = cost_beside_bound(
            step,
            || {
                bound.step();
            },
            20_000,
            5,
        );
        println!(
            "| {label} | {n} | {figure:.0} | {bound:.0} | {:.2} |",
            figure / bound
        );
    }
    println!();
    println!("| Road profile | harmonics | ns per 1 ms step (C ABI, 2 outputs) | rotation bound [ns] | ratio |");
    println!("|---|---|---|---|---|");
    for (profile, n) in [
        ("iso8608", 400),
        ("wong", 400),
        ("noise", 400),
        ("iso8608", 1000),
    ] {
        let inst = road(profile, n, 0.0);
        let mut ex = Exchange::new(&inst, vec![], outputs.clone(), |_, _| 0.0, 1e-3);
        row(profile, n, || ex.step());
    }
    // Variable steps (1 ms and 1.1 ms alternating) fall back to the direct sum: the cost
    // of every step before the recurrence.
    let inst = road("iso8608", 400, 0.0);
    let mut ex = Exchange::new(&inst, vec![], outputs.clone(), |_, _| 0.0, 1e-3);
    let mut k = 0u64;
    row("iso8608, variable step (direct sum)", 400, || {
        k += 1;
        ex.h = if k.is_multiple_of(2) { 1e-3 } else { 1.1e-3 };
        ex.step()
    });
    // A wheel still on the flat lead-in (x < 0: a rear axle at the start of a run, here
    // 1 km behind the start): the road holds its start value.
    let inst = road("iso8608", 400, 1000.0);
    let mut ex = Exchange::new(&inst, vec![], outputs.clone(), |_, _| 0.0, 1e-3);
    row("iso8608, wheel on the lead-in (x < 0)", 400, || ex.step());
    let inst = road("double_bump", 400, 0.0);
    let ns = fmi_cs_testing::c_abi_step_cost(&inst, &outputs, 1e-3, 100_000);
    println!("| double_bump | - | {ns:.0} | - | - |");
}
