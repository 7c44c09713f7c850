//! The runtime shared by every vehicle FMU: a [`Mech`], its named corners and measuring
//! points, the held inputs, the integrated state and the port-contract outputs.

use crate::composed::{columns, steps_before_composing, Composed, MAX_COMPOSED_SUBSTEPS, SIG};
use crate::mech::{
    dof_mask, rec, sparse_dot, ElementState, Generic, Inputs, Layout, LayoutId, Mech, Point,
    DAMPER_WORK, DISSIPATED, EMAX, NMAX, NY, ROAD_WORK,
};
use crate::metrics::{Lockstep, TyreForceMetrics, WkRms};
use crate::vehicles::{
    FullCarLayout, HalfTruckLayout, PitchPlaneLayout, QuarterCarLayout, SeatLayout,
};
use serde::{Deserialize, Serialize};

/// Maximum number of corners (full car: 4).
pub const CMAX: usize = 4;
/// Maximum number of measuring points for accelerations (motorcycle/half car: cg, front,
/// rear; seat: seat, upper, lower).
pub const PMAX: usize = 3;

/// Most RK4 sub-steps one communication step may take: the bound on the work of a
/// `fmi2DoStep` (about 0.2 ms to 1 ms of CPU time at this count).
pub const MAX_SUBSTEPS: usize = 10_000;
/// The communication step the plants are built for (the reference systems' 1 ms): an
/// instance whose stiffest motion needs more than [`MAX_SUBSTEPS`] sub-steps in it is
/// refused at initialization. Shorter sub-steps than this are never needed.
pub const DESIGN_STEP: f64 = 1e-3;
/// Smallest sub-step, `DESIGN_STEP / MAX_SUBSTEPS` (also the lower bound of `dt_max`).
pub const DT_MIN: f64 = DESIGN_STEP / MAX_SUBSTEPS as f64;
/// `|λ|·h_sub` of the fastest motion, at most. Classical RK4 is stable up to 2.8 on the
/// imaginary and 2.79 on the negative real axis; at 0.25 its amplitude error per sub-step
/// is below 3e-6 and its phase error 8e-6 rad, so the sub-step is chosen for accuracy with
/// a tenfold stability margin.
pub const RK4_RATE_STEP: f64 = 0.25;

/// Which elements make up a corner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CornerMap {
    /// The suspension element (upper point = body corner, lower point = wheel or floor).
    pub susp: u8,
    /// The tyre element (upper point = wheel, lower point = road), if the corner has one.
    pub tyre: Option<u8>,
}

