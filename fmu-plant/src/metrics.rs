//! # Online ride-comfort and road-damage metrics
//!
//! Every plant FMU reports, as ordinary outputs, metrics that a co-simulation master would
//! otherwise have to post-process from logged signals. All of them are updated online, once
//! per internal integration sub-step (or once per communication step), need no allocation
//! and are bit-for-bit deterministic.
//!
//! ## Frequency-weighted acceleration (ISO 2631-1, weighting Wk)
//!
//! The vertical acceleration at a measuring point is passed through the ISO 2631-1 (1997),
//! Annex A, weighting **Wk** (vertical, seated/standing/recumbent, "health, comfort and
//! perception"), the product of four analogue filters (s = jω, ωi = 2π·fi):
//!
//! | part | transfer function | Wk values |
//! |---|---|---|
//! | band limit, high pass | `Hh = 1 / (1 + √2·ω1/s + (ω1/s)²)` | f1 = 0.4 Hz |
//! | band limit, low pass | `Hl = 1 / (1 + √2·s/ω2 + (s/ω2)²)` | f2 = 100 Hz |
//! | acceleration–velocity transition | `Ht = (1 + s/ω3) / (1 + s/(Q4·ω4) + (s/ω4)²)` | f3 = f4 = 12.5 Hz, Q4 = 0.63 |
//! | upward step | `Hs = (1 + s/(Q5·ω5) + (s/ω5)²) / (1 + s/(Q6·ω6) + (s/ω6)²) · (ω5/ω6)²` | f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91 |
//!
//! `Wk(s) = Hh·Hl·Ht·Hs`. Its magnitude reproduces the third-octave table of
//! `000_5ab7957d66e5ddb6.txt` (Table 1, = ISO 2631-1 Table 3) within 0.3 % at the
//! **nominal** band frequencies 0.1 … 315 Hz. One entry of the paper is garbled: at 125 Hz the
//! paper prints 45.0 (×1/1000), ISO 2631-1 Table 3 gives 54.0 and the filter gives 54.04; we
//! use 54.0 (a transposition of the two digits).
//!
//! **Discretisation.** `Wk` is strictly proper of order 8 with four distinct complex pole
//! pairs, so it is realised in modal form, `Wk(s) = Σ_i [ r_i/(s−p_i) + conj ]`, one complex
//! state per pole pair, output `y = 2·Re Σ x_i`. Each mode is advanced over the sample
//! interval `dt` **exactly** for an input that varies linearly between the previous and the
//! new sample (first-order hold):
//!
//! `x⁺ = e^{p·dt}·x + r·dt·[(φ1(z) − φ2(z))·u_k + φ2(z)·u_{k+1}]`,  `z = p·dt`,
//! `φ1(z) = (e^z − 1)/z`, `φ2(z) = (e^z − 1 − z)/z²` (Taylor series for small |z|).
//!
//! Why this and not a bilinear transform: (a) the states are the states of the analogue
//! filter, so a varying `dt` (sub-steps, variable communication steps) needs nothing but new
//! coefficients — no state conversion, no prewarping choice; (b) it is exact (for a
//! piecewise-linear input) and unconditionally stable for any `dt`, no frequency warping;
//! (c) it costs 4 complex multiply–adds per sample; the coefficients (4 complex exponentials)
//! are cached and recomputed only when `dt` changes by more than 1e-9 relative or, late in a
//! run, by more than the rounding of the sample times it is taken from. The only
//! error is the reconstruction of a sampled signal by straight lines: for a sine of
//! frequency f the response is scaled by sinc²(f·dt) ≈ 1 − (π·f·dt)²/3, i.e. −0.33 % at
//! f = 1/(32·dt) (31 Hz at dt = 1 ms, 315 Hz at dt = 0.1 ms), −3.2 % at f = 1/(10·dt).
//! Call it per internal sub-step for accuracy at the upper end of the Wk band.
//!
//! A filter is started at rest for its first input value (as if that value had been applied
//! forever; `Wk(0) = 0`, so a constant offset such as gravity gives no transient).
//!
//! ## Running RMS and maximum (from a start time)
//!
//! With the averaging start time `t_s` (a parameter: it lets filter and vehicle transients
//! die out first) and the current time `t`:
//!
//! `x_rms(t) = sqrt( 1/(t − t_s) · ∫_{t_s}^{t} x(τ)² dτ )`,   `x_max(t) = max_{t_s ≤ t_k ≤ t} |x(t_k)|`
//!
//! The integral is the trapezoidal rule on x² over the samples; an interval that contains
//! `t_s` contributes only its part after `t_s` (x interpolated linearly at `t_s`). Before
//! `t_s` nothing accumulates and both outputs are 0. The Wk-weighted RMS `a_w` is this RMS
//! of the Wk-filtered acceleration (the filter itself runs from the start). [Riazian & Zarkandy] eq. (9)
//! and its Table 2 (comfort classes: < 0.315 m/s² not uncomfortable … > 2 m/s² extremely
//! uncomfortable) use exactly this `a_w`.
//!
//! ## Fourth-power road damage ([Guglielmino 2008], eqs. (7.9)–(7.10))
//!
//! [Guglielmino 2008] §7.6.3 uses the aggregate fourth-power force of Cole et
//! al. (1994), normalised by the static force: at road location k,
//! `A_k⁴ = Σ_{j=1}^{Na} ((F_static + F_dyn)/F_static)⁴_{jk}` over the Na axles j. An online
//! per-axle form of it is the mean over the road locations passed, which at constant speed is
//! the time mean:
//!
//! `D_j(t) = 1/(t − t_s) · ∫_{t_s}^{t} ( max(0, F_static,j + F_dyn,j(τ)) / F_static,j )⁴ dτ`
//!
//! (trapezoidal rule, same start-time handling as the RMS). `D_j = 1` for a tyre rolling with
//! its static load; a dynamic load raises it (for `F_dyn = a·F_static·sin ωt`:
//! `D = 1 + 3a² + 3a⁴/8`). The sum of `D_j` over the axles is the road-average of eq. (7.10).
//! Assumptions written down because the study does not state them: (1) the measure is taken
//! per tyre (per wheel path); for the pitch-plane models one tyre is one axle; (2) a tyre
//! that lifts off loads the road with 0, not with a negative force, hence `max(0, ·)`;
//! (3) the time mean stands for the mean over road locations k (constant speed); the study's
//! spatial statistics (e.g. a 95th percentile of A_k over k) are not online quantities and
//! are left to post-processing.
//!
//! ## API (for the plant)
//!
//! * [`WkRms`] — Wk filter + running RMS/max of the weighted signal: `new(t_start)`,
//!   `update(t, a)`, `rms()`, `max_abs()`, `weighted()` (current weighted value).
//! * [`TyreForceMetrics`] — running RMS and max of the dynamic tyre force and its
//!   fourth-power damage: `new(f_static, t_start)?`, `update(t, f_tyre_dyn)`, `rms()`,
//!   `max_abs()`, `damage()`.
//! * Building blocks: [`WkFilter`] (`step(dt, u)`), [`RunningStats`], [`FourthPowerDamage`],
//!   [`wk_magnitude`] (analogue |Wk(j2πf)|).
//!
//! `update(t, x)` takes the **time of the new sample** and its value; the first call after
//! `new` only records the initial sample (call it from `initialize` with the start time and
//! the initial value, then after each sub-step). A call with a time not later than the last
//! one replaces the last sample without integrating (repeated output updates at one time).
//! FMU state save/restore is a clone of the structs.

