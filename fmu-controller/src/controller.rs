//! The part every controller FMU shares: the port set, sample-and-hold, measurement noise,
//! chatter removal and switch counting. A control law only supplies [`Law::demand`] and its
//! parameter rows (see [`controller_fmu!`](crate::controller_fmu)).
//!
//! # Timing (the co-simulation contract of the set)
//! `force_demand` has direct feedthrough from every input: it is recomputed in
//! `update_outputs` from the inputs the master has just set, so a Gauss–Seidel master sees
//! no loop delay. Sample instants are `t_k = t0 + k·sample_period`. A sample is taken at the
//! first communication point at or after `t_k` (with a 1e-9 relative tolerance), from the
//! inputs present at that point; between samples the demand is held (zero-order hold). With
//! `sample_period` equal to (or a multiple of) the communication step this is exact. When
//! the period is shorter than the step, every communication point is a sample point.
//!
//! # Idempotence
//! `update_outputs` may be called any number of times per communication point (each
//! `fmi2SetReal` on an input marks the outputs stale). It computes a *trial* sample from the
//! committed state and never changes that state: the law is cloned before it is asked, the
//! noise is a pure function of `(noise_seed, sample index, channel)`, and the chatter
//! history and switch count are only advanced when the step is taken (`do_step` commits the
//! trial of the sample index it belongs to).

use crate::Describe;
use serde::{Deserialize, Serialize};

/// The per-corner sensor set: the inputs of every controller FMU (`../shared/DESIGN.md`).
/// All displacements/velocities positive up from static equilibrium;
/// `deflection = z_body − z_wheel`; `f_spring` is the spring force on the body (positive
/// up, so a linear spring gives `f_spring = −k·deflection`); `f_tyre_dyn` = tyre force −
/// static load.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    pub deflection: f64,
    pub v_rel: f64,
    pub v_body: f64,
    pub a_body: f64,
    pub v_wheel: f64,
    pub a_wheel: f64,
    pub f_spring: f64,
    pub f_tyre_dyn: f64,
}

/// Input names in table order; `force_demand` and the other outputs depend on all of them.
pub const INPUT_NAMES: [&str; 8] = [
    "deflection",
    "v_rel",
    "v_body",
    "a_body",
    "v_wheel",
    "a_wheel",
    "f_spring",
    "f_tyre_dyn",
];

/// Measured values closer to zero than this are taken as exactly zero (per channel, in
/// the units of `INPUT_NAMES`: m, m/s, m/s, m/s2, m/s, m/s2, N, N), so that no switching
/// decision (the sign of `v_body*v_rel`, `f*v_rel`, ...) turns on round-off. Two masters
/// whose clocks differ in the last bit (t = k*h versus t += h) give a wheel at the edge of
/// a bump v_rel = 0.0 in one and 5.6e-15 m/s in the other, and without this band a
/// different switching sequence. The band is 6 orders of magnitude below the smallest
/// motion a suspension control law acts on (um/s, mN) and as far above the round-off of
/// any physical signal (1e-16 relative).
pub const SENSOR_DEADBAND: [f64; 8] = [1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-6, 1e-6];

impl Sensors {
    pub const CHANNELS: usize = 8;

    pub fn to_array(self) -> [f64; 8] {
        [
            self.deflection,
            self.v_rel,
            self.v_body,
            self.a_body,
            self.v_wheel,
            self.a_wheel,
            self.f_spring,
            self.f_tyre_dyn,
        ]
    }

    pub fn from_array(a: [f64; 8]) -> Self {
        Sensors {
            deflection: a[0],
            v_rel: a[1],
            v_body: a[2],
            a_body: a[3],
            v_wheel: a[4],
            a_wheel: a[5],
            f_spring: a[6],
            f_tyre_dyn: a[7],
        }
    }
}

/// What a law asks for at one sample: the force on the body (positive up) and whether the
/// law is in its "on" (high-damping / cancelling) structure. Switches of `on` are what the
/// FMU counts ([Guglielmino 2008] §7.6.8 measures chattering as the number of on/off switches).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demand {
    pub force: f64,
    pub on: bool,
}

