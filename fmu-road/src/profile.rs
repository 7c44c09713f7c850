//! The road profiles: deterministic shapes with closed-form derivatives, and the dispatch
//! from a wheel's position/time to `(z, dz/dt)`.
//!
//! Two kinds of profile:
//! * **distance profiles** (`iso8608`, `wong`, `bump`, `pothole`, `double_bump`): a road
//!   `r(x)` [m] fixed in space. The wheel is at `x = speed·t − offset`, so `z = r(x)` and
//!   `dz/dt = r'(x)·speed`. A wheel `L` metres further back sees the same road `L/speed`
//!   seconds later.
//! * **time profiles** (`sine`, `step`, `sweep`, `pulse`, `noise`, and the forming filter
//!   `iso8608_filter`): signals of the wheel's local time `τ = t − offset/speed` (road-rig
//!   signals; with `speed > 0` they are also roads, of wavelength `speed/f`, and the rear
//!   wheel gets them delayed by wheelbase/speed). With `speed = 0` (shaker rig) `τ = t` and
//!   the offset is ignored (all wheels in phase).
//!
//! Before the road starts (`x < 0`, resp. `τ < 0`) every profile holds its value at the
//! start (0 for all but a harmonic road without fade-in) with zero derivative: a flat
//! lead-in, continuous with the profile.

use crate::filter::FormingFilter;
use crate::spectral::{fade_in, Harmonics, Rotor};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// 40 km/h in m/s: the speed at which [Riazian & Zarkandy] eq. (12) gives the double bump in time.
pub const V_DOUBLE_BUMP: f64 = 40.0 / 3.6;

/// Cosine bump/pothole of [Guglielmino 2008] eq. (7.13) (Pesterev et al. 2002):
/// `r(s) = −(a/2)(1 − cos(2π s/b))` for `0 ≤ s ≤ b`, else 0; `a > 0` is a pothole of depth
/// `a`, `a < 0` a bump of height `−a`; `b` the width. Returns `(r, dr/ds)`.
pub fn cosine_bump(s: f64, a: f64, b: f64) -> (f64, f64) {
    if (0.0..=b).contains(&s) {
        let u = TAU * s / b;
        (-0.5 * a * (1.0 - u.cos()), -0.5 * a * TAU / b * u.sin())
    } else {
        (0.0, 0.0)
    }
}

/// Motorcycle double bump of [Riazian & Zarkandy] eq. (12), rewritten in distance. At 40 km/h the
/// front wheel sees `0.035(1 − cos 8πt)` for 0.5 ≤ t ≤ 0.75 s and `0.025(1 − cos 8πt)` for
/// 3 ≤ t ≤ 3.25 s: one full cosine period (8π·0.25 = 2π) per bump, so in distance two
/// cosine bumps of eq. (7.13) shape, width `0.25 s·V` = 2.78 m, heights 0.07 m and 0.05 m
/// (twice the 0.035/0.025 amplitudes), starting at `0.5 s·V` = 5.56 m and `3 s·V` = 33.3 m
/// with `V` = 40 km/h. (At t = 0.5 s, cos 4π = 1, so the time form is the distance form
/// exactly; see the test at 40 km/h.) Returns `(r, dr/dx)`.
pub fn double_bump(x: f64) -> (f64, f64) {
    let w = 0.25 * V_DOUBLE_BUMP;
    let (z1, d1) = cosine_bump(x - 0.5 * V_DOUBLE_BUMP, -0.07, w);
    let (z2, d2) = cosine_bump(x - 3.0 * V_DOUBLE_BUMP, -0.05, w);
    (z1 + z2, d1 + d2)
}

/// `A sin(2π f τ)` for τ ≥ 0.
pub fn sine(tau: f64, amp: f64, f: f64) -> (f64, f64) {
    if tau < 0.0 {
        return (0.0, 0.0);
    }
    let (s, c) = (TAU * f * tau).sin_cos();
    (amp * s, amp * TAU * f * c)
}

/// Step of height `hgt` at τ = 0 with a half-cosine edge of duration `rise`:
/// `hgt (1 − cos(π τ/rise))/2` on `[0, rise]` (C¹). `rise = 0`: ideal step, whose derivative
/// (a Dirac impulse) cannot be output: `dz = 0` there.
pub fn step(tau: f64, hgt: f64, rise: f64) -> (f64, f64) {
    if tau < 0.0 {
        (0.0, 0.0)
    } else if tau >= rise {
        (hgt, 0.0)
    } else {
        let u = PI * tau / rise;
        (0.5 * hgt * (1.0 - u.cos()), 0.5 * hgt * PI / rise * u.sin())
    }
}