use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, SQRT_2};
use std::ops::{Add, Mul, Sub};

// ---------------------------------------------------------------------------------------------
// Minimal complex arithmetic (only what the modal filter needs; keeps the crate dependency-free)
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct C64 {
    re: f64,
    im: f64,
}

impl C64 {
    const ZERO: C64 = C64 { re: 0.0, im: 0.0 };
    const ONE: C64 = C64 { re: 1.0, im: 0.0 };

    fn new(re: f64, im: f64) -> Self {
        C64 { re, im }
    }
    fn real(re: f64) -> Self {
        C64 { re, im: 0.0 }
    }
    fn scale(self, k: f64) -> Self {
        C64::new(self.re * k, self.im * k)
    }
    fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn conj(self) -> Self {
        C64::new(self.re, -self.im)
    }
    fn div(self, d: C64) -> Self {
        let n = d.norm_sqr();
        let q = self * d.conj();
        C64::new(q.re / n, q.im / n)
    }
    fn exp(self) -> Self {
        let m = self.re.exp();
        let (s, c) = self.im.sin_cos();
        C64::new(m * c, m * s)
    }
}

impl Add for C64 {
    type Output = C64;
    fn add(self, o: C64) -> C64 {
        C64::new(self.re + o.re, self.im + o.im)
    }
}
impl Sub for C64 {
    type Output = C64;
    fn sub(self, o: C64) -> C64 {
        C64::new(self.re - o.re, self.im - o.im)
    }
}
impl Mul for C64 {
    type Output = C64;
    fn mul(self, o: C64) -> C64 {
        C64::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

/// φ1(z) = (e^z − 1)/z and φ2(z) = (e^z − 1 − z)/z², accurate for every z (Taylor series
/// below |z| = 0.5 where the closed forms cancel; 20 terms: truncation < 0.5^20/20! ≈ 4e-25).
fn phi12(z: C64) -> (C64, C64) {
    if z.abs() < 0.5 {
        // φ1 = Σ z^k/(k+1)!, φ2 = Σ z^k/(k+2)!, by Horner from the highest term.
        let mut p1 = C64::ZERO;
        let mut p2 = C64::ZERO;
        for k in (0..20).rev() {
            p1 = C64::real(1.0) + (z * p1).scale(1.0 / (k as f64 + 2.0));
            p2 = C64::real(1.0) + (z * p2).scale(1.0 / (k as f64 + 3.0));
        }
        // φ1 = 1 + (z/2)(1 + (z/3)(1 + …)) = p1;  φ2 = ½·(1 + (z/3)(1 + (z/4)(1 + …))) = ½·p2.
        (p1, p2.scale(0.5))
    } else {
        let em1 = z.exp() - C64::ONE;
        let phi1 = em1.div(z);
        let phi2 = (em1 - z).div(z * z);
        (phi1, phi2)
    }
}

// ---------------------------------------------------------------------------------------------
// ISO 2631-1 Wk
// ---------------------------------------------------------------------------------------------

/// ISO 2631-1 Annex A parameters of the Wk weighting (vertical direction).
mod wk {
    pub const F1: f64 = 0.4; // high pass (Q = 1/√2)
    pub const F2: f64 = 100.0; // low pass (Q = 1/√2)
    pub const F3: f64 = 12.5; // acceleration-velocity transition, numerator
    pub const F4: f64 = 12.5; // acceleration-velocity transition, denominator
    pub const Q4: f64 = 0.63;
    pub const F5: f64 = 2.37; // upward step, numerator
    pub const Q5: f64 = 0.91;
    pub const F6: f64 = 3.35; // upward step, denominator
    pub const Q6: f64 = 0.91;
}

fn w(f: f64) -> f64 {
    2.0 * PI * f
}

/// Wk(s) written as `K · N(s) / Π_i (s² + b_i s + c_i)` with monic quadratics:
/// Hh = s²/(s² + √2ω1 s + ω1²), Hl = ω2²/(s² + √2ω2 s + ω2²),
/// Ht = (ω4²/ω3)(s + ω3)/(s² + (ω4/Q4)s + ω4²),
/// Hs = (s² + (ω5/Q5)s + ω5²)/(s² + (ω6/Q6)s + ω6²) (the ISO gain factor (ω5/ω6)² cancels
/// against the monic normalisation, leaving Hs(0) = (ω5/ω6)²).
fn wk_denominators() -> [(f64, f64); 4] {
    let (w1, w2, w4, w6) = (w(wk::F1), w(wk::F2), w(wk::F4), w(wk::F6));
    [
        (SQRT_2 * w1, w1 * w1),
        (SQRT_2 * w2, w2 * w2),
        (w4 / wk::Q4, w4 * w4),
        (w6 / wk::Q6, w6 * w6),
    ]
}

fn wk_numerator(s: C64) -> C64 {
    let (w2, w3, w4, w5) = (w(wk::F2), w(wk::F3), w(wk::F4), w(wk::F5));
    let k = w2 * w2 * w4 * w4 / w3;
    let q5 = s * s + s.scale(w5 / wk::Q5) + C64::real(w5 * w5);
    (s * s * (s + C64::real(w3)) * q5).scale(k)
}

fn quad(s: C64, (b, c): (f64, f64)) -> C64 {
    s * s + s.scale(b) + C64::real(c)
}

fn wk_eval(s: C64) -> C64 {
    let mut d = C64::ONE;
    for q in wk_denominators() {
        d = d * quad(s, q);
    }
    wk_numerator(s).div(d)
}

/// Magnitude of the analogue ISO 2631-1 Wk weighting at frequency `f` (Hz).
pub fn wk_magnitude(f: f64) -> f64 {
    wk_eval(C64::new(0.0, w(f))).abs()
}

/// Poles (upper half plane, one per conjugate pair) and residues of Wk(s).
fn wk_modes() -> ([C64; 4], [C64; 4]) {
    let den = wk_denominators();
    let mut poles = [C64::ZERO; 4];
    for (p, &(b, c)) in poles.iter_mut().zip(den.iter()) {
        // Every Wk section is under-damped (Q ≥ 0.63 > 1/2): c > b²/4.
        *p = C64::new(-0.5 * b, (c - 0.25 * b * b).sqrt());
    }
    let mut res = [C64::ZERO; 4];
    for i in 0..4 {
        let p = poles[i];
        // r_i = N(p_i) / ((p_i − p̄_i) · Π_{m≠i} D_m(p_i))
        let mut d = p - p.conj();
        for (m, &q) in den.iter().enumerate() {
            if m != i {
                d = d * quad(p, q);
            }
        }
        res[i] = wk_numerator(p).div(d);
    }
    (poles, res)
}

/// One complex number per Wk mode, real and imaginary parts in separate arrays, so that
/// the four modes advance in two-lane vector operations (each lane the scalar IEEE
/// operation of the complex arithmetic: the same numbers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Modes {
    re: [f64; 4],
    im: [f64; 4],
}

impl Modes {
    fn set(&mut self, i: usize, z: C64) {
        self.re[i] = z.re;
        self.im[i] = z.im;
    }
}

/// Discrete-time ISO 2631-1 Wk filter for an arbitrary (also varying) sample interval.
///
/// Modal realisation of the analogue filter, advanced exactly for a piecewise-linear input
/// (see the module docs). `step(dt, u)` takes the interval since the previous sample and the
/// new input sample and returns the weighted value at the new sample time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WkFilter {
    poles: [C64; 4],
    residues: [C64; 4],
    /// Interval the cached coefficients belong to (0 = none yet).
    dt_cached: f64,
    /// e^{p dt}
    e: Modes,
    /// weight of the previous input sample: r·dt·(φ1 − φ2)
    g0: Modes,
    /// weight of the new input sample: r·dt·φ2
    g1: Modes,
    /// modal states
    x: Modes,
    u_prev: f64,
    y: f64,
}

