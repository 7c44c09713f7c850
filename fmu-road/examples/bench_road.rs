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

fn c_abi() {
    use fmi_cs::testing::{built_library, c_abi_step_cost, real_outputs, vr, Instance, Library};
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_road")) };
    let guid = fmi_cs::model_description::guid::<Road>();
    let outputs = real_outputs::<Road>();
    for profile in ["iso8608", "double_bump"] {
        let inst = Instance::new(&lib, &guid);
        assert_eq!(
            inst.set_integers(&[vr::<Road>("profile")], &[fmu_road::profile(profile)]),
            0
        );
        inst.initialize();
        let ns = c_abi_step_cost(&inst, &outputs, 1e-3, 100_000);
        println!(
            "C ABI fmi2DoStep + fmi2GetReal({} outputs), {profile:<12} {ns:>10.1} ns/step",
            outputs.len()
        );
    }
}