/// Raised-cosine (Hann) pulse of height `hgt` and duration `dur`:
/// `hgt (1 − cos(2π τ/dur))/2` on `[0, dur]`. Chosen over a rectangle or a half sine
/// because it is C¹ (zero slope at both ends), so the derivative is exact and bounded.
pub fn pulse(tau: f64, hgt: f64, dur: f64) -> (f64, f64) {
    cosine_bump(tau, -hgt, dur)
}

/// Swept sine `A sin φ(τ)` from `f0` to `f1` [Hz] over `dur` [s], then continuing at `f1`
/// (phase-continuous, so z and dz stay continuous at the end of the sweep).
/// Linear: instantaneous frequency `f0 + (f1 − f0) τ/dur`.
/// Logarithmic (exponential): `f0 (f1/f0)^(τ/dur)`, equal time per octave — with the paper's
/// 0.01–50 Hz (12 octaves) a linear sweep would spend 80% of its time above 10 Hz.
/// `dz = A cos φ · 2π f(τ)` exactly.
pub fn sweep(tau: f64, amp: f64, f0: f64, f1: f64, dur: f64, log: bool) -> (f64, f64) {
    if tau < 0.0 {
        return (0.0, 0.0);
    }
    let tt = tau.min(dur);
    let (mut phase, freq) = if log {
        let k = (f1 / f0).ln();
        let g = (k * tt / dur).exp();
        (TAU * f0 * dur * (k * tt / dur).exp_m1() / k, f0 * g)
    } else {
        let c = (f1 - f0) / dur;
        (TAU * (f0 * tt + 0.5 * c * tt * tt), f0 + c * tt)
    };
    let freq = if tau > dur {
        phase += TAU * f1 * (tau - dur);
        f1
    } else {
        freq
    };
    let (s, c) = phase.sin_cos();
    (amp * s, amp * c * TAU * freq)
}

/// The profile selected by the `profile` parameter, with everything it needs precomputed.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub enum Profile {
    #[default]
    Flat,
    /// Harmonic road in distance (ISO 8608 or Wong), fade-in length [m].
    SpatialHarmonics {
        h: Harmonics,
        fade: f64,
        /// Recurrence state of [`RoadSignal::advance`].
        rotor: Rotor,
    },
    /// Harmonic noise in local time, fade-in [s], start [s].
    TimeHarmonics {
        h: Harmonics,
        fade: f64,
        t_start: f64,
        rotor: Rotor,
    },
    Filter(FormingFilter),
    /// eq. (7.13): signed `a`, width `b`, start distance.
    Bump {
        a: f64,
        b: f64,
        start: f64,
    },
    DoubleBump,
    Sine {
        amp: f64,
        f: f64,
        t_start: f64,
    },
    Step {
        hgt: f64,
        rise: f64,
        t_start: f64,
    },
    Sweep {
        amp: f64,
        f0: f64,
        f1: f64,
        dur: f64,
        log: bool,
        t_start: f64,
    },
    Pulse {
        hgt: f64,
        dur: f64,
        t_start: f64,
    },
}

/// One wheel track point: a profile seen at `x = speed·t − offset`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct RoadSignal {
    pub profile: Profile,
    pub speed: f64,
    pub offset: f64,
}

impl RoadSignal {
    /// Distance travelled by this wheel on the road at time t [m].
    pub fn x(&self, t: f64) -> f64 {
        self.speed * t - self.offset
    }

    /// Local time of the time profiles [s].
    pub fn tau(&self, t: f64) -> f64 {
        if self.speed > 0.0 {
            t - self.offset / self.speed
        } else {
            t
        }
    }