impl Default for WkFilter {
    fn default() -> Self {
        Self::new()
    }
}

impl WkFilter {
    /// A Wk filter at rest for input 0.
    pub fn new() -> Self {
        let (poles, residues) = wk_modes();
        WkFilter {
            poles,
            residues,
            dt_cached: 0.0,
            e: Modes::default(),
            g0: Modes::default(),
            g1: Modes::default(),
            x: Modes::default(),
            u_prev: 0.0,
            y: 0.0,
        }
    }

    /// Put the filter in steady state for a constant input `u0` (states x_i = −r_i·u0/p_i;
    /// the output is Wk(0)·u0 = 0). Keeps the cached coefficients.
    pub fn reset(&mut self, u0: f64) {
        for i in 0..4 {
            self.x
                .set(i, self.residues[i].scale(-u0).div(self.poles[i]));
        }
        self.u_prev = u0;
        self.y = self.output();
    }

    #[inline]
    fn output(&self) -> f64 {
        2.0 * self.x.re.iter().sum::<f64>()
    }

    fn discretise(&mut self, dt: f64) {
        for i in 0..4 {
            let z = self.poles[i].scale(dt);
            let (phi1, phi2) = phi12(z);
            let r = self.residues[i].scale(dt);
            self.e.set(i, z.exp());
            self.g0.set(i, r * (phi1 - phi2));
            self.g1.set(i, r * phi2);
        }
        self.dt_cached = dt;
    }

    /// Advance by `dt` (s) to the new input sample `u`; returns the weighted output.
    /// `dt ≤ 0` (or not finite) only replaces the held input sample.
    #[inline]
    pub fn step(&mut self, dt: f64, u: f64) -> f64 {
        self.step_at(0.0, dt, u)
    }

    /// [`WkFilter::step`] to a sample at time `t` (s): `dt` is then taken as a difference
    /// of two times near `t`, and an interval within their rounding of the one the
    /// coefficients were computed for reuses them ([`time_rounding`]).
    #[inline]
    pub fn step_at(&mut self, t: f64, dt: f64, u: f64) -> f64 {
        // (0 < dt < ∞ is `dt > 0 && dt.is_finite()` in two comparisons; false for NaN)
        if !(dt > 0.0 && dt < f64::INFINITY) {
            self.u_prev = u;
            return self.y;
        }
        self.step_positive(t, dt, u)
    }

    /// Weighted value at the last sample.
    pub fn value(&self) -> f64 {
        self.y
    }
}

// ---------------------------------------------------------------------------------------------
// Start-time window shared by the accumulators
// ---------------------------------------------------------------------------------------------

/// The sample history an accumulator needs: last sample, and the part of the interval to the
/// new sample that lies after the start time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Window {
    t_start: f64,
    has_prev: bool,
    t_prev: f64,
    x_prev: f64,
    elapsed: f64,
}

/// The active part `[ta, tb]` of an interval with the (linearly interpolated) values there.
struct Active {
    dt: f64,
    xa: f64,
    xb: f64,
    /// `xa` is the previous sample itself (not interpolated at the start time).
    xa_is_prev: bool,
}

impl Window {
    fn new(t_start: f64) -> Self {
        Window {
            t_start,
            has_prev: false,
            t_prev: 0.0,
            x_prev: 0.0,
            elapsed: 0.0,
        }
    }

    /// Record a new sample; returns the part of the interval since the previous sample that
    /// lies after the start time (None if there is none).
    #[inline]
    fn advance(&mut self, t: f64, x: f64) -> Option<Active> {
        let (has_prev, t0, x0) = (self.has_prev, self.t_prev, self.x_prev);
        if has_prev && t <= t0 {
            // Same instant again (or time going back): replace the sample, integrate nothing.
            self.x_prev = x;
            return None;
        }
        self.has_prev = true;
        self.t_prev = t;
        self.x_prev = x;
        if !has_prev || t <= self.t_start {
            return None;
        }
        let xa_is_prev = t0 >= self.t_start;
        let (ta, xa) = if xa_is_prev {
            (t0, x0)
        } else {
            let s = (self.t_start - t0) / (t - t0);
            (self.t_start, x0 + s * (x - x0))
        };
        let dt = t - ta;
        self.elapsed += dt;
        Some(Active {
            dt,
            xa,
            xb: x,
            xa_is_prev,
        })
    }

    /// Whether the last recorded sample is at or after the start time.
    #[inline]
    fn sample_counts(&self) -> bool {
        self.has_prev && self.t_prev >= self.t_start
    }
}

// ---------------------------------------------------------------------------------------------
// Running RMS and max |x|
// ---------------------------------------------------------------------------------------------

/// Running RMS (trapezoidal ∫x² from the start time) and maximum of |x| over the samples at
/// or after the start time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningStats {
    win: Window,
    integral_sq: f64,
    max_abs: f64,
}

impl Default for RunningStats {
    fn default() -> Self {
        Self::new(0.0)
    }
}

impl RunningStats {
    /// Accumulate from `t_start` (s) on.
    pub fn new(t_start: f64) -> Self {
        RunningStats {
            win: Window::new(t_start),
            integral_sq: 0.0,
            max_abs: 0.0,
        }
    }

    /// New sample `x` at time `t`.
    pub fn update(&mut self, t: f64, x: f64) {
        self.update_active(t, x);
    }

    /// [`RunningStats::update`], handing back the active part of the interval (for a
    /// companion accumulator over the same samples).
    #[inline]
    fn update_active(&mut self, t: f64, x: f64) -> Option<Active> {
        let a = self.win.advance(t, x);
        if let Some(a) = &a {
            self.integral_sq += 0.5 * a.dt * (a.xa * a.xa + a.xb * a.xb);
        }
        if self.win.sample_counts() {
            self.max_abs = self.max_abs.max(x.abs());
        }
        a
    }

    /// RMS since the start time (0 before any time has accumulated).
    pub fn rms(&self) -> f64 {
        if self.win.elapsed > 0.0 {
            (self.integral_sq / self.win.elapsed).sqrt()
        } else {
            0.0
        }
    }

