//! Random profiles by harmonic superposition (the "random harmonic superposition method"
//! listed in [Ceiling algorithm] §2.1):
//!
//! ```text
//! r(s) = Σ_i A_i · sin(2π f_i s + φ_i),   A_i = sqrt(2 · ∫_{bin i} G(f) df)
//! ```
//!
//! `s` is distance [m] with `f` in cycles/m (ISO 8608, Wong) or time [s] with `f` in Hz
//! (band-limited noise). `G` is a ONE-SIDED power spectral density, so a harmonic of
//! amplitude `A` carries the variance `A²/2` = the PSD integrated over its bin: the
//! variance of the generated profile equals `∫ G` over the band exactly, for any number of
//! harmonics ("exact harmonic bookkeeping").
//!
//! Frequencies: the band is cut into `N` bins (geometric bins for the power-law road PSDs,
//! which keeps the same number of harmonics in every octave; equal bins for the flat noise
//! PSD), and each harmonic sits at a uniformly random position inside its bin. The jitter
//! makes the sum aperiodic (equally spaced lines would repeat after 1/Δf). Phases are
//! uniform in [0, 2π). Everything comes from the seed, in `new`, so evaluation is a pure
//! function of `s` (no state): two wheels with the same seed see the same road, the rear one
//! delayed by exactly its extra offset.

use crate::rng::SplitMix64;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// How the band is cut into bins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spacing {
    Geometric,
    Linear,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct Harmonics {
    /// Frequency f_i [cycles per unit of s].
    freq: Vec<f64>,
    amp: Vec<f64>,
    /// `A_i · 2π f_i`, the amplitude of the derivative term.
    amp_omega: Vec<f64>,
    /// Phase φ_i / 2π in turns, in [0, 1).
    phase: Vec<f64>,
}

/// `(sin 2πa, cos 2πa)` for an angle `a` in TURNS, in plain IEEE arithmetic.
///
/// Why not `(TAU * a).sin_cos()`: (1) speed — the road sums 400 (default) to 1000s of harmonics per step, and
/// libm's `sin_cos` is ~12 ns a call, this ~7–8 ns (bench example); (2) bit-identical
/// results of the per-step kernel on every platform (libm implementations differ in the
/// last bit, this is add/multiply only, and Rust never contracts them into FMAs); (3) the range reduction is
/// EXACT in turns: `a − round(a)` has no rounding error, unlike reducing `2πa` by 2π.
///
/// Reduction to the nearest quarter turn `n` (`4a − n` exact, |θ| ≤ π/4) and Taylor
/// polynomials to θ¹⁵ / θ¹⁶ (truncation < 5e-17 at π/4), then the quadrant rotation.
#[inline(always)]
pub fn sin_cos_turns(a: f64) -> (f64, f64) {
    // Round to nearest (ties even) by the 1.5·2^52 trick: valid for |4a| < 2^51, i.e. any
    // road shorter than ~10^14 m; needs no SSE4.1 `roundsd` nor a libm call.
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    let a4 = 4.0 * a;
    let shifted = a4 + MAGIC;
    let n = shifted - MAGIC;
    let t = (a4 - n) * std::f64::consts::FRAC_PI_2; // θ in [−π/4, π/4]
    let z = t * t;
    let s = t
        * (1.0
            + z * (-1.0 / 6.0
                + z * (1.0 / 120.0
                    + z * (-1.0 / 5040.0
                        + z * (1.0 / 362_880.0
                            + z * (-1.0 / 39_916_800.0
                                + z * (1.0 / 6_227_020_800.0
                                    + z * (-1.0 / 1_307_674_368_000.0))))))));
    let c = 1.0
        + z * (-0.5
            + z * (1.0 / 24.0
                + z * (-1.0 / 720.0
                    + z * (1.0 / 40_320.0
                        + z * (-1.0 / 3_628_800.0
                            + z * (1.0 / 479_001_600.0
                                + z * (-1.0 / 87_178_291_200.0
                                    + z * (1.0 / 20_922_789_888_000.0))))))));
    // Quadrant rotation, branch-free (random quadrants would mispredict half the time):
    // q = 0: (s, c), 1: (c, −s), 2: (−s, −c), 3: (−c, s), by bit selects and sign flips,
    // which are exact.
    // n mod 4 from the low mantissa bits of n + 1.5·2^52 (ulp 1; 2^51 ≡ 0 mod 4; two's
    // complement for n < 0): no float-to-int conversion.
    let q = shifted.to_bits() & 3;
    let odd = (q & 1).wrapping_neg(); // all ones if q is odd
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = ((sb & !odd) | (cb & odd)) ^ ((q >> 1) << 63);
    let cos_bits = ((cb & !odd) | (sb & odd)) ^ (((q ^ (q >> 1)) & 1) << 63);
    (f64::from_bits(sin_bits), f64::from_bits(cos_bits))
}

