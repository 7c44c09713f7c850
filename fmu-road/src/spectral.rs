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
    /// `f_i` split into two halves of 26 bits (Veltkamp), for the exact product `f_i·s`.
    freq_hi: Vec<f64>,
    freq_lo: Vec<f64>,
    amp: Vec<f64>,
    /// `A_i · 2π f_i`, the amplitude of the derivative term.
    amp_omega: Vec<f64>,
    /// `A_i · (2π f_i)²`, the amplitude of the second derivative (the recurrence's
    /// correction for a position a few ulps off its grid).
    amp_omega2: Vec<f64>,
    /// Phase φ_i / 2π in turns, in [0, 1).
    phase: Vec<f64>,
    /// `r(0)` by the direct sum: the value the road holds over its lead-in (`s < 0`), kept
    /// because a wheel can spend seconds there (the trailer axle of a truck starts 16 m
    /// behind the road's start) and a direct sum per step costs ~5 rotation steps.
    start: f64,
}

/// Veltkamp split of `a` into `hi + lo`, each with at most 26 significant bits, so that
/// products of halves are exact.
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `a + b = s + e` exactly (Knuth's two-sum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Nearest integer of `x` for |x| < 2^51 (the 1.5·2^52 trick of [`sin_cos_turns`]).
#[inline(always)]
fn round_nearest(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    (x + MAGIC) - MAGIC
}

/// `f·s + φ` in turns, reduced by the integer part of `f·s`, with `f·s` formed EXACTLY
/// (Dekker's two-product on the split halves): the phase is then right to ~1e-16 turns
/// at any distance. The plain `f·s` loses up to `ulp(f·s)/2`: 6e-11 turns at 72 km and
/// 10 cycles/m, which moves `dz_road` by ~1e-10 m/s — more than the whole error budget
/// of the recurrence, so the reference it is held to must not carry it.
#[inline(always)]
fn phase_turns(f: f64, f_hi: f64, f_lo: f64, s: f64, s_hi: f64, s_lo: f64, phi: f64) -> f64 {
    let p = f * s;
    let err = ((f_hi * s_hi - p) + f_hi * s_lo + f_lo * s_hi) + f_lo * s_lo;
    // p − round(p) is exact (|p| < 2^51: both are multiples of ulp(p) ≤ 1/2)
    (p - round_nearest(p)) + (err + phi)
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
            freq_hi: Vec::with_capacity(n),
            freq_lo: Vec::with_capacity(n),
            amp: Vec::with_capacity(n),
            amp_omega: Vec::with_capacity(n),
            amp_omega2: Vec::with_capacity(n),
            phase: Vec::with_capacity(n),
            start: 0.0,
        };
        let mut lo = edge(0);
        for j in 0..n {
            // The last edge is f_hi exactly, not f_lo·(f_hi/f_lo)^1 with its round-off.
            let hi = if j + 1 == n { f_hi } else { edge(j + 1) };
            let f = lo + (hi - lo) * rng.uniform();
            let a = (2.0 * band_power(lo, hi)).sqrt();
            h.freq.push(f);
            let (f_hi, f_lo) = split(f);
            h.freq_hi.push(f_hi);
            h.freq_lo.push(f_lo);
            h.amp.push(a);
            h.amp_omega.push(a * TAU * f);
            h.amp_omega2.push(a * (TAU * f) * (TAU * f));
            h.phase.push(rng.uniform());
            lo = hi;
        }
        h.start = h.eval(0.0).0;
        h
    }

    /// `r(0)`, as [`Harmonics::eval`] gives it.
    pub fn start(&self) -> f64 {
        self.start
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

    /// `(r(s), dr/ds)`, both analytic, by the direct sum. No allocation.
    #[inline]
    pub fn eval(&self, s: f64) -> (f64, f64) {
        self.direct(s, None)
    }

    /// The direct sum; with `phasors`, also keep each harmonic's `(sin, cos)` (the anchor
    /// of the recurrence).
    #[inline(always)]
    fn direct(&self, s: f64, mut phasors: Option<(&mut [f64], &mut [f64])>) -> (f64, f64) {
        // Four independent partial sums: breaks the add-latency chain so that the
        // harmonics overlap in the pipeline. The summation order is fixed: deterministic.
        const L: usize = 4;
        let n = self.len();
        let (s_hi, s_lo) = split(s);
        let (mut zs, mut dzs) = ([0.0; L], [0.0; L]);
        for i in 0..n {
            let a = phase_turns(
                self.freq[i],
                self.freq_hi[i],
                self.freq_lo[i],
                s,
                s_hi,
                s_lo,
                self.phase[i],
            );
            let (sn, cs) = sin_cos_turns(a);
            zs[i % L] += self.amp[i] * sn;
            dzs[i % L] += self.amp_omega[i] * cs;
            if let Some((ps, pc)) = phasors.as_mut() {
                ps[i] = sn;
                pc[i] = cs;
            }
        }
        (
            (zs[0] + zs[1]) + (zs[2] + zs[3]),
            (dzs[0] + dzs[1]) + (dzs[2] + dzs[3]),
        )
    }

    /// `(r(s), dr/ds)` for a caller that moves along `s` in equal steps (a fixed
    /// communication step at constant speed): within [`DRIFT_BUDGET`] (on `r` and on
    /// `rate·dr/ds`) of [`Harmonics::eval`], at a fraction of its cost. See [`Rotor`].
    pub fn eval_advancing(&self, rotor: &mut Rotor, s: f64, rate: f64) -> (f64, f64) {
        rotor.eval(self, s, rate)
    }
}