    /// Maximum |x| over the samples at or after the start time (0 before).
    pub fn max_abs(&self) -> f64 {
        self.max_abs
    }

    /// Time accumulated since the start time (s).
    pub fn elapsed(&self) -> f64 {
        self.win.elapsed
    }

    /// Averaging start time (s).
    pub fn t_start(&self) -> f64 {
        self.win.t_start
    }
}

// ---------------------------------------------------------------------------------------------
// Fourth-power road damage, [Guglielmino 2008] eq. (7.10)
// ---------------------------------------------------------------------------------------------

/// Time mean of `(max(0, F_static + F_dyn)/F_static)⁴` from the start time (per tyre/axle).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FourthPowerDamage {
    f_static: f64,
    win: Window,
    integral: f64,
    /// `instantaneous(x_prev)`: the next interval starts with it (one division saved).
    prev_fourth: f64,
}

impl Default for FourthPowerDamage {
    /// Placeholder with a unit static load; the plant builds the real one in `initialize`.
    fn default() -> Self {
        FourthPowerDamage {
            f_static: 1.0,
            win: Window::new(0.0),
            integral: 0.0,
            prev_fourth: 0.0,
        }
    }
}

impl FourthPowerDamage {
    /// `f_static`: static tyre (axle) load in N, must be positive and finite.
    pub fn new(f_static: f64, t_start: f64) -> Result<Self, String> {
        if !(f_static > 0.0 && f_static.is_finite()) {
            return Err(format!(
                "static tyre load {f_static} N: must be positive and finite for the \
                 fourth-power damage measure"
            ));
        }
        if !t_start.is_finite() {
            return Err(format!("averaging start time {t_start} s: must be finite"));
        }
        Ok(FourthPowerDamage {
            f_static,
            win: Window::new(t_start),
            integral: 0.0,
            prev_fourth: 0.0,
        })
    }

    /// Normalised fourth power of the total tyre force for a dynamic tyre force `f_dyn`.
    #[inline]
    pub fn instantaneous(&self, f_dyn: f64) -> f64 {
        let r = (self.f_static + f_dyn).max(0.0) / self.f_static;
        let r2 = r * r;
        r2 * r2
    }

    /// New dynamic tyre force sample `f_dyn` (N, positive = more load) at time `t`.
    pub fn update(&mut self, t: f64, f_dyn: f64) {
        let a = self.win.advance(t, f_dyn);
        self.accumulate(a, f_dyn);
    }

    /// Integrate the active part `a` of the interval to the new sample `f_dyn` (the
    /// window has already advanced to it).
    #[inline]
    fn accumulate(&mut self, a: Option<Active>, f_dyn: f64) {
        let fourth = self.instantaneous(f_dyn);
        if let Some(a) = a {
            let start = if a.xa_is_prev {
                self.prev_fourth
            } else {
                self.instantaneous(a.xa)
            };
            self.integral += 0.5 * a.dt * (start + fourth);
        }
        self.prev_fourth = fourth;
    }

    /// Mean normalised fourth-power force since the start time (1 = static load only;
    /// 0 before any time has accumulated).
    pub fn damage(&self) -> f64 {
        self.mean_over(self.win.elapsed)
    }

    fn mean_over(&self, elapsed: f64) -> f64 {
        if elapsed > 0.0 {
            self.integral / elapsed
        } else {
            0.0
        }
    }

    /// Static load used for the normalisation (N).
    pub fn f_static(&self) -> f64 {
        self.f_static
    }
}

// ---------------------------------------------------------------------------------------------
// Accumulators advanced in lockstep (the plant's sub-steps)
// ---------------------------------------------------------------------------------------------

/// The sample window every metric of a plant shares: all of them are started with the same
/// start time and updated at the same instants, so their windows hold the same `t_prev`,
/// `elapsed` and `has_prev`. Over a communication step whose sample times all lie after the
/// start time and after the last sample, strictly increasing (checked once per step by
/// [`Lockstep::begin`]), every `update` of every metric takes the same branch of
/// [`Window::advance`] (`xa_is_prev`, nothing interpolated): the branches are decided once,
/// and the interval and its half are computed once per sample for all metrics. Every
/// accumulator then does exactly the arithmetic of its own `update`, so the numbers are
/// the same bit for bit.
pub(crate) struct Lockstep {
    t_prev: f64,
    elapsed: f64,
}

impl Lockstep {
    /// `Some` if the samples at `t + k·hs`, `k = 1..=n`, may all take the lockstep path:
    /// every window of `wk` and `tyres` is the same, has a previous sample at or after the
    /// start time, the first new sample lies after it, and the spacing `hs` is far above
    /// the rounding of `t + k·hs` (more than 16 ulp of the largest time), so that the
    /// sample times increase strictly (both the rounded `k·hs` and their sums with `t` are
    /// monotonic; two reals more than 2 ulp apart round to different numbers).
    pub(crate) fn begin(
        wk: &[WkRms],
        tyres: &[TyreForceMetrics],
        t: f64,
        hs: f64,
        n: usize,
    ) -> Option<Lockstep> {
        let w = match (wk.first(), tyres.first()) {
            (Some(m), _) => m.stats.win,
            (None, Some(m)) => m.stats.win,
            (None, None) => return None,
        };
        let same = |v: &Window| {
            v.has_prev == w.has_prev
                && v.t_start.to_bits() == w.t_start.to_bits()
                && v.t_prev.to_bits() == w.t_prev.to_bits()
                && v.elapsed.to_bits() == w.elapsed.to_bits()
        };
        let span = n as f64 * hs;
        let ok = w.has_prev
            && w.t_prev >= w.t_start
            && t + hs > w.t_prev
            && (t + hs) - w.t_prev < f64::INFINITY
            && (t.abs() + span) < f64::MAX
            && hs > 16.0 * f64::EPSILON * (t.abs() + span)
            && wk.iter().all(|m| same(&m.stats.win))
            && tyres.iter().all(|m| same(&m.stats.win));
        ok.then_some(Lockstep {
            t_prev: w.t_prev,
            elapsed: w.elapsed,
        })
    }

    /// The next sample time: returns `0.5·dt` (the trapezoid weight of every accumulator)
    /// and `dt` (the Wk filters' interval), as [`Window::advance`] computes them, and `t`.
    #[inline(always)]
    pub(crate) fn advance(&mut self, t: f64) -> (f64, f64, f64) {
        let dt = t - self.t_prev;
        self.t_prev = t;
        self.elapsed += dt;
        (0.5 * dt, dt, t)
    }

    /// Write the shared window back into every metric (their own last samples are
    /// already there).
    pub(crate) fn end(self, wk: &mut [WkRms], tyres: &mut [TyreForceMetrics]) {
        let put = |v: &mut Window| {
            v.t_prev = self.t_prev;
            v.elapsed = self.elapsed;
        };
        wk.iter_mut().for_each(|m| put(&mut m.stats.win));
        tyres.iter_mut().for_each(|m| put(&mut m.stats.win));
    }
}

