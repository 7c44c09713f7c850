//! ISO 8608 road by the first-order forming filter of [Ceiling algorithm], eq. (3).
//!
//! The paper writes `q̇(t) = 2π n0 √Gq(n0) · v · w(t) − 2π v f0 · q(t)`. Two things in that
//! line are garbled and are rebuilt here from the physics:
//!
//! * **`v` under the root.** Dimensions: `n0 √(Gq v)` is m/s^½ and white noise is s^-½, so
//!   `q̇` is m/s only with `√(Gq(n0)·v)`; this is also the form of the usual reference
//!   (e.g. Liu et al.; Sun & Chen: `q̇ = −2π n00 v q + 2π n0 √(Gq(n0) v) w`).
//! * **`f0`.** It multiplies `v`, so it is a SPATIAL cut-off `n_c` [cycles/m] (commonly
//!   0.011 cycles/m, the ISO 8608 lower band limit); `2π v n_c` is then the corner in rad/s.
//!   We take it from the same `n_min` parameter that bounds the harmonic roads.
//!
//! With `a = 2π n_c v`, `b = 2π n0 √(Gd(n0) v)` and `w` Gaussian white noise of one-sided
//! PSD 1 (i.e. `E[w(t)w(t+τ)] = δ(τ)/2`, the convention under which the filter output has
//! one-sided PSD `b²/((2πf)² + a²)` → `Gd(n0)·n0²·v/f²` = the ISO PSD converted to time
//! above the corner), `q` is an Ornstein–Uhlenbeck process with stationary variance
//!
//! ```text
//! σ² = b²/(4a) = π n0² Gd(n0) / (2 n_c)        (independent of v: the same road in distance)
//! ```
//!
//! **Exact discretization** (any `h`, variable steps): `q(t+h) = φ q(t) + σ √(1−φ²) ξ`,
//! `φ = e^{−a h}`, `ξ ~ N(0,1)` — the transition law of the OU process itself, so the
//! statistics do not depend on the step size.
//!
//! **Derivative output.** An OU path has no derivative; what we output is the filter's
//! state derivative, eq. (3), `q̇ = −a q + b w̄`, with `w̄` the noise value that, held over the
//! step just taken, carries `q(t)` exactly to `q(t+h)` (the zero-order-hold reading of the
//! white noise that a fixed-step solver of eq. (3) would use). Solving for `w̄` gives
//! `q̇(t+h) = a φ (q(t+h) − q(t)) / (1 − φ)`, which tends to the backward difference
//! `(q(t+h) − q(t))/h` for `a h → 0`. It is consistent with `z_road` step by step (a plant
//! integrating `dz_road` over the step it was held gets the road's increment to O(a h)),
//! but it is not smooth: do not expect a central difference of `z_road` to match it.
//!
//! **Tiny steps.** That noise value has variance ∝ 1/h, so on a step far below any the
//! road is meant for (a master's ~1e-12 s last step before stopTime) the formula would
//! return thousands of m/s. White noise is not resolved below [`NOISE_RESOLUTION`]: on a
//! shorter step the held noise value is the one that carries `q` by its increment over
//! that resolution, `q̇ = a φ_r (q(t+h) − q(t)) / (1 − φ_r)` with `φ_r = e^{−a·max(h, r)}`.
//! Steps of `r` and longer (1 ms in every reference system) are unchanged; below, `q̇`
//! stays of the size it has at `h = r` and tends to 0 with the (tiny) increment.

use crate::rng::{SplitMix64, STREAM_FILTER};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FormingFilter {
    /// Pole `a = 2π n_c v` [1/s].
    pub a: f64,
    /// Input gain `b = 2π n0 √(Gd(n0) v)` [m/s^½].
    pub b: f64,
    /// Stationary standard deviation σ [m].
    pub sigma: f64,
    /// Current state q [m] and its derivative [m/s].
    pub q: f64,
    pub dq: f64,
    rng: SplitMix64,
}

/// Shortest time over which the forming filter's white noise is resolved in `dq` [s].
pub const NOISE_RESOLUTION: f64 = 1e-4;

/// ISO 8608 reference spatial frequency n0 [cycles/m].
pub const N0: f64 = 0.1;

impl FormingFilter {
    /// `gd_n0` [m³], cut-off `n_c` [cycles/m] (> 0), `speed` [m/s] (≥ 0). Starts at rest,
    /// `q = 0` (so the road starts level with the lead-in; the variance then builds up with
    /// time constant `1/(2a)`, i.e. over the first ≈ 1/(2π n_c) m ≈ 15 m of road).
    pub fn new(gd_n0: f64, n_c: f64, speed: f64, seed: i32) -> Self {
        let a = TAU * n_c * speed;
        let b = TAU * N0 * (gd_n0 * speed).sqrt();
        FormingFilter {
            a,
            b,
            sigma: Self::stationary_variance(gd_n0, n_c).sqrt(),
            q: 0.0,
            dq: 0.0,
            rng: SplitMix64::new(seed, STREAM_FILTER),
        }
    }

    /// Closed form σ² = π n0² Gd(n0) / (2 n_c) of the stationary filter output.
    pub fn stationary_variance(gd_n0: f64, n_c: f64) -> f64 {
        PI * N0 * N0 * gd_n0 / (2.0 * n_c)
    }