/// Port-contract outputs of one corner (sign convention of `shared/DESIGN.md`).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct CornerOut {
    /// `z_body_corner − z_wheel` from static equilibrium (positive = extension).
    pub deflection: f64,
    pub v_rel: f64,
    pub v_body: f64,
    pub a_body: f64,
    pub v_wheel: f64,
    pub a_wheel: f64,
    /// Dynamic spring force on the body, `−k_s·deflection` (the static part is
    /// `f_spring_static`).
    pub f_spring: f64,
    /// Total dynamic suspension force on the body (spring + passive damper + friction +
    /// external damper force).
    pub f_susp: f64,
    /// Tyre force − static tyre load (positive = more load on the road). For the seat, the
    /// dynamic force the seat suspension puts on the floor.
    pub f_tyre_dyn: f64,
    pub lifted: bool,
    /// Static tyre (or floor) load [N], positive = compressive.
    pub static_load: f64,
    /// Static spring force on the body [N].
    pub f_spring_static: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Plant {
    // ---- common parameters (settable through the variable table) ----
    /// Tyres may leave the road (a tyre cannot pull).
    pub lift_off: bool,
    /// Largest internal RK4 sub-step [s]; the communication step is divided evenly.
    pub dt_max: f64,
    /// Velocity scale of the smoothed Coulomb friction `F_r·tanh(v/v_eps)` [m/s].
    pub v_eps: f64,
    /// Time from which the online metrics average [s].
    pub metrics_start: f64,
    // ---- held inputs ----
    pub inp: Inputs,
    // ---- built at initialize ----
    pub mech: Mech,
    pub corners: [CornerMap; CMAX],
    pub nc: usize,
    pub points: [Point; PMAX],
    pub np: usize,
    // ---- state and outputs ----
    pub y: [f64; NY],
    pub qdd: [f64; NMAX],
    pub out: [CornerOut; CMAX],
    pub acc: [f64; PMAX],
    pub lift_off_count: i32,
    pub energy_stored: f64,
    /// Undamped natural frequencies of the linear model [Hz], ascending.
    pub f_nat: [f64; NMAX],
    /// Longest RK4 sub-step the stiffest motion allows, `RK4_RATE_STEP / |λ|max` [s]
    /// (`dt_max` caps it further).
    pub dt_stable: f64,
    /// Time at the start of the current/last communication step.
    pub t: f64,
    // ---- online metrics (updated after every RK4 sub-step) ----
    pub wk: [WkRms; PMAX],
    pub tyre_metrics: [TyreForceMetrics; CMAX],
    /// The metrics' output values, computed once per step (a master reads them, and the
    /// guard checks them, at least once per step; each is a division or a square root).
    pub metric_out: MetricOutputs,
    // ---- how the step is computed ----
    /// Bits of the last communication step size, and how many steps in a row had it: a
    /// step is composed ([`Composed`]) only after [`steps_before_composing`] steps of its
    /// size. With the bits of the last composed size and how many sizes were composed, part
    /// of the FMU state, so that a restored instance takes the same path, with the same
    /// bits, as the one it was saved from.
    pub last_step_bits: u64,
    pub steps_at_size: u32,
    pub last_composed_bits: u64,
    pub sizes_composed: u32,
    /// The composition for the current step size: a cache rebuilt from the parameters
    /// (not part of the FMU state). On the heap, allocated at initialization, so that a
    /// new instance (`fmi2Instantiate`, FMPy's once per run) neither zeroes nor copies its
    /// ~41 KB; absent after a restore from serialized bytes until the first step wants it.
    #[serde(skip)]
    pub composed: Option<Box<Composed>>,
    /// Always sub-step (tests and benchmarks compare the two paths; not a model parameter).
    #[serde(skip)]
    pub force_substepping: bool,
    /// Compose without AVX even where the processor has it (a test compares the two).
    #[serde(skip)]
    pub force_baseline_simd: bool,
    /// Steps taken by the composition since instantiation (a diagnostic for tests and
    /// benchmarks; not part of the FMU state).
    #[serde(skip)]
    pub composed_steps: u64,
    /// The sub-step count of the last step size (a cache, not part of the FMU state).
    #[serde(skip)]
    substep_cache: SubstepCache,
}

/// [`Plant::substeps`] for the step size and sub-step limits it was computed with: a master
/// steps with the same size again and again, and the count takes two divisions and two
/// `ceil` calls (a libm call on baseline x86-64), once in `check_step` and once in the step.
#[derive(Clone, Copy, Debug, Default)]
struct SubstepCache {
    key: [u64; 3],
    n: usize,
}

impl SubstepCache {
    fn key(h: f64, dt_max: f64, dt_stable: f64) -> [u64; 3] {
        [h.to_bits(), dt_max.to_bits(), dt_stable.to_bits()]
    }
}

/// [`WkRms::rms`], [`TyreForceMetrics::rms`] and [`TyreForceMetrics::damage`] at the end
/// of the last step (or at initialization).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct MetricOutputs {
    pub aw: [f64; PMAX],
    pub tyre_rms: [f64; CMAX],
    pub damage: [f64; CMAX],
}

impl Default for Plant {
    fn default() -> Self {
        Plant {
            lift_off: true,
            dt_max: 1e-4,
            v_eps: 0.01,
            metrics_start: 0.0,
            inp: Inputs::default(),
            mech: Mech::default(),
            corners: [CornerMap::default(); CMAX],
            nc: 0,
            points: [Point::default(); PMAX],
            np: 0,
            y: [0.0; NY],
            qdd: [0.0; NMAX],
            out: [CornerOut::default(); CMAX],
            acc: [0.0; PMAX],
            lift_off_count: 0,
            energy_stored: 0.0,
            f_nat: [0.0; NMAX],
            dt_stable: f64::INFINITY,
            t: 0.0,
            wk: Default::default(),
            tyre_metrics: Default::default(),
            metric_out: MetricOutputs::default(),
            last_step_bits: 0,
            steps_at_size: 0,
            last_composed_bits: 0,
            sizes_composed: 0,
            composed: None,
            force_substepping: false,
            force_baseline_simd: false,
            composed_steps: 0,
            substep_cache: SubstepCache::default(),
        }
    }
}

