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
//! Bouc–Wen model; for Spencer's model the force is a rational function of `I` whose
//! equation `F(I) = demand` is a quadratic, solved in closed form). The command of the
//! present inputs and state is remembered, so `update_outputs` then `do_step` ask the
//! inverse model once. That command goes through the shared delay and the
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
//! closed form at every stage. With n = 2 (the published exponent of both) the hysteresis
//! is followed exactly ([`crate::hysteresis`]: the Bouc–Wen equation is a Riccati equation
//! in the stroke of its element). The truck study's `z` is driven by the deflection
//! itself, so its step is the closed form and a Simpson quadrature of the energy. Spencer's
//! `z` is driven by its internal displacement, whose scalar equation is stiff where the
//! knee is steep: an exponential Rosenbrock integrator (exprb32), exact on its linear part,
//! takes it in one 1 ms sub-step (two where its error estimate asks) whatever γ, β, α and
//! the velocity. Any other n integrates the hysteresis in time by RK4 on sub-steps sized
//! from its local stiffness.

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

    /// The closed form of the Bouc–Wen element for n = 2 (used only when n = 2).
    fn hysteresis(&self) -> Hysteresis;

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

    /// Sub-steps [`Self::advance_piece`] adds to a piece of up to `h` for a lag of time
    /// constant `tau` (an estimate from above).
    fn lag_substeps(&self, _tau: f64, _h: f64) -> f64 {
        0.0
    }

    /// A step length up to which the bounded-work check passes from every state and for
    /// every input (0: none known, every step is checked in full).
    fn always_accepted_step(&self) -> f64 {
        0.0
    }

    /// The inverse model in closed form: the current in `[0, i_max]` whose resisting force
    /// is closest to `target`, and whether `target` is out of reach (`None`: the generic
    /// search of [`Mr::command`]).
    fn inverse(
        &self,
        _s: &MrState,
        _x: f64,
        _v: f64,
        _target: f64,
        _i_max: f64,
    ) -> Option<(f64, bool)> {
        None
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
    /// [`MrPhysics::hysteresis`], computed once per instance (three square roots).
    pub hysteresis: Hysteresis,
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
    let n = ceil(lambda * seg.len / STEP_PER_STIFFNESS).clamp(1.0, MAX_SUBSTEPS);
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

    fn hysteresis(&self) -> Hysteresis {
        Hysteresis::new(self.a, self.beta, self.gamma)
    }

    fn advance_piece(&self, state: &mut MrState, piece: &Piece) {
        if self.n == 2.0 {
            self.advance_exact(state, piece)
        } else {
            rk4_piece(self, state, piece)
        }
    }

    fn lag_substeps(&self, tau: f64, h: f64) -> f64 {
        // the transient of a lag faster than the piece: LAG_TRANSIENT intervals
        if self.n == 2.0 && tau > 0.0 && LAG_TRANSIENT * tau < h {
            LAG_TRANSIENT
        } else {
            0.0
        }
    }

    fn substep_rate(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64 {
        if self.n == 2.0 {
            // the knee rate √(A(β+γ)) of Hysteresis, without building one per step
            (self.a * (self.beta + self.gamma)).sqrt() * v.abs() / KNEE_PER_INTERVAL
        } else {
            self.stiffness(s, x, v, i_max) / STEP_PER_STIFFNESS
        }
    }
}

/// Knee widths of stroke per interval of the energy quadrature of the exact Bouc–Wen route:
/// Simpson's rule on `tanh` over one knee width is within 1e-4 of its integral.
const KNEE_PER_INTERVAL: f64 = 1.0;

impl BoucWen {
    /// The truck study's `z` is driven by the deflection itself, `ż = f(z, ẋ)` (eq. 7.6),
    /// and `x` moves monotonically over a step: for n = 2, `z` along the step is the
    /// closed form [`Hysteresis`] of the stroke `v·σ`, so nothing is integrated; only the
    /// absorbed energy `∫F·v` is a quadrature (Simpson, `z` and the lagged current exact
    /// at its nodes) on intervals of at most [`KNEE_PER_INTERVAL`] knee widths of stroke
    /// (one interval per 1 ms step below 0.38 m/s with the published parameters, where RK4
    /// took two sub-steps of four stages each).
    fn advance_exact(&self, state: &mut MrState, piece: &Piece) {
        let seg = &piece.seg;
        let lag = seg.tau > 0.0;
        let knees_per_second = piece.hysteresis.knee_rate() * piece.v.abs() / KNEE_PER_INTERVAL;
        // a lag faster than the piece whose current still moves: its transient (the first
        // LAG_TRANSIENT time constants) on intervals of at most one time constant, where
        // Simpson's rule follows the exponential, and the settled rest as usual
        let transient = if lag && seg.y0 != seg.u {
            (LAG_TRANSIENT * seg.tau).min(seg.len)
        } else {
            0.0
        };
        let i_0 = if lag { seg.y0 } else { seg.u };
        if transient > 0.0 && transient < seg.len {
            let n = intervals((knees_per_second * transient).max(transient / seg.tau));
            let i_1 = self.quadrature_span(state, piece, (0.0, transient), n, i_0, None);
            let rest = seg.len - transient;
            let n = intervals(knees_per_second * rest);
            self.quadrature_span(state, piece, (transient, rest), n, i_1, None);
        } else {
            let knees = knees_per_second * seg.len;
            let n = if transient > 0.0 {
                intervals(knees.max(seg.len / seg.tau))
            } else {
                intervals(knees)
            };
            // one interval over the whole piece: its decay is the actuator's
            let decay = (n == 1.0).then_some(seg.decay);
            self.quadrature_span(state, piece, (0.0, seg.len), n, i_0, decay);
        }
    }

    /// `z` in closed form and Simpson's rule for the energy on `n` equal intervals over
    /// `(start, length)` of the piece from the current `i_0` (`decay`: the lag's decay over
    /// the whole span if known); returns the current at its end.
    fn quadrature_span(
        &self,
        state: &mut MrState,
        piece: &Piece,
        (start, length): (f64, f64),
        n: f64,
        i_0: f64,
        decay: Option<f64>,
    ) -> f64 {
        let hysteresis = &piece.hysteresis;
        let (seg, v, vf) = (&piece.seg, piece.v, piece.vf);
        let ds = length / n;
        let lag = seg.tau > 0.0;
        // the lagged current at the interval ends and midpoints by its decay factors
        let decay = match decay {
            Some(decay) => decay,
            None if lag => (-ds / seg.tau).exp(),
            None => 0.0,
        };
        let half = decay.sqrt();
        let after = |i: f64, decay: f64| {
            if lag {
                seg.u + (i - seg.u) * decay
            } else {
                seg.u
            }
        };
        let force =
            |z: f64, sigma: f64, i: f64| self.resisting(&[z, 0.0, 0.0], piece.x(sigma), v, i, vf);
        let (mut z, mut i) = (state[0], i_0);
        let mut f_a = force(z, start, i);
        let mut energy = 0.0;
        for j in 0..n as usize {
            let sigma = start + j as f64 * ds;
            let (i_m, i_b) = (after(i, half), after(i, decay));
            let z_m = hysteresis.advance(z, 0.5 * v * ds);
            let z_b = hysteresis.advance(z, v * ds);
            let f_b = force(z_b, sigma + ds, i_b);
            energy += ds / 6.0 * (f_a + 4.0 * force(z_m, sigma + 0.5 * ds, i_m) + f_b) * v;
            (z, i, f_a) = (z_b, i_b, f_b);
        }
        state[0] = z;
        state[2] += energy;
        i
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

    fn hysteresis(&self) -> Hysteresis {
        Hysteresis::new(self.a, self.beta, self.gamma)
    }

    fn advance_piece(&self, state: &mut MrState, piece: &Piece) {
        if self.n == 2.0 {
            self.advance_exponential(state, piece)
        } else {
            rk4_piece(self, state, piece)
        }
    }

    fn substep_rate(&self, s: &MrState, x: f64, v: f64, i_max: f64) -> f64 {
        if self.n == 2.0 {
            // at most two accepted sub-steps per sub-step length, whatever the parameters
            2.0 / SPENCER_SUBSTEP
        } else {
            self.stiffness(s, x, v, i_max) / STEP_PER_STIFFNESS
        }
    }

    fn lag_substeps(&self, tau: f64, h: f64) -> f64 {
        // the transient of a lag faster than the piece: LAG_TRANSIENT sub-steps, each of
        // which may be halved
        if self.n == 2.0 && tau > 0.0 && LAG_TRANSIENT * tau < h {
            2.0 * LAG_TRANSIENT
        } else {
            0.0
        }
    }

    fn always_accepted_step(&self) -> f64 {
        // n = 2: `Mr::substeps(h)` is at most ⌈rate·h⌉ + 2 + 2·2·LAG_TRANSIENT with the
        // constant rate of `substep_rate`, whatever the state, inputs and lag, and grows
        // with h; one sub-step of margin for the rounding of rate·h
        if self.n == 2.0 {
            (MAX_SUBSTEPS - 3.0 - 4.0 * LAG_TRANSIENT) * (SPENCER_SUBSTEP / 2.0)
        } else {
            0.0
        }
    }

    fn inverse(&self, s: &MrState, x: f64, v: f64, target: f64, i_max: f64) -> Option<(f64, bool)> {
        // R(I) = S·(c1·N/D + k1·x) with N = α·z + c0·v + k0·(x − y) = n0 + n1·I,
        // D = c0 + c1 = d0 + d1·I > 0, c1 = c1a + c1i·I, so R(I) − target = q(I)/D(I) with
        // the quadratic q(I) = S·c1·N − W·D, W = target − S·k1·x: its signs at 0 and i_max
        // decide reach, and which end is closer and whether it is within tolerance compare
        // |q| with multiples of D, all without a division; one root lies between the ends
        // if the signs differ.
        // S > 0 (finite by the checks): a zero scale leaves the force without a current
        if self.force_scale <= 0.0 {
            return None;
        }
        let scale = self.force_scale;
        let w = target - scale * self.k1 * x;
        let u = x - s[1];
        let n0 = scale * (self.alpha_a * s[0] + self.c0_a * v + self.k0 * u);
        let n1 = scale * (self.alpha_i * s[0] + self.c0_i * v);
        let (d0, d1) = (self.c0_a + self.c1_a, self.c0_i + self.c1_i);
        let a2 = self.c1_i * n1;
        let a1 = self.c1_a * n1 + self.c1_i * n0 - w * d1;
        let a0 = self.c1_a * n0 - w * d0;
        let (q0, q1) = (a0, (a2 * i_max + a1) * i_max + a0);
        if q0 * q1 > 0.0 || q0 == q1 {
            // out of reach (or insensitive to current): the end closer to the demand,
            // |q0|/d0 <= |q1|/d1' multiplied through by both (positive) denominators
            let d_max = d0 + d1 * i_max;
            let (i, q, d) = if q0.abs() * d_max <= q1.abs() * d0 {
                (0.0, q0, d0)
            } else {
                (i_max, q1, d_max)
            };
            return Some((i, q.abs() > force_tolerance(target) * d));
        }
        let inside = |i: f64| i.is_finite() && (-1e-9 * i_max..=i_max * (1.0 + 1e-9)).contains(&i);
        let root = if a2 == 0.0 {
            -a0 / a1
        } else {
            // the root of the pair without cancellation, and its partner a0/q
            let q = -0.5 * (a1 + (a1 * a1 - 4.0 * a2 * a0).max(0.0).sqrt().copysign(a1));
            let r1 = q / a2;
            if inside(r1) {
                r1
            } else {
                a0 / q
            }
        };
        // at the root the force misses the demand by rounding only (~1e-12 of it, the
        // tolerance is 1 % + 1 N): realized
        inside(root).then(|| (root.clamp(0.0, i_max), false))
    }
}

/// Longest sub-step of the exponential integration of Spencer's internal displacement
/// (n = 2): what the accuracy of the knee asks, not its stiffness.
const SPENCER_SUBSTEP: f64 = DESIGN_STEP;
/// Time constants of a fast lag's transient taken on sub-steps of one time constant
/// (what is left of the current's change after it: e^-6 = 0.25 %).
const LAG_TRANSIENT: f64 = 6.0;
/// Local error allowed in one sub-step of the internal displacement `u`, in widths of the
/// hysteresis knee `1/k` (`k = √(A(β+γ))`): `k·|δu|` bounds the error of `z` relative to
/// its limit. A sub-step whose estimate exceeds it is taken again as two halves.
const SPENCER_TOLERANCE: f64 = 1e-3;

/// `(φ1, φ2, φ3)(x) = ((eˣ − 1)/x, (eˣ − 1 − x)/x², (eˣ − 1 − x − x²/2)/x³)`, the
/// weights of the exponential integrator. Near 0 the differences cancel: there the series
/// `φ3 = Σ xʲ/(j+3)!` to j = 7 (for |x| < 0.05 the rest is below 1e-15 of φ3, and φ1, the
/// weight that matters, takes φ3's error times x² < 2.5e-3) and the recurrence
/// `φk = 1/k! + x·φ(k+1)`, which also spares the `exp_m1` on a saturated knee. The series
/// is summed in Estrin's order (three levels of independent products instead of a chain
/// of eight: it is on the critical path of every sub-step).
#[inline]
fn phi(x: f64) -> (f64, f64, f64) {
    if x.abs() < 0.05 {
        const C: [f64; 8] = [
            1.0 / 6.0,
            1.0 / 24.0,
            1.0 / 120.0,
            1.0 / 720.0,
            1.0 / 5040.0,
            1.0 / 40320.0,
            1.0 / 362880.0,
            1.0 / 3628800.0,
        ];
        let x2 = x * x;
        let p01 = C[0] + C[1] * x;
        let p23 = C[2] + C[3] * x;
        let p45 = C[4] + C[5] * x;
        let p67 = C[6] + C[7] * x;
        let p3 = (p01 + p23 * x2) + (p45 + p67 * x2) * (x2 * x2);
        let p2 = 0.5 + x * p3;
        (1.0 + x * p2, p2, p3)
    } else {
        let inv = 1.0 / x;
        let p1 = x.exp_m1() * inv;
        let p2 = (p1 - 1.0) * inv;
        (p1, p2, (p2 - 0.5) * inv)
    }
}

impl Spencer {
    /// Exact hysteresis (n = 2) and an exponential integrator for the internal
    /// displacement. With `u = x − y` (the stroke of the Bouc–Wen element), `z` is the
    /// closed-form function [`Hysteresis`] of the stroke of `u` from the start of each
    /// sub-step, and what is left is the scalar equation
    ///
    /// `u̇ = g(t, u) = (c1·v − α·z(u) − k0·u)/(c0 + c1)`,
    ///
    /// stiff where `dz/du` is large (`∂g/∂u` down to −(α·A + k0)/(c0 + c1) ≈ −1 700 1/s at
    /// 2 A, ~37 sub-steps of the old RK4 in time, 2 of RK4 in `u`) and nearly constant on a
    /// saturated knee. Each sub-step is one step of the exponential Rosenbrock method
    /// exprb32 (Hochbruck, Ostermann, Schweitzer 2009; third order, exact for linear `g`):
    /// the linear part is `∂g/∂u` at the start, the time dependence (the lagged current
    /// moves α, c0, c1) enters through `∂g/∂t`, so stability never limits the sub-step. Its
    /// embedded second-order solution gives the local error; a sub-step whose error passes
    /// [`SPENCER_TOLERANCE`] (a sharp knee crossed fast, a fast current change) is taken
    /// again as two halves. The absorbed energy follows from the stroke itself:
    /// `∫F·v = S·v·(c1a·Δy + c1i·∫i·ẏ + k1·∫x)` with `∫i·ẏ = v·∫i − ∫i·du`, exact for a
    /// constant current (`∫i·du` by the trapezoid otherwise, a term ~2 % of the force).
    fn advance_exponential(&self, state: &mut MrState, piece: &Piece) {
        let seg = &piece.seg;
        let lag = seg.tau > 0.0;
        // A lag faster than the piece whose current still moves: its transient (the first
        // LAG_TRANSIENT time constants) on sub-steps of one time constant, where the
        // linearization in time holds, and the settled rest as usual. With the published
        // lag (5.26 ms) and 1 ms steps this is the whole piece at once.
        let transient = if lag && seg.y0 != seg.u {
            (LAG_TRANSIENT * seg.tau).min(seg.len)
        } else {
            0.0
        };
        let i_0 = if lag { seg.y0 } else { seg.u };
        if transient > 0.0 && transient < seg.len {
            let n = intervals(transient / seg.tau);
            let i_1 = self.advance_span(state, piece, (0.0, transient), n, i_0, None);
            let rest = seg.len - transient;
            let n = intervals(rest * (1.0 / SPENCER_SUBSTEP));
            self.advance_span(state, piece, (transient, rest), n, i_1, None);
        } else {
            // all transient (sub-steps of at most one time constant) or none
            let per_substep = seg.len * (1.0 / SPENCER_SUBSTEP);
            let n = if transient > 0.0 {
                intervals(per_substep.max(seg.len / seg.tau))
            } else {
                intervals(per_substep)
            };
            // one sub-step over the whole piece: its decay is the actuator's
            let decay = (n == 1.0).then_some(seg.decay);
            self.advance_span(state, piece, (0.0, seg.len), n, i_0, decay);
        }
    }

    /// `n` equal sub-steps over `(start, length)` of the piece from the current `i_0`
    /// (`decay`: the lag's decay over the whole span if known); returns the current at its
    /// end.
    fn advance_span(
        &self,
        state: &mut MrState,
        piece: &Piece,
        (start, length): (f64, f64),
        n: f64,
        i_0: f64,
        decay: Option<f64>,
    ) -> f64 {
        let hysteresis = &piece.hysteresis;
        let seg = &piece.seg;
        let ds = length / n;
        let lag = seg.tau > 0.0;
        // the lagged current i = u + (i_0 − u)·e^(−σ/τ) at the sub-step ends
        let decay = match decay {
            Some(decay) => decay,
            None if lag => (-ds / seg.tau).exp(),
            None => 0.0,
        };
        let after = |i: f64, decay: f64| {
            if lag {
                seg.u + (i - seg.u) * decay
            } else {
                seg.u
            }
        };
        let mut i_a = i_0;
        for j in 0..n as usize {
            let sigma = start + j as f64 * ds;
            let i_b = after(i_a, decay);
            let (next, error) =
                self.exponential_substep(hysteresis, state, piece, sigma, ds, (i_a, i_b), decay);
            if error <= SPENCER_TOLERANCE {
                *state = next;
            } else {
                let half = decay.sqrt();
                let i_m = after(i_a, half);
                let h = 0.5 * ds;
                let (mid, _) =
                    self.exponential_substep(hysteresis, state, piece, sigma, h, (i_a, i_m), half);
                let (end, _) = self.exponential_substep(
                    hysteresis,
                    &mid,
                    piece,
                    sigma + h,
                    h,
                    (i_m, i_b),
                    half,
                );
                *state = end;
            }
            i_a = i_b;
        }
        i_a
    }

    /// One exprb32 sub-step of `ds` from `s0 + sigma` (currents `i_a`, `i_b` at its ends,
    /// lag decay `decay` over it): the state after it and its local error in knee widths.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn exponential_substep(
        &self,
        hysteresis: &Hysteresis,
        s: &MrState,
        piece: &Piece,
        sigma: f64,
        ds: f64,
        (i_a, i_b): (f64, f64),
        decay: f64,
    ) -> (MrState, f64) {
        let (seg, v) = (&piece.seg, piece.v);
        let (x_a, x_b) = (piece.x(sigma), piece.x(sigma + ds));
        let (z, y) = (s[0], s[1]);
        let u_a = x_a - y;
        let (alpha_a, c0_a, c1_a) = self.coefficients(i_a);
        let (alpha_b, c0_b, c1_b) = self.coefficients(i_b);
        // both reciprocals depend on the currents only: off the chain through the state
        let (inv_a, inv_b) = (1.0 / (c0_a + c1_a), 1.0 / (c0_b + c1_b));
        let g = (c1_a * v - alpha_a * z - self.k0 * u_a) * inv_a;
        // ∂g/∂t = ∂g/∂i · di/dt, di/dt = (u − i)/τ on the lag
        let di = if seg.tau > 0.0 {
            (seg.u - i_a) / seg.tau
        } else {
            0.0
        };
        let g_t = (self.c1_i * v - self.alpha_i * z - (self.c0_i + self.c1_i) * g) * inv_a * di;
        // ∂g/∂u on the branch the stroke takes
        let jac = -(alpha_a * hysteresis.slope(z, g + 0.5 * ds * g_t) + self.k0) * inv_a;
        let (p1, p2, p3) = phi(ds * jac);
        // second order (exponential Rosenbrock–Euler with the time derivative) ...
        let du2 = ds * (p1 * g + ds * p2 * g_t);
        let z2 = hysteresis.advance(z, du2);
        let g2 = (c1_b * v - alpha_b * z2 - self.k0 * (u_a + du2)) * inv_b;
        // ... and the third-order correction from the defect of the linearization
        let correction = 2.0 * ds * p3 * (g2 - g - jac * du2 - ds * g_t);
        let du = du2 + correction;
        let y_b = x_b - (u_a + du);
        let i_integral = if seg.tau > 0.0 {
            seg.u * ds + (i_a - seg.u) * seg.tau * (1.0 - decay)
        } else {
            seg.u * ds
        };
        let i_ydot = v * i_integral - 0.5 * (i_a + i_b) * du;
        let energy = self.force_scale
            * v
            * (self.c1_a * (y_b - y) + self.c1_i * i_ydot + self.k1 * ds * 0.5 * (x_a + x_b));
        (
            [hysteresis.advance(z, du), y_b, s[2] + energy],
            hysteresis.knee_rate() * correction.abs(),
        )
    }
}

/// `⌈x⌉` in `[1, MAX_SUBSTEPS]` for a count of intervals of at most a nominal length,
/// `x` = length / nominal, allowing the nominal length to be exceeded by 1e-9: a piece
/// `(t + h) − t` is `h` only to the rounding of `t`, and a 1 ms step a few units in the last
/// place long must not take two sub-steps of 0.5 ms. Without the `ceil` call for the common
/// `x ≤ 1` (the baseline x86-64 target has no rounding instruction: it is a libm call).
#[inline]
fn intervals(x: f64) -> f64 {
    if x <= 1.0 + 1e-9 {
        1.0
    } else {
        ceil(x * (1.0 - 1e-9)).clamp(1.0, MAX_SUBSTEPS)
    }
}

/// `x.ceil()`, bit for bit, without the libm call (the baseline x86-64 target has no
/// rounding instruction, and the bounded-work check asks for one every step): below 2^52
/// in magnitude the truncating cast is exact, so the ceiling is the truncation or one
/// more; larger magnitudes, ±inf and NaN are already what `ceil` returns. `copysign`
/// keeps the sign of a zero result (`ceil(-0.5)` is `-0.0`).
#[inline]
fn ceil(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        (if t < x { t + 1.0 } else { t }).copysign(x)
    } else {
        x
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
    /// The last command of the inverse model and what it was computed from (inputs,
    /// `i_max`, `fail_safe`; the state is that of this step: cleared whenever it moves).
    /// `update_outputs` then `do_step` at the same inputs ask it once. Not part of an FMU
    /// state: a restored one recomputes it.
    #[serde(skip)]
    command_cache: Option<([u64; 4], bool, (f64, bool))>,
    /// [`MrPhysics::velocity_factor`] of the `v_rel` with these bits (the truck study's
    /// shear thinning is a `powf` and an `exp`, asked for three times per step).
    #[serde(skip)]
    vf_cache: Option<(u64, f64)>,
    /// [`MrPhysics::hysteresis`] of the parameters initialized with.
    #[serde(skip)]
    hysteresis: Option<Hysteresis>,
    /// [`MrPhysics::always_accepted_step`] of the parameters initialized with (0 until
    /// then, and in a restored state until it initializes: every step checked in full).
    #[serde(skip)]
    accepted_step: f64,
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
            command_cache: None,
            vf_cache: None,
            hysteresis: None,
            accepted_step: 0.0,
        }
    }
}