/// A control law: its parameters live in the implementing struct (declared as rows in the
/// FMU's table through `m.law.<field>`), its decision in `demand`.
pub trait Law: Default + Clone + Serialize + for<'de> Deserialize<'de> + 'static {
    /// Cross-parameter checks beyond the declared `min`/`max` (e.g. `c_min > c_max`).
    /// Return `Err("parameter 'x' ...: why")`.
    fn check(&self) -> Result<(), String> {
        Ok(())
    }

    /// The demand for one sample of (measured, possibly noisy) sensors. `&mut self` lets a
    /// law keep internal state; the controller only keeps the changes of samples that are
    /// committed, so this may be called repeatedly for the same sample.
    fn demand(&mut self, s: &Sensors) -> Demand;

    /// `demand` is a pure function of the parameters and the sensors (it never changes
    /// `self`). Then, without measurement noise, the sample `do_step` takes at `t + h` from
    /// the inputs still held is the sample it has just committed at `t`, and its demand is
    /// reused instead of asked again (bit-identical: the same function of the same values).
    /// `false`, the safe default, always asks the law.
    const STATELESS: bool = false;
}

/// Previous samples the chatter-removal cubic is fitted through ([Riazian & Zarkandy]: "the best curve
/// of degree 3 passing a total of 20 earlier points").
pub const CHATTER_WINDOW: usize = 20;

/// Least-squares weights `w` such that `Σ w_j·y_j` is the value at the *next* sample of the
/// cubic that best fits `y_0 … y_19` (oldest first, unit spacing). The fit is linear in `y`,
/// so the whole fit-and-extrapolate collapses to one dot product per sample.
///
/// Derived from the normal equations `(VᵀV) a = Vᵀy` with `V_jm = x_j^m`, `x_j = j − 19`
/// (so the next sample is at `x = 1`): `ŷ(1) = pᵀ (VᵀV)⁻¹ Vᵀ y`, `p = (1, 1, 1, 1)`.
pub fn cubic_extrapolation_weights() -> [f64; CHATTER_WINDOW] {
    const N: usize = CHATTER_WINDOW;
    let x = |j: usize| j as f64 - (N as f64 - 1.0);
    // Normal matrix and the row vector p at x = 1.
    let mut g = [[0.0f64; 4]; 4];
    for j in 0..N {
        let xj = x(j);
        let pw = [1.0, xj, xj * xj, xj * xj * xj];
        for r in 0..4 {
            for c in 0..4 {
                g[r][c] += pw[r] * pw[c];
            }
        }
    }
    // Solve G q = p (G symmetric positive definite) by Gauss–Jordan with partial pivoting;
    // then w_j = q · (1, x_j, x_j², x_j³).
    let mut a = [[0.0f64; 5]; 4];
    for r in 0..4 {
        a[r][..4].copy_from_slice(&g[r]);
        a[r][4] = 1.0; // p = (1, 1, 1, 1): powers of x = 1
    }
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&i, &k| a[i][col].abs().total_cmp(&a[k][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        let d = a[col][col];
        for x in a[col].iter_mut() {
            *x /= d;
        }
        let pivot_row = a[col];
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col];
                for (x, p) in row.iter_mut().zip(pivot_row) {
                    *x -= f * p;
                }
            }
        }
    }
    let q = [a[0][4], a[1][4], a[2][4], a[3][4]];
    let mut w = [0.0; N];
    for (j, wj) in w.iter_mut().enumerate() {
        let xj = x(j);
        *wj = q[0] + q[1] * xj + q[2] * xj * xj + q[3] * xj * xj * xj;
    }
    w
}