impl Harmonics {
    /// `n` harmonics over `[f_lo, f_hi]`; `band_power(a, b)` = ∫_a^b G(f) df.
    pub fn new(
        f_lo: f64,
        f_hi: f64,
        n: usize,
        spacing: Spacing,
        band_power: impl Fn(f64, f64) -> f64,
        rng: &mut SplitMix64,
    ) -> Self {
        let edge = |j: usize| match spacing {
            Spacing::Geometric => f_lo * (f_hi / f_lo).powf(j as f64 / n as f64),
            Spacing::Linear => f_lo + (f_hi - f_lo) * (j as f64 / n as f64),
        };
        let mut h = Harmonics {
            freq: Vec::with_capacity(n),
            amp: Vec::with_capacity(n),
            amp_omega: Vec::with_capacity(n),
            phase: Vec::with_capacity(n),
        };
        let mut lo = edge(0);
        for j in 0..n {
            // The last edge is f_hi exactly, not f_lo·(f_hi/f_lo)^1 with its round-off.
            let hi = if j + 1 == n { f_hi } else { edge(j + 1) };
            let f = lo + (hi - lo) * rng.uniform();
            let a = (2.0 * band_power(lo, hi)).sqrt();
            h.freq.push(f);
            h.amp.push(a);
            h.amp_omega.push(a * TAU * f);
            h.phase.push(rng.uniform());
            lo = hi;
        }
        h
    }

    pub fn len(&self) -> usize {
        self.freq.len()
    }

    pub fn is_empty(&self) -> bool {
        self.freq.is_empty()
    }

    /// Variance of the profile = Σ A_i²/2 (= ∫ G over the band).
    pub fn variance(&self) -> f64 {
        self.amp.iter().map(|a| 0.5 * a * a).sum()
    }

    /// Frequencies f_i [1/unit of s] and amplitudes A_i, for tests and documentation.
    pub fn lines(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.freq.iter().copied().zip(self.amp.iter().copied())
    }

    /// `(r(s), dr/ds)`, both analytic. No allocation.
    #[inline]
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let mut z = 0.0;
        let mut dz = 0.0;
        // Four independent partial sums: breaks the add-latency chain so that the
        // harmonics overlap in the pipeline (the compiler does not vectorize this for the
        // x86-64 baseline; tried). The summation order is fixed: still deterministic.
        const L: usize = 4;
        let n = self.freq.len();
        let m = n - n % L;
        let (mut zs, mut dzs) = ([0.0; L], [0.0; L]);
        let chunks = self.freq[..m]
            .chunks_exact(L)
            .zip(self.phase[..m].chunks_exact(L))
            .zip(self.amp[..m].chunks_exact(L))
            .zip(self.amp_omega[..m].chunks_exact(L));
        for (((f, p), a), aw) in chunks {
            for j in 0..L {
                let (sn, cs) = sin_cos_turns(f[j] * s + p[j]);
                zs[j] += a[j] * sn;
                dzs[j] += aw[j] * cs;
            }
        }
        for i in m..n {
            let (sn, cs) = sin_cos_turns(self.freq[i] * s + self.phase[i]);
            z += self.amp[i] * sn;
            dz += self.amp_omega[i] * cs;
        }
        z += (zs[0] + zs[1]) + (zs[2] + zs[3]);
        dz += (dzs[0] + dzs[1]) + (dzs[2] + dzs[3]);
        (z, dz)
    }
}

/// ∫_a^b C·f^(−w) df, exact (the power-law PSDs of ISO 8608 and Wong).
pub fn power_law_band(c: f64, w: f64, a: f64, b: f64) -> f64 {
    if (w - 1.0).abs() < 1e-12 {
        c * (b / a).ln()
    } else {
        let e = 1.0 - w;
        c * (b.powf(e) - a.powf(e)) / e
    }
}