impl<P: MrPhysics> Mr<P> {
    /// [`MrPhysics::velocity_factor`] of the present `v_rel`, computed once per value.
    fn velocity_factor(&mut self) -> f64 {
        let key = self.v_rel.to_bits();
        match self.vf_cache {
            Some((k, vf)) if k == key => vf,
            _ => {
                let vf = self.p.velocity_factor(self.v_rel);
                self.vf_cache = Some((key, vf));
                vf
            }
        }
    }

    /// Inverse model: the current in `[0, I_max]` whose force is closest to the demand,
    /// and whether the demand is out of reach.
    pub fn command(&self) -> (f64, bool) {
        self.command_with(self.p.velocity_factor(self.v_rel))
    }

    /// [`Self::command`], remembered for the inputs and state it was computed from.
    fn cached_command(&mut self) -> (f64, bool) {
        let key = [
            self.v_rel.to_bits(),
            self.deflection.to_bits(),
            self.force_demand.to_bits(),
            self.i_max.to_bits(),
        ];
        if let Some((k, fail_safe, command)) = self.command_cache {
            if k == key && fail_safe == self.fail_safe {
                return command;
            }
        }
        let vf = self.velocity_factor();
        let command = self.command_with(vf);
        self.command_cache = Some((key, self.fail_safe, command));
        command
    }