/// splitmix64 finalizer (Steele, Lea, Flood 2014): a counter-based generator, so the noise of
/// sample `k` on channel `ch` is a pure function of `(seed, k, ch)`.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Standard normal deviate for (seed, sample index, channel), by Box–Muller on two
/// independent counter-based uniforms.
pub fn gaussian(seed: i32, k: u64, channel: usize) -> f64 {
    let base = splitmix64((seed as u32 as u64) ^ splitmix64(k));
    let h1 = splitmix64(base ^ ((2 * channel as u64) << 56 | 0x5A5A));
    let h2 = splitmix64(base ^ ((2 * channel as u64 + 1) << 56 | 0xA5A5));
    // u1 in (0, 1] (never 0, so ln is finite), u2 in [0, 1).
    let u1 = ((h1 >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
    let u2 = (h2 >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Clip a desired force to what a damper with coefficient in `[c_min, c_max]` can give at
/// `v_rel`: the band between `−c_min·v_rel` and `−c_max·v_rel`. This is the force form of
/// "c = f/(−v_rel) clipped to [c_min, c_max]" ([Ceiling algorithm] eq. (6)) and needs no division, so
/// it is well defined at `v_rel = 0` (the band collapses to 0). A non-dissipative desired
/// force (same sign as `v_rel`, i.e. a negative coefficient) ends at `−c_min·v_rel`.
pub fn clip_damping(f_desired: f64, v_rel: f64, c_min: f64, c_max: f64) -> f64 {
    let a = -c_min * v_rel;
    let b = -c_max * v_rel;
    f_desired.clamp(a.min(b), a.max(b))
}

/// `x > 0` and finite (false for NaN).
pub fn is_positive(x: f64) -> bool {
    x > 0.0 && x.is_finite()
}

/// Check a set of named non-negative, finite parameters (the table declares `min = 0`, this
/// repeats it so the plain-Rust model is as strict as the FMU).
pub fn check_non_negative(params: &[(&str, f64)]) -> Result<(), String> {
    for &(name, x) in params {
        if !x.is_finite() {
            return Err(format!("parameter '{name}' = {x}: must be finite"));
        }
        if x < 0.0 {
            return Err(format!("parameter '{name}' = {x}: must not be negative"));
        }
    }
    Ok(())
}

/// `c_min ≤ c_max` check shared by the two-state laws.
pub fn check_c_range(c_min: f64, c_max: f64) -> Result<(), String> {
    check_non_negative(&[("c_min", c_min), ("c_max", c_max)])?;
    if c_min > c_max {
        return Err(format!(
            "parameter 'c_min' = {c_min} is greater than 'c_max' = {c_max}"
        ));
    }
    Ok(())
}

/// A sample computed from the current inputs but not yet committed.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Trial<L> {
    /// Sample index this trial belongs to.
    k: u64,
    /// The inputs it was computed from (a repeated call with the same ones is free).
    u: Sensors,
    /// The law after being asked (committed with the sample).
    law: L,
    /// Unsmoothed demand of the law (goes into the chatter history).
    raw: f64,
    /// Measured relative velocity (goes into the chatter detector's history).
    v_rel: f64,
    force: f64,
    on: bool,
    chatter: bool,
}

/// State that only advances when a sample is committed.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Committed {
    /// Index of the next sample not yet committed.
    next_k: u64,
    /// `on` of the last committed sample (`None` before the first).
    last_on: Option<bool>,
    switches: i32,
    held_force: f64,
    chatter: bool,
    /// Ring buffer of the last raw demands and their count (≤ window).
    raw_hist: [f64; CHATTER_WINDOW],
    raw_head: usize,
    raw_len: usize,
    /// Measured v_rel of the two previous samples, newest first.
    v_prev: [f64; 2],
    v_len: usize,
}

impl Committed {
    fn new() -> Self {
        Committed {
            next_k: 0,
            last_on: None,
            switches: 0,
            held_force: 0.0,
            chatter: false,
            raw_hist: [0.0; CHATTER_WINDOW],
            raw_head: 0,
            raw_len: 0,
            v_prev: [0.0; 2],
            v_len: 0,
        }
    }

    /// j-th oldest raw demand of the full window (0 = oldest). Only valid when full.
    fn raw(&self, j: usize) -> f64 {
        self.raw_hist[(self.raw_head + j) % CHATTER_WINDOW]
    }
}

/// One controller FMU: the common ports and machinery around a law `L`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Controller<L: Law> {
    /// Inputs (true signals, before measurement noise).
    pub u: Sensors,

    // Common parameters.
    pub sample_period: f64,
    /// Standard deviation of the white Gaussian measurement noise, per input channel.
    pub noise_std: Sensors,
    pub noise_seed: i32,
    pub chatter_removal: bool,
    /// Half-width of the band around the switching axis `v_rel = 0` in which a sign change
    /// of the rate of `v_rel` counts as chatter ([Riazian & Zarkandy] eq. (13), second condition).
    pub chatter_band: f64,
    /// While the demand is smoothed, the damper counts as "on" when `|force_demand|` is at
    /// least this.
    pub on_threshold: f64,

    /// The law: its parameters and (committed) internal state.
    pub law: L,

    // Outputs.
    pub force_demand: f64,
    pub damper_on: bool,
    pub switch_count: i32,
    pub chatter_active: bool,

    // Internal.
    t0: f64,
    time: f64,
    weights: [f64; CHATTER_WINDOW],
    committed: Committed,
    trial: Option<Trial<L>>,
    /// Noise of sample `noise_k` (scaled by its std), per channel.
    noise_k: Option<u64>,
    noise: [f64; 8],
}

impl<L: Law> Default for Controller<L> {
    fn default() -> Self {
        Controller {
            u: Sensors::default(),
            // [Guglielmino 2008] samples its controllers at 100 Hz; the default here is the 1 ms
            // communication step of the reference systems, i.e. a sample every step.
            sample_period: 1e-3,
            noise_std: Sensors::default(),
            noise_seed: 1,
            chatter_removal: false,
            chatter_band: 0.01,
            on_threshold: 1.0,
            law: L::default(),
            force_demand: 0.0,
            damper_on: false,
            switch_count: 0,
            chatter_active: false,
            t0: 0.0,
            time: 0.0,
            weights: [0.0; CHATTER_WINDOW],
            committed: Committed::new(),
            trial: None,
            noise_k: None,
            noise: [0.0; 8],
        }
    }
}

impl<L: Law> Controller<L> {
    /// A controller with default common parameters around the given law.
    pub fn with_law(law: L) -> Self {
        Controller {
            law,
            ..Default::default()
        }
    }

    fn check(&self) -> Result<(), String> {
        if !is_positive(self.sample_period) {
            return Err(format!(
                "parameter 'sample_period' = {}: must be finite and > 0",
                self.sample_period
            ));
        }
        let std = self.noise_std.to_array();
        for (name, s) in INPUT_NAMES.iter().zip(std) {
            if !s.is_finite() || s < 0.0 {
                return Err(format!(
                    "parameter 'noise_std.{name}' = {s}: must be finite and not negative"
                ));
            }
        }
        check_non_negative(&[
            ("chatter_band", self.chatter_band),
            ("on_threshold", self.on_threshold),
        ])?;
        self.law.check()
    }

    /// Index of the latest sample instant at or before the current communication point.
    fn sample_index_now(&self) -> u64 {
        let r = (self.time - self.t0) / self.sample_period;
        // Tolerance: FMPy accumulates float steps, libcosim rounds to nanoseconds.
        // The float-to-integer cast truncates and saturates (negative and NaN to 0): for
        // these values it is `floor().max(0.0)`, without the libm `floor` call (the
        // baseline x86-64 target has no rounding instruction), twice per step.
        (r + 1e-9 * r.abs().max(1.0)) as u64
    }

    /// Measured sensors of sample `k`: true inputs plus the deterministic noise. The noise
    /// of the current sample index is cached (it is a pure function of the index, so the
    /// cache changes no result, only the cost of re-evaluating a sample).
    fn measured(&mut self, k: u64) -> Sensors {
        let mut a = self.u.to_array();
        let std = self.noise_std.to_array();
        if self.noise_k != Some(k) {
            for (ch, (n, sd)) in self.noise.iter_mut().zip(std).enumerate() {
                *n = if sd > 0.0 {
                    sd * gaussian(self.noise_seed, k, ch)
                } else {
                    0.0
                };
            }
            self.noise_k = Some(k);
        }
        for ((x, n), dead) in a.iter_mut().zip(self.noise).zip(SENSOR_DEADBAND) {
            *x += n;
            if x.abs() < dead {
                *x = 0.0;
            }
        }
        Sensors::from_array(a)
    }

    /// Compute the trial sample for the current point (if one is due) and the outputs.
    /// Never touches the committed state: idempotent.
    fn compute(&mut self) {
        self.compute_with(None)
    }

    /// [`Self::compute`], given (if `known` is `Some`) the law's demand and the measured
    /// `v_rel` of the sensors this point measures (see [`Law::STATELESS`]).
    fn compute_with(&mut self, known: Option<(Demand, f64)>) {
        let c = &self.committed;
        let k = self.sample_index_now();
        if k < c.next_k {
            // Between samples: hold.
            self.trial = None;
            self.force_demand = c.held_force;
            self.damper_on = c.last_on.unwrap_or(false);
            self.switch_count = c.switches;
            self.chatter_active = c.chatter;
            return;
        }
        if self
            .trial
            .as_ref()
            .is_some_and(|tr| tr.k == k && tr.u == self.u)
        {
            // Same sample, same inputs: the outputs already hold its result.
            return;
        }
        let mut law = self.law.clone();
        let (d, v_rel) = match known {
            Some(known) => {
                // what `measured(k)` leaves behind without noise: zeros for sample k
                self.noise_k = Some(k);
                known
            }
            None => {
                let s = self.measured(k);
                (law.demand(&s), s.v_rel)
            }
        };
        let (force, on, chatter) = if self.chatter_removal {
            self.smooth(d, v_rel)
        } else {
            (d.force, d.on, false)
        };
        let c = &self.committed;
        let switched = matches!(c.last_on, Some(prev) if prev != on);
        self.force_demand = force;
        self.damper_on = on;
        self.switch_count = c.switches.saturating_add(switched as i32);
        self.chatter_active = chatter;
        self.trial = Some(Trial {
            k,
            u: self.u,
            law,
            raw: d.force,
            v_rel,
            force,
            on,
            chatter,
        });
    }

    /// Chatter removal of [Riazian & Zarkandy] (eq. (13), garbled in the extraction; rebuilt from its
    /// text). Entry into chatter at sample i needs both
    /// 1. the rate of change of the (relative) velocity changes sign between successive
    ///    samples: `(v_i − v_{i−1})·(v_{i−1} − v_{i−2}) < 0`, and
    /// 2. the state is near the switching axis of the balance logic (the horizontal axis
    ///    `v = 0` of the phase plane): `|v_i| < chatter_band`,
    ///
    /// and at least 20 earlier samples to fit. While in chatter the demand is replaced by the
    /// least-squares cubic through the previous 20 *unsmoothed* demands, evaluated at the
    /// current sample, and clamped to their range (and the current raw demand) so smoothing
    /// never asks for more than the unsmoothed law would. Chatter ends when the trajectory
    /// leaves the band (`|v_i| ≥ chatter_band`).
    fn smooth(&self, d: Demand, v: f64) -> (f64, bool, bool) {
        let c = &self.committed;
        let full = c.raw_len == CHATTER_WINDOW;
        let near_axis = v.abs() < self.chatter_band;
        let chatter = if !full || !near_axis {
            false
        } else if c.chatter {
            true
        } else {
            c.v_len == 2 && (v - c.v_prev[0]) * (c.v_prev[0] - c.v_prev[1]) < 0.0
        };
        if !chatter {
            return (d.force, d.on, false);
        }
        let (mut lo, mut hi) = (d.force, d.force);
        let mut f = 0.0;
        for j in 0..CHATTER_WINDOW {
            let y = c.raw(j);
            f += self.weights[j] * y;
            lo = lo.min(y);
            hi = hi.max(y);
        }
        let f = f.clamp(lo, hi);
        (f, f.abs() >= self.on_threshold, true)
    }

    /// The law's demand and measured `v_rel` of the trial about to be committed, when a
    /// later sample of the same inputs must give the same ones: the law is stateless and
    /// nothing is added to the inputs (no noise channel on; the deadband is a function of
    /// the input alone). Without chatter the trial's `on` is the law's own; while chatter
    /// is smoothed it is not, and the law is asked again.
    fn reusable_demand(&self) -> Option<(Demand, f64)> {
        if !L::STATELESS || self.noise_std.to_array().iter().any(|&s| s != 0.0) {
            return None;
        }
        // Called right after `compute`, which leaves either no trial or one computed from
        // (or found equal to) the present inputs: `tr.u == self.u` holds, and comparing the
        // eight inputs again cost ~25 instructions a step.
        let tr = self.trial.as_ref().filter(|tr| !tr.chatter)?;
        debug_assert!(tr.u == self.u);
        Some((
            Demand {
                force: tr.raw,
                on: tr.on,
            },
            tr.v_rel,
        ))
    }

    /// Commit the trial sample (if any) of the current point.
    fn commit(&mut self) {
        if let Some(tr) = self.trial.take() {
            let c = &mut self.committed;
            if c.last_on.is_some_and(|p| p != tr.on) {
                c.switches = c.switches.saturating_add(1);
            }
            c.last_on = Some(tr.on);
            c.held_force = tr.force;
            c.chatter = tr.chatter;
            // Ring buffer: overwrite the oldest.
            let idx = (c.raw_head + c.raw_len) % CHATTER_WINDOW;
            c.raw_hist[idx] = tr.raw;
            if c.raw_len < CHATTER_WINDOW {
                c.raw_len += 1;
            } else {
                c.raw_head = (c.raw_head + 1) % CHATTER_WINDOW;
            }
            c.v_prev = [tr.v_rel, c.v_prev[0]];
            c.v_len = (c.v_len + 1).min(2);
            c.next_k = tr.k + 1;
            self.law = tr.law;
        }
    }

    /// Number of committed on/off switches.
    pub fn switches(&self) -> i32 {
        self.committed.switches
    }
}

impl<L: Law> fmi_cs::Model for Controller<L>
where
    Controller<L>: Describe,
{
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        self.check()?;
        self.t0 = start_time;
        self.time = start_time;
        self.weights = cubic_extrapolation_weights();
        self.committed = Committed::new();
        self.trial = None;
        self.noise_k = None;
        self.compute();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // The master may have set inputs without reading outputs: take the sample of this
        // point from the inputs as they are now, then commit it.
        self.time = t;
        self.compute();
        let known = self.reusable_demand();
        self.commit();
        self.time = t + h;
        // Outputs at t + h with the inputs still held (the master will set new ones).
        self.compute_with(known);
        Ok(())
    }

    fn update_outputs(&mut self) {
        self.compute();
    }
}

