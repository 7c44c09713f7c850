//! Magnetorheological dampers: the Bouc–Wen model of the truck study ([Guglielmino 2008] §7.6.2,
//! eqs. 7.6–7.8) and the phenomenological model of Spencer et al. (1997), one FMU each.
//!
//! Why two FMUs and not one with a switch: the two models share nothing but the actuator
//! and the inverse-model scheme, their parameter sets differ entirely, and a switch would
//! leave half the parameters of every instance without effect (and the documentation of
//! each parameter conditional). Both are one generic wrapper [`Mr`] over a [`MrPhysics`].
//!
//! Sign convention. The study writes the *resisting* force `F` (the force needed to stroke
//! the damper, positive in extension); the force on the body is `force = -F`, with
//! `x = deflection` and `ẋ = v_rel`.
//!
//! Control chain. At each communication point an inverse model finds the coil current
//! `I ∈ [0, I_max]` whose force, in the damper's present state and at the present
//! velocity, is closest to the demand (regula falsi with the Illinois modification on
//! `[0, I_max]`, exact in one iteration when the force is affine in `I` as in the
//! Bouc–Wen model; for Spencer's model the force is a rational function of `I` and
//! monotone on the loading branch). That command goes through the shared delay and the
//! first-order lag ([Guglielmino 2008] §7.6.9: 11 ms, 5–20 ms studied). `fail_safe = true` holds
//! the current at 0 A whatever the demand: the "passive MR damper" of the truck study.
//!
//! Dissipation. Hysteresis lets `force·v_rel > 0` for a moment after each velocity
//! reversal (the hysteretic force still points the old way) and the spring terms store and
//! return energy, so only the energy absorbed over a closed stroke cycle is >= 0; the
//! physical model is not clipped.
//!
//! Integration. `v_rel` and `deflection` are held over a step: `x(s) = deflection +
//! v_rel·(s − t)`. The state (and the dissipated energy, as an extra state) is integrated
//! inside each piece on which the delayed command is constant, with the lagged current in
//! closed form at every stage. Spencer's model with n = 2 (its published exponent) follows
//! its hysteresis exactly ([`crate::hysteresis`]: the Bouc–Wen equation is a Riccati
//! equation in the stroke of its element) and integrates only the slow internal
//! displacement by RK4, on 1–2 sub-steps per millisecond whatever γ, β and the velocity.
//! The Bouc–Wen model of the truck study, and Spencer's with any other n, integrate the
//! hysteresis in time by RK4 on sub-steps sized from its local stiffness.

use crate::actuator::{Actuator, Segment};
use crate::hysteresis::Hysteresis;
use crate::{finite, force_tolerance, rk4};
use crate::{DEFLECTION_MAX, DESIGN_STEP, V_REL_MAX};
use fmi_cs::{Describe, Model, Var};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// `|z|^n`, with the common n = 2 and n = 1 without `powf`.
#[inline]
fn abs_pow(z: f64, n: f64) -> f64 {
    if n == 2.0 {
        z * z
    } else if n == 1.0 {
        z.abs()
    } else {
        z.abs().powf(n)
    }
}

/// Bouc–Wen evolution ([Guglielmino 2008] eq. 7.6) for relative velocity `w`:
/// `ż = −γ|w||z|^{n−1}z − β w |z|^n + A w`.
#[inline]
fn bouc_wen_rate(z: f64, w: f64, gamma: f64, beta: f64, a: f64, n: f64) -> f64 {
    let zn = abs_pow(z, n); // |z|^n ; |z|^{n-1} z = |z|^n sign(z)
    -gamma * w.abs() * zn * z.signum() - beta * w * zn + a * w
}

/// Value the hysteretic variable settles to on a long stroke: `(A/(β+γ))^{1/n}`.
fn z_ultimate(a: f64, beta: f64, gamma: f64, n: f64) -> f64 {
    (a / (beta + gamma)).powf(1.0 / n)
}

fn check_bouc_wen(a: f64, beta: f64, gamma: f64, n: f64) -> Result<(), String> {
    for (name, x) in [("A", a), ("beta", beta), ("gamma", gamma), ("n", n)] {
        finite(name, x)?;
    }
    if a <= 0.0 {
        return Err(format!("parameter 'A' = {a}: must be > 0"));
    }
    if n < 1.0 {
        return Err(format!(
            "parameter 'n' = {n}: the Bouc-Wen exponent must be >= 1"
        ));
    }
    // γ >= |β| makes the hysteresis loops dissipative and bounded (β + γ > 0).
    if gamma < beta.abs() || gamma <= 0.0 || gamma + beta <= 0.0 {
        return Err(format!(
            "parameter 'gamma' = {gamma}: must be > 0, >= |beta| = {} and > -beta for dissipative, bounded hysteresis",
            beta.abs()
        ));
    }
    Ok(())
}

/// State of an MR model: `[z, y, energy]` (`y` is used by Spencer's model only).
pub type MrState = [f64; 3];

/// What distinguishes one MR model from another.
pub trait MrPhysics: Clone + Default + Serialize + DeserializeOwned + 'static {
    /// Default actuator time constant.
    const DEFAULT_TAU: f64;
    /// Cross-check the parameters.
    fn check(&self) -> Result<(), String>;
    /// Per-step factor of the velocity (constant while `v_rel` is held).
    fn velocity_factor(&self, v: f64) -> f64;
    /// Resisting force `F` (force on the body is `-F`).
    fn resisting(&self, s: &MrState, x: f64, v: f64, i: f64, vf: f64) -> f64;
    /// `d[z, y, energy]/dt`.
    fn rates(&self, s: &MrState, x: f64, v: f64, i: f64, vf: f64) -> MrState;
    /// Bound on the magnitude of the Jacobian eigenvalues, for the sub-step size.
    fn stiffness(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64;
    /// `γ + |β|` and the Bouc–Wen exponent `n`, for messages (the stiffness grows as
    /// `(γ + |β|)^(1/n)` at a given velocity).
    fn hysteresis_rate(&self) -> (f64, f64);

    /// Advance `state` (`[z, y, energy]`) over one piece of a step on which the delayed
    /// command is constant. By default: RK4 on sub-steps sized from [`Self::stiffness`].
    fn advance_piece(&self, state: &mut MrState, piece: &Piece) {
        rk4_piece(self, state, piece)
    }

    /// Sub-steps per second the integration of [`Self::advance_piece`] takes from this
    /// state and these inputs (an estimate from above), for the bounded-work check.
    fn substep_rate(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64 {
        self.stiffness(s, x, v, i_max) / STEP_PER_STIFFNESS
    }

    /// Why parameters whose [`Self::substep_rate`] at the largest accepted inputs is
    /// `rate` (needing `n` sub-steps per design step) are refused, and what would work.
    fn too_stiff(&self, rate: f64, n: f64) -> String {
        hysteresis_too_stiff(self, rate, n)
    }
}

/// [`MrPhysics::too_stiff`] of a model integrated by [`rk4_piece`]: the hysteresis is what
/// is stiff.
fn hysteresis_too_stiff<P: MrPhysics>(p: &P, rate: f64, n: f64) -> String {
    let (hysteresis, exponent) = p.hysteresis_rate();
    format!(
        "parameters 'gamma' + |'beta'| = {hysteresis:e} 1/m2: at |v_rel| = {V_REL_MAX} m/s \
         (its declared maximum) the hysteresis changes at {:.3e} 1/s and would need \
         {n:.0} RK4 sub-steps per {DESIGN_STEP} s step, at most {MAX_SUBSTEPS} are taken; \
         use gamma + |beta| about {:.0}x smaller",
        rate * STEP_PER_STIFFNESS,
        (n / (MAX_SUBSTEPS - 2.0)).powf(exponent)
    )
}

/// One piece of a communication step, as [`MrPhysics::advance_piece`] integrates it: the
/// actuator piece (the lagged current in closed form), and the stroke of the step from `t`:
/// deflection `x0` at `t`, held velocity `v`.
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    pub seg: Segment,
    pub t: f64,
    pub x0: f64,
    pub v: f64,
    /// [`MrPhysics::velocity_factor`] of `v`.
    pub vf: f64,
    pub i_max: f64,
}

impl Piece {
    /// Deflection at `seg.s0 + sigma`.
    #[inline]
    pub fn x(&self, sigma: f64) -> f64 {
        self.x0 + self.v * (self.seg.s0 + sigma - self.t)
    }
}

/// RK4 of [`MrPhysics::rates`] over a piece, on sub-steps sized from the stiffness at its
/// start (the integration of every MR model without a closed-form hysteresis).
fn rk4_piece<P: MrPhysics>(p: &P, state: &mut MrState, piece: &Piece) {
    let Piece {
        seg, v, vf, i_max, ..
    } = *piece;
    let lambda = p.stiffness(state, piece.x(0.0), v, i_max);
    let n = (lambda * seg.len / STEP_PER_STIFFNESS)
        .ceil()
        .clamp(1.0, MAX_SUBSTEPS);
    let ds = seg.len / n;
    let rates = |sigma: f64, s: &MrState| p.rates(s, piece.x(sigma), v, seg.value(sigma), vf);
    for j in 0..n as usize {
        *state = rk4::step(&rates, j as f64 * ds, state, ds);
    }
}