/// An empty composition on the heap. Out of line: building its ~41 KB on the stack inside
/// the step function would give that function a frame the size of it, probed page by page
/// at every step (measured: +42 instructions per QuarterCar exchange).
#[cold]
#[inline(never)]
fn new_composition() -> Box<Composed> {
    Box::default()
}

impl Plant {
    /// Install a freshly built mechanism, solve its static equilibrium and start at rest
    /// in it (parameters only: idempotent; the held inputs are kept).
    ///
    /// The start outputs are those of the vehicle at rest on a level road with no damper
    /// force (the inputs' start values, 0), whatever inputs a master set during
    /// initialization; those act from the first step on. So the plant's initial outputs
    /// depend on its parameters alone, as its model description declares: a master that
    /// sets inputs in Initialization Mode (libcosim) sees no algebraic loop through
    /// plant -> controller -> damper -> plant (the acceleration outputs would otherwise
    /// depend on f_damper at t0), and gets the same start values as one that sets them
    /// afterwards (our runner).
    pub fn configure(
        &mut self,
        start_time: f64,
        mut mech: Mech,
        corners: &[CornerMap],
        points: &[Point],
        inertia: &[&str],
    ) -> Result<(), String> {
        crate::vehicles::positive("dt_max", self.dt_max)?;
        crate::vehicles::positive("v_eps", self.v_eps)?;
        if self.dt_max < DT_MIN {
            return Err(format!(
                "parameter 'dt_max' = {:e} s: sub-steps shorter than {DT_MIN:e} s are never \
                 needed and would cost more than {MAX_SUBSTEPS} per {DESIGN_STEP} s step",
                self.dt_max
            ));
        }
        mech.lift_off = self.lift_off;
        mech.v_eps = self.v_eps;
        mech.solve_static()?;
        // (one eigenvalue analysis serves the stability check and the f_n outputs)
        let f_nat = mech.natural_frequencies();
        // The stability check first: where the motion is too fast (or not computable) it
        // names the parameter to change.
        self.dt_stable = stable_substep(&mech, &f_nat, inertia)?;
        self.f_nat = f_nat;
        if !self.f_nat.iter().all(|f| f.is_finite()) {
            return Err("the natural frequencies of the linear model could not be computed".into());
        }
        self.mech = mech;
        self.nc = corners.len();
        self.corners[..corners.len()].copy_from_slice(corners);
        self.np = points.len();
        self.points[..points.len()].copy_from_slice(points);
        self.y = [0.0; NY];
        self.t = start_time;
        // allocated once per instance, here rather than at instantiation (see the field)
        self.composed.get_or_insert_with(new_composition).clear();
        self.last_step_bits = 0;
        self.steps_at_size = 0;
        self.last_composed_bits = 0;
        self.sizes_composed = 0;
        self.lift_off_count = 0;
        for c in 0..self.nc {
            self.out[c].lifted = false;
        }
        let held = std::mem::take(&mut self.inp);
        self.update(0.0);
        self.inp = held;
        for p in 0..self.np {
            self.wk[p] = WkRms::new(self.metrics_start);
            self.wk[p].update(start_time, self.acc[p]);
        }
        for c in 0..self.nc {
            let f_static = self.out[c].static_load;
            self.tyre_metrics[c] = TyreForceMetrics::new(f_static, self.metrics_start)
                .map_err(|e| format!("static load of corner {c}: {e}"))?;
            self.tyre_metrics[c].update(start_time, self.out[c].f_tyre_dyn);
        }
        self.refresh_metric_outputs();
        Ok(())
    }

