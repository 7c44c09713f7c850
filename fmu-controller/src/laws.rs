//! The control laws. Each is a plain struct of parameters with a [`Law::demand`], and one
//! `controller_fmu!` line that appends its parameter rows to the common table.
//!
//! Sign convention (DESIGN.md, must): velocities positive up, `v_rel = d(z_body − z_wheel)/dt`,
//! force on the body positive up, a passive damper gives `f = −c·v_rel`, and a force is
//! dissipative iff `f·v_rel ≤ 0`. All "desired" forces below are forces on the body.

use crate::controller::{
    check_c_range, check_non_negative, clip_damping, is_positive, Demand, Law, Sensors,
};
use crate::controller_fmu;
use crate::fuzzy;
use serde::{Deserialize, Serialize};

// Defaults for the two-state damper of [Ceiling algorithm] Table 2 (front suspension of the car).
const C_MIN_004: f64 = 1910.0;
const C_MAX_004: f64 = 11400.0;

// ---------------------------------------------------------------------------------------
/// Passive reference: `f = −c·v_rel`, always "on" (never switches).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Passive {
    pub c: f64,
}

impl Default for Passive {
    fn default() -> Self {
        // Mid-range of the [Ceiling algorithm] damper; any passive rate can be set.
        Passive { c: 3000.0 }
    }
}

impl Law for Passive {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_non_negative(&[("c", self.c)])
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        Demand {
            force: -self.c * s.v_rel,
            on: true,
        }
    }
}

controller_fmu!(
    Passive,
    "PassiveController",
    "Passive viscous reference f = -c*v_rel through the common controller ports",
    "Default c = 3000 N.s/m, inside the range 1910..11400 N.s/m of controllable damper of [Ceiling algorithm] Table 2; set it to the passive rate to compare with.",
    [V::parameter(
        "c",
        "N.s/m",
        "Passive damping coefficient: force per m/s of v_rel",
        |m| m.law.c,
        |m, x| m.law.c = x
    )
    .min(0.0)]
);

// ---------------------------------------------------------------------------------------
/// Skyhook on–off, [Ceiling algorithm] eq. (7): `c = c_max` when `v_body·v_rel > 0`, else `c_min`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SkyhookOnOff {
    pub c_min: f64,
    pub c_max: f64,
}

impl Default for SkyhookOnOff {
    fn default() -> Self {
        SkyhookOnOff {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
        }
    }
}

impl Law for SkyhookOnOff {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let on = s.v_body * s.v_rel > 0.0;
        let c = if on { self.c_max } else { self.c_min };
        Demand {
            force: -c * s.v_rel,
            on,
        }
    }
}

controller_fmu!(
    SkyhookOnOff,
    "SkyhookOnOff",
    "Two-state skyhook: c_max when v_body*v_rel > 0, else c_min",
    "Law: [Ceiling algorithm] eq. (7). Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2.",
    [
        V::parameter(
            "c_min",
            "N.s/m",
            "Low damping coefficient (off state): force per m/s of v_rel",
            |m| m.law.c_min,
            |m, x| m.law.c_min = x
        )
        .min(0.0),
        V::parameter(
            "c_max",
            "N.s/m",
            "High damping coefficient (on state): force per m/s of v_rel",
            |m| m.law.c_max,
            |m, x| m.law.c_max = x
        )
        .min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Continuous skyhook, [Ceiling algorithm] eq. (6): `c = c_sky·v_body/v_rel` clipped to
/// `[c_min, c_max]`, i.e. the ideal sky damper force `−c_sky·v_body` clipped to the band the
/// real damper can give (`clip_damping`, division-free). "On" = the skyhook condition
/// `v_body·v_rel > 0` holds (the damper tracks the sky force instead of sitting at `c_min`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SkyhookContinuous {
    pub c_min: f64,
    pub c_max: f64,
    pub c_sky: f64,
}

impl Default for SkyhookContinuous {
    fn default() -> Self {
        SkyhookContinuous {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
            // [Ceiling algorithm] calls c_sky a calibration parameter without a value; chosen inside
            // [c_min, c_max].
            c_sky: 8000.0,
        }
    }
}

impl Law for SkyhookContinuous {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)?;
        check_non_negative(&[("c_sky", self.c_sky)])
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let f = clip_damping(-self.c_sky * s.v_body, s.v_rel, self.c_min, self.c_max);
        Demand {
            force: f,
            on: s.v_body * s.v_rel > 0.0,
        }
    }
}