impl WkFilter {
    /// [`WkFilter::step`] for `0 < dt < ∞` (checked by `step`, or once per step by the
    /// lockstep path).
    #[inline(always)]
    fn step_positive(&mut self, t: f64, dt: f64, u: f64) -> f64 {
        // Reuse the coefficients when dt is the same up to the rounding of the sample
        // times (the second test runs only where the first fails: late in a run, or at a
        // new step size).
        let off = (dt - self.dt_cached).abs();
        if off > 1e-9 * dt && off > time_rounding(dt, t) {
            self.discretise(dt);
        }
        let (u0, u1) = (self.u_prev, u);
        for i in 0..4 {
            // x⁺ = e·x + g0·u0 + g1·u1, the complex product written out
            let (xr, xi) = (self.x.re[i], self.x.im[i]);
            let (er, ei) = (self.e.re[i], self.e.im[i]);
            self.x.re[i] = (er * xr - ei * xi) + self.g0.re[i] * u0 + self.g1.re[i] * u1;
            self.x.im[i] = (er * xi + ei * xr) + self.g0.im[i] * u0 + self.g1.im[i] * u1;
        }
        self.u_prev = u;
        self.y = self.output();
        self.y
    }
}

/// How far a sample interval `dt` ending at time `t` may be from the interval the Wk
/// coefficients were computed for and still reuse them, besides 1e-9 of `dt`: the rounding
/// of the sample times near `t` that `dt` is a difference of (16 ε·|t|, at most 1e-4 of
/// `dt`).
///
/// Why the second term: at 1e-9 alone, an interval of 0.1 ms taken from times past ~500 s
/// (whose rounding is ~1e-13 s) differs from the cached one by more than the tolerance at
/// many samples, and each such sample recomputed the coefficients (four complex
/// exponentials and two 20-term series): a QuarterCar step at t ≈ 1 h cost 9× one at the
/// start (measured, README). Reusing them within the times' own rounding moves the
/// response by less than that rounding moves the samples. The cap keeps a step size a
/// master really changed (by more than 0.01 %) a new interval up to t ≈ 3·10⁶ s at 0.1 ms.
/// Below ~28 s at 0.1 ms the first term is the larger, as it was alone before.
#[inline(always)]
fn time_rounding(dt: f64, t: f64) -> f64 {
    (16.0 * f64::EPSILON * t.abs()).min(1e-4 * dt)
}

impl RunningStats {
    /// [`RunningStats::update`] on the lockstep path (`half_dt = 0.5·dt`, the window
    /// advanced by [`Lockstep::advance`]).
    #[inline(always)]
    fn update_lockstep(&mut self, half_dt: f64, x: f64) {
        let xa = self.win.x_prev;
        self.win.x_prev = x;
        self.integral_sq += half_dt * (xa * xa + x * x);
        self.max_abs = max_abs_with(self.max_abs, x);
    }
}

/// `m.max(x.abs())` for a maximum `m` that is not NaN (it starts at 0 and only ever
/// takes this function's values) as one compare-and-select: `f64::max` also handles a NaN
/// `m`, which costs five more instructions per metric and sample (the x86 `maxsd` needs
/// a blend for it). A NaN `x` leaves `m` as `f64::max` does; for every other `x` the
/// result is the same number.
#[inline(always)]
fn max_abs_with(m: f64, x: f64) -> f64 {
    let a = x.abs();
    if a > m {
        a
    } else {
        m
    }
}

impl WkRms {
    /// [`WkRms::update`] on the lockstep path.
    #[inline(always)]
    pub(crate) fn update_lockstep(&mut self, (half_dt, dt, t): (f64, f64, f64), a: f64) {
        let y = self.filter.step_positive(t, dt, a);
        self.stats.update_lockstep(half_dt, y);
    }
}

impl TyreForceMetrics {
    /// [`TyreForceMetrics::update`] on the lockstep path.
    #[inline(always)]
    pub(crate) fn update_lockstep(&mut self, (half_dt, _, _): (f64, f64, f64), f_dyn: f64) {
        self.stats.update_lockstep(half_dt, f_dyn);
        let d = &mut self.damage;
        let fourth = d.instantaneous(f_dyn);
        d.integral += half_dt * (d.prev_fourth + fourth);
        d.prev_fourth = fourth;
    }
}

// ---------------------------------------------------------------------------------------------
// Convenience bundles for the plant
// ---------------------------------------------------------------------------------------------

/// Wk-weighted acceleration with its running RMS (`a_w`) and maximum.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WkRms {
    filter: WkFilter,
    stats: RunningStats,
}

impl WkRms {
    /// Averaging from `t_start` (s); the filter itself runs from the first sample.
    pub fn new(t_start: f64) -> Self {
        WkRms {
            filter: WkFilter::new(),
            stats: RunningStats::new(t_start),
        }
    }

    /// New acceleration sample `a` (m/s²) at time `t`. The first call puts the filter in
    /// steady state for `a`.
    #[inline]
    pub fn update(&mut self, t: f64, a: f64) {
        let y = if self.stats.win.has_prev {
            self.filter.step_at(t, t - self.stats.win.t_prev, a)
        } else {
            self.filter.reset(a);
            self.filter.value()
        };
        self.stats.update(t, y);
    }

    /// Wk-weighted RMS acceleration a_w since the start time (m/s²).
    pub fn rms(&self) -> f64 {
        self.stats.rms()
    }

    /// Maximum |weighted acceleration| since the start time (m/s²).
    pub fn max_abs(&self) -> f64 {
        self.stats.max_abs()
    }

    /// Current Wk-weighted acceleration (m/s²).
    pub fn weighted(&self) -> f64 {
        self.filter.value()
    }
}

/// Running RMS and max of a dynamic tyre force and its fourth-power damage measure.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TyreForceMetrics {
    stats: RunningStats,
    damage: FourthPowerDamage,
}

impl TyreForceMetrics {
    /// `f_static`: static load of this tyre (N, > 0); averaging from `t_start` (s).
    pub fn new(f_static: f64, t_start: f64) -> Result<Self, String> {
        Ok(TyreForceMetrics {
            stats: RunningStats::new(t_start),
            damage: FourthPowerDamage::new(f_static, t_start)?,
        })
    }

    /// New dynamic tyre force sample (N) at time `t`.
    #[inline]
    pub fn update(&mut self, t: f64, f_dyn: f64) {
        // Both accumulators see the same samples from the same start time: their windows
        // advance identically, so one advance serves both.
        let a = self.stats.update_active(t, f_dyn);
        self.damage.accumulate(a, f_dyn);
    }

    /// RMS dynamic tyre force since the start time (N).
    pub fn rms(&self) -> f64 {
        self.stats.rms()
    }

    /// Maximum |dynamic tyre force| since the start time (N).
    pub fn max_abs(&self) -> f64 {
        self.stats.max_abs()
    }