    fn refresh_metric_outputs(&mut self) {
        for p in 0..self.np {
            self.metric_out.aw[p] = self.wk[p].rms();
        }
        for c in 0..self.nc {
            self.metric_out.tyre_rms[c] = self.tyre_metrics[c].rms();
            self.metric_out.damage[c] = self.tyre_metrics[c].damage();
        }
    }

    /// Sub-steps for a communication step `h`: as many as `dt_max` asks for, or as the
    /// stiffest motion needs if that is more (then `dt_max` is only a cap). For the
    /// default parameters `dt_stable` is far above `dt_max`, so the count is
    /// `ceil(h/dt_max)` as it always was.
    pub fn substeps(&self, h: f64) -> usize {
        let cache = self.substep_cache;
        if cache.key == SubstepCache::key(h, self.dt_max, self.dt_stable) {
            return cache.n;
        }
        self.count_substeps(h)
    }

    /// [`Plant::substeps`], remembered for the next call with the same step size.
    fn substeps_remembered(&mut self, h: f64) -> usize {
        let key = SubstepCache::key(h, self.dt_max, self.dt_stable);
        if self.substep_cache.key != key {
            self.substep_cache = SubstepCache {
                key,
                n: self.count_substeps(h),
            };
        }
        self.substep_cache.n
    }

    fn count_substeps(&self, h: f64) -> usize {
        let by = |dt: f64| ((h / dt) * (1.0 - 1e-12)).ceil();
        by(self.dt_max)
            .max(by(self.dt_stable))
            .clamp(1.0, usize::MAX as f64) as usize
    }

    /// Refuse a communication step that would take more than [`MAX_SUBSTEPS`] sub-steps
    /// (a hang for the master), saying which step would work.
    pub fn check_step(&self, h: f64) -> Result<(), String> {
        let n = self.substeps(h);
        if n <= MAX_SUBSTEPS {
            return Ok(());
        }
        let dt = self.dt_max.min(self.dt_stable);
        Err(format!(
            "communicationStepSize {h} s would need {n} RK4 sub-steps of {dt:.3e} s \
             (dt_max = {:e} s, stiffest motion {:.3e} s); at most {MAX_SUBSTEPS} are taken per \
             step: use steps of at most {:.6e} s{}",
            self.dt_max,
            self.dt_stable,
            dt * MAX_SUBSTEPS as f64,
            if self.dt_max < self.dt_stable {
                " or a larger dt_max"
            } else {
                ""
            }
        ))
    }

    /// Advance from `t` by `h` with the inputs held. No allocation. The metrics and the
    /// lift-off detection see every RK4 sub-step; the port outputs are those at `t + h`.
    pub fn step(&mut self, t: f64, h: f64) {
        if h.to_bits() == self.last_step_bits {
            self.steps_at_size = self.steps_at_size.saturating_add(1);
        } else {
            self.last_step_bits = h.to_bits();
            self.steps_at_size = 1;
        }
        // Friction is a parameter: without it the force loop is compiled without tanh.
        if self.mech.has_friction() {
            self.step_layout::<true>(t, h)
        } else {
            self.step_layout::<false>(t, h)
        }
    }

    fn step_layout<const FRICTION: bool>(&mut self, t: f64, h: f64) {
        match self.mech.layout {
            LayoutId::Generic => self.step_with::<Generic, FRICTION>(t, h),
            LayoutId::QuarterCar => self.step_with::<QuarterCarLayout, FRICTION>(t, h),
            LayoutId::PitchPlane => self.step_with::<PitchPlaneLayout, FRICTION>(t, h),
            LayoutId::FullCar => self.step_with::<FullCarLayout, FRICTION>(t, h),
            LayoutId::HalfTruck => self.step_with::<HalfTruckLayout, FRICTION>(t, h),
            LayoutId::Seat => self.step_with::<SeatLayout, FRICTION>(t, h),
        }
    }