    /// Advance by `h` ≥ 0 seconds of road (exact OU transition). No allocation.
    pub fn step(&mut self, h: f64) {
        if h <= 0.0 || self.a == 0.0 {
            // Standing still: the road under the wheel does not change.
            self.dq = 0.0;
            return;
        }
        let one_minus_phi = -(-self.a * h).exp_m1(); // 1 − e^{−ah} without cancellation
        let phi = 1.0 - one_minus_phi;
        let one_minus_phi2 = -(-2.0 * self.a * h).exp_m1();
        let q0 = self.q;
        let q1 = phi * q0 + self.sigma * one_minus_phi2.sqrt() * self.rng.gaussian();
        self.q = q1;
        self.dq = if h >= NOISE_RESOLUTION {
            self.a * phi * (q1 - q0) / one_minus_phi
        } else {
            let one_minus_phi_r = -(-self.a * NOISE_RESOLUTION).exp_m1();
            self.a * (1.0 - one_minus_phi_r) * (q1 - q0) / one_minus_phi_r
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stationary variance matches the closed form, for fixed small, fixed large and
    /// random variable steps (the exact discretization makes it step-size independent).
    #[test]
    fn stationary_variance_matches_closed_form() {
        let gd = 64e-6; // class B
        let n_c = 0.011;
        let v = 20.0;
        let var = FormingFilter::stationary_variance(gd, n_c);
        // σ² = π·0.01·64e-6/(0.022) = 9.139e-5 m² (σ = 9.56 mm)
        assert!((var - PI * 0.01 * 64e-6 / 0.022).abs() < 1e-18);
        let mut step_rng = SplitMix64::new(99, 0);
        for (case, h_fixed) in [
            ("h=1ms", Some(1e-3)),
            ("h=0.5s", Some(0.5)),
            ("variable", None),
        ] {
            let mut f = FormingFilter::new(gd, n_c, v, 11);
            // the closed form is that of the continuous filter of eq. (3): b²/(4a)
            assert!((f.b * f.b / (4.0 * f.a) - var).abs() < 1e-12 * var);
            // time constant of q: 1/a = 0.72 s; simulate ≫ that and skip the transient.
            let t_end = 6000.0;
            let (mut t, mut s2, mut tw) = (0.0, 0.0, 0.0);
            while t < t_end {
                let h = h_fixed.unwrap_or_else(|| 1e-4 + 0.2 * step_rng.uniform());
                f.step(h);
                t += h;
                if t > 20.0 {
                    // time-weighted (variable steps): each sample stands for its step
                    s2 += f.q * f.q * h;
                    tw += h;
                }
            }
            let est = s2 / tw;
            assert!(
                ((est - var) / var).abs() < 0.08,
                "{case}: variance {est:e} vs closed form {var:e}"
            );
        }
    }

    /// One-step correlation of the exact discretization is e^{−a h}.
    #[test]
    fn lag_correlation_is_exponential() {
        let mut f = FormingFilter::new(256e-6, 0.011, 10.0, 4);
        let h = 0.05;
        for _ in 0..1000 {
            f.step(h);
        }
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for _ in 0..400_000 {
            let q0 = f.q;
            f.step(h);
            sxy += q0 * f.q;
            sxx += q0 * q0;
        }
        let rho = sxy / sxx;
        let expect = (-f.a * h).exp();
        assert!((rho - expect).abs() < 0.01, "rho {rho} vs {expect}");
    }

    /// The derivative output is the eq. (3) state derivative with the held-equivalent noise:
    /// integrating `q̇ = −a q + b w̄` over the step from q(t) lands on q(t+h).
    #[test]
    fn derivative_is_the_state_derivative_with_held_noise() {
        let mut f = FormingFilter::new(64e-6, 0.011, 20.0, 8);
        let h = 2e-3;
        for _ in 0..100 {
            let q0 = f.q;
            f.step(h);
            // w̄ from the output derivative: q̇(t+h) = −a q1 + b w̄
            let w_bar = (f.dq + f.a * f.q) / f.b;
            // exact solution of q̇ = −a q + b w̄ from q0 over h
            let phi = (-f.a * h).exp();
            let q1 = phi * q0 + (1.0 - phi) * f.b * w_bar / f.a;
            assert!((q1 - f.q).abs() < 1e-12, "{q1} vs {}", f.q);
            // and w̄ has the variance of white noise of one-sided PSD 1 held over h, ≈ 1/(2h)
        }
        let mut s2 = 0.0;
        let n = 100_000;
        for _ in 0..n {
            f.step(h);
            let w_bar = (f.dq + f.a * f.q) / f.b;
            s2 += w_bar * w_bar;
        }
        let var_w = s2 / n as f64;
        assert!(
            (var_w * 2.0 * h - 1.0).abs() < 0.03,
            "held noise variance·2h = {}",
            var_w * 2.0 * h
        );
    }

    #[test]
    fn standing_still_is_a_fixed_road() {
        let mut f = FormingFilter::new(64e-6, 0.011, 0.0, 1);
        f.step(0.1);
        assert_eq!((f.q, f.dq), (0.0, 0.0));
    }
}
