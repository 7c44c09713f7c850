//! The first `fmi2Instantiate` after a load, as FMPy pays it for every instance (it
//! `dlclose`s the library after each): cycles of dlopen + dlsym + `fmi2Instantiate` +
//! `fmi2FreeInstance` + dlclose, beside cycles of dlopen + dlsym + dlclose alone of the same
//! library (the bound: what loading costs before any model code runs), timed in
//! interleaved rounds of the same run.
//!
//! Beside the first instantiate, the minor page faults it adds to a load (counted from
//! `/proc/self/stat`): after a load each first touch of a page of the library's code is one,
//! and on a VM they are most of that call's cost.
//!
//! The last column adds `fmi2SetupExperiment` and entering and leaving initialization mode
//! with the defaults (a plant builds its mechanism there): what a run pays before its first
//! step, beyond the load.
//!
//! Rows: the shipped build (`target/shipped/linux64/`, GUIDs and tokens embedded by
//! packaging) and, if present, a plain `cargo build --release` of the same source
//! (`target/release/`, renders the descriptions on first use), for the first and the last
//! model of each library and HalfTruck. Run after `cargo run --release -p packaging` (linux64 is enough)
//! and `cargo build --release`:
//!
//! `nice cargo run --release -p packaging --example bench_instantiate`

use packaging::{
    check_binary_accepts, describe_library, described_library, instantiate_and_initialize,
    library_file_name, timed_first_instantiate, workspace_root,
};
use std::path::Path;
use std::time::Instant;

const CYCLES: usize = 40;
const ROUNDS: usize = 15;

/// dlopen + the two symbols + dlclose.
fn load_only(path: &Path) {
    // SAFETY: our own FMU library; nothing is called.
    let lib = unsafe { libloading::Library::new(path) }.unwrap();
    // SAFETY: symbols are only looked up.
    unsafe {
        lib.get::<unsafe extern "C" fn()>(b"fmi2Instantiate\0")
            .unwrap();
        lib.get::<unsafe extern "C" fn()>(b"fmi2FreeInstance\0")
            .unwrap();
    }
    drop(lib);
}

fn per_cycle_us(mut f: impl FnMut()) -> f64 {
    let started = Instant::now();
    for _ in 0..CYCLES {
        f();
    }
    started.elapsed().as_secs_f64() * 1e6 / CYCLES as f64
}

/// The process's minor page faults so far (`/proc/self/stat`, field 10): a fault is most of
/// what a first touch of the library's code costs after a load.
fn minor_faults() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // the fields after the command name, which is in parentheses and may hold spaces
    let after_name = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    after_name
        .split_whitespace()
        .nth(7)
        .and_then(|f| f.parse().ok())
        .unwrap_or(f64::NAN)
}

fn faults_per_cycle(mut f: impl FnMut()) -> f64 {
    let before = minor_faults();
    for _ in 0..CYCLES {
        f();
    }
    (minor_faults() - before) / CYCLES as f64
}

fn main() {
    println!("{}\n", fmi_cs_testing::host_line());
    let root = workspace_root();
    println!("| library | model | dlopen + fmi2Instantiate + free + dlclose [µs] | dlopen + dlsym + dlclose bound [µs] | first instantiate [µs] | the same, timed around the two calls [µs] | its page faults | warm instantiate + free [µs] | first instantiate + initialization [µs] |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for krate in ["fmu-plant", "fmu-damper", "fmu-controller", "fmu-road"] {
        let file = library_file_name(krate);
        let describe = described_library(&root.join("target/describe"), krate);
        let models = match describe_library(&describe) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{krate}: {e} (run `cargo run --release -p packaging` first)");
                continue;
            }
        };
        let libraries = [
            ("shipped", root.join("target/shipped/linux64").join(&file)),
            ("plain cargo build", root.join("target/release").join(&file)),
        ];
        for (kind, path) in &libraries {
            if !path.exists() {
                eprintln!("{}: absent, row skipped", path.display());
                continue;
            }
            // the first model of the library (found first), HalfTruck (the example,
            // fifth of six) and the last (every GUID before it compared)
            let mut shown = vec![models.first().unwrap()];
            shown.extend(models.iter().find(|m| m.model_identifier == "HalfTruck"));
            if models.len() > 1 {
                shown.push(models.last().unwrap());
            }
            for model in shown {
                let (mut figure, mut bound, mut initialized, mut timed) =
                    (f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY);
                for _ in 0..ROUNDS {
                    // each cycle also times the two calls alone after its load: not a
                    // difference of two figures ten times its size, which the machine's
                    // drift blurs by ±10 µs
                    figure = figure.min(per_cycle_us(|| {
                        let took = timed_first_instantiate(path, model).unwrap();
                        timed = timed.min(took.as_secs_f64() * 1e6);
                    }));
                    bound = bound.min(per_cycle_us(|| load_only(path)));
                    // what a master's run pays before its first step, after a load (FMPy
                    // loads the library for every run): instantiate and initialize
                    initialized = initialized.min(per_cycle_us(|| {
                        instantiate_and_initialize(path, model).unwrap()
                    }));
                }
                // the same with the library kept loaded: what the model's own construction
                // costs once its code is paged in and its GUID known
                // SAFETY: our own FMU library, kept loaded across the calls.
                let resident = unsafe { libloading::Library::new(path) }.unwrap();
                let warm = (0..ROUNDS)
                    .map(|_| per_cycle_us(|| check_binary_accepts(path, model).unwrap()))
                    .fold(f64::INFINITY, f64::min);
                let warm = warm
                    - (0..ROUNDS)
                        .map(|_| per_cycle_us(|| load_only(path)))
                        .fold(f64::INFINITY, f64::min);
                drop(resident);
                // the page faults the first instantiate + free adds to a load (the same in
                // every round: counted once)
                let faults = faults_per_cycle(|| check_binary_accepts(path, model).unwrap())
                    - faults_per_cycle(|| load_only(path));
                println!(
                    "| {krate} ({kind}) | {} | {figure:.1} | {bound:.1} | {:.1} | {timed:.1} | {faults:.1} | {warm:.1} | {:.1} |",
                    model.model_identifier,
                    figure - bound,
                    initialized - bound
                );
            }
        }
    }
    println!("(target: fmi2Instantiate <= 20 µs, including the first after a load)");
}
