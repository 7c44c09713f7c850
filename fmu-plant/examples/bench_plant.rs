//! Cost of one co-simulation exchange of each vehicle FMU through its C ABI, beside the
//! least a model of its size can cost, both measured in the same run:
//!
//! - figure: `fmi2SetReal` (every Real input) + `fmi2DoStep` (1 ms, default 0.1 ms RK4
//!   sub-steps, the online metrics included) + `fmi2GetReal` (every Real output). The
//!   default plants are linear and their tyres stay on the road under these inputs, so
//!   after their first 3 steps they take the composed step (`fmu_plant::composed`), with
//!   AVX where the processor has it (printed): the figure is that path's;
//! - bound: a DENSE linear RK4 of the same state size (2 × DOFs) and the same number of
//!   sub-steps on nalgebra `SMatrix` (`ẋ = A x + b`, A from the vehicle's own M, K, C), no
//!   FMI calls, no outputs, no metrics, compiled like the rest for the baseline x86-64
//!   (SSE2). For the bound at AVX width build the whole bench with
//!   `RUSTFLAGS="-C target-feature=+avx"` (into its own `CARGO_TARGET_DIR`): a bound
//!   function marked `#[target_feature(enable = "avx")]` alone measured slower than the
//!   baseline one, nalgebra's loops not being compiled for it.
//!
//! - the model's step alone: `Model::do_step` called from Rust with the same inputs set
//!   through the variable table, no FMI call, no output read, no guard (the figure less
//!   this is the cost of the exchange itself);
//! - the same figure late in a run: an instance started at t = 1 h (`fmi2SetupExperiment`),
//!   where the metrics' sample intervals, differences of times near 3600 s, carry ~1e-12 s
//!   of rounding (the Wk filters once recomputed their coefficients for it: 5–9× the cost).
//!
//! The machine is shared: the two are timed in interleaved rounds and the fastest round of
//! each is kept, so the ratio holds even when the absolute numbers drift.
//! Run (briefly, niced): `nice cargo run --release -p fmu-plant --example bench_plant`.

use fmi_cs::Model;
use fmi_cs_testing::{built_library, cost_beside_bound, real_inputs, real_outputs};
use fmi_cs_testing::{Exchange, Instance, Library};
use fmu_plant::mech::Mech;
use fmu_plant::{FullCar, HalfCar, HalfTruck, Motorcycle, QuarterCar, Seat};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;

const H: f64 = 1e-3;

/// Dense `ẋ = A x + b` with `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` of the vehicle (N = 2 × DOFs).
struct DenseRk4<const N: usize> {
    a: SMatrix<f64, N, N>,
    b: SVector<f64, N>,
    x: SVector<f64, N>,
    substeps: usize,
}

impl<const N: usize> DenseRk4<N> {
    fn of(mech: &Mech, substeps: usize) -> Self {
        let n = N / 2;
        assert_eq!(n, mech.n);
        let (k, c) = (mech.stiffness(), mech.damping());
        let mut a = SMatrix::<f64, N, N>::zeros();
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -k[i][j] / mech.mass[i];
                a[(n + i, n + j)] = -c[i][j] / mech.mass[i];
            }
        }
        let b = SVector::<f64, N>::from_fn(|i, _| if i >= n { 1e-3 } else { 0.0 });
        DenseRk4 {
            a,
            b,
            x: SVector::zeros(),
            substeps,
        }
    }

    fn step(&mut self) {
        let hs = H / self.substeps as f64;
        let (a, b) = (&self.a, &self.b);
        let f = |x: &SVector<f64, N>| a * x + b;
        let mut x = self.x;
        for _ in 0..self.substeps {
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (0.5 * hs)));
            let k3 = f(&(x + k2 * (0.5 * hs)));
            let k4 = f(&(x + k3 * hs));
            x += (k1 + (k2 + k3) * 2.0 + k4) * (hs / 6.0);
        }
        self.x = black_box(x);
    }
}

/// Every Real input gets a slow small triangle wave, 1.5 Hz, phase by input (the cost does
/// not depend on the values; a triangle instead of a sine keeps the harness's own cost —
/// a libm `sin` per input, ~10 % of a small plant's figure — out of the FMU's figure).
fn input(k: usize, t: f64) -> f64 {
    let phase = 1.5 * t + 0.16 * k as f64;
    1e-3 * (4.0 * (phase - (phase + 0.5).floor()).abs() - 1.0)
}

/// Start time of the late-run figure: one hour.
const LATE: f64 = 3600.0;