/// The Bouc–Wen MR damper of [Guglielmino 2008] (eqs. 7.6–7.8), after Lau and Liao (2005):
///
/// - `ż = −γ|ẋ||z|^{n−1}z − β ẋ|z|^n + A ẋ`            (7.6)
/// - `C(ẋ) = a1 · exp(−(|ẋ|/v0)^p)`                     (7.7, shear thinning)
/// - `F = f0 + a·z + k·x + C(ẋ)·ẋ`                      (7.8, without `m·ẍ`)
///
/// Table 7.5 (constant parameters) is garbled in the document; it reads
/// "32000 m⁻² | m 100 kg | 22 m^2 | 2500 N/m | 220 | 0.54". We read it as γ = 32000 m⁻²,
/// β = 22 m⁻² (the "m^2" a lost minus sign; γ >= |β| is also what gives the usual loop
/// shape), A = 220, m = 100 kg, k = 2500 N/m, p = 0.54 — the six constants the text names
/// (β, γ, A, m, k, p; "a, a1, a2, n and f0 are current dependent"). The current-dependent
/// values are not given at all (they were in a figure); we assume
/// `a = alpha_0 + alpha_i·I`, `a1 = c_0 + c_i·I`, `n = 2` (the seat study's Bouc–Wen
/// exponent, Table 7.1), `a2 = 1/v0` fixed, `f0` fixed (a current-dependent offset would
/// create energy from nothing over a closed cycle), chosen to give truck-damper forces at
/// the 22 mm, 1 Hz stroke of Fig. 7.39: about 0.6 kN at 0 A and 5 kN at 2 A (the passive
/// drive-axle damper, 27.6 kN·s/m, gives 3.8 kN at that stroke's 0.138 m/s peak).
/// The fluid-inertia term `m·ẍ` (m = 100 kg) is left out: the FMU only knows `ẍ` as a
/// difference of held velocities, and an inerter of 100 kg fed back explicitly through a
/// 1 ms step (gain m/h = 10⁵ N·s/m) destabilizes the loop; it belongs in the plant's
/// unsprung mass. `f0` defaults to 0 because the plant's static equilibrium already holds
/// the static loads (a nonzero `f0` would shift it).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BoucWen {
    pub gamma: f64,
    pub beta: f64,
    pub a: f64,
    pub n: f64,
    pub k: f64,
    pub p: f64,
    pub v0: f64,
    pub alpha_0: f64,
    pub alpha_i: f64,
    pub c_0: f64,
    pub c_i: f64,
    pub f0: f64,
}

impl Default for BoucWen {
    fn default() -> Self {
        BoucWen {
            gamma: 32000.0,
            beta: 22.0,
            a: 220.0,
            n: 2.0,
            k: 2500.0,
            p: 0.54,
            v0: 0.2,
            alpha_0: 6000.0,
            alpha_i: 20000.0,
            c_0: 2000.0,
            c_i: 8000.0,
            f0: 0.0,
        }
    }
}

impl MrPhysics for BoucWen {
    const DEFAULT_TAU: f64 = 0.011;

    fn check(&self) -> Result<(), String> {
        check_bouc_wen(self.a, self.beta, self.gamma, self.n)?;
        for (name, x) in [
            ("k", self.k),
            ("p", self.p),
            ("v0", self.v0),
            ("alpha_0", self.alpha_0),
            ("alpha_i", self.alpha_i),
            ("c_0", self.c_0),
            ("c_i", self.c_i),
            ("f0", self.f0),
        ] {
            finite(name, x)?;
        }
        if self.v0 <= 0.0 {
            return Err(format!("parameter 'v0' = {}: must be > 0", self.v0));
        }
        if self.p <= 0.0 {
            return Err(format!("parameter 'p' = {}: must be > 0", self.p));
        }
        for (name, x) in [("alpha_0", self.alpha_0), ("c_0", self.c_0), ("k", self.k)] {
            if x < 0.0 {
                return Err(format!("parameter '{name}' = {x}: must be >= 0"));
            }
        }
        Ok(())
    }

    fn velocity_factor(&self, v: f64) -> f64 {
        (-(v.abs() / self.v0).powf(self.p)).exp()
    }

    #[inline]
    fn resisting(&self, s: &MrState, x: f64, v: f64, i: f64, vf: f64) -> f64 {
        self.f0
            + (self.alpha_0 + self.alpha_i * i) * s[0]
            + self.k * x
            + (self.c_0 + self.c_i * i) * vf * v
    }

    #[inline]
    fn rates(&self, s: &MrState, x: f64, v: f64, i: f64, vf: f64) -> MrState {
        let dz = bouc_wen_rate(s[0], v, self.gamma, self.beta, self.a, self.n);
        [dz, 0.0, self.resisting(s, x, v, i, vf) * v]
    }

    fn stiffness(&self, s: &MrState, _x: f64, v: f64, _i_max: f64) -> f64 {
        let z = s[0]
            .abs()
            .max(z_ultimate(self.a, self.beta, self.gamma, self.n));
        self.n * (self.gamma + self.beta.abs()) * abs_pow(z, self.n - 1.0) * v.abs()
    }

    fn hysteresis_rate(&self) -> (f64, f64) {
        (self.gamma + self.beta.abs(), self.n)
    }
}

/// Spencer, Dyke, Sain and Carlson (1997), "Phenomenological model for
/// magnetorheological dampers", J. Eng. Mech. 123(3):230–238, with their published
/// parameters (SI), scaled in force by `force_scale`:
///
/// - `F = c1·ẏ + k1·x`
/// - `ẏ = (α z + c0 ẋ + k0 (x − y)) / (c0 + c1)`
/// - `ż = −γ|ẋ−ẏ| z |z|^{n−1} − β (ẋ−ẏ)|z|^n + A (ẋ−ẏ)`
/// - `α = α_a + α_b u`, `c0 = c0_a + c0_b u`, `c1 = c1_a + c1_b u`
///
/// Published: c0a = 21.0 N·s/cm, c0b = 3.50 N·s/(cm·V), k0 = 46.9 N/cm, c1a = 283 N·s/cm,
/// c1b = 2.95 N·s/(cm·V), k1 = 5.00 N/cm, x0 = 14.3 cm, αa = 140 N/cm, αb = 695 N/(cm·V),
/// γ = β = 363 cm⁻², A = 301, n = 2, η = 190 s⁻¹, u ∈ [0, 2.25 V].
/// Adaptations: (1) the command is a current, `u = I · 2.25 V / 2 A` (a linear current
/// driver reaching Spencer's 2.25 V at I_max = 2 A), so the `_i` coefficients are the
/// published `b` values × 1.125 per ampere; (2) Spencer's first-order filter
/// `u̇ = −η(u − v)` is the shared actuator lag, so `tau` defaults to 1/η = 5.26 ms;
/// (3) the accumulator preload `k1·x0` is dropped, since `x` is measured from the static
/// equilibrium the plant already balances; (4) multiplying all force coefficients
/// (α, c0, c1, k0, k1) by one factor S scales the force by exactly S and leaves the
/// displacement dynamics (y, z) unchanged, so `force_scale` (default 3.5) lifts the
/// ≈1.5 kN laboratory damper to the force level of the truck study's Bouc–Wen damper.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Spencer {
    pub c0_a: f64,
    pub c0_i: f64,
    pub k0: f64,
    pub c1_a: f64,
    pub c1_i: f64,
    pub k1: f64,
    pub alpha_a: f64,
    pub alpha_i: f64,
    pub gamma: f64,
    pub beta: f64,
    pub a: f64,
    pub n: f64,
    pub force_scale: f64,
}

impl Default for Spencer {
    fn default() -> Self {
        let per_amp = 2.25 / 2.0;
        Spencer {
            c0_a: 2100.0,
            c0_i: 350.0 * per_amp,
            k0: 4690.0,
            c1_a: 28300.0,
            c1_i: 295.0 * per_amp,
            k1: 500.0,
            alpha_a: 14000.0,
            alpha_i: 69500.0 * per_amp,
            gamma: 3.63e6,
            beta: 3.63e6,
            a: 301.0,
            n: 2.0,
            force_scale: 3.5,
        }
    }
}

impl Spencer {
    /// (α, c0, c1) at current `i`.
    #[inline]
    fn coefficients(&self, i: f64) -> (f64, f64, f64) {
        (
            self.alpha_a + self.alpha_i * i,
            self.c0_a + self.c0_i * i,
            self.c1_a + self.c1_i * i,
        )
    }

    #[inline]
    fn y_rate(&self, s: &MrState, x: f64, v: f64, i: f64) -> (f64, f64) {
        let (alpha, c0, c1) = self.coefficients(i);
        (
            (alpha * s[0] + c0 * v + self.k0 * (x - s[1])) / (c0 + c1),
            c1,
        )
    }
}

impl MrPhysics for Spencer {
    const DEFAULT_TAU: f64 = 1.0 / 190.0;