controller_fmu!(
    SkyhookContinuous,
    "SkyhookContinuous",
    "Continuous skyhook: c = c_sky*v_body/v_rel clipped to [c_min, c_max]",
    "Law: [Ceiling algorithm] eq. (6), in force form (the sky force -c_sky*v_body clipped to the band between -c_min*v_rel and -c_max*v_rel, defined at v_rel = 0). Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2; c_sky = 8000 N.s/m is a tuning value (the paper calls it a calibration parameter and gives none).",
    [
        V::parameter(
            "c_min",
            "N.s/m",
            "Low damping coefficient (off state): force per m/s of v_rel",
            |m| m.law.c_min,
            |m, x| m.law.c_min = x
        )
        .min(0.0),
        V::parameter(
            "c_max",
            "N.s/m",
            "High damping coefficient (on state): force per m/s of v_rel",
            |m| m.law.c_max,
            |m, x| m.law.c_max = x
        )
        .min(0.0),
        V::parameter(
            "c_sky",
            "N.s/m",
            "Skyhook coefficient: force per m/s of body velocity (a virtual damper to the sky)",
            |m| m.law.c_sky,
            |m, x| m.law.c_sky = x
        )
        .min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Groundhook (wheel velocity). The ideal groundhook damper acts between wheel and ground:
/// force on the wheel `−c_gnd·v_wheel`, i.e. on the body `+c_gnd·v_wheel`. A real damper
/// (`f_body = −c·v_rel`, `c ≥ 0`) can do that only when `v_wheel·v_rel < 0` ("on").
/// On–off: `c_max`/`c_min`; continuous: the ideal force clipped to `[c_min, c_max]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Groundhook {
    pub c_min: f64,
    pub c_max: f64,
    pub c_gnd: f64,
    pub continuous: bool,
}

impl Default for Groundhook {
    fn default() -> Self {
        Groundhook {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
            c_gnd: 8000.0,
            continuous: false,
        }
    }
}

impl Law for Groundhook {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)?;
        check_non_negative(&[("c_gnd", self.c_gnd)])
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let on = s.v_wheel * s.v_rel < 0.0;
        let force = if self.continuous {
            clip_damping(self.c_gnd * s.v_wheel, s.v_rel, self.c_min, self.c_max)
        } else {
            -(if on { self.c_max } else { self.c_min }) * s.v_rel
        };
        Demand { force, on }
    }
}

controller_fmu!(
    Groundhook,
    "Groundhook",
    "Groundhook: high damping when v_wheel*v_rel < 0 (on-off, or continuous c_gnd clipped to [c_min, c_max])",
    "Classical groundhook (not in the cited publications). Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2; c_gnd = 8000 N.s/m is a tuning value.",
    [
        V::parameter("c_min", "N.s/m", "Low damping coefficient (off state): force per m/s of v_rel", |m| m.law.c_min, |m, x| m.law.c_min = x).min(0.0),
        V::parameter("c_max", "N.s/m", "High damping coefficient (on state): force per m/s of v_rel", |m| m.law.c_max, |m, x| m.law.c_max = x).min(0.0),
        V::parameter("c_gnd", "N.s/m", "Groundhook coefficient (continuous mode): force per m/s of wheel velocity (a virtual damper from the wheel to the ground)", |m| m.law.c_gnd, |m, x| m.law.c_gnd = x).min(0.0),
        V::boolean_parameter("continuous", "Continuous (clipped c_gnd) instead of on-off", |m| m.law.continuous, |m, x| m.law.continuous = x),
    ]
);

// ---------------------------------------------------------------------------------------
/// Hybrid skyhook–groundhook (Ahmadian's hybrid control):
/// `f_des = −G·(α·σ_sky − (1−α)·σ_gnd)` with `σ_sky = v_body` if `v_body·v_rel > 0` else 0,
/// `σ_gnd = v_wheel` if `v_wheel·v_rel < 0` else 0 (each term is dissipative where it is
/// active), clipped to `[c_min, c_max]`. `α = 1` is pure skyhook, `α = 0` pure groundhook.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HybridSkyGround {
    pub c_min: f64,
    pub c_max: f64,
    pub g: f64,
    pub alpha: f64,
}