/// The recurrence that advances every harmonic by its constant per-step rotation.
///
/// At a fixed step `Δs`, harmonic i turns by the same angle `2π f_i Δs` every step, so its
/// phasor `(sin, cos)` is multiplied by the constant `e^{j2π f_i Δs}`: one complex
/// multiplication instead of a sine and a cosine. Round-off makes the phasors drift
/// (linearly in the number of steps: a few units of round-off per step in magnitude and
/// angle), so they are RE-ANCHORED — recomputed by the direct sum — every `run` steps,
/// `run` chosen from the amplitude sums `Σ A_i`, `Σ A_i 2πf_i` so that the drift stays
/// below [`DRIFT_BUDGET`] on `r` and on `rate·dr/ds`. The master's clock need not land
/// exactly on the grid: the position the phasors stand for is kept in double-double, and
/// an offset `ε` (a few ulps for an accumulated `t += h`) is corrected to first order
/// (`r + ε r'`, `r' + ε r''`; a bound on `ε` keeps the neglected `ε²` terms below 1e-14).
/// A step that differs from the previous one (a variable-step master) is evaluated
/// directly; a new constant step gets its rotations once it has been seen twice.
///
/// The state is part of the FMU state (a plain clone): restoring it resumes bit for bit.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct Rotor {
    sin: Vec<f64>,
    cos: Vec<f64>,
    rot_sin: Vec<f64>,
    rot_cos: Vec<f64>,
    /// The step the rotations are built for (0 = none).
    ds: f64,
    /// Position the phasors stand for, `pos_hi + pos_lo` (valid when `anchored`).
    pos_hi: f64,
    pos_lo: f64,
    anchored: bool,
    /// Previous position and step seen (to detect a constant step).
    s_prev: f64,
    step_prev: f64,
    has_prev: bool,
    /// Steps since the last anchor, and the most allowed before the next.
    since_anchor: u32,
    run: u32,
    /// Largest |ε| the first-order correction covers.
    eps_max: f64,
    /// The `rate` the run length was chosen for.
    rate: f64,
}

/// Share of the 1e-12 tolerance (m on `r`, m/s on `rate·r'`) the recurrence's drift may
/// take: two instances that anchor at different steps (the front and rear wheel of one
/// road) then still agree within 1e-12.
pub const DRIFT_BUDGET: f64 = 0.4e-12;

/// Round-off per recurrence step, in units of the unit round-off, that the run length
/// assumes (complex product: ≤ 2 per component; rotation factor: ≤ 2 in magnitude and
/// angle, systematic; margin ×2). The test over an hour measures the real drift.
const ROUNDOFF_PER_STEP: f64 = 8.0;

impl Rotor {
    /// A recurrence for `n` harmonics (allocates its buffers: call it where allocation is
    /// allowed, in `initialize`).
    pub fn new(n: usize) -> Self {
        Rotor {
            sin: vec![0.0; n],
            cos: vec![0.0; n],
            rot_sin: vec![0.0; n],
            rot_cos: vec![0.0; n],
            ..Rotor::default()
        }
    }