    /// `(z, dz/dt)` at time `t` for the stateless profiles; for the forming filter its
    /// current state (advanced by [`RoadSignal::step_filter`]).
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let v = self.speed;
        let dist = |r: (f64, f64)| (r.0, r.1 * v);
        match &self.profile {
            Profile::Flat => (0.0, 0.0),
            Profile::SpatialHarmonics { h, fade, .. } => {
                let x = self.x(t);
                if x < 0.0 || v == 0.0 {
                    // Lead-in (or standing): level with the start of the road.
                    let x0 = x.max(0.0);
                    let (w, _) = fade_in(x0, *fade);
                    let r0 = if x0 == 0.0 { h.start() } else { h.eval(x0).0 };
                    return (w * r0, 0.0);
                }
                let (r, dr) = h.eval(x);
                let (w, dw) = fade_in(x, *fade);
                dist((w * r, dw * r + w * dr))
            }
            Profile::TimeHarmonics {
                h, fade, t_start, ..
            } => {
                let tau = self.tau(t) - t_start;
                if tau < 0.0 {
                    let (w, _) = fade_in(0.0, *fade);
                    return (w * h.start(), 0.0);
                }
                let (r, dr) = h.eval(tau);
                let (w, dw) = fade_in(tau, *fade);
                (w * r, dw * r + w * dr)
            }
            Profile::Filter(f) => (f.q, f.dq),
            Profile::Bump { a, b, start } => {
                if v == 0.0 {
                    (cosine_bump(self.x(t) - start, *a, *b).0, 0.0)
                } else {
                    dist(cosine_bump(self.x(t) - start, *a, *b))
                }
            }
            Profile::DoubleBump => {
                if v == 0.0 {
                    (double_bump(self.x(t)).0, 0.0)
                } else {
                    dist(double_bump(self.x(t)))
                }
            }
            Profile::Sine { amp, f, t_start } => sine(self.tau(t) - t_start, *amp, *f),
            Profile::Step { hgt, rise, t_start } => step(self.tau(t) - t_start, *hgt, *rise),
            Profile::Sweep {
                amp,
                f0,
                f1,
                dur,
                log,
                t_start,
            } => sweep(self.tau(t) - t_start, *amp, *f0, *f1, *dur, *log),
            Profile::Pulse { hgt, dur, t_start } => pulse(self.tau(t) - t_start, *hgt, *dur),
        }
    }

    /// `(z, dz/dt)` at time `t` as [`RoadSignal::eval`], for a caller that moves forward
    /// in time (the FMU's outputs after each step): the harmonic profiles advance their
    /// phasors by the constant per-step rotation ([`crate::spectral::Rotor`]) instead of
    /// summing sines, within 0.4e-12 (m, m/s) of the direct sum.
    pub fn advance(&mut self, t: f64) -> (f64, f64) {
        let v = self.speed;
        let x = self.x(t);
        let tau = self.tau(t);
        match &mut self.profile {
            Profile::SpatialHarmonics { h, fade, rotor } if x >= 0.0 && v != 0.0 => {
                let (r, dr) = h.eval_advancing(rotor, x, v);
                let (w, dw) = fade_in(x, *fade);
                (w * r, (dw * r + w * dr) * v)
            }
            Profile::TimeHarmonics {
                h,
                fade,
                t_start,
                rotor,
            } if tau - *t_start >= 0.0 => {
                let tau = tau - *t_start;
                let (r, dr) = h.eval_advancing(rotor, tau, 1.0);
                let (w, dw) = fade_in(tau, *fade);
                (w * r, dw * r + w * dr)
            }
            _ => self.eval(t),
        }
    }

    /// Advance the forming filter over the part of `[t, t + h]` where the road has started
    /// (`τ ≥ 0`). No-op for the stateless profiles.
    pub fn step_filter(&mut self, t: f64, h: f64) {
        let tau0 = self.tau(t);
        let tau1 = self.tau(t + h);
        if let Profile::Filter(f) = &mut self.profile {
            let dt = if tau1 <= 0.0 {
                0.0
            } else {
                tau1 - tau0.max(0.0)
            };
            f.step(dt);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Shape = dyn Fn(f64) -> (f64, f64);

    fn fd(f: impl Fn(f64) -> f64, s: f64, d: f64) -> f64 {
        (f(s + d) - f(s - d)) / (2.0 * d)
    }

    #[test]
    fn bump_closed_form() {
        // Table 7.6 pothole: a = 0.008 m, width 1 m: depth 8 mm at mid-width.
        let (z, dz) = cosine_bump(0.5, 0.008, 1.0);
        assert!((z + 0.008).abs() < 1e-15 && dz.abs() < 1e-15);
        let (z, dz) = cosine_bump(0.25, 0.008, 1.0);
        assert!((z + 0.004).abs() < 1e-15);
        assert!((dz + 0.008 * PI).abs() < 1e-15); // −(a/2)(2π/b) sin(π/2)
        assert_eq!(cosine_bump(-0.1, 0.008, 1.0), (0.0, 0.0));
        assert_eq!(cosine_bump(1.1, 0.008, 1.0), (0.0, 0.0));
        // bump: a < 0 goes up
        assert!((cosine_bump(0.5, -0.008, 1.0).0 - 0.008).abs() < 1e-15);
    }

    #[test]
    fn double_bump_reproduces_riazian_zarkandy_time_form_at_40_kmh() {
        let v = V_DOUBLE_BUMP;
        let mut checked = 0;
        for k in 0..=4000 {
            let t = k as f64 * 1e-3;
            let (z, dz) = double_bump(v * t);
            let w = 8.0 * PI * t;
            let (ze, dze) = if (0.5..=0.75).contains(&t) {
                (0.035 * (1.0 - w.cos()), 0.035 * 8.0 * PI * w.sin())
            } else if (3.0..=3.25).contains(&t) {
                (0.025 * (1.0 - w.cos()), 0.025 * 8.0 * PI * w.sin())
            } else {
                (0.0, 0.0)
            };
            // round-off of v·t and of the phase shift 4π / 24π only
            assert!((z - ze).abs() < 1e-12, "t={t}: {z} vs {ze}");
            assert!((dz * v - dze).abs() < 1e-10, "t={t}: {} vs {dze}", dz * v);
            if ze != 0.0 {
                checked += 1;
            }
        }
        assert!(checked > 490);
        // peaks 0.07 m at 0.625 s and 0.05 m at 3.125 s
        assert!((double_bump(v * 0.625).0 - 0.07).abs() < 1e-12);
        assert!((double_bump(v * 3.125).0 - 0.05).abs() < 1e-12);
    }

    #[test]
    fn sine_step_pulse_closed_forms() {
        let (z, dz) = sine(0.125, 0.005, 2.0); // quarter period
        assert!((z - 0.005).abs() < 1e-15 && dz.abs() < 1e-15);
        let (z, dz) = sine(0.0, 0.005, 2.0);
        assert!(z == 0.0 && (dz - 0.005 * 4.0 * PI).abs() < 1e-15);
        assert_eq!(sine(-1.0, 0.005, 2.0), (0.0, 0.0));

        let (z, dz) = step(0.005, 0.01, 0.01); // middle of the edge
        assert!((z - 0.005).abs() < 1e-15 && (dz - 0.01 * PI / 0.02).abs() < 1e-13);
        assert_eq!(step(0.02, 0.01, 0.01), (0.01, 0.0));
        assert_eq!(step(0.0, 0.01, 0.0), (0.01, 0.0));
        assert_eq!(step(-1e-9, 0.01, 0.0), (0.0, 0.0));

        let (z, dz) = pulse(0.025, 0.005, 0.05); // 5 mm peak in the middle
        assert!((z - 0.005).abs() < 1e-15 && dz.abs() < 1e-13);
        let (z, dz) = pulse(0.0125, 0.005, 0.05);
        assert!((z - 0.0025).abs() < 1e-15);
        assert!((dz - 0.0025 * TAU / 0.05).abs() < 1e-12);
        assert_eq!(pulse(0.06, 0.005, 0.05), (0.0, 0.0));
    }

    #[test]
    fn sweep_closed_forms() {
        // linear 1 → 3 Hz over 2 s: φ(τ) = 2π(τ + τ²/2); φ(1) = 3π → sin = 0, cos = −1
        let (z, dz) = sweep(1.0, 0.01, 1.0, 3.0, 2.0, false);
        assert!(z.abs() < 1e-14);
        assert!((dz - -0.01 * TAU * 2.0/* cos 3π = −1 */).abs() < 1e-13);
        // log 1 → 4 Hz over 2 s: f(1) = 2 Hz; φ(1) = 2π·2·(2 − 1)/ln 4
        let (z, dz) = sweep(1.0, 0.01, 1.0, 4.0, 2.0, true);
        let ph = TAU * 2.0 / 4f64.ln();
        assert!((z - 0.01 * ph.sin()).abs() < 1e-14);
        assert!((dz - 0.01 * ph.cos() * TAU * 2.0).abs() < 1e-13);
        // after the sweep: f1, phase continuous
        for log in [false, true] {
            let a = sweep(2.0 - 1e-9, 0.01, 1.0, 4.0, 2.0, log);
            let b = sweep(2.0 + 1e-9, 0.01, 1.0, 4.0, 2.0, log);
            assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-7);
            let (z3, _) = sweep(3.0, 0.01, 1.0, 4.0, 2.0, log);
            let ph_end = if log {
                TAU * 2.0 * 3.0 / 4f64.ln()
            } else {
                TAU * 5.0
            };
            assert!((z3 - 0.01 * (ph_end + TAU * 4.0).sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        let d = 1e-7;
        for k in 1..500 {
            let s = k as f64 * 0.00731;
            let cases: [(&str, &Shape); 7] = [
                ("bump", &|s| cosine_bump(s, 0.008, 1.0)),
                ("double_bump", &|s| double_bump(s * 10.0)),
                ("sine", &|s| sine(s, 0.005, 2.0)),
                ("step", &|s| step(s, 0.01, 0.9)),
                ("pulse", &|s| pulse(s, 0.005, 0.7)),
                ("sweep_lin", &|s| sweep(s, 0.005, 0.01, 50.0, 2.0, false)),
                ("sweep_log", &|s| sweep(s, 0.005, 0.01, 50.0, 2.0, true)),
            ];
            for (name, f) in cases {
                let num = fd(|s| f(s).0, s, d);
                let mut an = f(s).1;
                if name == "double_bump" {
                    an *= 10.0;
                }
                assert!(
                    (num - an).abs() < 1e-6 * (1.0 + an.abs()),
                    "{name} at {s}: fd {num} vs {an}"
                );
            }
        }
    }
}