/// Writes `impl Describe for Controller<Law>`: the common rows (inputs, outputs, common
/// parameters — always first and in the same order, so every controller FMU also has the
/// same value references for its ports) followed by the law's own parameter rows.
#[macro_export]
macro_rules! controller_fmu {
    ($law:ty, $id:literal, $desc:expr, $notes:literal, [$($row:expr),* $(,)?]) => {
        impl $crate::Describe for $crate::controller::Controller<$law> {
            const MODEL_IDENTIFIER: &'static str = $id;
            const DESCRIPTION: &'static str = $desc;
            const NOTES: &'static str = concat!(
                $notes,
                "\n\nCommon to every controller FMU: sample_period 1 ms (zero-order hold; the truck \
                 study of [Guglielmino 2008] samples at 100 Hz: set 0.01 s); switch_count is the chattering measure of the truck study of \
                 [Guglielmino 2008] (section 7.6.8), whose robustness study adds white \
                 measurement noise (noise_std.*, noise_seed); chatter_removal is the \
                 least-squares cubic of [Riazian & Zarkandy] (eq. 13) over the previous 20 \
                 samples."
            );
            const VARIABLES: &'static [$crate::Var<Self>] = {
                /// Row type of this FMU's table (law rows write `V::parameter(..)`: a method
                /// chain such as `.min(0.0)` needs the model type spelled out for inference).
                #[allow(dead_code)]
                type V = $crate::Var<$crate::controller::Controller<$law>>;
                &[
                V::input("deflection", "m", "Suspension deflection z_body - z_wheel (positive = extension)", |m| m.u.deflection, |m, x| m.u.deflection = x),
                V::input("v_rel", "m/s", "Suspension relative velocity d(deflection)/dt", |m| m.u.v_rel, |m, x| m.u.v_rel = x),
                V::input("v_body", "m/s", "Body vertical velocity at the corner (positive up)", |m| m.u.v_body, |m, x| m.u.v_body = x),
                V::input("a_body", "m/s2", "Body vertical acceleration at the corner (positive up)", |m| m.u.a_body, |m, x| m.u.a_body = x),
                V::input("v_wheel", "m/s", "Wheel (unsprung mass) vertical velocity (positive up)", |m| m.u.v_wheel, |m, x| m.u.v_wheel = x),
                V::input("a_wheel", "m/s2", "Wheel (unsprung mass) vertical acceleration (positive up)", |m| m.u.a_wheel, |m, x| m.u.a_wheel = x),
                V::input("f_spring", "N", "Suspension spring force on the body (positive up; linear spring: -k*deflection)", |m| m.u.f_spring, |m, x| m.u.f_spring = x),
                V::input("f_tyre_dyn", "N", "Dynamic tyre force = tyre force - static load (positive = more load on the road)", |m| m.u.f_tyre_dyn, |m, x| m.u.f_tyre_dyn = x),
                V::output("force_demand", "N", "Force asked of the damper, on the body, positive up", |m| m.force_demand).depends_on(&$crate::controller::INPUT_NAMES),
                V::boolean_output("damper_on", "Damper in its on (high-damping / cancelling) state at the current sample", |m| m.damper_on).depends_on(&$crate::controller::INPUT_NAMES),
                V::integer_output("switch_count", "Running count of on/off switches (a chattering measure)", |m| m.switch_count).depends_on(&$crate::controller::INPUT_NAMES),
                V::boolean_output("chatter_active", "Chatter removal is smoothing the demand at the current sample", |m| m.chatter_active).depends_on(&$crate::controller::INPUT_NAMES),
                V::parameter("sample_period", "s", "Controller sample period (zero-order hold between samples; must be > 0)", |m| m.sample_period, |m, x| m.sample_period = x).min(0.0),
                V::integer_parameter("noise_seed", "Seed of the measurement noise generator (same seed -> same noise)", |m| m.noise_seed, |m, x| m.noise_seed = x),
                V::parameter("noise_std.deflection", "m", "Std. dev. of white measurement noise on deflection", |m| m.noise_std.deflection, |m, x| m.noise_std.deflection = x).min(0.0),
                V::parameter("noise_std.v_rel", "m/s", "Std. dev. of white measurement noise on v_rel", |m| m.noise_std.v_rel, |m, x| m.noise_std.v_rel = x).min(0.0),
                V::parameter("noise_std.v_body", "m/s", "Std. dev. of white measurement noise on v_body", |m| m.noise_std.v_body, |m, x| m.noise_std.v_body = x).min(0.0),
                V::parameter("noise_std.a_body", "m/s2", "Std. dev. of white measurement noise on a_body", |m| m.noise_std.a_body, |m, x| m.noise_std.a_body = x).min(0.0),
                V::parameter("noise_std.v_wheel", "m/s", "Std. dev. of white measurement noise on v_wheel", |m| m.noise_std.v_wheel, |m, x| m.noise_std.v_wheel = x).min(0.0),
                V::parameter("noise_std.a_wheel", "m/s2", "Std. dev. of white measurement noise on a_wheel", |m| m.noise_std.a_wheel, |m, x| m.noise_std.a_wheel = x).min(0.0),
                V::parameter("noise_std.f_spring", "N", "Std. dev. of white measurement noise on f_spring", |m| m.noise_std.f_spring, |m, x| m.noise_std.f_spring = x).min(0.0),
                V::parameter("noise_std.f_tyre_dyn", "N", "Std. dev. of white measurement noise on f_tyre_dyn", |m| m.noise_std.f_tyre_dyn, |m, x| m.noise_std.f_tyre_dyn = x).min(0.0),
                V::boolean_parameter("chatter_removal", "While the demand chatters, replace it by the least-squares cubic extrapolation of the previous 20 samples", |m| m.chatter_removal, |m, x| m.chatter_removal = x),
                V::parameter("chatter_band", "m/s", "Band |v_rel| < chatter_band around the switching axis where chatter is detected", |m| m.chatter_band, |m, x| m.chatter_band = x).min(0.0),
                V::parameter("on_threshold", "N", "While smoothing, the damper counts as on when |force_demand| >= on_threshold", |m| m.on_threshold, |m, x| m.on_threshold = x).min(0.0),
                $($row),*
            ]};
        }
    };
}

/// Number of common rows written by [`controller_fmu!`] (law rows start here).
pub const COMMON_ROWS: usize = 25;
