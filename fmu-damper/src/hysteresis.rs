//! Exact solution of the Bouc–Wen hysteresis equation for the exponent n = 2.
//!
//! Bouc–Wen is rate independent: `ż = −γ|u̇| z|z| − β u̇ z² + A u̇` (n = 2) is, per unit of the
//! displacement `u` that drives it,
//!
//! `dz/du = A − (β + γ·sgn(z·du)) · z²`,
//!
//! a Riccati equation with constant coefficients on each branch. Along a monotone stroke
//! `du` it has closed forms:
//!
//! - loading (`z·du ≥ 0`), `c = β + γ > 0`: `z = z∞·tanh(k·u + C)` with `z∞ = √(A/c)`,
//!   `k = √(A·c)`, i.e. by the addition theorem the Möbius map
//!   `z = (z0 + z∞·T) / (1 + z0·T/z∞)`, `T = tanh(k·du)`;
//! - unloading (`z·du < 0`), `c' = γ − β ≥ 0`: `dz/du = A + c'·z²`, so `z = z0 + A·du` when
//!   β = γ (Spencer et al.'s published parameters) and `z = (z0 + q·T)/(1 − z0·T/q)`,
//!   `T = tan(k'·du)`, `q = √(A/c')`, `k' = √(A·c')` otherwise, until `z` reaches 0 (after
//!   `|du| = atan(|z0|/q)/k'`, or `|z0|/A`); from there on the stroke is loading again.
//!
//! Why: the published Spencer model (γ = β = 363 cm⁻²) relaxes `z` by ~13 e-folds per
//! millisecond at 0.14 m/s, so an explicit integrator of `ż` in time needs dozens of
//! sub-steps per step; followed exactly in `u`, the hysteresis adds no stiffness at all.

/// Relative distance from `z∞` within which a loading stroke leaves `z` as it is.
const SATURATED: f64 = 4.0 * f64::EPSILON;

/// The Bouc–Wen map `z0 → z` over a monotone stroke `du`, for n = 2.
#[derive(Debug, Clone, Copy)]
pub struct Hysteresis {
    a: f64,
    inv_a: f64,
    /// Loading branch: limit `z∞ = √(A/(β+γ))`, its inverse, and rate `k = √(A(β+γ))`.
    z_limit: f64,
    inv_z_limit: f64,
    k_load: f64,
    /// Unloading branch (`c' = γ − β`): `q = √(A/c')`, `k' = √(A·c')` (k' = 0: linear).
    q_unload: f64,
    k_unload: f64,
}

impl Hysteresis {
    /// For `A > 0`, `β + γ > 0`, `γ ≥ |β|` (what [`crate::mr`] checks at initialization).
    pub fn new(a: f64, beta: f64, gamma: f64) -> Self {
        let c_load = beta + gamma;
        let c_unload = (gamma - beta).max(0.0);
        let z_limit = (a / c_load).sqrt();
        Hysteresis {
            a,
            inv_a: 1.0 / a,
            z_limit,
            inv_z_limit: 1.0 / z_limit,
            k_load: (a * c_load).sqrt(),
            q_unload: if c_unload > 0.0 {
                (a / c_unload).sqrt()
            } else {
                f64::INFINITY
            },
            k_unload: (a * c_unload).sqrt(),
        }
    }

    /// `z` after the stroke `du` from `z0` (the stroke taken as monotone).
    #[inline]
    pub fn advance(&self, z0: f64, du: f64) -> f64 {
        if z0 * du >= 0.0 {
            return self.load(z0, du);
        }
        if self.k_unload == 0.0 {
            // linear unloading; past zero, what it overshoots is the loading stroke's A·du
            let z = z0 + self.a * du;
            return if z * z0 >= 0.0 {
                z
            } else {
                self.load(0.0, z * self.inv_a)
            };
        }
        let reach = self.unloading_reach(z0);
        if du.abs() <= reach {
            self.unload(z0, du)
        } else {
            // through zero: the rest of the stroke loads from z = 0
            self.load(0.0, du - reach.copysign(du))
        }
    }