    fn check(&self) -> Result<(), String> {
        check_bouc_wen(self.a, self.beta, self.gamma, self.n)?;
        for (name, x) in [
            ("c0_a", self.c0_a),
            ("c0_i", self.c0_i),
            ("k0", self.k0),
            ("c1_a", self.c1_a),
            ("c1_i", self.c1_i),
            ("k1", self.k1),
            ("alpha_a", self.alpha_a),
            ("alpha_i", self.alpha_i),
            ("force_scale", self.force_scale),
        ] {
            finite(name, x)?;
            if x < 0.0 {
                return Err(format!("parameter '{name}' = {x}: must be >= 0"));
            }
        }
        if self.c0_a + self.c1_a <= 0.0 {
            return Err(format!(
                "parameter 'c1_a' = {}: c0_a + c1_a must be > 0 (the internal dashpots)",
                self.c1_a
            ));
        }
        Ok(())
    }

    fn velocity_factor(&self, _v: f64) -> f64 {
        1.0
    }

    #[inline]
    fn resisting(&self, s: &MrState, x: f64, v: f64, i: f64, _vf: f64) -> f64 {
        let (ydot, c1) = self.y_rate(s, x, v, i);
        self.force_scale * (c1 * ydot + self.k1 * x)
    }

    #[inline]
    fn rates(&self, s: &MrState, x: f64, v: f64, i: f64, _vf: f64) -> MrState {
        let (ydot, c1) = self.y_rate(s, x, v, i);
        let w = v - ydot;
        let dz = bouc_wen_rate(s[0], w, self.gamma, self.beta, self.a, self.n);
        let force = self.force_scale * (c1 * ydot + self.k1 * x);
        [dz, ydot, force * v]
    }

    fn stiffness(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64 {
        let (alpha, c0, _) = self.coefficients(i_max);
        let damping = self.c0_a + self.c1_a; // smallest c0 + c1
        let z = s[0]
            .abs()
            .max(z_ultimate(self.a, self.beta, self.gamma, self.n));
        let ydot = (alpha * z + c0 * v.abs() + self.k0 * (x - s[1]).abs()) / damping;
        (self.a * alpha + self.k0) / damping
            + self.n * (self.gamma + self.beta.abs()) * abs_pow(z, self.n - 1.0) * (v.abs() + ydot)
    }

    fn hysteresis_rate(&self) -> (f64, f64) {
        (self.gamma + self.beta.abs(), self.n)
    }

    fn advance_piece(&self, state: &mut MrState, piece: &Piece) {
        if self.n == 2.0 {
            self.advance_exact(state, piece)
        } else {
            rk4_piece(self, state, piece)
        }
    }

    fn substep_rate(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64 {
        if self.n == 2.0 {
            self.internal_rate(i_max) / INTERNAL_STEP_PER_RATE
        } else {
            self.stiffness(s, x, v, i_max) / STEP_PER_STIFFNESS
        }
    }

    fn too_stiff(&self, rate: f64, n: f64) -> String {
        if self.n != 2.0 {
            return hysteresis_too_stiff(self, rate, n);
        }
        format!(
            "parameters 'alpha_a' + 'alpha_i'*i_max and 'k0' over 'c0_a' + 'c1_a': the internal \
             displacement relaxes at up to {:.3e} 1/s and would need {n:.0} sub-steps per \
             {DESIGN_STEP} s step, at most {MAX_SUBSTEPS} are taken; use alpha_a + alpha_i*i_max \
             about {:.2}x smaller (or c0_a + c1_a larger)",
            rate * INTERNAL_STEP_PER_RATE,
            n / (MAX_SUBSTEPS - 2.0)
        )
    }
}

/// Sub-steps per unit of `rate × step` of the internal displacement (the exact-hysteresis
/// route of Spencer's model): RK4 at `λ·Δ ≤ 1` is well inside its stability region (2.78)
/// and keeps the cycle energies within 0.1 % of a fine-step solution.
const INTERNAL_STEP_PER_RATE: f64 = 1.0;

impl Spencer {
    fn hysteresis(&self) -> Hysteresis {
        Hysteresis::new(self.a, self.beta, self.gamma)
    }

    /// Upper bound of the rate `|∂u̇/∂u| = (α·dz/du + k0)/(c0 + c1)` at which the internal
    /// displacement `u = x − y` relaxes, for currents up to `i_hi` (c0, c1 grow with `I`).
    fn internal_rate(&self, i_hi: f64) -> f64 {
        let (alpha, _, _) = self.coefficients(i_hi);
        let slope = Hysteresis::max_slope(self.a, self.beta, self.gamma);
        (alpha * slope + self.k0) / (self.c0_a + self.c1_a)
    }

    /// Exact hysteresis (n = 2), RK4 on the slow rest. With `u = x − y` (the stroke of the
    /// Bouc–Wen element, `u̇ = ẋ − ẏ`), `z` is the closed-form function [`Hysteresis`] of the
    /// stroke of `u` from the start of each sub-step, and
    /// `(c0 + c1)·ẏ = α·z(u) + c0·v + k0·u` is integrated by RK4 together with the absorbed
    /// power. The hysteresis then adds no stiffness: what is left relaxes at
    /// [`Self::internal_rate`] (≈ 140 1/s at 0 A, 1 700 1/s at 2 A), whatever γ, β and the
    /// velocity, so a 1 ms step takes 1 or 2 sub-steps instead of ~37.
    fn advance_exact(&self, state: &mut MrState, piece: &Piece) {
        let hysteresis = self.hysteresis();
        let (seg, v) = (piece.seg, piece.v);
        // the lagged current moves monotonically from y0 towards u on the piece
        let rate = self.internal_rate(seg.u.max(seg.y0)) / INTERNAL_STEP_PER_RATE;
        let n = (rate * seg.len).ceil().clamp(1.0, MAX_SUBSTEPS);
        let ds = seg.len / n;
        // the lagged current i = u + (y0 − u)·e^(−σ/τ) at the RK4 nodes, the exponential
        // advanced by its half-sub-step factor (one exp per piece instead of three per
        // sub-step)
        let half = if seg.tau > 0.0 {
            (-0.5 * ds / seg.tau).exp()
        } else {
            0.0
        };
        let mut decay = 1.0;
        let current = |decay: f64| seg.u + (seg.y0 - seg.u) * decay;
        // ẏ = α'·z + c0v' + k0'·u at one current, primes divided by c0 + c1 (the divisions
        // stay off the chain of dependent RK4 stages)
        let node = |i: f64| {
            let (alpha, c0, c1) = self.coefficients(i);
            let inv = 1.0 / (c0 + c1);
            (alpha * inv, c0 * v * inv, self.k0 * inv, c1)
        };
        let mut start = node(current(if seg.tau > 0.0 { 1.0 } else { 0.0 }));
        let (mut mid, mut end) = (start, start);
        for j in 0..n as usize {
            let s_j = j as f64 * ds;
            let (z_j, y_j) = (state[0], state[1]);
            let u_j = piece.x(s_j) - y_j;
            // (ẏ, absorbed power) at `s_j + sigma` at a node, internal displacement `y`
            let rates = |sigma: f64, (alpha, c0v, k0, c1): (f64, f64, f64, f64), y: f64| {
                let x = piece.x(sigma);
                let u = x - y;
                let z = hysteresis.advance(z_j, u - u_j);
                let ydot = alpha * z + c0v + k0 * u;
                (ydot, self.force_scale * (c1 * ydot + self.k1 * x) * v)
            };
            if seg.tau > 0.0 {
                mid = node(current(decay * half));
                decay *= half * half;
                end = node(current(decay));
            }
            let (y1, p1) = rates(s_j, start, y_j);
            let (y2, p2) = rates(s_j + 0.5 * ds, mid, y_j + 0.5 * ds * y1);
            let (y3, p3) = rates(s_j + 0.5 * ds, mid, y_j + 0.5 * ds * y2);
            let (y4, p4) = rates(s_j + ds, end, y_j + ds * y3);
            let y = y_j + ds / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4);
            state[1] = y;
            state[2] += ds / 6.0 * (p1 + 2.0 * p2 + 2.0 * p3 + p4);
            state[0] = hysteresis.advance(z_j, piece.x(s_j + ds) - y - u_j);
            start = end;
        }
    }
}

/// RK4 stages per unit of `stiffness × step`: 0.5 keeps RK4 well inside its stability
/// region and accurate on the hysteresis knee.
const STEP_PER_STIFFNESS: f64 = 0.5;
/// Most RK4 sub-steps one communication step may take. Parameters that would need more
/// at the largest accepted velocity and the design step are refused at initialization; a
/// longer step that would need more is refused before any work ([`Model::check_step`]).
/// The per-piece clamp below is then never reached.
const MAX_SUBSTEPS: f64 = 20000.0;

/// An MR damper FMU over one of the physics models.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mr<P> {
    pub p: P,
    pub i_max: f64,
    pub tau: f64,
    pub delay: f64,
    pub fail_safe: bool,
    pub v_rel: f64,
    pub deflection: f64,
    pub force_demand: f64,
    pub force: f64,
    pub current: f64,
    pub current_command: f64,
    pub power: f64,
    pub energy: f64,
    pub z: f64,
    pub demand_unrealized: bool,
    pub unrealized_count: i32,
    state: MrState,
    time: f64,
    actuator: Actuator,
}