/// Half-cosine fade-in `(1 − cos(π s/L))/2` over `[0, L]` and its derivative: C¹, 0 at
/// s = 0 (the road starts level with the flat lead-in), 1 from `L` on. `L = 0`: no fade.
#[inline]
pub fn fade_in(s: f64, len: f64) -> (f64, f64) {
    if s >= len {
        (1.0, 0.0)
    } else if s <= 0.0 {
        (0.0, 0.0)
    } else {
        let u = std::f64::consts::PI * s / len;
        (
            0.5 * (1.0 - u.cos()),
            0.5 * std::f64::consts::PI / len * u.sin(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::STREAM_SPATIAL;

    #[test]
    fn sin_cos_turns_matches_libm() {
        let mut rng = SplitMix64::new(1, 0);
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            // small arguments (where 2πa is exact enough to compare) and the quadrant
            // boundaries exactly
            let a = if k < 64 {
                k as f64 / 8.0 - 4.0
            } else {
                8.0 * rng.uniform() - 4.0
            };
            let (s, c) = sin_cos_turns(a);
            let (se, ce) = (TAU * a).sin_cos();
            worst = worst.max((s - se).abs()).max((c - ce).abs());
        }
        assert!(worst < 4e-15, "worst {worst:e}");
        // exact values at the quarter turns, large arguments reduce exactly
        assert_eq!(sin_cos_turns(0.0), (0.0, 1.0));
        assert_eq!(sin_cos_turns(0.25), (1.0, 0.0));
        assert_eq!(sin_cos_turns(-0.5), (-0.0, -1.0));
        assert_eq!(sin_cos_turns(1e6 + 0.75), (-1.0, 0.0));
        let (s, c) = sin_cos_turns(123_456.125);
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!((s - r).abs() < 2e-16 && (c - r).abs() < 2e-16);
    }

    #[test]
    fn band_power_closed_forms() {
        // ∫ n^-2 from 0.1 to 0.2 = 1/0.1 - 1/0.2 = 5
        assert!((power_law_band(1.0, 2.0, 0.1, 0.2) - 5.0).abs() < 1e-12);
        assert!((power_law_band(3.0, 1.0, 1.0, std::f64::consts::E) - 3.0).abs() < 1e-12);
        assert!((power_law_band(2.0, 0.0, 1.0, 4.0) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn bookkeeping_variance_is_the_band_integral() {
        let mut rng = SplitMix64::new(3, STREAM_SPATIAL);
        let g = |a, b| power_law_band(64e-6 * 0.01, 2.0, a, b);
        for n in [1, 7, 100, 1000] {
            let h = Harmonics::new(0.011, 10.0, n, Spacing::Geometric, g, &mut rng);
            let exact = g(0.011, 10.0);
            assert!(((h.variance() - exact) / exact).abs() < 1e-12, "n={n}");
            for (f, _) in h.lines() {
                assert!((0.011..=10.0).contains(&f));
            }
        }
    }

    #[test]
    fn derivative_matches_central_difference() {
        let mut rng = SplitMix64::new(5, STREAM_SPATIAL);
        let h = Harmonics::new(
            0.05,
            5.0,
            50,
            Spacing::Geometric,
            |a, b| power_law_band(1e-6, 2.0, a, b),
            &mut rng,
        );
        let d = 1e-6;
        for k in 0..200 {
            let s = 0.37 * k as f64;
            let fd = (h.eval(s + d).0 - h.eval(s - d).0) / (2.0 * d);
            let dz = h.eval(s).1;
            assert!(
                (fd - dz).abs() < 1e-6 * (1.0 + dz.abs()),
                "s={s}: {fd} vs {dz}"
            );
        }
    }

    #[test]
    fn fade_is_c1() {
        let l = 4.0;
        assert_eq!(fade_in(0.0, l), (0.0, 0.0));
        assert_eq!(fade_in(l, l), (1.0, 0.0));
        assert_eq!(fade_in(3.0, 0.0), (1.0, 0.0));
        let (w, dw) = fade_in(l / 2.0, l);
        assert!((w - 0.5).abs() < 1e-15);
        assert!((dw - std::f64::consts::PI / (2.0 * l)).abs() < 1e-15);
        let d = 1e-6;
        for s in [0.1, 1.0, 2.5, 3.9] {
            let fd = (fade_in(s + d, l).0 - fade_in(s - d, l).0) / (2.0 * d);
            assert!((fd - fade_in(s, l).1).abs() < 1e-8);
        }
    }
}