    fn eval(&mut self, h: &Harmonics, s: f64, rate: f64) -> (f64, f64) {
        let n = h.len();
        let sized = [&self.sin, &self.cos, &self.rot_sin, &self.rot_cos]
            .iter()
            .all(|v| v.len() == n);
        if !sized {
            // built without `Rotor::new(n)` (or a restored state of another size): the
            // only allocation, never in a normal run
            *self = Rotor::new(n);
        }
        if rate != self.rate {
            // a new speed: a new run length; start over with the buffers kept
            *self = Rotor {
                sin: std::mem::take(&mut self.sin),
                cos: std::mem::take(&mut self.cos),
                rot_sin: std::mem::take(&mut self.rot_sin),
                rot_cos: std::mem::take(&mut self.rot_cos),
                rate,
                ..Rotor::default()
            };
        }
        let step = s - self.s_prev;
        let same_step = |a: f64, b: f64| a > 0.0 && (a - b).abs() <= 1e-9 * a;
        if self.anchored && self.since_anchor < self.run && same_step(step, self.ds) {
            // the position after one more step of ds, in double-double
            let (hi, lo) = two_sum(self.pos_hi, self.ds);
            let (hi, lo) = two_sum(hi, lo + self.pos_lo);
            let (d, e) = two_sum(s, -hi);
            let eps = d + (e - lo);
            if eps.abs() <= self.eps_max {
                self.pos_hi = hi;
                self.pos_lo = lo;
                self.since_anchor += 1;
                self.s_prev = s;
                self.step_prev = step;
                return self.rotate(h, eps);
            }
        }
        // Anchor: the direct sum, keeping the phasors.
        let out = h.direct(s, Some((&mut self.sin, &mut self.cos)));
        self.anchored = true;
        self.pos_hi = s;
        self.pos_lo = 0.0;
        self.since_anchor = 0;
        if self.has_prev && same_step(step, self.step_prev) && step != self.ds {
            self.build_rotations(h, step, rate);
        }
        self.s_prev = s;
        self.step_prev = step;
        self.has_prev = true;
        out
    }

    fn build_rotations(&mut self, h: &Harmonics, ds: f64, rate: f64) {
        let (ds_hi, ds_lo) = split(ds);
        let rotations = self.rot_sin.iter_mut().zip(self.rot_cos.iter_mut());
        for (i, (rs, rc)) in rotations.enumerate() {
            let a = phase_turns(h.freq[i], h.freq_hi[i], h.freq_lo[i], ds, ds_hi, ds_lo, 0.0);
            (*rs, *rc) = sin_cos_turns(a);
        }
        let s0: f64 = h.amp.iter().sum();
        let s1: f64 = h.amp_omega.iter().sum();
        let s2: f64 = h.amp_omega2.iter().sum();
        let s3: f64 = h
            .amp_omega2
            .iter()
            .zip(&h.freq)
            .map(|(a, f)| a * TAU * f)
            .sum();
        let per_step = ROUNDOFF_PER_STEP * f64::EPSILON / 2.0 * s0.max(rate.abs() * s1);
        let run = (DRIFT_BUDGET / per_step).floor();
        // A run of 1 would only add the rotation cost to the direct sum.
        self.run = if run >= 2.0 { run.min(1e6) as u32 } else { 0 };
        // ε²/2·|r''| and rate·ε²/2·|r'''| below 1e-14
        let second = s2.max(rate.abs() * s3);
        self.eps_max = if second > 0.0 {
            (2e-14 / second).sqrt()
        } else {
            f64::INFINITY
        };
        self.ds = ds;
    }

    /// One step of every phasor, then the sums with the first-order correction for `ε`.
    #[inline]
    fn rotate(&mut self, h: &Harmonics, eps: f64) -> (f64, f64) {
        const L: usize = 4;
        let n = h.len();
        let (mut zs, mut dzs, mut d2s) = ([0.0; L], [0.0; L], [0.0; L]);
        let (sin, cos) = (&mut self.sin[..n], &mut self.cos[..n]);
        let (rs, rc) = (&self.rot_sin[..n], &self.rot_cos[..n]);
        let (amp, amp_w, amp_w2) = (&h.amp[..n], &h.amp_omega[..n], &h.amp_omega2[..n]);
        for i in 0..n {
            let (sn, cs) = (sin[i], cos[i]);
            let sn1 = sn * rc[i] + cs * rs[i];
            let cs1 = cs * rc[i] - sn * rs[i];
            sin[i] = sn1;
            cos[i] = cs1;
            zs[i % L] += amp[i] * sn1;
            dzs[i % L] += amp_w[i] * cs1;
            d2s[i % L] += amp_w2[i] * sn1;
        }
        let z = (zs[0] + zs[1]) + (zs[2] + zs[3]);
        let dz = (dzs[0] + dzs[1]) + (dzs[2] + dzs[3]);
        let d2 = -((d2s[0] + d2s[1]) + (d2s[2] + d2s[3]));
        (z + eps * dz, dz + eps * d2)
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