    /// [`Plant::step`] with the force loop of layout `L`.
    fn step_with<L: Layout, const FRICTION: bool>(&mut self, t: f64, h: f64) {
        let n = self.substeps_remembered(h);
        if !FRICTION
            && !self.force_substepping
            && n <= MAX_COMPOSED_SUBSTEPS
            && self.steps_at_size
                > steps_before_composing(h.to_bits(), self.last_composed_bits, self.sizes_composed)
        {
            if self.last_composed_bits != h.to_bits() || self.sizes_composed == 0 {
                self.last_composed_bits = h.to_bits();
                self.sizes_composed = self.sizes_composed.saturating_add(1);
            }
            // (allocates only in the first step after a restore from serialized bytes)
            let composed = self.composed.get_or_insert_with(new_composition);
            if !composed.built_for(h) {
                composed.build(
                    &self.mech,
                    &self.points[..self.np.min(PMAX)],
                    &self.corners[..self.nc.min(CMAX)],
                    h,
                    n,
                );
            }
            if composed.usable() && self.composed_step_dispatched::<L>(t, h, n) {
                self.composed_steps += 1;
                return;
            }
        }
        self.t = t;
        let hs = h / n as f64;
        let mut k = [0.0; NY];
        let mut elements = [ElementState::default(); EMAX];
        // The DOFs each measuring point involves (1 of 7 for a heave point): its
        // acceleration after every sub-step sums only those terms.
        let mut point_dofs = [0u8; PMAX];
        for p in 0..self.np.min(PMAX) {
            point_dofs[p] = dof_mask(&self.points[p]);
        }
        self.mech.derivative_with::<L, { rec::NONE }, FRICTION>(
            &self.y,
            &self.inp,
            0.0,
            &mut k,
            &mut elements,
        );
        // Past the metrics' start (the usual case) every metric takes the same branches
        // at every sub-step: decided here once (see `Lockstep`).
        let mut lockstep = Lockstep::begin(
            &self.wk[..self.np.min(PMAX)],
            &self.tyre_metrics[..self.nc.min(CMAX)],
            t,
            hs,
            n,
        );
        for s in 0..n {
            let tau0 = s as f64 * hs;
            self.mech
                .rk4_substep_with::<L, FRICTION>(&mut self.y, &self.inp, tau0, hs, &k);
            let tau = (s + 1) as f64 * hs;
            // derivative at the new state: its accelerations for the outputs and metrics,
            // the element forces for the metrics and outputs, and the first RK4 stage of
            // the next sub-step
            // (the outputs need every element's state after the last sub-step only)
            if s + 1 == n {
                self.mech.derivative_recorded::<L, { rec::ALL }, FRICTION>(
                    &self.y,
                    &self.inp,
                    tau,
                    &mut k,
                    &mut elements,
                );
            } else {
                self.mech
                    .derivative_recorded::<L, { rec::FORCES }, FRICTION>(
                        &self.y,
                        &self.inp,
                        tau,
                        &mut k,
                        &mut elements,
                    );
            }
            self.qdd.copy_from_slice(&k[NMAX..2 * NMAX]);
            if s + 1 == n {
                self.fill_from(&elements);
            } else {
                self.sample(&elements, &point_dofs);
            }
            self.update_metrics_at(&mut lockstep, t + tau);
        }
        if let Some(l) = lockstep {
            l.end(
                &mut self.wk[..self.np.min(PMAX)],
                &mut self.tyre_metrics[..self.nc.min(CMAX)],
            );
        }
        self.refresh_metric_outputs();
    }

    /// [`Plant::composed_step`], compiled for AVX where the processor has it: the step's
    /// combinations of columns run four lanes at a time instead of SSE2's two. Without FMA
    /// (AVX alone has none) every lane does the same IEEE operations in the same order, so
    /// the numbers are the same bit for bit on either path
    /// (`tests::composed_step_is_the_same_with_and_without_avx`).
    #[inline(always)]
    fn composed_step_dispatched<L: Layout>(&mut self, t: f64, h: f64, n: usize) -> bool {
        #[cfg(target_arch = "x86_64")]
        if !self.force_baseline_simd && std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX (detected just above; std caches the answer).
            return unsafe { self.composed_step_avx::<L>(t, h, n) };
        }
        self.composed_step::<L>(t, h, n)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn composed_step_avx<L: Layout>(&mut self, t: f64, h: f64, n: usize) -> bool {
        self.composed_step::<L>(t, h, n)
    }