/// The Bouc–Wen MR damper of the truck study.
pub type MRDamper = Mr<BoucWen>;
/// Spencer et al. (1997) MR damper, scaled.
pub type MRDamperSpencer = Mr<Spencer>;

impl<P: MrPhysics> Default for Mr<P> {
    fn default() -> Self {
        Mr {
            p: P::default(),
            i_max: 2.0,
            tau: P::DEFAULT_TAU,
            delay: 0.0,
            fail_safe: false,
            v_rel: 0.0,
            deflection: 0.0,
            force_demand: 0.0,
            force: 0.0,
            current: 0.0,
            current_command: 0.0,
            power: 0.0,
            energy: 0.0,
            z: 0.0,
            demand_unrealized: false,
            unrealized_count: 0,
            state: [0.0; 3],
            time: 0.0,
            actuator: Actuator::default(),
        }
    }
}

impl<P: MrPhysics> Mr<P> {
    /// Resisting force now for current `i`.
    fn resisting_now(&self, i: f64) -> f64 {
        let vf = self.p.velocity_factor(self.v_rel);
        self.p
            .resisting(&self.state, self.deflection, self.v_rel, i, vf)
    }

    /// Inverse model: the current in `[0, I_max]` whose force is closest to the demand,
    /// and whether the demand is out of reach.
    pub fn command(&self) -> (f64, bool) {
        let target = -self.force_demand; // resisting force wanted
        let vf = self.p.velocity_factor(self.v_rel);
        let f = |i: f64| {
            self.p
                .resisting(&self.state, self.deflection, self.v_rel, i, vf)
                - target
        };
        let (mut a, mut b) = (0.0, self.i_max);
        let (mut fa, mut fb) = (f(a), f(b));
        let i = if self.fail_safe {
            0.0
        } else if fa * fb > 0.0 || fa == fb {
            // out of reach (or insensitive to current): the end closer to the demand
            if fa.abs() <= fb.abs() {
                a
            } else {
                b
            }
        } else {
            // Illinois regula falsi: exact at once for a force affine in the current
            let tol = 1e-3 * force_tolerance(target);
            let mut side = 0;
            let mut x = a;
            for _ in 0..30 {
                x = (a * fb - b * fa) / (fb - fa);
                let fx = f(x);
                if fx.abs() <= tol {
                    break;
                }
                if fx * fb > 0.0 {
                    b = x;
                    fb = fx;
                    if side == -1 {
                        fa *= 0.5;
                    }
                    side = -1;
                } else {
                    a = x;
                    fa = fx;
                    if side == 1 {
                        fb *= 0.5;
                    }
                    side = 1;
                }
            }
            x.clamp(0.0, self.i_max)
        };
        (i, f(i).abs() > force_tolerance(target))
    }

    fn refresh_outputs(&mut self, command: f64) {
        self.current_command = command;
        self.current = self.actuator.output_now(self.time, command);
        self.force = -self.resisting_now(self.current);
        self.power = -self.force * self.v_rel;
        self.z = self.state[0];
    }

    /// Advance with a given current command (bypassing the inverse model): the loops
    /// example and the cycle tests drive the damper at fixed currents with this.
    pub fn step_with_command(&mut self, t: f64, h: f64, command: f64) {
        let command = command.clamp(0.0, self.i_max);
        self.actuator.record(t, command);
        let mut actuator = std::mem::take(&mut self.actuator);
        let (v, x0) = (self.v_rel, self.deflection);
        let vf = self.p.velocity_factor(v);
        let mut state = self.state;
        state[2] = 0.0;
        let p = &self.p;
        let i_max = self.i_max;
        actuator.advance(t, h, |seg: &Segment| {
            let piece = Piece {
                seg: *seg,
                t,
                x0,
                v,
                vf,
                i_max,
            };
            p.advance_piece(&mut state, &piece);
        });
        self.actuator = actuator;
        self.energy += state[2];
        state[2] = 0.0;
        self.state = state;
        self.time = t + h;
        // the deflection input still holds its value at t; the model's x has moved on
        self.deflection = x0 + v * h;
        self.refresh_outputs(command);
        self.deflection = x0;
    }

    /// Sub-steps a step of `h` takes from the present state and inputs (an estimate from
    /// above: the rate at the start of the step, plus one per piece boundary the actuator
    /// may add).
    fn substeps(&self, h: f64) -> f64 {
        let rate = self
            .p
            .substep_rate(&self.state, self.deflection, self.v_rel, self.i_max);
        (rate * h).ceil() + 2.0
    }

    /// Bounded work: a step the hysteresis cannot be followed through within
    /// [`MAX_SUBSTEPS`] is refused, saying which step would work.
    pub fn check_step(&self, h: f64) -> Result<(), String> {
        let n = self.substeps(h);
        if n <= MAX_SUBSTEPS {
            return Ok(());
        }
        Err(format!(
            "communicationStepSize {h} s would need {n:.0} sub-steps of the MR damper's \
             dynamics at v_rel = {} m/s; at most {MAX_SUBSTEPS} are taken per step: use steps \
             of at most {:.3e} s",
            self.v_rel,
            h * (MAX_SUBSTEPS - 2.0) / n
        ))
    }

    fn start(&mut self, start_time: f64) -> Result<(), String> {
        self.p.check()?;
        finite("i_max", self.i_max)?;
        if self.i_max < 0.0 {
            return Err(format!("parameter 'i_max' = {}: must be >= 0", self.i_max));
        }
        // The hysteresis must be followable at every accepted input with the design step.
        let rate = self
            .p
            .substep_rate(&[0.0; 3], DEFLECTION_MAX, V_REL_MAX, self.i_max);
        let n = rate * DESIGN_STEP;
        if n.is_nan() || n > MAX_SUBSTEPS - 2.0 {
            return Err(self.p.too_stiff(rate, n));
        }
        self.actuator.configure(self.tau, self.delay, 0.0)?;
        self.state = [0.0; 3];
        self.time = start_time;
        self.energy = 0.0;
        self.unrealized_count = 0;
        self.update(true);
        Ok(())
    }

    fn update(&mut self, _: bool) {
        let (command, unrealized) = self.command();
        self.demand_unrealized = unrealized;
        self.refresh_outputs(command);
    }

    fn step(&mut self, t: f64, h: f64) {
        let (command, unrealized) = self.command();
        if unrealized {
            self.unrealized_count = self.unrealized_count.saturating_add(1);
        }
        self.step_with_command(t, h, command);
        self.demand_unrealized = unrealized;
    }
}

impl Model for MRDamper {
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        self.start(start_time)
    }
    fn check_step(&self, h: f64) -> Result<(), String> {
        Mr::check_step(self, h)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.step(t, h);
        Ok(())
    }
    fn update_outputs(&mut self) {
        self.update(false)
    }
}

impl Model for MRDamperSpencer {
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        self.start(start_time)
    }
    fn check_step(&self, h: f64) -> Result<(), String> {
        Mr::check_step(self, h)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.step(t, h);
        Ok(())
    }
    fn update_outputs(&mut self) {
        self.update(false)
    }
}

/// The table of an MR FMU: its own parameters, then the rows every MR FMU has.
macro_rules! mr_table {
    ($($own:expr),* $(,)?) => {
        &[
            $($own,)*
            Var::<Self>::parameter("i_max", "A", "Largest coil current the driver can supply", |m| m.i_max, |m, x| m.i_max = x).min(0.0).max(1e6),
            Var::<Self>::parameter("tau", "s", "Time constant of the first-order lag of the coil current (0 = none)",
                |m| m.tau, |m, x| m.tau = x).min(0.0).max(1.0),
            Var::<Self>::parameter("delay", "s", "Transport delay of the current: a command takes effect this long later (0 = none)",
                |m| m.delay, |m, x| m.delay = x).min(0.0).max(1.0),
            Var::<Self>::boolean_parameter("fail_safe",
                "Hold the current at 0 A whatever the demand (passive MR damper)",
                |m| m.fail_safe, |m, x| m.fail_safe = x),
            Var::<Self>::input("v_rel", "m/s", "Rate of deflection (positive = extension)",
                |m| m.v_rel, |m, x| m.v_rel = x).min(-crate::V_REL_MAX).max(crate::V_REL_MAX),
            Var::<Self>::input("deflection", "m", "z_body_corner - z_wheel from static equilibrium",
                |m| m.deflection, |m, x| m.deflection = x).min(-crate::DEFLECTION_MAX).max(crate::DEFLECTION_MAX),
            Var::<Self>::input("force_demand", "N", "Force on the body asked by the controller",
                |m| m.force_demand, |m, x| m.force_demand = x).min(-crate::FORCE_DEMAND_MAX).max(crate::FORCE_DEMAND_MAX),
            Var::<Self>::output("force", "N", "Force on the body, positive up", |m| m.force)
                .depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("current", "A", "Coil current now (after delay and lag)", |m| m.current)
                .depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("current_command", "A", "Current the inverse model asks for the present demand",
                |m| m.current_command).depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("power", "W", "Power absorbed -force*v_rel (briefly < 0 at velocity reversals)",
                |m| m.power).depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("energy", "J", "Energy absorbed since the start", |m| m.energy),
            Var::<Self>::output("z", "m", "Bouc-Wen hysteretic variable", |m| m.z),
            Var::<Self>::boolean_output("demand_unrealized",
                "The present demand is out of reach of any current in [0, i_max] (or fail_safe)",
                |m| m.demand_unrealized).depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::integer_output("unrealized_count",
                "Number of communication steps whose demand could not be realized",
                |m| m.unrealized_count),
        ]
    };
}