    /// Mean normalised fourth-power tyre force, [Guglielmino 2008] eq. (7.10) per axle (1 = static).
    pub fn damage(&self) -> f64 {
        // (the damage accumulator's own window is not advanced here: the RMS window is
        // the same one)
        self.damage.mean_over(self.stats.win.elapsed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [Riazian & Zarkandy] Table 1 (= ISO 2631-1 Table 3, Wk column), (nominal frequency Hz, Wk·1000).
    /// The paper's two interleaved columns are de-interleaved here. The 125 Hz entry is
    /// printed 45.0 in the paper; ISO 2631-1 gives 54.0 (see `printed_125hz_entry_is_garbled`).
    const TABLE1: [(f64, f64); 36] = [
        (0.1, 31.2),
        (0.125, 48.6),
        (0.16, 79.0),
        (0.2, 121.0),
        (0.25, 182.0),
        (0.315, 263.0),
        (0.4, 352.0),
        (0.5, 418.0),
        (0.63, 459.0),
        (0.8, 477.0),
        (1.0, 482.0),
        (1.25, 484.0),
        (1.6, 494.0),
        (2.0, 531.0),
        (2.5, 631.0),
        (3.15, 804.0),
        (4.0, 967.0),
        (5.0, 1039.0),
        (6.3, 1054.0),
        (8.0, 1036.0),
        (10.0, 988.0),
        (12.5, 902.0),
        (16.0, 768.0),
        (20.0, 636.0),
        (25.0, 513.0),
        (31.5, 405.0),
        (40.0, 314.0),
        (50.0, 246.0),
        (63.0, 186.0),
        (80.0, 132.0),
        (100.0, 88.7),
        (125.0, 54.0), // paper: 45.0 (digits transposed)
        (160.0, 28.5),
        (200.0, 15.2),
        (250.0, 7.90),
        (315.0, 3.98),
    ];

    fn rel(a: f64, b: f64) -> f64 {
        (a / b - 1.0).abs()
    }

    #[test]
    fn wk_magnitude_matches_table1_within_2_percent() {
        let mut worst: f64 = 0.0;
        for &(f, wk1000) in TABLE1.iter() {
            let ours = 1000.0 * wk_magnitude(f);
            let e = rel(ours, wk1000);
            println!(
                "{f:7.3} Hz  paper {wk1000:8.2}  ours {ours:8.2}  {:+.2} %",
                100.0 * (ours / wk1000 - 1.0)
            );
            assert!(e < 0.02, "{f} Hz: ours {ours}, table {wk1000}");
            worst = worst.max(e);
        }
        // The real agreement is much better than the required 2 %.
        assert!(worst < 0.003, "worst deviation {worst}");
    }

    #[test]
    fn printed_125hz_entry_is_garbled() {
        let ours = 1000.0 * wk_magnitude(125.0);
        assert!(
            rel(ours, 45.0) > 0.15,
            "the printed value 45.0 would fit: {ours}"
        );
        assert!(rel(ours, 54.0) < 0.002, "{ours}");
    }

    #[test]
    fn modal_form_equals_transfer_function() {
        // Σ_i [r_i/(s − p_i) + conj] must reproduce Wk(s) at any s.
        let (p, r) = wk_modes();
        for &f in &[0.05, 0.4, 1.0, 3.0, 12.5, 80.0, 400.0] {
            let s = C64::new(0.3, w(f));
            let mut h = C64::ZERO;
            for i in 0..4 {
                h = h + r[i].div(s - p[i]) + r[i].conj().div(s - p[i].conj());
            }
            let exact = wk_eval(s);
            assert!(
                (h - exact).abs() < 1e-12 * exact.abs().max(1e-3),
                "{f}: {h:?} {exact:?}"
            );
        }
    }

    #[test]
    fn phi_series_and_closed_form_agree_at_switch() {
        for &(re, im) in &[(-0.5, 0.0), (-0.3, 0.4), (0.0, 0.5), (-0.35, -0.35)] {
            let z = C64::new(re, im).scale(0.999_999);
            let (a1, a2) = phi12(z);
            let em1 = z.exp() - C64::ONE;
            let (b1, b2) = (em1.div(z), (em1 - z).div(z * z));
            assert!((a1 - b1).abs() < 1e-14 && (a2 - b2).abs() < 1e-13, "{z:?}");
        }
    }

    /// Steady-state RMS of the discrete filter output for A·sin(2πft) sampled every dt
    /// (time steps from a repeating pattern of multiples of dt when `jitter`).
    fn weighted_sine_rms(f: f64, dt: f64, jitter: bool) -> f64 {
        let amp = 2.0;
        let period = 1.0 / f;
        // Slowest mode: 0.4 Hz, ζ = 0.707 → decay 1.78 1/s; 25 s settle → e^-44.
        let settle = (25.0 / period).ceil() * period;
        let n_per = (5.0 / period).ceil().max(3.0);
        let t_end = settle + n_per * period;
        let mut m = WkRms::new(settle);
        let mut t = 0.0;
        let mut k: u64 = 0;
        m.update(0.0, 0.0);
        while t < t_end {
            let h = if jitter {
                [1.0, 0.5, 0.25, 1.5, 0.75][(k % 5) as usize] * dt
            } else {
                dt
            };
            k += 1;
            t = (t + h).min(t_end);
            m.update(t, amp * (w(f) * t).sin());
        }
        m.rms() / amp
    }

    #[test]
    fn weighted_sine_rms_at_1ms() {
        // FOH reconstruction error sinc²(f dt): ≤ 0.33 % up to 31.5 Hz at dt = 1 ms.
        for &(f, _) in TABLE1.iter().filter(|(f, _)| *f <= 31.5) {
            let got = weighted_sine_rms(f, 1e-3, false);
            let want = wk_magnitude(f) / SQRT_2;
            println!(
                "{f:7.3} Hz: a_w/A {got:.6} vs |Wk|/√2 {want:.6}: {:+.3} %",
                100.0 * (got / want - 1.0)
            );
            assert!(rel(got, want) < 0.01, "{f} Hz: {got} vs {want}");
        }
    }

    #[test]
    fn weighted_sine_rms_at_0_1ms_up_to_315hz() {
        for &(f, _) in TABLE1.iter().filter(|(f, _)| *f >= 1.0) {
            let got = weighted_sine_rms(f, 1e-4, false);
            let want = wk_magnitude(f) / SQRT_2;
            println!(
                "{f:7.3} Hz: a_w/A {got:.6} vs |Wk|/√2 {want:.6}: {:+.3} %",
                100.0 * (got / want - 1.0)
            );
            assert!(rel(got, want) < 0.01, "{f} Hz: {got} vs {want}");
        }
    }

    #[test]
    fn weighted_sine_rms_with_varying_step() {
        for &f in &[0.5, 2.0, 5.0, 12.5, 20.0] {
            let got = weighted_sine_rms(f, 1e-3, true);
            let want = wk_magnitude(f) / SQRT_2;
            println!(
                "{f:7.3} Hz: a_w/A {got:.6} vs |Wk|/√2 {want:.6}: {:+.3} %",
                100.0 * (got / want - 1.0)
            );
            assert!(rel(got, want) < 0.01, "{f} Hz: {got} vs {want}");
        }
    }

    #[test]
    fn discretisation_is_exact_for_piecewise_linear_input() {
        // A piecewise-linear input with corners every 1 ms, filtered at dt = 1 ms and at
        // dt = 0.125 ms (same function, sampled finer): identical at the common instants.
        let corner = |k: usize| ((k * 7919) % 13) as f64 - 6.0;
        let u = |t: f64| {
            let k = (t / 1e-3).floor() as usize;
            let s = t / 1e-3 - k as f64;
            corner(k) + s * (corner(k + 1) - corner(k))
        };
        let mut coarse = WkFilter::new();
        let mut fine = WkFilter::new();
        coarse.reset(corner(0));
        fine.reset(corner(0));
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for k in 1..=3000 {
            let yc = coarse.step(1e-3, corner(k));
            let mut yf = 0.0;
            for j in 1..=8 {
                let t = (k - 1) as f64 * 1e-3 + j as f64 * 1.25e-4;
                let v = if j == 8 { corner(k) } else { u(t) };
                yf = fine.step(1.25e-4, v);
            }
            worst = worst.max((yc - yf).abs());
            scale = scale.max(yc.abs());
        }
        assert!(scale > 0.5, "{scale}");
        assert!(worst < 1e-11 * scale, "{worst} (scale {scale})");
    }

    #[test]
    fn constant_input_is_rejected() {
        // Wk(0) = 0: a step to 9.81 m/s² decays away; a filter reset on 9.81 stays at 0.
        let mut f = WkFilter::new();
        let mut peak: f64 = 0.0;
        for _ in 0..40_000 {
            peak = peak.max(f.step(1e-3, 9.81).abs());
        }
        assert!(peak > 1.0, "{peak}");
        assert!(f.value().abs() < 1e-9, "{}", f.value());
        let mut g = WkFilter::new();
        g.reset(9.81);
        for _ in 0..1000 {
            assert!(g.step(1e-3, 9.81).abs() < 1e-12);
        }
    }

    #[test]
    fn large_steps_stay_stable() {
        let mut f = WkFilter::new();
        for k in 0..1000 {
            let y = f.step(0.05, ((k % 2) as f64) * 2.0 - 1.0);
            assert!(y.is_finite() && y.abs() < 10.0, "{y}");
        }
    }

    #[test]
    fn rms_and_max_of_sine_against_closed_form() {
        // x = A sin(ωt), f = 2.5 Hz: the peaks t = 0.1 + 0.4k lie on the 1 ms grid.
        let (amp, om, dt) = (3.0, w(2.5), 1e-3);
        let t_s = 0.333_7; // not on the grid
        let mut s = RunningStats::new(t_s);
        // A large value before t_s must not count.
        s.update(0.0, 100.0);
        let n = 2000;
        for k in 1..=n {
            let t = k as f64 * dt;
            s.update(t, amp * (om * t).sin());
            if t < t_s {
                assert_eq!(s.rms(), 0.0);
                assert_eq!(s.max_abs(), 0.0);
            }
        }
        let t1 = n as f64 * dt;
        let integral = amp
            * amp
            * (0.5 * (t1 - t_s) - ((2.0 * om * t1).sin() - (2.0 * om * t_s).sin()) / (4.0 * om));
        let want = (integral / (t1 - t_s)).sqrt();
        assert!(rel(s.elapsed(), t1 - t_s) < 1e-12);
        assert!(rel(s.rms(), want) < 1e-4, "{} vs {want}", s.rms());
        assert!(rel(s.max_abs(), amp) < 1e-9, "{}", s.max_abs());
    }

    #[test]
    fn rms_of_ramp_and_partial_first_interval() {
        // x = t from 0 to 1: RMS = 1/√3 (trapezoid error dt²/(2T²) relative).
        let mut s = RunningStats::new(0.0);
        for k in 0..=1000 {
            let t = k as f64 * 1e-3;
            s.update(t, t);
        }
        assert!(rel(s.rms(), 1.0 / 3f64.sqrt()) < 1e-6);
        assert!(rel(s.max_abs(), 1.0) < 1e-12);
        // Constant 2 with the start inside the first interval: exactly 2 over 9.5 ms.
        let mut c = RunningStats::new(5e-4);
        for k in 0..=10 {
            c.update(k as f64 * 1e-3, -2.0);
        }
        assert!(rel(c.elapsed(), 9.5e-3) < 1e-12);
        assert!(rel(c.rms(), 2.0) < 1e-14);
        assert_eq!(c.max_abs(), 2.0);
    }

    #[test]
    fn repeated_time_does_not_accumulate() {
        let mut s = RunningStats::new(0.0);
        s.update(0.0, 1.0);
        s.update(0.5, 1.0);
        let (r, e) = (s.rms(), s.elapsed());
        s.update(0.5, 1.0);
        s.update(0.5, 1.0);
        assert_eq!((s.rms(), s.elapsed()), (r, e));
        s.update(0.4, 1.0); // time going back: nothing integrates
        assert_eq!(s.elapsed(), e);
    }

    #[test]
    fn damage_of_sine_tyre_force_against_closed_form() {
        // F_dyn = a·F_s·sin ωt: mean (1 + a sin)^4 = 1 + 3a² + 3a⁴/8 (integer periods; the
        // trapezoidal rule is exact for this trigonometric polynomial of degree 4).
        let f_s = 40_000.0;
        for &a in &[0.1, 0.3, 0.9] {
            let mut d = FourthPowerDamage::new(f_s, 0.25).unwrap();
            let om = w(4.0);
            for k in 0..=2250 {
                let t = k as f64 * 1e-3; // [0.25, 2.25] = 8 periods averaged
                d.update(t, a * f_s * (om * t).sin());
            }
            let want = 1.0 + 3.0 * a * a + 3.0 * a.powi(4) / 8.0;
            assert!(
                rel(d.damage(), want) < 1e-9,
                "a={a}: {} vs {want}",
                d.damage()
            );
        }
    }

    #[test]
    fn damage_static_and_lift_off() {
        let mut stat = FourthPowerDamage::new(12_000.0, 0.0).unwrap();
        let mut half = FourthPowerDamage::new(12_000.0, 0.0).unwrap();
        let mut lift = FourthPowerDamage::new(12_000.0, 0.0).unwrap();
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            stat.update(t, 0.0);
            half.update(t, -6_000.0);
            lift.update(t, -24_000.0); // would be +1 without the max(0, ·) of lift-off
        }
        assert_eq!(stat.damage(), 1.0);
        assert!(rel(half.damage(), 1.0 / 16.0) < 1e-14);
        assert_eq!(lift.damage(), 0.0);
    }

    #[test]
    fn tyre_metrics_bundle() {
        let f_s = 5_000.0;
        let mut m = TyreForceMetrics::new(f_s, 0.0).unwrap();
        let om = w(5.0);
        for k in 0..=1000 {
            let t = k as f64 * 1e-3;
            m.update(t, 0.2 * f_s * (om * t).sin());
        }
        assert!(rel(m.rms(), 0.2 * f_s / SQRT_2) < 1e-9);
        assert!(rel(m.max_abs(), 0.2 * f_s) < 1e-9); // peak at t = 0.05 on the grid
        assert!(rel(m.damage(), 1.0 + 3.0 * 0.04 + 3.0 * 0.0016 / 8.0) < 1e-9);
    }

    #[test]
    fn bad_static_load_is_an_error() {
        for &f in &[0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = TyreForceMetrics::new(f, 0.0).unwrap_err();
            assert!(e.contains("static tyre load"), "{e}");
        }
        assert!(FourthPowerDamage::new(1.0, f64::NAN).is_err());
    }

    #[test]
    fn deterministic_and_clone_continues_identically() {
        let run = |m: &mut WkRms, k0: usize, k1: usize| {
            for k in k0..k1 {
                let t = k as f64 * 2.5e-4;
                m.update(t, (w(3.0) * t).sin() + 0.3 * (w(17.0) * t).cos());
            }
        };
        let mut a = WkRms::new(0.5);
        let mut b = WkRms::new(0.5);
        run(&mut a, 0, 4000);
        run(&mut b, 0, 4000);
        assert_eq!(a, b);
        let mut c = a.clone();
        run(&mut a, 4000, 8000);
        run(&mut c, 4000, 8000);
        assert_eq!(a.rms().to_bits(), c.rms().to_bits());
        assert_eq!(a, c);
    }

    /// The lockstep path of a plant's sub-steps leaves every metric exactly as its own
    /// `update` would, over steps before, across and after the start time (where
    /// `Lockstep::begin` refuses, the plain updates run, as in the plant).
    #[test]
    fn lockstep_updates_equal_plain_updates() {
        let t_start = 0.0123;
        let new = || {
            let wk = [WkRms::new(t_start), WkRms::new(t_start)];
            let ty = [
                TyreForceMetrics::new(4000.0, t_start).unwrap(),
                TyreForceMetrics::new(9000.0, t_start).unwrap(),
            ];
            (wk, ty)
        };
        let (mut wa, mut ta) = new();
        let (mut wb, mut tb) = new();
        let sig = |k: usize, t: f64| (w(3.0 + k as f64) * t).sin() * (100.0 + 900.0 * k as f64);
        for (w, t) in wa.iter_mut().chain(wb.iter_mut()).zip([0, 1, 0, 1]) {
            w.update(0.0, sig(t, 0.0));
        }
        for (m, t) in ta.iter_mut().chain(tb.iter_mut()).zip([0, 1, 0, 1]) {
            m.update(0.0, sig(t, 0.0));
        }
        let (h, n) = (1e-3, 7);
        let hs = h / n as f64;
        let mut locked = 0;
        for step in 0..40 {
            let t = step as f64 * h;
            let mut lock = Lockstep::begin(&wb, &tb, t, hs, n);
            locked += lock.is_some() as usize;
            for s in 0..n {
                let ts = t + (s + 1) as f64 * hs;
                for k in 0..2 {
                    wa[k].update(ts, sig(k, ts));
                    ta[k].update(ts, sig(k, ts));
                }
                match &mut lock {
                    Some(l) => {
                        let w = l.advance(ts);
                        for k in 0..2 {
                            wb[k].update_lockstep(w, sig(k, ts));
                            tb[k].update_lockstep(w, sig(k, ts));
                        }
                    }
                    None => {
                        for k in 0..2 {
                            wb[k].update(ts, sig(k, ts));
                            tb[k].update(ts, sig(k, ts));
                        }
                    }
                }
            }
            if let Some(l) = lock {
                l.end(&mut wb, &mut tb);
            }
            assert_eq!((&wa, &ta), (&wb, &tb), "step {step}");
        }
        // before the start time and across it the plain path, after it the lockstep one
        assert_eq!(locked, 40 - 13, "steps on the lockstep path");
        assert!(wa[1].rms() > 0.0 && ta[1].damage() > 1.0);
        // a sub-step too short for its times to increase strictly is refused
        assert!(Lockstep::begin(&wb, &tb, 1e9, 1e-9, 10).is_none());
    }

    /// Late in a run the sample intervals, differences of times near `t`, jitter by the
    /// times' rounding: the coefficients are still computed once for a step size (they
    /// used to be recomputed at many samples past ~500 s of simulated time), and a master
    /// that changes its step by 0.1 % still gets new ones.
    #[test]
    fn coefficients_are_computed_once_per_step_size_late_in_a_run() {
        for t0 in [0.0, 3600.0, 86_400.0, 1e6] {
            for (h, n) in [(1e-3, 10), (1e-3, 3), (5e-4, 7)] {
                let mut m = WkRms::new(0.0);
                m.update(t0, 0.0);
                let mut t = t0;
                let mut run = |m: &mut WkRms, h: f64, steps: usize| {
                    let hs = h / n as f64;
                    let mut cached = None;
                    for step in 0..steps {
                        for s in 0..n {
                            let ts = t + (s + 1) as f64 * hs;
                            m.update(ts, (31.4 * ts).sin());
                            // a recomputation always sets an interval other than the one
                            // cached (else it is the same one): the bits would change
                            let bits = m.filter.dt_cached.to_bits();
                            let first = *cached.get_or_insert(bits);
                            assert_eq!(first, bits, "t0 {t0}, h {h}, n {n}, step {step}");
                        }
                        // the master's clock, as FMPy and the testing Exchange keep it
                        t += h;
                    }
                    f64::from_bits(cached.unwrap())
                };
                let before = run(&mut m, h, 5000);
                let after = run(&mut m, h * 1.001, 10);
                assert!(
                    (after / before - 1.001).abs() < 1e-6,
                    "{t0} {h}: {before} → {after}"
                );
                assert!(m.rms().is_finite() && m.rms() > 0.0);
            }
        }
    }

    /// Not a test: `cargo test --release -p fmu-plant metrics::tests::bench -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn bench_update_ns() {
        use std::hint::black_box;
        use std::time::Instant;
        let n = 5_000_000;
        let mut wkr = WkRms::new(1.0);
        let mut tyre = TyreForceMetrics::new(4000.0, 1.0).unwrap();
        let t0 = Instant::now();
        for k in 0..n {
            let t = k as f64 * 1e-3;
            wkr.update(t, black_box((k % 17) as f64 - 8.0));
        }
        let wk_ns = t0.elapsed().as_nanos() as f64 / n as f64;
        let t0 = Instant::now();
        for k in 0..n {
            let t = k as f64 * 1e-3;
            tyre.update(t, black_box((k % 17) as f64 * 10.0));
        }
        let ty_ns = t0.elapsed().as_nanos() as f64 / n as f64;
        let mut f = WkFilter::new();
        let t0 = Instant::now();
        for k in 0..n {
            // dt alternating: coefficients recomputed every call (worst case)
            let dt = if k % 2 == 0 { 1e-3 } else { 5e-4 };
            black_box(f.step(dt, black_box((k % 17) as f64)));
        }
        let var_ns = t0.elapsed().as_nanos() as f64 / n as f64;
        println!(
            "WkRms::update {wk_ns:.1} ns, TyreForceMetrics::update {ty_ns:.1} ns, \
             WkFilter::step with new dt every call {var_ns:.1} ns ({})",
            black_box(wkr.rms() + tyre.damage())
        );
    }
}