    /// [`Plant::step_with`] by the composition built for `h` (`n` sub-steps), if every tyre
    /// stays on the road over the step (else nothing is changed and it returns false). The
    /// same samples, outputs and state as the sub-stepping, up to rounding.
    #[inline(always)]
    fn composed_step<L: Layout>(&mut self, t: f64, h: f64, n: usize) -> bool {
        let Some(c) = self.composed.as_deref() else {
            return false;
        };
        // The sizes as constants of the layout where it has them, so that every loop over
        // the columns below is unrolled (the same operations in the same order: the same
        // numbers); they are the mechanism's own (a test checks every plant).
        let sizes = L::SIZES.unwrap_or(c.sizes());
        if sizes != c.sizes() {
            return false;
        }
        let w = columns(sizes);
        let (z, dz, u) = (&self.inp.z_road, &self.inp.dz_road, &self.inp.u);
        let x0 = c.start_vector(&self.y, z, dz, u, sizes);
        if !c.stays_in_contact(&x0, w) {
            return false;
        }
        // Everything the composition gives, first: the signals after each inner sub-step
        // and the end state (all linear in x0), so that the metrics below may take the
        // plant mutably.
        let inner = (n - 1).min(MAX_COMPOSED_SUBSTEPS - 1);
        // Uninitialised rows, of which the first `inner` are written: zeroing all of them
        // first was a 1.2 KB `memset` call at every step.
        let mut rows = [std::mem::MaybeUninit::<[f64; SIG]>::uninit(); MAX_COMPOSED_SUBSTEPS - 1];
        for (s, row) in rows[..inner].iter_mut().enumerate() {
            row.write(c.signals(s, &x0, w));
        }
        // SAFETY: the first `inner` rows were written just above; `MaybeUninit<T>` has the
        // layout of `T`.
        let samples: &[[f64; SIG]] =
            unsafe { std::slice::from_raw_parts(rows.as_ptr().cast::<[f64; SIG]>(), inner) };
        let (end, growth) = c.end_state(&x0, w);
        self.t = t;
        let hs = h / n as f64;
        let (np, nc) = (self.np.min(PMAX), self.nc.min(CMAX));
        let mut lockstep = Lockstep::begin(&self.wk[..np], &self.tyre_metrics[..nc], t, hs, n);
        // The metrics read the signals where they are: the plant's own copies (`acc`,
        // `out[c].f_tyre_dyn`) are written once, for the end of the step, by `fill_from`.
        // No tyre leaves the road in a composed step, and none was off it at the start
        // (`stays_in_contact`), so the lift-off flags stay as they are.
        match lockstep.as_mut() {
            Some(window) => {
                // Each metric through all the samples of the inner sub-steps, one metric at
                // a time (a Wk filter's state still goes through memory at every sample, as
                // perf shows: its loop holds the call that recomputes its coefficients when
                // the interval changes; README: a variant without it). Every metric does
                // the same operations on the same samples in the same order as sample by
                // sample (the metrics are independent of each other), so the numbers are
                // the same.
                let mut weights = [(0.0, 0.0, 0.0); MAX_COMPOSED_SUBSTEPS - 1];
                for (s, weight) in weights[..inner].iter_mut().enumerate() {
                    *weight = window.advance(t + (s + 1) as f64 * hs);
                }
                let weights = &weights[..inner];
                for (p, wk) in self.wk[..np].iter_mut().enumerate() {
                    for (signals, &w) in samples.iter().zip(weights) {
                        wk.update_lockstep(w, signals[p]);
                    }
                }
                for (c, metric) in self.tyre_metrics[..nc].iter_mut().enumerate() {
                    for (signals, &w) in samples.iter().zip(weights) {
                        metric.update_lockstep(w, signals[(np + c).min(SIG - 1)]);
                    }
                }
            }
            None => {
                // (the metrics' plain path reads the plant's copies)
                for (s, signals) in samples.iter().enumerate() {
                    for (acc, &a) in self.acc[..np].iter_mut().zip(signals) {
                        *acc = a;
                    }
                    for (o, &f) in self.out[..nc].iter_mut().zip(&signals[np..]) {
                        o.f_tyre_dyn = f;
                    }
                    self.update_metrics(t + (s + 1) as f64 * hs);
                }
            }
        }
        self.y[..2 * NMAX].copy_from_slice(&end);
        for (integral, g) in self.y[ROAD_WORK..=DISSIPATED].iter_mut().zip(growth) {
            *integral += g;
        }
        // The end of the step as the sub-stepping ends it: one derivative evaluation gives
        // the accelerations and every element's state for the outputs.
        let tau = n as f64 * hs;
        let mut k = [0.0; NY];
        let mut elements = [ElementState::default(); EMAX];
        self.mech.derivative_recorded::<L, { rec::ALL }, false>(
            &self.y,
            &self.inp,
            tau,
            &mut k,
            &mut elements,
        );
        self.qdd.copy_from_slice(&k[NMAX..2 * NMAX]);
        self.fill_from(&elements);
        self.update_metrics_at(&mut lockstep, t + tau);
        if let Some(l) = lockstep {
            l.end(&mut self.wk[..np], &mut self.tyre_metrics[..nc]);
        }
        self.refresh_metric_outputs();
        true
    }