impl Describe for MRDamper {
    const MODEL_IDENTIFIER: &'static str = "MRDamper";
    const DESCRIPTION: &'static str = "MR damper, Bouc-Wen model with shear-thinning viscous and \
        spring terms, current-dependent coefficients, inverse model from force demand to current, \
        actuator delay and lag. Force on the body, positive up.";
    const NOTES: &'static str =
        "Model of the truck study of [Guglielmino 2008], eqs. (7.6)-(7.8) (after Lau and Liao, \
         2005). Its Table 7.5 is garbled in the document; read as gamma = 32000 m^-2, \
         beta = 22 m^-2, A = 220, k = 2500 N/m, p = 0.54. Assumed: the exponent n = 2 (as the \
         seat study's Table 7.1); the current dependence, which the study does not give: \
         alpha = 6000 + 20000*I N/m, a1 = 2000 + 8000*I N.s/m, v0 = 0.2 m/s, f0 = 0 (about \
         0.6 kN at 0 A and 4.9 kN at 2 A on a 22 mm, 1 Hz stroke; the truck's passive \
         drive-axle damper gives 3.8 kN there). The fluid inertia of the study (100 kg) is left \
         out: it belongs to the plant's unsprung mass. i_max = 2 A, tau = 11 ms, no delay.\n\n\
         Actuator: the command goes through the transport delay, then the first-order lag; \
         both act on the control variable, not on the force, so the device stays dissipative. \
         The truck study of [Guglielmino 2008] uses an 11 ms lag (5-20 ms studied); \
         [Riazian & Zarkandy] studies delays of 10, 20 and 30 ms.";
    const VARIABLES: &'static [Var<Self>] = mr_table![
        Var::<Self>::parameter(
            "gamma",
            "1/m2",
            "Bouc-Wen shape coefficient gamma of the hysteretic variable z (per square metre)",
            |m| m.p.gamma,
            |m, x| m.p.gamma = x
        ).min(0.0).max(1e12),
        Var::<Self>::parameter(
            "beta",
            "1/m2",
            "Bouc-Wen shape coefficient beta of the hysteretic variable z (per square metre)",
            |m| m.p.beta,
            |m, x| m.p.beta = x
        ).min(-1e12).max(1e12),
        Var::<Self>::parameter(
            "A",
            "",
            "Bouc-Wen coefficient A (dimensionless): initial rate dz/dx of the hysteretic variable",
            |m| m.p.a,
            |m, x| m.p.a = x
        ).min(1e-6).max(1e6),
        Var::<Self>::parameter(
            "n",
            "",
            "Bouc-Wen exponent n (dimensionless, >= 1): sharpness of the yield transition",
            |m| m.p.n,
            |m, x| m.p.n = x
        ).min(1.0).max(10.0),
        Var::<Self>::parameter(
            "k",
            "N/m",
            "Spring (gas accumulator) stiffness: force per metre of deflection",
            |m| m.p.k,
            |m, x| m.p.k = x
        ).min(0.0).max(1e7),
        Var::<Self>::parameter(
            "p",
            "",
            "Shear-thinning exponent p (dimensionless) of the viscous term C = a1*exp(-(|v|/v0)^p)",
            |m| m.p.p,
            |m, x| m.p.p = x
        ).min(1e-3).max(10.0),
        Var::<Self>::parameter(
            "v0",
            "m/s",
            "Shear-thinning velocity v0 of the viscous term C = a1*exp(-(|v|/v0)^p)",
            |m| m.p.v0,
            |m, x| m.p.v0 = x
        ).min(1e-6).max(1e6),
        Var::<Self>::parameter(
            "alpha_0",
            "N/m",
            "Hysteretic coefficient at 0 A: force per metre of the hysteretic variable z (a = alpha_0 + alpha_i*I)",
            |m| m.p.alpha_0,
            |m, x| m.p.alpha_0 = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "alpha_i",
            "N/(m.A)",
            "Increase of the hysteretic coefficient per ampere of coil current",
            |m| m.p.alpha_i,
            |m, x| m.p.alpha_i = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "c_0",
            "N.s/m",
            "Viscous (post-yield) coefficient a1 at 0 A: force per m/s of v_rel (a1 = c_0 + c_i*I)",
            |m| m.p.c_0,
            |m, x| m.p.c_0 = x
        ).min(0.0).max(1e7),
        Var::<Self>::parameter(
            "c_i",
            "N.s/(m.A)",
            "Increase of the viscous coefficient a1 per ampere of coil current",
            |m| m.p.c_i,
            |m, x| m.p.c_i = x
        ).min(0.0).max(1e7),
        Var::<Self>::parameter(
            "f0",
            "N",
            "Constant offset force (0: the plant's static equilibrium already carries the static load)",
            |m| m.p.f0,
            |m, x| m.p.f0 = x
        ).min(-1e5).max(1e5),
    ];
}