impl Default for HybridSkyGround {
    fn default() -> Self {
        HybridSkyGround {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
            g: 8000.0,
            alpha: 0.5,
        }
    }
}

impl Law for HybridSkyGround {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)?;
        check_non_negative(&[("g", self.g), ("alpha", self.alpha)])?;
        if self.alpha > 1.0 {
            return Err(format!(
                "parameter 'alpha' = {}: must be in [0, 1]",
                self.alpha
            ));
        }
        Ok(())
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let sky = s.v_body * s.v_rel > 0.0;
        let gnd = s.v_wheel * s.v_rel < 0.0;
        let s_sky = if sky { s.v_body } else { 0.0 };
        let s_gnd = if gnd { s.v_wheel } else { 0.0 };
        let f_des = -self.g * (self.alpha * s_sky - (1.0 - self.alpha) * s_gnd);
        Demand {
            force: clip_damping(f_des, s.v_rel, self.c_min, self.c_max),
            on: (sky && self.alpha > 0.0) || (gnd && self.alpha < 1.0),
        }
    }
}

controller_fmu!(
    HybridSkyGround,
    "HybridSkyGround",
    "Hybrid skyhook-groundhook blend (alpha), clipped to [c_min, c_max]",
    "Classical hybrid skyhook-groundhook (not in the cited publications); alpha = 1 is continuous skyhook with c_sky = g. Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2; g = 8000 N.s/m and alpha = 0.5 are tuning values.",
    [
        V::parameter(
            "c_min",
            "N.s/m",
            "Low damping coefficient (off state): force per m/s of v_rel",
            |m| m.law.c_min,
            |m, x| m.law.c_min = x
        )
        .min(0.0),
        V::parameter(
            "c_max",
            "N.s/m",
            "High damping coefficient (on state): force per m/s of v_rel",
            |m| m.law.c_max,
            |m, x| m.law.c_max = x
        )
        .min(0.0),
        V::parameter(
            "g",
            "N.s/m",
            "Hybrid gain G: force per m/s of the blended body/wheel velocity",
            |m| m.law.g,
            |m, x| m.law.g = x
        )
        .min(0.0),
        V::parameter(
            "alpha",
            "",
            "Blend: 1 = pure skyhook, 0 = pure groundhook",
            |m| m.law.alpha,
            |m, x| m.law.alpha = x
        )
        .range(0.0, 1.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Acceleration-driven damper (Savaresi, Silani, Bittanti 2005, J. Dyn. Sys. Meas. Control
/// 127): `c = c_max` when `a_body·v_rel > 0`, else `c_min`. Why: the body sees
/// `m·a = … − c·v_rel`, so raising `c` changes `a` by `−v_rel·Δc/m`; that reduces `|a|`
/// exactly when `a·v_rel > 0`. Not in the cited publications; the best-known near-optimal comfort law.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Add {
    pub c_min: f64,
    pub c_max: f64,
}

impl Default for Add {
    fn default() -> Self {
        Add {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
        }
    }
}

impl Law for Add {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let on = s.a_body * s.v_rel > 0.0;
        let c = if on { self.c_max } else { self.c_min };
        Demand {
            force: -c * s.v_rel,
            on,
        }
    }
}

controller_fmu!(
    Add,
    "ADD",
    "Acceleration-driven damper (Savaresi 2005): c_max when a_body*v_rel > 0, else c_min",
    "Law: S. M. Savaresi, E. Silani, S. Bittanti, acceleration-driven damper, Journal of Dynamic Systems, Measurement, and Control 127, 2005. Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2.",
    [
        V::parameter(
            "c_min",
            "N.s/m",
            "Low damping coefficient (off state): force per m/s of v_rel",
            |m| m.law.c_min,
            |m, x| m.law.c_min = x
        )
        .min(0.0),
        V::parameter(
            "c_max",
            "N.s/m",
            "High damping coefficient (on state): force per m/s of v_rel",
            |m| m.law.c_max,
            |m, x| m.law.c_max = x
        )
        .min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Mixed skyhook–ADD (Savaresi & Spelta 2007, J. Dyn. Sys. Meas. Control 129):
/// `c_max` if `[v_body² − α²a_body² ≤ 0 ∧ a_body·v_rel > 0] ∨ [v_body² − α²a_body² > 0 ∧
/// v_body·v_rel > 0]`, else `c_min`. For a harmonic body motion at ω, `v² − α²a² > 0` iff
/// `ω < 1/α`: skyhook below the crossover frequency, ADD above. Parameterised by the
/// crossover `f_cross` (Hz), `α = 1/(2π·f_cross)`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SkyhookAdd {
    pub c_min: f64,
    pub c_max: f64,
    pub f_cross: f64,
}

impl Default for SkyhookAdd {
    fn default() -> Self {
        SkyhookAdd {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
            // Assumption: a crossover between body resonance (~1–1.5 Hz) and wheel hop; a
            // tuning value, not from a publication.
            f_cross: 2.0,
        }
    }
}

impl Law for SkyhookAdd {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)?;
        if !is_positive(self.f_cross) {
            return Err(format!(
                "parameter 'f_cross' = {}: must be > 0",
                self.f_cross
            ));
        }
        Ok(())
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let alpha = 1.0 / (std::f64::consts::TAU * self.f_cross);
        let sh_region = s.v_body * s.v_body - alpha * alpha * s.a_body * s.a_body > 0.0;
        let on = if sh_region {
            s.v_body * s.v_rel > 0.0
        } else {
            s.a_body * s.v_rel > 0.0
        };
        let c = if on { self.c_max } else { self.c_min };
        Demand {
            force: -c * s.v_rel,
            on,
        }
    }
}

controller_fmu!(
    SkyhookAdd,
    "SkyhookADD",
    "Mixed skyhook-ADD (Savaresi & Spelta 2007): skyhook below f_cross, ADD above",
    "Law: S. M. Savaresi, C. Spelta, mixed skyhook-ADD, 2007. Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2; f_cross = 2 Hz is a tuning value (between body resonance and wheel hop).",
    [
        V::parameter(
            "c_min",
            "N.s/m",
            "Low damping coefficient (off state): force per m/s of v_rel",
            |m| m.law.c_min,
            |m, x| m.law.c_min = x
        )
        .min(0.0),
        V::parameter(
            "c_max",
            "N.s/m",
            "High damping coefficient (on state): force per m/s of v_rel",
            |m| m.law.c_max,
            |m, x| m.law.c_max = x
        )
        .min(0.0),
        V::parameter(
            "f_cross",
            "Hz",
            "Crossover frequency between skyhook (below) and ADD (above); alpha = 1/(2*pi*f_cross)",
            |m| m.law.f_cross,
            |m, x| m.law.f_cross = x
        )
        .min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Balance logic ([Riazian & Zarkandy] eqs. (10)–(11), [Guglielmino 2008] §7.4 with gains b, z1, z2).
///
/// The damper cancels the spring force on the body, `f_cancel = −f_spring` (`= k·deflection`
/// for a linear spring), whenever that is dissipative, `f_cancel·v_rel < 0` (for a linear
/// spring: `deflection·v_rel < 0`, the suspension moving back toward equilibrium — the two
/// quadrants where a passive device can cancel the spring). Eq. (10) of [Riazian & Zarkandy] is garbled
/// and its text states the condition with the opposite sign, which with our sign
/// convention would demand energy; the dissipativity condition decides.
///
/// Gains ([Guglielmino 2008] §7.4, Fig. 7.21): the friction damper's normal-force demand is scaled by
/// `b`, the reciprocal of the assumed friction coefficient, so the friction force it yields
/// is `b·μ·f_cancel` — full cancellation when `b = 1/μ` (b = 2.5 for μ = 0.4). Our output
/// is a force, so the law asks for `b·mu·f_cancel` with `mu` the friction coefficient of the
/// actual damper (parameter; b·mu = 1 cancels fully). `z1`, `z2` add velocity feedback:
/// `−z·k_spring·v_rel` (assumption: z in seconds times the spring rate gives a viscous
/// coefficient; the book's Chapter 4 with the exact normalisation is not in the document),
/// `z1` in the cancelling quadrants, `z2` in the other two:
/// - X:   b = 2.5, z1 = 0,   z2 = 0   (pure position feedback, the default)
/// - XV:  b = 2.5, z1 = 0,   z2 = 0.1
/// - XVV: b = 2.5, z1 = 0.1, z2 = 0.1
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Balance {
    pub b: f64,
    pub mu: f64,
    pub z1: f64,
    pub z2: f64,
    pub k_spring: f64,
}

impl Default for Balance {
    fn default() -> Self {
        Balance {
            b: 2.5,
            mu: 0.4,
            z1: 0.0,
            z2: 0.0,
            // Only scales the velocity terms; a car corner spring (assumption).
            k_spring: 20000.0,
        }
    }
}

impl Law for Balance {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_non_negative(&[
            ("b", self.b),
            ("mu", self.mu),
            ("z1", self.z1),
            ("z2", self.z2),
            ("k_spring", self.k_spring),
        ])
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let f_cancel = -s.f_spring;
        let on = f_cancel * s.v_rel < 0.0;
        let force = if on {
            self.b * self.mu * f_cancel - self.z1 * self.k_spring * s.v_rel
        } else {
            -self.z2 * self.k_spring * s.v_rel
        };
        Demand { force, on }
    }
}

controller_fmu!(
    Balance,
    "Balance",
    "Balance logic: cancel the suspension spring force when that is dissipative, position (X) and velocity (XV, XVV) feedback via b, z1, z2, optional chatter removal",
    "Law: balance logic of [Riazian & Zarkandy] eqs. (10)-(13) and of the friction damper study of [Guglielmino 2008] section 7.4 (X, XV, XVV). The on condition is dissipativity (f_cancel*v_rel < 0): the printed condition of [Riazian & Zarkandy] has the opposite sign in our convention and would demand energy. Defaults: b = 2.5 with mu = 0.4 (full cancellation, the study's friction damper), z1 = z2 = 0 (X); XV: z2 = 0.1 s; XVV: z1 = z2 = 0.1 s. Assumed: the velocity terms as -z*k_spring*v_rel with k_spring = 20000 N/m (the study's normalisation is not in the document).",
    [
        V::parameter("b", "", "Closed-loop gain b (dimensionless): the reciprocal of the friction coefficient the law assumes; b*mu = 1 cancels the spring force fully", |m| m.law.b, |m, x| m.law.b = x).min(0.0),
        V::parameter("mu", "", "Friction coefficient (dimensionless) of the damper that realises the demand (b*mu = 1: full cancellation)", |m| m.law.mu, |m, x| m.law.mu = x).min(0.0),
        V::parameter("z1", "s", "Velocity feedback time in the cancelling quadrants (XVV): adds -z1*k_spring*v_rel", |m| m.law.z1, |m, x| m.law.z1 = x).min(0.0),
        V::parameter("z2", "s", "Velocity feedback time in the non-cancelling quadrants (XV, XVV): demand -z2*k_spring*v_rel", |m| m.law.z2, |m, x| m.law.z2 = x).min(0.0),
        V::parameter("k_spring", "N/m", "Suspension spring rate that turns z1, z2 into damping coefficients c = z*k_spring", |m| m.law.k_spring, |m, x| m.law.k_spring = x).min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Hybrid balance for road damage, [Guglielmino 2008] eqs. (7.11)–(7.12):
/// ```text
/// Fc = b_r·(−F_s − m_u·a_wheel) + b_2·F_d   if Fc·v_rel < 0   (damper on)
///      b_3·F_d                              otherwise          (damper off)
/// ```
/// With `F_s = f_spring` (force on the body) the wheel's balance reads
/// `f_tyre_dyn = m_u·a_wheel + f_spring + f_damper`, so `f_damper = −f_spring − m_u·a_wheel`
/// cancels the dynamic tyre force; `b_r` is the cancellation fraction (25–100 %, Fig. 7.45).
/// `F_d = −c_crit·v_rel` is the pseudo-viscous term, `b_2`, `b_3` fractions of the critical
/// passive damping (0.2 per §7.6.4). (7.12) writes `F_sd` in its off branch: a typo for
/// `F_dt`, as in (7.11).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HybridBalance {
    pub b_r: f64,
    pub m_u: f64,
    pub b_2: f64,
    pub b_3: f64,
    pub c_crit: f64,
}

impl Default for HybridBalance {
    fn default() -> Self {
        HybridBalance {
            b_r: 1.0,
            // Table 7.4: drive tractor unsprung mass.
            m_u: 520.0,
            b_2: 0.2,
            b_3: 0.2,
            // Table 7.4 drive-axle damping rate c_r, as the reference "critical passive
            // damping" (the study gives no separate value; set it for your corner).
            // Table 7.4 drive axle: 2·sqrt(k_r·m_sprung); b_2 = 0.2 of it is its c_r = 27627 N·s/m.
            c_crit: 138134.0,
        }
    }
}

impl Law for HybridBalance {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_non_negative(&[
            ("b_r", self.b_r),
            ("m_u", self.m_u),
            ("b_2", self.b_2),
            ("b_3", self.b_3),
            ("c_crit", self.c_crit),
        ])
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let f_d = -self.c_crit * s.v_rel;
        let fc = self.b_r * (-s.f_spring - self.m_u * s.a_wheel) + self.b_2 * f_d;
        if fc * s.v_rel < 0.0 {
            Demand {
                force: fc,
                on: true,
            }
        } else {
            Demand {
                force: self.b_3 * f_d,
                on: false,
            }
        }
    }
}

controller_fmu!(
    HybridBalance,
    "HybridBalance",
    "Hybrid balance for road damage: cancel the dynamic tyre force when that is dissipative, plus a pseudo-viscous term",
    "Law: truck study of [Guglielmino 2008] eqs. (7.11)-(7.12) (the off branch of (7.12) prints F_sd, read as F_dt as in (7.11)). Defaults for its drive axle (Table 7.4): m_u = 520 kg; c_crit = 138134 N.s/m = 2*sqrt(k_s*m_sprung), so b_2 = 0.2 gives the table's passive c_r = 27627 N.s/m; b_2 = b_3 = 0.2 (20 % of critical, section 7.6.4); b_r = 1 (the study varies it from 25 to 100 %). Set m_u and c_crit for your corner.",
    [
        V::parameter("b_r", "", "Fraction (dimensionless, 0..1) of the dynamic tyre force the demand cancels", |m| m.law.b_r, |m, x| m.law.b_r = x).range(0.0, 1.0),
        V::parameter("m_u", "kg", "Unsprung mass of the corner (estimates the tyre force from f_spring and a_wheel)", |m| m.law.m_u, |m, x| m.law.m_u = x).min(0.0),
        V::parameter("b_2", "", "Pseudo-viscous damping while on, as a fraction (dimensionless) of c_crit", |m| m.law.b_2, |m, x| m.law.b_2 = x).min(0.0),
        V::parameter("b_3", "", "Pseudo-viscous damping while off, as a fraction (dimensionless) of c_crit", |m| m.law.b_3, |m, x| m.law.b_3 = x).min(0.0),
        V::parameter("c_crit", "N.s/m", "Critical damping 2*sqrt(k_s*m_sprung) of the corner: force per m/s of v_rel", |m| m.law.c_crit, |m, x| m.law.c_crit = x).min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Fuzzy damping-coefficient controller, [Zamahsari 2010] Table 4.1 (see [`fuzzy::table_4_1`]).
/// Output `f = −c·v_rel` with `c` in `[c_min, c_max]`; "on" when `c` is above mid-range.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Fuzzy {
    pub c_min: f64,
    pub c_max: f64,
    pub v_body_range: f64,
    pub v_rel_range: f64,
}

impl Default for Fuzzy {
    fn default() -> Self {
        Fuzzy {
            c_min: C_MIN_004,
            c_max: C_MAX_004,
            // [Zamahsari 2010] gives no ranges; chosen to cover typical corner velocities.
            v_body_range: 0.3,
            v_rel_range: 0.5,
        }
    }
}

impl Law for Fuzzy {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_c_range(self.c_min, self.c_max)?;
        for (name, r) in [
            ("v_body_range", self.v_body_range),
            ("v_rel_range", self.v_rel_range),
        ] {
            if !is_positive(r) {
                return Err(format!("parameter '{name}' = {r}: must be > 0"));
            }
        }
        Ok(())
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let c = fuzzy::table_4_1(
            s.v_body / self.v_body_range,
            s.v_rel / self.v_rel_range,
            self.c_min,
            self.c_max,
        );
        Demand {
            force: -c * s.v_rel,
            on: c > 0.5 * (self.c_min + self.c_max),
        }
    }
}

controller_fmu!(
    Fuzzy,
    "Fuzzy",
    "Fuzzy damping coefficient from body and relative velocity (9 rules, Mamdani min/max inference, centroid defuzzification)",
    "Rules: [Zamahsari 2010] Table 4.1 (9 rules: Large where both velocities have the same sign, Small where opposite, Medium if either is Zero), Mamdani min/max with exact centroid. Assumed (the thesis gives no ranges): v_body_range = 0.3 m/s, v_rel_range = 0.5 m/s, triangular output sets on [c_min, c_max]. Defaults c_min = 1910, c_max = 11400 N.s/m: the controllable damper of [Ceiling algorithm] Table 2.",
    [
        V::parameter("c_min", "N.s/m", "Damping coefficient of the fuzzy output 'Small': force per m/s of v_rel", |m| m.law.c_min, |m, x| m.law.c_min = x).min(0.0),
        V::parameter("c_max", "N.s/m", "Damping coefficient of the fuzzy output 'Large': force per m/s of v_rel", |m| m.law.c_max, |m, x| m.law.c_max = x).min(0.0),
        V::parameter("v_body_range", "m/s", "Body velocity at which 'Positive'/'Negative' are fully true", |m| m.law.v_body_range, |m, x| m.law.v_body_range = x).min(0.0),
        V::parameter("v_rel_range", "m/s", "Relative velocity at which 'Positive'/'Negative' are fully true", |m| m.law.v_rel_range, |m, x| m.law.v_rel_range = x).min(0.0),
    ]
);

// ---------------------------------------------------------------------------------------
/// Fuzzy variable-structure balance, [Guglielmino 2008] §7.5 eqs. (7.4)–(7.5). The crisp law (7.4)
/// sets the MR current `u = a·|x|` when `x·ẋ ≤ 0`, else 0; (7.5) replaces the switch by a
/// fuzzy weight `u(x, ẋ) ∈ [0, 1]` (Small = 0, Big = 1, see [`fuzzy::vsc_weight`]) and
/// scales by `η·|x|`. The MR force opposes the relative velocity, so the demand is
/// `f = −sign(v_rel)·η·|deflection|·u`: where `u = 1` this is `η·deflection`, the balance
/// force (full cancellation for `η = k`). "On" when `u > 0.5`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FuzzyVsc {
    pub eta: f64,
    pub x_width: f64,
    pub v_width: f64,
}

impl Default for FuzzyVsc {
    fn default() -> Self {
        FuzzyVsc {
            // A car corner spring rate (assumption); set to the spring rate to cancel fully.
            eta: 20000.0,
            // Fig. 7.35 (not extracted): widths of the neg/pos ramps (assumption).
            x_width: 0.01,
            v_width: 0.05,
        }
    }
}

impl Law for FuzzyVsc {
    const STATELESS: bool = true;
    fn check(&self) -> Result<(), String> {
        check_non_negative(&[("eta", self.eta)])?;
        for (name, r) in [("x_width", self.x_width), ("v_width", self.v_width)] {
            if !is_positive(r) {
                return Err(format!("parameter '{name}' = {r}: must be > 0"));
            }
        }
        Ok(())
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        let u = fuzzy::vsc_weight(s.deflection / self.x_width, s.v_rel / self.v_width);
        let sign = if s.v_rel > 0.0 {
            1.0
        } else if s.v_rel < 0.0 {
            -1.0
        } else {
            0.0
        };
        Demand {
            force: -sign * self.eta * s.deflection.abs() * u,
            on: u > 0.5,
        }
    }
}

controller_fmu!(
    FuzzyVsc,
    "FuzzyVSC",
    "Fuzzy variable-structure balance: spring-like demand -sign(v_rel)*eta*|deflection|*u, u from fuzzy rules on deflection and v_rel",
    "Law: seat study of [Guglielmino 2008] section 7.5, eqs. (7.4)-(7.5); its membership figure and rule table are not in the document, so the ramps (x_width = 0.01 m, v_width = 0.05 m/s) and rules (rebuilt from the crisp law 7.4) are assumptions. eta = 20000 N/m: full balance for a 20 kN/m spring.",
    [
        V::parameter(
            "eta",
            "N/m",
            "Gain eta: demand per metre of deflection (of the order of the suspension spring rate)",
            |m| m.law.eta,
            |m, x| m.law.eta = x
        )
        .min(0.0),
        V::parameter(
            "x_width",
            "m",
            "Deflection at which the fuzzy sets negative/positive are fully true",
            |m| m.law.x_width,
            |m, x| m.law.x_width = x
        )
        .min(0.0),
        V::parameter(
            "v_width",
            "m/s",
            "Relative velocity at which the fuzzy sets negative/positive are fully true",
            |m| m.law.v_width,
            |m, x| m.law.v_width = x
        )
        .min(0.0),
    ]
);