    /// Give the metrics the current signals as the sample at `t` (by the lockstep path
    /// where it applies).
    #[inline(always)]
    fn update_metrics_at(&mut self, lockstep: &mut Option<Lockstep>, t: f64) {
        match lockstep {
            Some(l) => {
                let w = l.advance(t);
                for p in 0..self.np.min(PMAX) {
                    self.wk[p].update_lockstep(w, self.acc[p]);
                }
                for c in 0..self.nc.min(CMAX) {
                    self.tyre_metrics[c].update_lockstep(w, self.out[c].f_tyre_dyn);
                }
            }
            None => self.update_metrics(t),
        }
    }

    /// The signals the metrics and the lift-off counter need, from the element states of
    /// the current sub-step (cheaper than [`Plant::update`]: no port outputs).
    #[inline]
    fn sample(&mut self, elements: &[ElementState; EMAX], point_dofs: &[u8; PMAX]) {
        for p in 0..self.np.min(PMAX) {
            // the acceleration part of `Mech::point_motion` (its velocity is not needed),
            // without the terms of zero coefficients: the same sum (see `sparse_dot`)
            self.acc[p] = sparse_dot(&self.points[p].c, point_dofs[p], &self.qdd);
        }
        for c in 0..self.nc {
            let map = self.corners[c];
            let idx = map.tyre.unwrap_or(map.susp) as usize;
            let st = elements[idx];
            let o = &mut self.out[c];
            o.f_tyre_dyn = st.f;
            if map.tyre.is_some() {
                if st.lifted && !o.lifted {
                    self.lift_off_count += 1;
                }
                o.lifted = st.lifted;
            }
        }
    }

    #[inline]
    fn update_metrics(&mut self, t: f64) {
        for p in 0..self.np {
            self.wk[p].update(t, self.acc[p]);
        }
        for c in 0..self.nc {
            self.tyre_metrics[c].update(t, self.out[c].f_tyre_dyn);
        }
    }

    /// Outputs at `τ` into the held step (after a step: `τ = h`).
    pub fn update(&mut self, tau: f64) {
        self.qdd = self.mech.accelerations(&self.y, &self.inp, tau);
        self.fill(tau);
    }

    /// Port outputs from the state and `self.qdd`, `τ` into the held step.
    fn fill(&mut self, tau: f64) {
        let mut elements = [ElementState::default(); EMAX];
        for idx in 0..self.mech.ne.min(EMAX) {
            elements[idx] = self.mech.element_at(idx, &self.y, &self.inp, tau);
        }
        self.fill_from(&elements);
    }