impl Describe for MRDamperSpencer {
    const MODEL_IDENTIFIER: &'static str = "MRDamperSpencer";
    const DESCRIPTION: &'static str = "MR damper, phenomenological model of Spencer et al. (1997) \
        with its published parameters scaled to truck-damper force, current command through an \
        inverse model, actuator delay and lag (the model's eta filter). Force on the body, positive up.";
    const NOTES: &'static str =
        "Model and parameters of B. F. Spencer Jr., S. J. Dyke, M. K. Sain, J. D. Carlson, \
         \"Phenomenological model for magnetorheological dampers\", Journal of Engineering \
         Mechanics 123(3), 230-238, 1997: c0a = 21.0 N.s/cm, c0b = 3.50 N.s/(cm.V), \
         k0 = 46.9 N/cm, c1a = 283 N.s/cm, c1b = 2.95 N.s/(cm.V), k1 = 5.00 N/cm, \
         alpha_a = 140 N/cm, alpha_b = 695 N/(cm.V), gamma = beta = 363 cm^-2, A = 301, n = 2, \
         eta = 190 1/s, in SI. Adaptations: the command is a current, 2.25 V at 2 A, so each \
         per-ampere coefficient is the published per-volt one times 1.125 V/A; Spencer's input \
         filter is the actuator lag (tau = 1/eta = 5.26 ms); the accumulator preload k1*x0 is \
         dropped (x is measured from static equilibrium); force_scale = 3.5 lifts the 1.5 kN \
         laboratory damper to the force of the truck damper of [Guglielmino 2008] (4.8 kN at \
         2 A on its 22 mm, 1 Hz stroke).\n\n\
         Actuator: the command goes through the transport delay, then the first-order lag; \
         both act on the control variable, not on the force, so the device stays dissipative. \
         The truck study of [Guglielmino 2008] uses an 11 ms lag (5-20 ms studied); \
         [Riazian & Zarkandy] studies delays of 10, 20 and 30 ms.";
    const VARIABLES: &'static [Var<Self>] = mr_table![
        Var::<Self>::parameter(
            "c0_a",
            "N.s/m",
            "Viscous coefficient c0 at 0 A (high-velocity damping): force per m/s",
            |m| m.p.c0_a,
            |m, x| m.p.c0_a = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "c0_i",
            "N.s/(m.A)",
            "Increase of c0 per ampere of coil current",
            |m| m.p.c0_i,
            |m, x| m.p.c0_i = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "k0",
            "N/m",
            "Stiffness k0 (large-velocity stiffness): force per metre",
            |m| m.p.k0,
            |m, x| m.p.k0 = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "c1_a",
            "N.s/m",
            "Viscous coefficient c1 at 0 A (roll-off at low velocity): force per m/s",
            |m| m.p.c1_a,
            |m, x| m.p.c1_a = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "c1_i",
            "N.s/(m.A)",
            "Increase of c1 per ampere of coil current",
            |m| m.p.c1_i,
            |m, x| m.p.c1_i = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "k1",
            "N/m",
            "Accumulator stiffness k1: force per metre of deflection",
            |m| m.p.k1,
            |m, x| m.p.k1 = x
        ).min(0.0).max(1e8),
        Var::<Self>::parameter(
            "alpha_a",
            "N/m",
            "Hysteretic coefficient alpha at 0 A: force per metre of the hysteretic variable z",
            |m| m.p.alpha_a,
            |m, x| m.p.alpha_a = x
        ).min(0.0).max(1e9),
        Var::<Self>::parameter(
            "alpha_i",
            "N/(m.A)",
            "Increase of alpha per ampere of coil current",
            |m| m.p.alpha_i,
            |m, x| m.p.alpha_i = x
        ).min(0.0).max(1e9),
        Var::<Self>::parameter(
            "gamma",
            "1/m2",
            "Bouc-Wen shape coefficient gamma of the hysteretic variable z (per square metre)",
            |m| m.p.gamma,
            |m, x| m.p.gamma = x
        ).min(0.0).max(1e12),
        Var::<Self>::parameter(
            "beta",
            "1/m2",
            "Bouc-Wen shape coefficient beta of the hysteretic variable z (per square metre)",
            |m| m.p.beta,
            |m, x| m.p.beta = x
        ).min(-1e12).max(1e12),
        Var::<Self>::parameter("A", "", "Bouc-Wen coefficient A (dimensionless)", |m| m.p.a, |m, x| m.p.a = x).min(1e-6).max(1e6),
        Var::<Self>::parameter("n", "", "Bouc-Wen exponent n (dimensionless, >= 1)", |m| m.p.n, |m, x| m.p.n = x).min(1.0).max(10.0),
        Var::<Self>::parameter(
            "force_scale",
            "",
            "Factor (dimensionless) on every force coefficient: scales the whole force, leaves the hysteresis shape unchanged",
            |m| m.p.force_scale,
            |m, x| m.p.force_scale = x
        ).min(0.0).max(1e3),
    ];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{assert_table_ok, Rng};
    use std::f64::consts::PI;

    #[test]
    fn tables_are_valid() {
        assert_table_ok::<MRDamper>();
        assert_table_ok::<MRDamperSpencer>();
    }

    /// Drive `d` along the closed stroke `x(t)` with steps `h`, holding on each step the
    /// secant velocity (so the model's piecewise-linear `x` is exactly the sampled stroke),
    /// at a fixed current or through the inverse model with `demand(t)`.
    /// Returns (x, v, resisting force) at every communication point.
    fn drive<P: MrPhysics>(
        d: &mut Mr<P>,
        t0: f64,
        t1: f64,
        h: f64,
        x: &impl Fn(f64) -> f64,
        current: Option<f64>,
        demand: &impl Fn(f64) -> f64,
    ) -> Vec<(f64, f64, f64)>
    where
        Mr<P>: Model,
    {
        let n = ((t1 - t0) / h).round() as usize;
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let t = t0 + k as f64 * h;
            d.deflection = x(t);
            d.v_rel = (x(t + h) - x(t)) / h;
            d.force_demand = demand(t);
            match current {
                Some(i) => d.step_with_command(t, h, i),
                None => {
                    d.update_outputs();
                    d.do_step(t, h).unwrap();
                }
            }
            out.push((x(t + h), d.v_rel, -d.force));
        }
        out
    }

    fn fig_7_39_loops<P: MrPhysics>(d0: Mr<P>, min_gap: f64)
    where
        Mr<P>: Model,
    {
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        let h = 1e-3;
        let mut previous: Option<(f64, f64)> = None;
        for current in [0.0, 0.5, 1.0, 2.0] {
            let mut d = d0.clone();
            d.tau = 0.0;
            d.initialize(0.0).unwrap();
            drive(&mut d, 0.0, 2.0, h, &x, Some(current), &|_| 0.0);
            let e0 = d.energy;
            let cycle = drive(&mut d, 2.0, 3.0, h, &x, Some(current), &|_| 0.0);
            let energy = d.energy - e0;
            let peak = cycle.iter().map(|c| c.2.abs()).fold(0.0, f64::max);
            // closed: the next cycle retraces this one
            let again = drive(&mut d, 3.0, 4.0, h, &x, Some(current), &|_| 0.0);
            for (a, b) in cycle.iter().zip(&again) {
                assert!(
                    (a.2 - b.2).abs() < 1e-3 * peak,
                    "{current} A: loop not closed"
                );
            }
            // the loop area in the force–displacement plane is the absorbed energy
            let area: f64 = cycle
                .windows(2)
                .map(|w| 0.5 * (w[0].2 + w[1].2) * (w[1].0 - w[0].0))
                .sum();
            assert!(
                (area - energy).abs() < 0.02 * energy,
                "{current} A: {area} vs {energy}"
            );
            // hysteretic in the force–displacement plane: the loop encloses the area
            // (= absorbed energy > 0) a single-valued F(x) could not.
            // Hysteretic in the force–velocity plane: steps k and 999 − k have the same
            // secant velocity (cos is even about the stroke ends), one on the branch
            // decelerating into the top of the stroke, the other accelerating out of the
            // bottom. The widest gap between the branches is about twice the hysteretic
            // force (a spring term alone would give at most 2·k·22 mm ≈ 110 N).
            let (gap, at) = (0..250)
                .map(|k| (cycle[k].2 - cycle[999 - k].2, k))
                .fold((f64::MIN, 0), |a, b| if b.0 > a.0 { b } else { a });
            assert!((cycle[at].1 - cycle[999 - at].1).abs() < 1e-9 && cycle[at].1 > 0.0);
            eprintln!(
                "{current} A: peak {peak:.0} N, energy {energy:.1} J, widest F-v gap {gap:.0} N at v = {:.4} m/s",
                cycle[at].1
            );
            assert!(
                gap > min_gap * peak,
                "no force–velocity hysteresis: {gap} N"
            );
            assert!(energy > 0.0);
            if let Some((e_prev, p_prev)) = previous {
                assert!(
                    energy > 1.2 * e_prev && peak > 1.2 * p_prev,
                    "{current} A: no growth"
                );
            }
            previous = Some((energy, peak));
        }
    }

    #[test]
    fn bouc_wen_loops_of_fig_7_39_are_closed_hysteretic_and_grow_with_current() {
        fig_7_39_loops(MRDamper::default(), 1.0);
    }

    #[test]
    fn spencer_loops_are_closed_hysteretic_and_grow_with_current() {
        // Spencer's loops are narrow in velocity at high current: their gap is smaller
        fig_7_39_loops(MRDamperSpencer::default(), 0.1);
    }

    #[test]
    fn bouc_wen_force_level_at_fig_7_39_stroke() {
        // the calibration stated in the BoucWen docs: ~0.6 kN at 0 A, ~5 kN at 2 A
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        for (current, lo, hi) in [(0.0, 500.0, 800.0), (2.0, 4000.0, 6000.0)] {
            let mut d = MRDamper {
                tau: 0.0,
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            let c = drive(&mut d, 0.0, 2.0, 1e-3, &x, Some(current), &|_| 0.0);
            let peak = c[1000..].iter().map(|c| c.2.abs()).fold(0.0, f64::max);
            assert!(peak > lo && peak < hi, "{current} A: {peak}");
        }
    }

    /// Energy absorbed over closed stroke cycles with inner loops, random amplitudes,
    /// frequencies, step sizes, actuator settings, and currents either fixed or chosen by
    /// the inverse model from a random demand.
    fn closed_cycles_absorb_energy<P: MrPhysics>(d0: Mr<P>, seed: u64)
    where
        Mr<P>: Model,
    {
        let mut rng = Rng(seed);
        let mut worst = f64::INFINITY;
        for case in 0..60 {
            let f = rng.uniform(0.5, 12.0);
            let (a1, a2, a3) = (
                rng.uniform(1e-3, 0.04),
                rng.uniform(0.0, 0.01),
                rng.uniform(0.0, 0.005),
            );
            let (p2, p3) = (rng.uniform(0.0, 2.0 * PI), rng.uniform(0.0, 2.0 * PI));
            let w = 2.0 * PI * f;
            let x = move |t: f64| {
                a1 * (w * t).sin() + a2 * (2.0 * w * t + p2).sin() + a3 * (3.0 * w * t + p3).sin()
            };
            let period = 1.0 / f;
            let per = (rng.uniform(20.0, 400.0)).round();
            let h = period / per;
            let mut d = d0.clone();
            d.tau = rng.uniform(0.0, 0.02);
            d.delay = if case % 2 == 0 {
                0.0
            } else {
                rng.uniform(0.0, 0.03)
            };
            d.initialize(0.0).unwrap();
            let fixed = if case % 3 == 0 {
                Some(rng.uniform(0.0, d.i_max))
            } else {
                None
            };
            // a random demand, piecewise constant, changing every few steps
            let levels: Vec<f64> = (0..64).map(|_| rng.uniform(-8000.0, 8000.0)).collect();
            let demand = move |t: f64| levels[((t / (7.3 * h)) as usize) % 64];
            for c in 0..4 {
                let e0 = d.energy;
                let t0 = c as f64 * period;
                drive(&mut d, t0, t0 + period, h, &x, fixed, &demand);
                let absorbed = d.energy - e0;
                worst = worst.min(absorbed);
                assert!(absorbed >= 0.0, "case {case} cycle {c}: {absorbed} J");
            }
        }
        assert!(worst.is_finite());
    }

    #[test]
    fn bouc_wen_absorbs_energy_over_every_closed_cycle() {
        closed_cycles_absorb_energy(MRDamper::default(), 2024);
    }

    #[test]
    fn spencer_absorbs_energy_over_every_closed_cycle() {
        closed_cycles_absorb_energy(MRDamperSpencer::default(), 1997);
    }

    #[test]
    fn bouc_wen_loading_branch_matches_closed_form() {
        // Constant v > 0 from z = 0 (n = 2): dz/dx = A − (β + γ) z², so
        // z(x) = √(A/(β+γ)) · tanh(√(A(β+γ)) · x); the force follows with a = alpha_0 + alpha_i·I.
        for (v, h) in [(0.05, 1e-3), (0.3, 1e-3), (0.05, 2.5e-4)] {
            let mut d = MRDamper {
                tau: 0.0,
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            d.v_rel = v;
            let p = d.p.clone();
            let (c, a) = (p.beta + p.gamma, p.a);
            let mut t = 0.0;
            for k in 0..20 {
                d.deflection = v * t;
                d.step_with_command(t, h, 1.0);
                t = (k + 1) as f64 * h;
                let x = v * t;
                let z = (a / c).sqrt() * ((a * c).sqrt() * x).tanh();
                // RK4 with λ·Δ ≤ 0.5 per sub-step: ~1e-5 of z_max on the knee of the curve
                assert!(
                    (d.z - z).abs() < 5e-5 * (a / c).sqrt(),
                    "v {v} x {x}: {} vs {z}",
                    d.z
                );
                // eq. 7.8 on the model's own z (z itself checked above)
                let f = (p.alpha_0 + p.alpha_i) * d.z
                    + p.k * x
                    + (p.c_0 + p.c_i) * (-(v / p.v0).powf(p.p)).exp() * v;
                assert!((-d.force - f).abs() < 1e-9 * f.abs(), "{} vs {f}", -d.force);
            }
        }
    }

    /// Spencer's model integrated by RK4 in time (the route of every n != 2, and of n = 2
    /// before the exact hysteresis): the reference for the exact route.
    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    struct Rk4Spencer(Spencer);

    impl MrPhysics for Rk4Spencer {
        const DEFAULT_TAU: f64 = Spencer::DEFAULT_TAU;
        fn check(&self) -> Result<(), String> {
            self.0.check()
        }
        fn velocity_factor(&self, v: f64) -> f64 {
            self.0.velocity_factor(v)
        }
        fn resisting(&self, s: &MrState, x: f64, v: f64, i: f64, vf: f64) -> f64 {
            self.0.resisting(s, x, v, i, vf)
        }
        fn rates(&self, s: &MrState, x: f64, v: f64, i: f64, vf: f64) -> MrState {
            self.0.rates(s, x, v, i, vf)
        }
        fn stiffness(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64 {
            self.0.stiffness(s, x, v, i_max)
        }
        fn hysteresis_rate(&self) -> (f64, f64) {
            self.0.hysteresis_rate()
        }
    }

    /// Drive an MR model at a given current schedule along the piecewise-linear stroke that
    /// samples `x` every `h`, each `h` taken in `split` equal calls (same held velocity).
    /// Returns (resisting force, z) at every `h` and the energy per period of 1 s.
    fn drive_split<P: MrPhysics>(
        d: &mut Mr<P>,
        cycles: usize,
        h: f64,
        split: usize,
        x: &impl Fn(f64) -> f64,
        current: &impl Fn(f64) -> f64,
    ) -> (Vec<(f64, f64)>, Vec<f64>) {
        let per_cycle = (1.0 / h).round() as usize;
        let (mut out, mut energies) = (Vec::new(), Vec::new());
        let mut e0 = d.energy;
        for k in 0..cycles * per_cycle {
            let t = k as f64 * h;
            let (x0, v) = (x(t), (x(t + h) - x(t)) / h);
            let hs = h / split as f64;
            for m in 0..split {
                let s = t + m as f64 * hs;
                d.deflection = x0 + v * (m as f64 * hs);
                d.v_rel = v;
                d.step_with_command(s, hs, current(t));
            }
            out.push((-d.force, d.z));
            if (k + 1) % per_cycle == 0 {
                energies.push(d.energy - e0);
                e0 = d.energy;
            }
        }
        (out, energies)
    }

    /// The exact-hysteresis route against RK4 on 10 µs steps (λ·Δ ≤ 0.13 on the knee) along
    /// the same stroke: forces within 0.2 % of the peak, cycle energies within 0.1 %, with
    /// the lag and a delay moving the current inside the steps, at 1 ms and 5 ms steps.
    #[test]
    fn spencer_exact_hysteresis_matches_a_fine_step_reference() {
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin() + 0.004 * (2.0 * PI * 7.0 * t).sin();
        // square-wave command 0 <-> 2 A, through the 5.26 ms lag and a 3 ms delay
        let current = |t: f64| {
            if (t / 0.037) as i64 % 2 == 0 {
                2.0
            } else {
                0.0
            }
        };
        for h in [1e-3, 5e-3] {
            let mut exact = MRDamperSpencer {
                delay: 3e-3,
                ..Default::default()
            };
            exact.initialize(0.0).unwrap();
            let mut fine = Mr::<Rk4Spencer> {
                delay: 3e-3,
                ..Default::default()
            };
            fine.start(0.0).unwrap();
            let (a, ea) = drive_split(&mut exact, 2, h, 1, &x, &current);
            let split = (h / 1e-5).round() as usize;
            let (b, eb) = drive_split(&mut fine, 2, h, split, &x, &current);
            let peak = b.iter().map(|f| f.0.abs()).fold(0.0, f64::max);
            let z_limit = Hysteresis::new(301.0, 3.63e6, 3.63e6).limit();
            let (mut force_error, mut z_error) = (0.0f64, 0.0f64);
            for (p, q) in a.iter().zip(&b) {
                force_error = force_error.max((p.0 - q.0).abs() / peak);
                z_error = z_error.max((p.1 - q.1).abs() / z_limit);
            }
            let energy_error = ea
                .iter()
                .zip(&eb)
                .map(|(p, q)| (p - q).abs() / q)
                .fold(0.0, f64::max);
            eprintln!(
                "h {h}: force {force_error:.2e} of peak {peak:.0} N, z {z_error:.2e} of z_limit, \
                 energy {energy_error:.2e} ({ea:?} vs {eb:?} J)"
            );
            assert!(force_error < 2e-3, "h {h}: force {force_error:e}");
            assert!(energy_error < 1e-3, "h {h}: energy {energy_error:e}");
        }
    }

    /// Issue 14: the exact-hysteresis route keeps the cycle energies of the 22 mm, 1 Hz
    /// stroke (`examples/loops.rs`: third cycle, no lag) within 0.5 % of what RK4 with
    /// stiffness-sized sub-steps gave before it (measured on the code before the change).
    #[test]
    fn spencer_cycle_energies_within_half_a_percent_of_the_rk4_integration() {
        let before = [
            (0.0, 91.727540),
            (0.5, 168.796323),
            (1.0, 244.555286),
            (2.0, 391.256293),
        ];
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        for (current, energy_before) in before {
            let mut d = MRDamperSpencer {
                tau: 0.0,
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            let (_, energies) = drive_split(&mut d, 3, 1e-3, 1, &x, &|_| current);
            let change = energies[2] / energy_before - 1.0;
            eprintln!("{current} A: {:.6} J ({change:+.2e})", energies[2]);
            assert!(change.abs() < 5e-3, "{current} A: {} J", energies[2]);
        }
    }

    #[test]
    fn spencer_force_scale_scales_the_force_exactly() {
        let x = |t: f64| 0.015 * (2.0 * PI * 2.5 * t).sin();
        let run = |scale: f64| {
            let mut d = MRDamperSpencer {
                tau: 0.0,
                ..Default::default()
            };
            d.p.force_scale = scale;
            d.initialize(0.0).unwrap();
            drive(&mut d, 0.0, 0.8, 1e-3, &x, Some(1.3), &|_| 0.0)
        };
        let (a, b) = (run(1.0), run(3.5));
        for (p, q) in a.iter().zip(&b) {
            assert!((3.5 * p.2 - q.2).abs() <= 1e-9 * q.2.abs().max(1.0));
        }
    }

    #[test]
    fn loops_do_not_depend_on_the_communication_step() {
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        for spencer in [false, true] {
            let energy = |h: f64| {
                if spencer {
                    let mut d = MRDamperSpencer {
                        tau: 0.0,
                        ..Default::default()
                    };
                    d.initialize(0.0).unwrap();
                    drive(&mut d, 0.0, 2.0, h, &x, Some(1.0), &|_| 0.0);
                    d.energy
                } else {
                    let mut d = MRDamper {
                        tau: 0.0,
                        ..Default::default()
                    };
                    d.initialize(0.0).unwrap();
                    drive(&mut d, 0.0, 2.0, h, &x, Some(1.0), &|_| 0.0);
                    d.energy
                }
            };
            let (e1, e2) = (energy(1e-3), energy(2.5e-4));
            assert!(
                (e1 - e2).abs() < 2e-3 * e2,
                "spencer {spencer}: {e1} vs {e2}"
            );
        }
    }

    #[test]
    fn hysteresis_gives_brief_non_dissipative_instants() {
        // the pointwise rule does NOT hold for MR (and must not be faked by clipping)
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        let mut d = MRDamper {
            tau: 0.0,
            ..Default::default()
        };
        d.initialize(0.0).unwrap();
        let c = drive(&mut d, 0.0, 2.0, 1e-3, &x, Some(1.0), &|_| 0.0);
        let pushing = c[1000..].iter().filter(|c| -c.2 * c.1 > 0.0).count();
        assert!(pushing > 0 && pushing < 100, "{pushing} of 1000 instants");
    }

    #[test]
    fn inverse_model_meets_reachable_demands() {
        let mut rng = Rng(77);
        for spencer in [false, true] {
            for _ in 0..300 {
                let x = |t: f64| 0.02 * (2.0 * PI * 1.5 * t).sin();
                let t_end = rng.uniform(0.05, 1.0);
                let demand = rng.uniform(-6000.0, 6000.0);
                let (force, realized, unrealized) = if spencer {
                    let mut d = MRDamperSpencer {
                        tau: 0.0,
                        ..Default::default()
                    };
                    d.initialize(0.0).unwrap();
                    drive(&mut d, 0.0, t_end, 1e-3, &x, Some(0.7), &|_| 0.0);
                    d.force_demand = demand;
                    d.update_outputs();
                    (d.force, d.current, d.demand_unrealized)
                } else {
                    let mut d = MRDamper {
                        tau: 0.0,
                        ..Default::default()
                    };
                    d.initialize(0.0).unwrap();
                    drive(&mut d, 0.0, t_end, 1e-3, &x, Some(0.7), &|_| 0.0);
                    d.force_demand = demand;
                    d.update_outputs();
                    (d.force, d.current, d.demand_unrealized)
                };
                assert!((0.0..=2.0).contains(&realized));
                if !unrealized {
                    assert!(
                        (force - demand).abs() <= force_tolerance(demand),
                        "{force} vs {demand}"
                    );
                } else {
                    // out of reach: the current sits at a bound
                    assert!(realized == 0.0 || realized == 2.0, "{realized}");
                }
            }
        }
    }

    #[test]
    fn fail_safe_holds_zero_current() {
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        let mut a = MRDamper {
            fail_safe: true,
            ..Default::default()
        };
        let mut b = MRDamper::default();
        a.initialize(0.0).unwrap();
        b.initialize(0.0).unwrap();
        drive(&mut a, 0.0, 1.0, 1e-3, &x, None, &|t| {
            -3000.0 * (7.0 * t).cos()
        });
        drive(&mut b, 0.0, 1.0, 1e-3, &x, Some(0.0), &|_| 0.0);
        assert_eq!(a.current, 0.0);
        assert_eq!(a.force.to_bits(), b.force.to_bits());
        assert!(a.unrealized_count > 0);
    }

    #[test]
    fn current_lag_reaches_63_percent_at_tau() {
        let mut d = MRDamper::default(); // tau = 11 ms
        d.initialize(0.0).unwrap();
        d.v_rel = 0.1;
        let mut t = 0.0;
        for _ in 0..11 {
            d.step_with_command(t, 1e-3, 2.0);
            t += 1e-3;
        }
        assert!((d.current / 2.0 - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn deterministic_bit_for_bit() {
        let x = |t: f64| 0.03 * (2.0 * PI * 2.0 * t).sin();
        let run = || {
            let mut d = MRDamperSpencer {
                delay: 0.01,
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            drive(&mut d, 0.0, 0.5, 1e-3, &x, None, &|t| {
                2000.0 * (9.0 * t).sin()
            });
            (d.force.to_bits(), d.energy.to_bits(), d.z.to_bits())
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn bad_parameters_are_refused() {
        let cases: Vec<(MRDamper, &str)> = vec![
            (
                MRDamper {
                    tau: -0.01,
                    ..Default::default()
                },
                "'tau'",
            ),
            (
                MRDamper {
                    delay: -0.01,
                    ..Default::default()
                },
                "'delay'",
            ),
            (
                MRDamper {
                    i_max: -1.0,
                    ..Default::default()
                },
                "'i_max'",
            ),
            (
                MRDamper {
                    p: BoucWen {
                        gamma: 10.0,
                        ..Default::default()
                    },
                    ..Default::default()
                },
                "'gamma'",
            ),
            (
                MRDamper {
                    p: BoucWen {
                        a: f64::NAN,
                        ..Default::default()
                    },
                    ..Default::default()
                },
                "'A'",
            ),
            (
                MRDamper {
                    p: BoucWen {
                        v0: 0.0,
                        ..Default::default()
                    },
                    ..Default::default()
                },
                "'v0'",
            ),
        ];
        for (mut d, name) in cases {
            let e = d.initialize(0.0).unwrap_err();
            assert!(e.contains(name), "{e}");
        }
        let mut s = MRDamperSpencer {
            p: Spencer {
                k0: -1.0,
                ..Default::default()
            },
            ..Default::default()
        };
        assert!(s.initialize(0.0).unwrap_err().contains("'k0'"));
    }

    /// Issue 10: stiff dynamics are refused at initialization (naming the parameters), a
    /// step that would need more than the sub-step bound is refused before any work, and
    /// the defaults follow 1 ms steps at the largest accepted velocity. Issue 14: with the
    /// exact hysteresis (n = 2) γ, β and the velocity no longer set the work; the RK4 route
    /// (any other n) keeps the issue-10 refusals.
    #[test]
    fn stiff_hysteresis_is_refused_and_work_is_bounded() {
        let mut d = MRDamperSpencer::default();
        d.initialize(0.0).unwrap();
        d.v_rel = crate::V_REL_MAX;
        d.deflection = crate::DEFLECTION_MAX;
        d.check_step(1e-3).unwrap();
        println!("Spencer at 10 m/s: {} sub-steps per ms", d.substeps(1e-3));
        assert!(d.substeps(1e-3) <= 4.0);
        // Spencer beta = -3.63e6 (= -gamma: the hysteretic variable never saturates) at
        // h = 0.1 went NaN: now refused at initialization.
        let mut d = MRDamperSpencer::default();
        d.p.beta = -3.63e6;
        assert!(d.initialize(0.0).unwrap_err().contains("'gamma'"));
        // A 0.1 s step at 2 m/s: ~170 sub-steps of the internal displacement (it needed
        // 4e4 RK4 sub-steps of the hysteresis in time); taken, finite, z within its limit.
        let mut d = MRDamperSpencer::default();
        d.initialize(0.0).unwrap();
        d.v_rel = 2.0;
        d.check_step(0.1).unwrap();
        d.do_step(0.0, 0.1).unwrap();
        assert!(d.force.is_finite() && d.z.abs() <= d.p.hysteresis().limit());
        // Steps beyond the bound are refused with the step that works (~12 s at 2 A).
        let e = Mr::check_step(&d, 20.0).unwrap_err();
        println!("{e}");
        assert!(e.contains("use steps of at most"), "{e}");
        // On the RK4 route (n = 1.5) the 0.1 s step at 2 m/s would need ~1e5 sub-steps.
        let mut d = MRDamperSpencer::default();
        d.p.n = 1.5;
        d.initialize(0.0).unwrap();
        d.v_rel = 2.0;
        let e = Mr::check_step(&d, 0.1).unwrap_err();
        println!("{e}");
        assert!(e.contains("use steps of at most"), "{e}");
        d.check_step(1e-3).unwrap();
        d.do_step(0.0, 1e-3).unwrap();
        assert!(d.force.is_finite());
        // gamma 10^4 x the published value: exact with n = 2 (a sharper knee, no more
        // work), refused at initialization on the RK4 route.
        let mut d = MRDamperSpencer::default();
        d.p.gamma = 3.63e10;
        d.initialize(0.0).unwrap();
        d.v_rel = crate::V_REL_MAX;
        d.check_step(1e-3).unwrap();
        d.do_step(0.0, 1e-3).unwrap();
        assert!(d.force.is_finite() && d.z.abs() <= d.p.hysteresis().limit());
        d.p.n = 1.5;
        let e = d.initialize(0.0).unwrap_err();
        println!("{e}");
        assert!(e.contains("'gamma'"), "{e}");
        // An internal displacement too fast for the bound is refused, naming alpha.
        let mut d = MRDamperSpencer::default();
        (d.p.alpha_a, d.p.alpha_i) = (1e9, 1e9);
        let e = d.initialize(0.0).unwrap_err();
        println!("{e}");
        assert!(e.contains("'alpha_a'"), "{e}");
        // MRDamper n = 1e300 is refused.
        let mut m = MRDamper::default();
        m.p.n = 1e300;
        assert!(m.initialize(0.0).is_err());
        let mut m = MRDamper::default();
        m.initialize(0.0).unwrap();
        m.v_rel = crate::V_REL_MAX;
        m.check_step(1e-3).unwrap();
    }
}