    /// Largest `|dz/du|` on any branch for `|z| ≤ z∞`: `A` on loading and on linear
    /// unloading, `A(1 + c'·z∞²) = 2Aγ/(β+γ)` at the start of a tan-form unloading.
    pub fn max_slope(a: f64, beta: f64, gamma: f64) -> f64 {
        a * (2.0 * gamma / (beta + gamma)).max(1.0)
    }

    /// `dz/du` at `z` on a stroke in the direction of `du` (its sign only): `A − (β+γ)·z²`
    /// loading (`z·du ≥ 0`, never below 0, and 0 where [`Self::advance`] keeps a saturated
    /// `z`), `A + (γ−β)·z²` unloading.
    #[inline]
    pub fn slope(&self, z: f64, du: f64) -> f64 {
        let z2 = z * z;
        if z * du >= 0.0 {
            if self.z_limit - z.abs() <= SATURATED * self.z_limit {
                return 0.0; // where `load` keeps z
            }
            (self.a - self.a * z2 * self.inv_z_limit * self.inv_z_limit).max(0.0)
        } else {
            self.a + self.k_unload * self.k_unload * self.inv_a * z2
        }
    }

    /// `k = √(A(β+γ))`: `1/k` is the width of the knee in the stroke, the scale on which
    /// `z` saturates.
    pub fn knee_rate(&self) -> f64 {
        self.k_load
    }

    /// The value `z` settles to on a long stroke, `√(A/(β+γ))`.
    pub fn limit(&self) -> f64 {
        self.z_limit
    }

    /// Loading: `(z0 + z∞·T)/(1 + z0·T/z∞)` with `T = tanh(k·du) = s·(1 − e)/(1 + e)`,
    /// `e = exp(−2k|du|)`, `s = sgn du`, multiplied through by `1 + e`: one `exp` and one
    /// division (this is on the integrator's critical path, four times per sub-step).
    #[inline]
    fn load(&self, z0: f64, du: f64) -> f64 {
        // Saturated: `±z∞` is the fixed point of the loading map, and from within a few
        // units in the last place of it a stroke moves `z` by less than that distance
        // (`z∞ − z` shrinks by `e ≤ 1` per stroke). Keeping `z0` is exact to rounding and
        // spares the `exp` and the division on most of a long stroke.
        if du == 0.0 || self.z_limit - z0.abs() <= SATURATED * self.z_limit {
            return z0;
        }
        let e = (-2.0 * self.k_load * du.abs()).exp();
        let t = (1.0 - e).copysign(du); // (1 + e)·T
                                        // z0 and t have the same sign (or z0 = 0): the denominator is >= 1 + e > 0
        (z0 * (1.0 + e) + self.z_limit * t) / ((1.0 + e) + z0 * t * self.inv_z_limit)
    }

    /// `|du|` of tan-form unloading that brings `z0` to 0.
    #[inline]
    fn unloading_reach(&self, z0: f64) -> f64 {
        (z0.abs() / self.q_unload).atan() / self.k_unload
    }