    /// Port outputs from the state, `self.qdd` and the state of every element there (the
    /// last derivative evaluation of a step recorded them: the same numbers
    /// [`Mech::element_at`] gives).
    fn fill_from(&mut self, elements: &[ElementState; EMAX]) {
        for c in 0..self.nc {
            let map = self.corners[c];
            let e = &self.mech.elems[map.susp as usize];
            let s = elements[map.susp as usize];
            let (v_body, a_body) = self
                .mech
                .point_motion(&e.upper, &self.y, &self.qdd, &self.inp);
            let (v_wheel, a_wheel) = self
                .mech
                .point_motion(&e.lower, &self.y, &self.qdd, &self.inp);
            let o = &mut self.out[c];
            o.deflection = s.d;
            o.v_rel = s.v;
            o.v_body = v_body;
            o.a_body = a_body;
            o.v_wheel = v_wheel;
            o.a_wheel = a_wheel;
            o.f_spring = s.f_spring;
            o.f_susp = s.f;
            o.f_spring_static = e.preload;
            match map.tyre {
                Some(t) => {
                    let ts = elements[t as usize];
                    o.f_tyre_dyn = ts.f;
                    o.static_load = self.mech.elems[t as usize].preload;
                    if ts.lifted && !o.lifted {
                        self.lift_off_count += 1;
                    }
                    o.lifted = ts.lifted;
                }
                None => {
                    // Base-excited seat: the load on the floor is the suspension force on
                    // the seat (it pushes the floor down as much as it pushes the seat up).
                    o.f_tyre_dyn = s.f;
                    o.static_load = e.preload;
                }
            }
        }
        for p in 0..self.np {
            let pt = self.points[p];
            self.acc[p] = self.mech.point_motion(&pt, &self.y, &self.qdd, &self.inp).1;
        }
        self.energy_stored = self.mech.stored_energy_of(&self.y, elements);
    }

    /// The integrated state must stay finite (the layer checks the outputs).
    pub fn check_finite(&self) -> Result<(), String> {
        // one pass in vector lanes (this runs after every step)
        if fmi_cs::all_finite(&self.y) {
            return Ok(());
        }
        match self.y.iter().position(|x| !x.is_finite()) {
            None => Ok(()),
            Some(i) => Err(format!(
                "integrator state {i} = {} is not finite",
                self.y[i]
            )),
        }
    }

    /// Work done on the vehicle by the road (or floor) since the start [J].
    pub fn road_work(&self) -> f64 {
        self.y[ROAD_WORK]
    }
    /// Work done by the external damper forces [J] (negative when they dissipate).
    pub fn damper_work(&self) -> f64 {
        self.y[DAMPER_WORK]
    }
    /// Energy dissipated by the passive dampers and friction [J].
    pub fn dissipated(&self) -> f64 {
        self.y[DISSIPATED]
    }
}

/// The sub-step the stiffest motion of `mech` allows, or why the instance is refused: its
/// fastest motion would need sub-steps below [`DT_MIN`]. The message names the mass of the
/// DOF that moves fastest and the value that would be accepted (about: the mode involves
/// other DOFs too).
fn stable_substep(mech: &Mech, f_nat: &[f64; NMAX], inertia: &[&str]) -> Result<f64, String> {
    let (rate, dof, damped) = mech.rate_bound_with(f_nat);
    let dt = RK4_RATE_STEP / rate;
    if dt >= DT_MIN {
        return Ok(dt);
    }
    let limit = RK4_RATE_STEP / DT_MIN;
    let name = inertia.get(dof).copied().unwrap_or("a mass");
    let m = mech.mass[dof];
    // The mass at which this DOF alone would move at the limit rate: sqrt(K_ii/m) or
    // C_ii/m equal to it.
    let needed = if damped {
        mech.damping_bound()[dof][dof] / limit
    } else {
        mech.stiffness()[dof][dof] / (limit * limit)
    };
    Err(format!(
        "parameter '{name}' = {m:e}: the fastest motion of this vehicle, dominated by '{name}', \
         has a rate of {rate:.3e} 1/s ({what}); explicit RK4 follows at most {limit:.3e} 1/s \
         within {MAX_SUBSTEPS} sub-steps per {DESIGN_STEP} s step. Increase '{name}' to about \
         {needed:.3e} or more, or lower the {what} acting on it",
        what = if damped {
            "damping or friction F_r/v_eps"
        } else {
            "stiffness"
        }
    ))
}