fn row<M: Model, const N: usize>(lib: &Library, mech: &Mech, substeps: usize) {
    let guid = fmi_cs::model_description::guid::<M>();
    let inst = Instance::new(lib, &guid);
    inst.initialize();
    let (inputs, outputs) = (real_inputs::<M>(), real_outputs::<M>());
    let (ni, no) = (inputs.len(), outputs.len());
    let mut ex = Exchange::new(&inst, inputs.clone(), outputs.clone(), input, H);
    let mut dense = DenseRk4::<N>::of(mech, substeps);
    let (figure, bound) = cost_beside_bound(|| ex.step(), || dense.step(), 20_000, 5);
    let late = Instance::new(lib, &guid);
    late.initialize_at(LATE);
    let mut ex_late = Exchange::new(&late, inputs, outputs, input, H);
    ex_late.t = LATE;
    let (late_figure, late_bound) =
        cost_beside_bound(|| ex_late.step(), || dense.step(), 20_000, 5);
    let (alone, alone_bound) = model_step_alone::<M, N>(&mut dense);
    println!(
        "| {:<10} | {:>2} | {ni:>2} in, {no:>2} out | {substeps:>2} | {figure:>7.0} | {bound:>7.0} | {:>5.2} | {late_figure:>7.0} | {:>5.2} | {alone:>5.0} ({:.2}) |",
        M::MODEL_IDENTIFIER,
        N,
        figure / bound,
        late_figure / late_bound,
        alone / alone_bound
    );
}

/// The model's own step, without the FMI layer: the same inputs set through the variable
/// table's setters and `Model::do_step` called from Rust (the crate compiled into this
/// bench), no output read, no guard, beside the same bound. The figure less this is what
/// the exchange through the C ABI costs: the calls, the finiteness guard of every output,
/// and the copies of the values in and out.
fn model_step_alone<M: Model, const N: usize>(dense: &mut DenseRk4<N>) -> (f64, f64) {
    use fmi_cs::model_description::Access;
    let mut model = M::fresh();
    model.initialize(0.0).expect("default parameters");
    let setters: Vec<fn(&mut M, f64)> = real_inputs::<M>()
        .iter()
        .filter_map(|&r| match M::VARIABLES[r as usize].access {
            Access::Real(_, Some(set)) => Some(set),
            _ => None,
        })
        .collect();
    let mut t = 0.0;
    cost_beside_bound(
        || {
            for (k, set) in setters.iter().enumerate() {
                set(&mut model, input(k, t));
            }
            model.do_step(t, H).expect("a step");
            t += H;
        },
        || dense.step(),
        20_000,
        5,
    )
}

fn main() {
    println!("{}\n", fmi_cs_testing::host_line());
    // SAFETY: the library built from this crate.
    let lib = unsafe { Library::load(&built_library("fmu_plant")) };
    step_costs(&lib);
    // unloaded here, so that the next load starts with no GUID cached
    drop(lib);

    // fmi2Instantiate + fmi2FreeInstance: the first call of a model in a loaded library
    // computes its GUID (renders its model description), later ones compare the cached one.
    println!();
    println!(
        "| FMU | first fmi2Instantiate after load [µs] | fmi2Instantiate + fmi2FreeInstance [µs] |"
    );
    println!("|---|---|---|");
    // SAFETY: as above.
    let lib = unsafe { Library::load(&built_library("fmu_plant")) };
    instantiate_cost::<HalfTruck>(&lib);
    instantiate_cost::<QuarterCar>(&lib);
    instantiate_cost::<Seat>(&lib);
}

fn step_costs(lib: &Library) {
    #[cfg(target_arch = "x86_64")]
    println!(
        "(composed step with AVX: {})\n",
        std::arch::is_x86_feature_detected!("avx")
    );
    println!("| FMU | states | C-ABI exchange | RK4 sub-steps | ns per 1 ms step | dense linear RK4 bound [ns] | ratio | ns per step from t = 1 h | ratio | model step alone, no FMI layer [ns] (ratio) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let subs = |p: &fmu_plant::plant::Plant| p.substeps(H);
    let m = QuarterCar::default();
    row::<QuarterCar, 4>(lib, &m.plant.mech, subs(&m.plant));
    let m = HalfCar::default();
    row::<HalfCar, 8>(lib, &m.plant.mech, subs(&m.plant));
    let m = Motorcycle::default();
    row::<Motorcycle, 8>(lib, &m.plant.mech, subs(&m.plant));
    let m = FullCar::default();
    row::<FullCar, 14>(lib, &m.plant.mech, subs(&m.plant));
    let m = HalfTruck::default();
    row::<HalfTruck, 14>(lib, &m.plant.mech, subs(&m.plant));
    let m = Seat::default();
    row::<Seat, 6>(lib, &m.plant.mech, subs(&m.plant));
}

fn instantiate_cost<M: Model>(lib: &Library) {
    let guid = fmi_cs::model_description::guid::<M>();
    let started = std::time::Instant::now();
    drop(Instance::new(lib, &guid));
    let first = started.elapsed().as_secs_f64() * 1e6;
    let calls = 200;
    let best = (0..5)
        .map(|_| {
            let started = std::time::Instant::now();
            for _ in 0..calls {
                drop(Instance::new(lib, &guid));
            }
            started.elapsed().as_secs_f64() * 1e6 / calls as f64
        })
        .fold(f64::INFINITY, f64::min);
    println!("| {} | {first:.0} | {best:.1} |", M::MODEL_IDENTIFIER);
}