    /// [`Self::command`] with the velocity factor given.
    fn command_with(&self, vf: f64) -> (f64, bool) {
        let target = -self.force_demand; // resisting force wanted
        if !self.fail_safe {
            let inverse =
                self.p
                    .inverse(&self.state, self.deflection, self.v_rel, target, self.i_max);
            if let Some(command) = inverse {
                return command;
            }
        }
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
        let vf = self.velocity_factor();
        self.force = -self
            .p
            .resisting(&self.state, self.deflection, self.v_rel, self.current, vf);
        self.power = -self.force * self.v_rel;
        self.z = self.state[0];
    }

    /// Advance with a given current command (bypassing the inverse model): the loops
    /// example and the cycle tests drive the damper at fixed currents with this.
    pub fn step_with_command(&mut self, t: f64, h: f64, command: f64) {
        let command = command.clamp(0.0, self.i_max);
        self.command_cache = None; // the state moves
        self.actuator.record(t, command);
        let (v, x0) = (self.v_rel, self.deflection);
        let vf = self.velocity_factor();
        let hysteresis = match self.hysteresis {
            Some(h) => h,
            None => *self.hysteresis.insert(self.p.hysteresis()),
        };
        let mut state = self.state;
        state[2] = 0.0;
        let p = &self.p;
        let i_max = self.i_max;
        // The actuator is borrowed beside the physics (disjoint fields), not moved out and
        // back: a `mem::take` copied its ~90 bytes twice and wrote a default every step.
        self.actuator.advance_pieces(t, h, |seg: &Segment| {
            let piece = Piece {
                seg: *seg,
                t,
                x0,
                v,
                vf,
                i_max,
                hysteresis,
            };
            p.advance_piece(&mut state, &piece);
        });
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
    /// may add, plus what the integration adds per piece for a lag faster than the step,
    /// for the two pieces of a step).
    fn substeps(&self, h: f64) -> f64 {
        let rate = self
            .p
            .substep_rate(&self.state, self.deflection, self.v_rel, self.i_max);
        ceil(rate * h) + 2.0 + 2.0 * self.p.lag_substeps(self.tau, h)
    }

    /// Bounded work: a step the hysteresis cannot be followed through within
    /// [`MAX_SUBSTEPS`] is refused, saying which step would work.
    pub fn check_step(&self, h: f64) -> Result<(), String> {
        // a step the parameters accept from any state (~50 instructions of the full
        // estimate every step otherwise)
        if h <= self.accepted_step {
            return Ok(());
        }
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
        (self.command_cache, self.vf_cache, self.hysteresis) = (None, None, None);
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
        self.accepted_step = self.p.always_accepted_step();
        self.state = [0.0; 3];
        self.time = start_time;
        self.energy = 0.0;
        self.unrealized_count = 0;
        self.update(true);
        Ok(())
    }

    fn update(&mut self, _: bool) {
        let (command, unrealized) = self.cached_command();
        self.demand_unrealized = unrealized;
        self.refresh_outputs(command);
    }

    fn step(&mut self, t: f64, h: f64) {
        let (command, unrealized) = self.cached_command();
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
            Var::<Self>::output("force", "N", "Force on the body, positive up", |m| m.force).at(|m| &m.force)
                .depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("current", "A", "Coil current now (after delay and lag)", |m| m.current).at(|m| &m.current)
                .depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("current_command", "A", "Current the inverse model asks for the present demand",
                |m| m.current_command).at(|m| &m.current_command).depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("power", "W", "Power absorbed -force*v_rel (briefly < 0 at velocity reversals)",
                |m| m.power).at(|m| &m.power).depends_on(&["v_rel", "deflection", "force_demand"]),
            Var::<Self>::output("energy", "J", "Energy absorbed since the start", |m| m.energy).at(|m| &m.energy),
            Var::<Self>::output("z", "m", "Bouc-Wen hysteretic variable", |m| m.z).at(|m| &m.z),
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

    /// A model integrated by RK4 in time (the route of every n != 2, and of n = 2 before
    /// the closed forms): the reference for the exact routes. Everything but the route is
    /// the model's own.
    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    struct Rk4<P>(P);

    impl<P: MrPhysics> MrPhysics for Rk4<P> {
        fn hysteresis(&self) -> Hysteresis {
            self.0.hysteresis()
        }
        const DEFAULT_TAU: f64 = P::DEFAULT_TAU;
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

    /// `exact` (one call per step `h`) against `fine` (RK4 in 10 µs calls) along one stroke
    /// with a 0 <-> 2 A square-wave command: the largest force error as a fraction of the
    /// peak, z error as a fraction of `z_limit`, relative cycle-energy error.
    fn errors_against_fine_reference<E: MrPhysics, F: MrPhysics>(
        exact: &mut Mr<E>,
        fine: &mut Mr<F>,
        h: f64,
        z_limit: f64,
    ) -> (f64, f64, f64) {
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin() + 0.004 * (2.0 * PI * 7.0 * t).sin();
        let current = |t: f64| {
            if (t / 0.037) as i64 % 2 == 0 {
                2.0
            } else {
                0.0
            }
        };
        let (a, ea) = drive_split(exact, 2, h, 1, &x, &current);
        let split = (h / 1e-5).round() as usize;
        let (b, eb) = drive_split(fine, 2, h, split, &x, &current);
        let peak = b.iter().map(|f| f.0.abs()).fold(0.0, f64::max);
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
        (force_error, z_error, energy_error)
    }

    /// The exact-hysteresis route against RK4 on 10 µs steps (λ·Δ ≤ 0.13 on the knee) along
    /// the same stroke: forces within 0.2 % of the peak, cycle energies within 0.1 %, with
    /// the lag and a delay moving the current inside the steps, at 1 ms and 5 ms steps.
    #[test]
    fn spencer_exact_hysteresis_matches_a_fine_step_reference() {
        // the published lag (5.26 ms), and one much faster than the step (0.1 ms)
        for (h, tau) in [
            (1e-3, Spencer::DEFAULT_TAU),
            (5e-3, Spencer::DEFAULT_TAU),
            (1e-3, 1e-4),
            (5e-3, 1e-4),
        ] {
            let mut exact = MRDamperSpencer {
                delay: 3e-3,
                tau,
                ..Default::default()
            };
            exact.initialize(0.0).unwrap();
            let mut fine = Mr::<Rk4<Spencer>> {
                delay: 3e-3,
                tau,
                ..Default::default()
            };
            fine.start(0.0).unwrap();
            let z_limit = Hysteresis::new(301.0, 3.63e6, 3.63e6).limit();
            let (force_error, _, energy_error) =
                errors_against_fine_reference(&mut exact, &mut fine, h, z_limit);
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

    /// Issue 14: the closed-form route of the truck study's model against RK4 on 10 µs
    /// steps along the same stroke: z to rounding, forces within 1e-4 of the peak, cycle
    /// energies within 1e-4, with the lag and a delay moving the current inside the steps,
    /// at 1 ms and 5 ms steps.
    #[test]
    fn bouc_wen_exact_hysteresis_matches_a_fine_step_reference() {
        // the study's lag (11 ms), and one much faster than the step (0.1 ms)
        for (h, tau) in [
            (1e-3, BoucWen::DEFAULT_TAU),
            (5e-3, BoucWen::DEFAULT_TAU),
            (1e-3, 1e-4),
            (5e-3, 1e-4),
        ] {
            let mut exact = MRDamper {
                delay: 3e-3,
                tau,
                ..Default::default()
            };
            exact.initialize(0.0).unwrap();
            let mut fine = Mr::<Rk4<BoucWen>> {
                delay: 3e-3,
                tau,
                ..Default::default()
            };
            fine.start(0.0).unwrap();
            let z_limit = exact.p.hysteresis().limit();
            let (force_error, z_error, energy_error) =
                errors_against_fine_reference(&mut exact, &mut fine, h, z_limit);
            assert!(z_error < 1e-6, "h {h}: z {z_error:e}");
            assert!(force_error < 1e-4, "h {h}: force {force_error:e}");
            assert!(energy_error < 1e-4, "h {h}: energy {energy_error:e}");
        }
    }

    /// Third-cycle energies [J] of the truck study's model at 0, 0.5, 1, 2 A on the 22 mm,
    /// 1 Hz stroke with the RK4 route (`examples/loops.rs` of fd5fde3, printed to 1e-6 J).
    const BOUC_WEN_ENERGIES_BEFORE: [(f64, f64); 4] = [
        (0.0, 52.191884),
        (0.5, 142.215541),
        (1.0, 232.239198),
        (2.0, 412.286511),
    ];

    /// Issue 14: the closed-form route keeps the truck study's cycle energies of the 22 mm,
    /// 1 Hz stroke (third cycle, no lag) within 0.5 % of what RK4 with stiffness-sized
    /// sub-steps gave before it (measured on the code before the change).
    #[test]
    fn bouc_wen_cycle_energies_within_half_a_percent_of_the_rk4_integration() {
        let before = BOUC_WEN_ENERGIES_BEFORE;
        let x = |t: f64| 0.022 * (2.0 * PI * t).sin();
        for (current, energy_before) in before {
            let mut d = MRDamper {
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

    /// Issue 14: Spencer's closed-form inverse model against the generic search (regula
    /// falsi over the force, what it replaced) in random states: the same reach flag and
    /// end where out of reach, the same force to the search's tolerance where reachable.
    #[test]
    fn spencer_closed_form_inverse_agrees_with_the_search() {
        let mut rng = Rng(140);
        let z_limit = Spencer::default().hysteresis().limit();
        let (mut reachable, mut out_of_reach, mut worst) = (0, 0, 0.0f64);
        for _ in 0..20_000 {
            let exact = MRDamperSpencer {
                state: [
                    rng.uniform(-z_limit, z_limit),
                    rng.uniform(-0.02, 0.02),
                    0.0,
                ],
                deflection: rng.uniform(-0.05, 0.05),
                v_rel: rng.uniform(-1.0, 1.0) * rng.uniform(0.0, 1.0).powi(3),
                force_demand: rng.uniform(-8000.0, 8000.0),
                i_max: rng.uniform(0.5, 3.0),
                ..Default::default()
            };
            let search = Mr::<Rk4<Spencer>> {
                state: exact.state,
                deflection: exact.deflection,
                v_rel: exact.v_rel,
                force_demand: exact.force_demand,
                i_max: exact.i_max,
                ..Default::default()
            };
            let ((i, unrealized), (j, flagged)) = (exact.command(), search.command());
            assert_eq!(unrealized, flagged, "{i} vs {j}");
            let force = |i: f64| {
                exact
                    .p
                    .resisting(&exact.state, exact.deflection, exact.v_rel, i, 1.0)
            };
            if unrealized {
                assert_eq!(i, j);
                out_of_reach += 1;
            } else {
                let tol = 2e-3 * force_tolerance(exact.force_demand);
                assert!((force(i) - force(j)).abs() <= tol, "{i} vs {j}");
                // a root inside is exact to rounding; an end may be realized within tolerance
                let miss =
                    (force(i) + exact.force_demand).abs() / force_tolerance(exact.force_demand);
                if i > 0.0 && i < exact.i_max {
                    worst = worst.max(miss);
                    reachable += 1;
                } else {
                    assert!(miss <= 1.0, "{miss}");
                }
            }
        }
        eprintln!(
            "{reachable} inside, {out_of_reach} out of reach; worst miss inside {worst:e} of the tolerance"
        );
        // rounding only: the tolerance is 1 % of the demand + 1 N
        assert!(worst < 1e-6, "{worst:e}");
        assert!(
            reachable > 1000 && out_of_reach > 1000,
            "{reachable} {out_of_reach}"
        );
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
    fn ceil_without_libm_is_ceil_bit_for_bit() {
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 + f64::EPSILON,
            -1.0 - f64::EPSILON,
            2.5,
            -2.5,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9.007_199_254_740_993e15,
            1e300,
            -1e300,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut r = crate::testutil::Rng(7);
        for _ in 0..100_000 {
            let e = r.uniform(-60.0, 60.0).exp2();
            cases.push(r.uniform(-1.0, 1.0) * e);
        }
        for x in cases {
            assert_eq!(ceil(x).to_bits(), x.ceil().to_bits(), "{x:e}");
        }
        assert!(ceil(f64::NAN).is_nan());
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
    /// `check_step` lets steps up to `always_accepted_step` through without the estimate:
    /// the estimate must accept every one of them (from any state, with the lag's
    /// transient counted), and refuse a step not much longer.
    #[test]
    fn spencer_steps_accepted_without_the_estimate_pass_it() {
        for tau in [0.0, 1e-4, Spencer::DEFAULT_TAU] {
            let mut d = MRDamperSpencer {
                tau,
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            let bound = d.accepted_step;
            assert!(bound > 1.0, "{bound}");
            for (v, x, z) in [(0.0, 0.0, 0.0), (10.0, 1.0, 1.0), (-10.0, -1.0, -1.0)] {
                (d.v_rel, d.deflection, d.state[0]) = (v, x, z * d.p.hysteresis().limit());
                for k in 1..=2000 {
                    let h = bound * k as f64 / 2000.0;
                    assert!(d.substeps(h) <= MAX_SUBSTEPS, "tau {tau} h {h}");
                }
                assert!(Mr::check_step(&d, 1.01 * bound).is_err());
            }
        }
    }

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
        // An internal displacement relaxing 10^5 x faster (alpha 1e9, ~1e10 1/s: refused by
        // the RK4-in-u route of issue 14): the exponential integrator is exact on the linear
        // part that makes it fast, so the same sub-steps follow it, finite and bounded.
        let mut d = MRDamperSpencer::default();
        (d.p.alpha_a, d.p.alpha_i) = (1e9, 1e9);
        d.initialize(0.0).unwrap();
        d.v_rel = crate::V_REL_MAX;
        d.force_demand = -1e6;
        for k in 0..20 {
            d.check_step(1e-3).unwrap();
            d.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            assert!(d.force.is_finite() && d.z.abs() <= d.p.hysteresis().limit());
        }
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