    /// Tan-form unloading by `du` (opposite sign to `z0`, `|du|` at most the reach).
    #[inline]
    fn unload(&self, z0: f64, du: f64) -> f64 {
        let t = (self.k_unload * du).tan();
        // z0·t < 0: the denominator is >= 1; |k'·du| < π/2 by the reach
        (z0 + self.q_unload * t) / (1.0 - z0 * t / self.q_unload)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::Rng;

    /// `dz/du` of the Bouc–Wen equation, n = 2, moving in direction `sign`.
    fn slope(z: f64, sign: f64, a: f64, beta: f64, gamma: f64) -> f64 {
        a - (beta + gamma * (z * sign).signum()) * z * z
    }

    /// Fine RK4 in `u` of the Bouc–Wen equation itself (the branch re-chosen at every
    /// sub-step), the reference for the closed form.
    fn reference(z0: f64, du: f64, a: f64, beta: f64, gamma: f64) -> f64 {
        let n = 20_000;
        let d = du / n as f64;
        let sign = du.signum();
        let f = |z: f64| slope(z, sign, a, beta, gamma);
        let mut z = z0;
        for _ in 0..n {
            let k1 = f(z);
            let k2 = f(z + 0.5 * d * k1);
            let k3 = f(z + 0.5 * d * k2);
            let k4 = f(z + d * k3);
            z += d / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        z
    }

    #[test]
    fn closed_form_matches_fine_integration_on_every_branch() {
        let mut rng = Rng(363);
        // Spencer's published β = γ (linear unloading), β < γ (tan unloading), β < 0
        for (a, beta, gamma) in [
            (301.0, 3.63e6, 3.63e6),
            (301.0, 1.0e6, 3.63e6),
            (220.0, 22.0, 32000.0),
            (50.0, -2.0e5, 3.0e5),
        ] {
            let h = Hysteresis::new(a, beta, gamma);
            let zl = h.limit();
            let mut worst: f64 = 0.0;
            for _ in 0..200 {
                let z0 = rng.uniform(-zl, zl);
                // strokes from a small part of the knee to several knee widths
                let du = rng.uniform(-6.0, 6.0) * zl / a;
                let (exact, fine) = (h.advance(z0, du), reference(z0, du, a, beta, gamma));
                worst = worst.max((exact - fine).abs() / zl);
            }
            // the reference's own error at the zero crossing (one kinked sub-step) dominates
            assert!(
                worst < 1e-9,
                "A {a} beta {beta} gamma {gamma}: {worst:e} of z_limit"
            );
        }
    }

    #[test]
    fn strokes_compose_and_saturate() {
        let h = Hysteresis::new(301.0, 3.63e6, 3.63e6);
        let zl = h.limit();
        let mut rng = Rng(1997);
        for _ in 0..500 {
            let z0 = rng.uniform(-zl, zl);
            let (d1, d2) = (
                rng.uniform(0.0, 3.0) * zl / 301.0,
                rng.uniform(0.0, 3.0) * zl / 301.0,
            );
            for s in [1.0, -1.0] {
                // one monotone stroke in two parts is the same stroke
                let two = h.advance(h.advance(z0, s * d1), s * d2);
                let one = h.advance(z0, s * (d1 + d2));
                assert!((two - one).abs() < 1e-12 * zl, "{two} vs {one}");
            }
        }
        // a long stroke settles at ±z∞ and never passes it
        assert!((h.advance(-zl, 1.0) - zl).abs() < 1e-15);
        assert!((h.advance(0.3 * zl, -1.0) + zl).abs() < 1e-15);
        assert_eq!(h.advance(0.5 * zl, 0.0), 0.5 * zl);
        // saturated: the limit is a fixed point, kept exactly, and so is z within rounding
        // of it; a hair further below (δ = 1 − z/z∞ = 1e-9), z moves toward the limit and
        // never past it, δ shrinking by e^(−2k·du) (1 − tanh w ≈ 2e^(−2w); the fine
        // reference cannot tell: its increments are a few units in the last place of z)
        let k = (301.0f64 * 2.0 * 3.63e6).sqrt();
        for s in [1.0, -1.0] {
            assert_eq!(h.advance(s * zl, s * 1e-3), s * zl);
            let z0 = s * zl * (1.0 - 2.0 * f64::EPSILON);
            assert_eq!(h.advance(z0, s * 1e-3), z0);
            let z0 = s * zl * (1.0 - 1e-9);
            let moved = h.advance(z0, s * 1e-5);
            let shrink = (1.0 - moved / (s * zl)) / (1e-9 * (-2.0 * k * 1e-5).exp());
            assert!((shrink - 1.0).abs() < 1e-5, "{shrink}");
            assert!(s * (moved - z0) > 0.0 && s * (s * zl - moved) >= 0.0);
        }
        assert_eq!(Hysteresis::max_slope(301.0, 3.63e6, 3.63e6), 301.0);
        let tan = Hysteresis::new(301.0, 1.0e6, 3.63e6);
        let steepest = slope(tan.limit(), -1.0, 301.0, 1.0e6, 3.63e6);
        let bound = Hysteresis::max_slope(301.0, 1.0e6, 3.63e6);
        assert!((bound - steepest).abs() < 1e-9 * steepest);
    }
}
