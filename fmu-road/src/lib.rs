//! Road excitation FMU `Road`: one instance per wheel track point.
//!
//! This file is the FMU wiring only (variable table, parameter checks, `Model`); the
//! physics is in [`profile`], [`spectral`], [`filter`], [`iso8608`] and [`rng`]. See
//! `README.md` for the profiles, formulas and assumptions.

pub mod filter;
pub mod iso8608;
pub mod profile;
pub mod rng;
pub mod spectral;

use fmi_cs::{Describe, Experiment, Item, Model, Selector, Var};
use profile::{Profile, RoadSignal};
use rng::{SplitMix64, STREAM_NOISE, STREAM_SPATIAL};
use serde::{Deserialize, Serialize};
use spectral::{Harmonics, Rotor, Spacing};

/// The choices of the `profile` parameter (an Integer: 1 = flat, 2 = iso8608, ...; see
/// [`fmi_cs::Selector`] for why not a String or an FMI Enumeration).
pub const PROFILE: Selector = Selector {
    type_name: "RoadProfile",
    items: &[
        Item {
            name: "flat",
            description: "z = 0",
        },
        Item {
            name: "iso8608",
            description: "ISO 8608 class, harmonic superposition in distance",
        },
        Item {
            name: "iso8608_filter",
            description: "ISO 8608 class, first-order forming filter in time",
        },
        Item {
            name: "wong",
            description: "PSD Csp*n^-N, n in cycles/m",
        },
        Item {
            name: "bump",
            description: "cosine bump",
        },
        Item {
            name: "pothole",
            description: "cosine pothole",
        },
        Item {
            name: "double_bump",
            description: "two cosine bumps, fixed in distance",
        },
        Item {
            name: "sine",
            description: "",
        },
        Item {
            name: "step",
            description: "",
        },
        Item {
            name: "sweep",
            description: "swept sine",
        },
        Item {
            name: "pulse",
            description: "raised-cosine pulse",
        },
        Item {
            name: "noise",
            description: "band-limited white noise",
        },
    ],
};

/// The choices of the `iso8608.class` parameter: ISO 8608 classes A..H (1 = A, ..., 8 = H).
pub const ISO_CLASS: Selector = Selector {
    type_name: "Iso8608Class",
    items: &[
        Item {
            name: "A",
            description: "Gd(n0) = 16e-6 m3",
        },
        Item {
            name: "B",
            description: "Gd(n0) = 64e-6 m3",
        },
        Item {
            name: "C",
            description: "Gd(n0) = 256e-6 m3",
        },
        Item {
            name: "D",
            description: "Gd(n0) = 1024e-6 m3",
        },
        Item {
            name: "E",
            description: "Gd(n0) = 4096e-6 m3",
        },
        Item {
            name: "F",
            description: "Gd(n0) = 16384e-6 m3",
        },
        Item {
            name: "G",
            description: "Gd(n0) = 65536e-6 m3",
        },
        Item {
            name: "H",
            description: "Gd(n0) = 262144e-6 m3",
        },
    ],
};

/// The value of profile `name` (panics on a name that is not an item: for code and tests
/// that name profiles literally).
pub fn profile(name: &str) -> i32 {
    PROFILE
        .value_of(name)
        .unwrap_or_else(|| panic!("no road profile '{name}'"))
}

/// The value of ISO 8608 class `name` ("A".."H"); panics otherwise.
pub fn iso_class(name: &str) -> i32 {
    ISO_CLASS
        .value_of(name)
        .unwrap_or_else(|| panic!("no ISO 8608 class '{name}'"))
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Road {
    // --- parameters -------------------------------------------------------------------
    /// An item of [`PROFILE`].
    pub profile: i32,
    pub speed: f64,
    pub offset: f64,
    pub seed: i32,
    pub harmonics: i32,
    pub n_min: f64,
    pub n_max: f64,
    pub fade_in: f64,
    /// An item of [`ISO_CLASS`].
    pub iso_class: i32,
    pub wong_csp: f64,
    pub wong_n: f64,
    pub bump_height: f64,
    pub bump_width: f64,
    pub bump_start: f64,
    pub t_start: f64,
    pub sine_amplitude: f64,
    pub sine_frequency: f64,
    pub step_height: f64,
    pub step_rise_time: f64,
    pub sweep_amplitude: f64,
    pub sweep_f0: f64,
    pub sweep_f1: f64,
    pub sweep_duration: f64,
    pub sweep_log: bool,
    pub pulse_height: f64,
    pub pulse_duration: f64,
    pub noise_rms: f64,
    pub noise_bandwidth: f64,
    pub noise_fade_in: f64,
    // --- calculated parameters ----------------------------------------------------------
    pub gd_n0: f64,
    pub rms_design: f64,
    // --- outputs ------------------------------------------------------------------------
    pub z_road: f64,
    pub dz_road: f64,
    pub x: f64,
    // --- state (built by initialize) ----------------------------------------------------
    pub signal: RoadSignal,
}

impl Default for Road {
    fn default() -> Self {
        Road {
            profile: 1,
            speed: 20.0,
            offset: 0.0,
            seed: 1,
            harmonics: 400,
            n_min: 0.011,
            n_max: 10.0,
            fade_in: 5.0,
            iso_class: 2,
            wong_csp: iso8608::WONG_SMOOTH_HIGHWAY.0,
            wong_n: iso8608::WONG_SMOOTH_HIGHWAY.1,
            bump_height: 0.008,
            bump_width: 1.0,
            bump_start: 5.0,
            t_start: 0.0,
            sine_amplitude: 0.005,
            sine_frequency: 2.0,
            step_height: 0.01,
            step_rise_time: 0.0,
            sweep_amplitude: 0.005,
            sweep_f0: 0.01,
            sweep_f1: 50.0,
            sweep_duration: 100.0,
            sweep_log: true,
            pulse_height: 0.005,
            pulse_duration: 0.05,
            noise_rms: 0.005,
            noise_bandwidth: 25.0,
            noise_fade_in: 0.2,
            gd_n0: 0.0,
            rms_design: 0.0,
            z_road: 0.0,
            dz_road: 0.0,
            x: 0.0,
            signal: RoadSignal::default(),
        }
    }
}

/// Largest phase, in turns, the harmonic and sine profiles evaluate (see
/// `Road::check_domain`).
pub const MAX_PHASE_TURNS: f64 = (1u64 << 30) as f64;

/// `Err("parameter 'name' = value: why")` unless `ok`.
fn check(ok: bool, name: &str, value: impl std::fmt::Display, why: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("parameter '{name}' = {value}: {why}"))
    }
}

fn positive(name: &str, v: f64) -> Result<(), String> {
    check(v.is_finite() && v > 0.0, name, v, "must be finite and > 0")
}

fn non_negative(name: &str, v: f64) -> Result<(), String> {
    check(
        v.is_finite() && v >= 0.0,
        name,
        v,
        "must be finite and >= 0",
    )
}

fn finite(name: &str, v: f64) -> Result<(), String> {
    check(v.is_finite(), name, v, "must be finite")
}

impl Road {
    fn check_harmonic_band(&self) -> Result<usize, String> {
        check(
            (1..=100_000).contains(&self.harmonics),
            "random.harmonics",
            self.harmonics,
            "must be in 1..=100000",
        )?;
        positive("random.n_min", self.n_min)?;
        positive("random.n_max", self.n_max)?;
        check(
            self.n_max > self.n_min,
            "random.n_max",
            self.n_max,
            "must be > random.n_min",
        )?;
        non_negative("random.fade_in", self.fade_in)?;
        Ok(self.harmonics as usize)
    }

    fn class_gd(&self) -> Result<f64, String> {
        ISO_CLASS
            .item(self.iso_class)
            .and_then(|it| iso8608::class_gd_n0(it.name))
            .ok_or_else(|| {
                format!(
                    "parameter 'iso8608.class' = {}: not one of its items: {}",
                    self.iso_class,
                    ISO_CLASS.listing()
                )
            })
    }

    /// Check the parameters the selected profile uses and build its signal.
    fn build(&self) -> Result<(RoadSignal, f64, f64), String> {
        non_negative("speed", self.speed)?;
        finite("offset", self.offset)?;
        let mut gd_n0 = 0.0;
        let mut rms = 0.0;
        // fmi2SetInteger accepts only items; a value from elsewhere (plain Rust, a state) is
        // checked here as well.
        let Some(selected) = PROFILE.item(self.profile) else {
            return Err(format!(
                "parameter 'profile' = {}: not one of its items: {}",
                self.profile,
                PROFILE.listing()
            ));
        };
        let profile = match selected.name {
            "flat" => Profile::Flat,
            "iso8608" | "wong" => {
                let n = self.check_harmonic_band()?;
                let mut rng = SplitMix64::new(self.seed, STREAM_SPATIAL);
                let h = if selected.name == "iso8608" {
                    gd_n0 = self.class_gd()?;
                    Harmonics::new(
                        self.n_min,
                        self.n_max,
                        n,
                        Spacing::Geometric,
                        |a, b| iso8608::iso_band_power(gd_n0, a, b),
                        &mut rng,
                    )
                } else {
                    positive("wong.Csp", self.wong_csp)?;
                    positive("wong.N", self.wong_n)?;
                    let (c, w) = (self.wong_csp, self.wong_n);
                    Harmonics::new(
                        self.n_min,
                        self.n_max,
                        n,
                        Spacing::Geometric,
                        |a, b| spectral::power_law_band(c, w, a, b),
                        &mut rng,
                    )
                };
                rms = h.variance().sqrt();
                Profile::SpatialHarmonics {
                    rotor: Rotor::new(h.len()),
                    h,
                    fade: self.fade_in,
                }
            }
            "iso8608_filter" => {
                gd_n0 = self.class_gd()?;
                positive("random.n_min", self.n_min)?;
                let f = filter::FormingFilter::new(gd_n0, self.n_min, self.speed, self.seed);
                rms = f.sigma;
                Profile::Filter(f)
            }
            "bump" | "pothole" => {
                positive("bump.height", self.bump_height)?;
                positive("bump.width", self.bump_width)?;
                finite("bump.start", self.bump_start)?;
                // eq. (7.13): a > 0 pothole, a < 0 bump
                let a = if selected.name == "bump" {
                    -self.bump_height
                } else {
                    self.bump_height
                };
                Profile::Bump {
                    a,
                    b: self.bump_width,
                    start: self.bump_start,
                }
            }
            "double_bump" => Profile::DoubleBump,
            "sine" => {
                finite("sine.amplitude", self.sine_amplitude)?;
                positive("sine.frequency", self.sine_frequency)?;
                finite("t_start", self.t_start)?;
                Profile::Sine {
                    amp: self.sine_amplitude,
                    f: self.sine_frequency,
                    t_start: self.t_start,
                }
            }
            "step" => {
                finite("step.height", self.step_height)?;
                non_negative("step.rise_time", self.step_rise_time)?;
                finite("t_start", self.t_start)?;
                Profile::Step {
                    hgt: self.step_height,
                    rise: self.step_rise_time,
                    t_start: self.t_start,
                }
            }
            "sweep" => {
                finite("sweep.amplitude", self.sweep_amplitude)?;
                positive("sweep.f0", self.sweep_f0)?;
                positive("sweep.f1", self.sweep_f1)?;
                check(
                    self.sweep_f1 > self.sweep_f0,
                    "sweep.f1",
                    self.sweep_f1,
                    "must be > sweep.f0",
                )?;
                positive("sweep.duration", self.sweep_duration)?;
                finite("t_start", self.t_start)?;
                Profile::Sweep {
                    amp: self.sweep_amplitude,
                    f0: self.sweep_f0,
                    f1: self.sweep_f1,
                    dur: self.sweep_duration,
                    log: self.sweep_log,
                    t_start: self.t_start,
                }
            }
            "pulse" => {
                finite("pulse.height", self.pulse_height)?;
                positive("pulse.duration", self.pulse_duration)?;
                finite("t_start", self.t_start)?;
                Profile::Pulse {
                    hgt: self.pulse_height,
                    dur: self.pulse_duration,
                    t_start: self.t_start,
                }
            }
            "noise" => {
                check(
                    (1..=100_000).contains(&self.harmonics),
                    "random.harmonics",
                    self.harmonics,
                    "must be in 1..=100000",
                )?;
                non_negative("noise.rms", self.noise_rms)?;
                positive("noise.bandwidth", self.noise_bandwidth)?;
                non_negative("noise.fade_in", self.noise_fade_in)?;
                finite("t_start", self.t_start)?;
                let mut rng = SplitMix64::new(self.seed, STREAM_NOISE);
                let (s2, bw) = (self.noise_rms * self.noise_rms, self.noise_bandwidth);
                let h = Harmonics::new(
                    0.0,
                    bw,
                    self.harmonics as usize,
                    Spacing::Linear,
                    |a, b| s2 * (b - a) / bw,
                    &mut rng,
                );
                rms = h.variance().sqrt();
                Profile::TimeHarmonics {
                    rotor: Rotor::new(h.len()),
                    h,
                    fade: self.noise_fade_in,
                    t_start: self.t_start,
                }
            }
            other => unreachable!("item '{other}' of PROFILE has no case"),
        };
        Ok((
            RoadSignal {
                profile,
                speed: self.speed,
                offset: self.offset,
            },
            gd_n0,
            rms,
        ))
    }

    /// Is the road exact at time `t`? Harmonic and sine profiles evaluate a phase
    /// `f·s + φ` in turns from a coordinate `s` (distance `x = speed·t − offset`, or local
    /// time `τ = t − offset/speed − t_start`) that is itself a sum of terms. Each rounding
    /// costs at most ε·(largest term)·f turns, so while every term stays below
    /// `MAX_PHASE_TURNS / f_max` the phase is right to `2π·2^30·ε ≈ 1.5e-6` rad, i.e. the
    /// height to 1.5e-6 of its amplitude (and the exact quarter-turn reduction of
    /// `sin_cos_turns`, valid to 2^49 turns, is far inside). Beyond that the road refuses
    /// rather than return garbage (at offset −5e15 m the old road returned 3e4 m).
    fn check_domain(&self, t: f64) -> Result<(), String> {
        let sig = &self.signal;
        let (f_max, spatial) = match &sig.profile {
            Profile::SpatialHarmonics { .. } => (self.n_max, true),
            Profile::TimeHarmonics { .. } => (self.noise_bandwidth, false),
            Profile::Sine { f, .. } => (*f, false),
            Profile::Sweep { f0, f1, .. } => (f0.max(*f1), false),
            _ => return Ok(()),
        };
        let limit = MAX_PHASE_TURNS / f_max;
        let (terms, unit, what): ([(f64, &str); 3], &str, &str) = if spatial {
            (
                [
                    (sig.speed * t, "speed*t"),
                    (sig.offset, "offset"),
                    (self.x, "x"),
                ],
                "m",
                "highest spatial frequency random.n_max",
            )
        } else {
            let delay = if sig.speed > 0.0 {
                sig.offset / sig.speed
            } else {
                0.0
            };
            (
                [
                    (t, "time t"),
                    (delay, "offset/speed"),
                    (self.t_start, "t_start"),
                ],
                "s",
                "highest frequency",
            )
        };
        for (value, name) in terms {
            if value.is_nan() || value.abs() > limit {
                return Err(format!(
                    "{name} = {value:e} {unit} at t = {t}: profile '{}' is exact (phase to \
                     1.5e-6 rad) only while |{name}| <= {limit:.3e} {unit}, 2^30 turns of its \
                     {what} {f_max} (shorten the run, or lower the frequency)",
                    PROFILE.item(self.profile).map_or("?", |it| it.name)
                ));
            }
        }
        Ok(())
    }

    fn set_outputs(&mut self, t: f64) {
        let (z, dz) = self.signal.advance(t);
        self.z_road = z;
        self.dz_road = dz;
        self.x = self.signal.x(t);
    }
}

impl Describe for Road {
    const MODEL_IDENTIFIER: &'static str = "Road";
    const DESCRIPTION: &'static str = "Road excitation for one wheel track point: ISO 8608 \
        random road (harmonic superposition in distance, or first-order forming filter), Wong \
        PSD, cosine bump/pothole, motorcycle double bump, sine, step, sweep, pulse, \
        band-limited noise. The wheel is at x = speed*t - offset.";
    const NOTES: &'static str = "Sources of the profiles and defaults. ISO 8608 classes A..H: \
        Gd(n0) = 16e-6 * 4^k m3 at n0 = 0.1 cycles/m (A..D as in [Ceiling algorithm] Table 1, \
        E..H from ISO 8608), default class B, the class of [Ceiling algorithm]. iso8608_filter \
        is the first-order forming filter of [Ceiling algorithm] eq. (3), rebuilt \
        dimensionally (the document prints sqrt(Gq(n0))*v for sqrt(Gq(n0)*v)); its cut-off is \
        random.n_min.\n\n\
        wong: S(n) = Csp*n^-N as used by the truck study of [Guglielmino 2008] section 7.6.2, \
        values from Wong's Theory of Ground Vehicles with n in cycles/m: smooth highway \
        Csp = 4.8e-7 (default), highway with gravel 4.4e-6, N = 2.1. Csp has the unit \
        m2/(cycles/m)^(1-N), which is no SI symbol, so it is declared dimensionless.\n\n\
        bump and pothole: the cosine bump of [Guglielmino 2008] eq. (7.13), default 8 mm by \
        1 m as its Table 7.6. double_bump: the motorcycle road of [Riazian & Zarkandy] \
        eq. (12), 0.07 m and 0.05 m cosine bumps at 40 km/h, written in distance so that it \
        is the same road at any speed. Default sine 5 mm at 2 Hz as the truck study's \
        Figs. 7.40-7.42; sweep 0.01-50 Hz over 100 s and the 5 mm pulse as [Ceiling \
        algorithm] section 2.3 (the pulse as a raised cosine, so that its derivative is \
        bounded); speed 20 m/s.";
    const DEFAULT_EXPERIMENT: Experiment = Experiment {
        start_time: 0.0,
        stop_time: 10.0,
        step_size: 1e-3,
    };
    const VARIABLES: &'static [Var<Self>] = &[
        Var::<Self>::selector_parameter(
            "profile",
            &PROFILE,
            "Road profile (an Integer: the item's number).",
            |m| m.profile,
            |m, x| m.profile = x,
        ),
        Var::<Self>::parameter(
            "speed",
            "m/s",
            "Vehicle speed (>= 0); 0 = standing / shaker rig (time profiles use tau = t)",
            |m| m.speed,
            |m, x| m.speed = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "offset",
            "m",
            "Distance of this wheel behind the front axle: it sees the road at x = \
             speed*t - offset (time profiles delayed by offset/speed); flat lead-in for x < 0",
            |m| m.offset,
            |m, x| m.offset = x,
        ).min(-1e6).max(1e6),
        Var::<Self>::integer_parameter(
            "seed",
            "Random seed of the iso8608, iso8608_filter, wong and noise profiles (same seed = same road)",
            |m| m.seed,
            |m, x| m.seed = x,
        ),
        Var::<Self>::integer_parameter(
            "random.harmonics",
            "Number of harmonics of iso8608, wong (log-spaced bins) and noise (equal bins)",
            |m| m.harmonics,
            |m, x| m.harmonics = x,
        )
        .range(1.0, 100_000.0),
        Var::<Self>::parameter(
            "random.n_min",
            "1/m",
            "Lowest spatial frequency [cycles/m] of iso8608/wong; cut-off n_c of \
             iso8608_filter",
            |m| m.n_min,
            |m, x| m.n_min = x,
        ).min(0.0).max(100.0),
        Var::<Self>::parameter(
            "random.n_max",
            "1/m",
            "Highest spatial frequency [cycles/m] of iso8608/wong",
            |m| m.n_max,
            |m, x| m.n_max = x,
        ).min(0.0).max(100.0),
        Var::<Self>::parameter(
            "random.fade_in",
            "m",
            "Half-cosine fade-in length of iso8608/wong from x = 0 (0 = none)",
            |m| m.fade_in,
            |m, x| m.fade_in = x,
        )
        .min(0.0)
        .max(1e5),
        Var::<Self>::selector_parameter(
            "iso8608.class",
            &ISO_CLASS,
            "ISO 8608 road class of iso8608 and iso8608_filter (an Integer: the item's \
             number); Gd(n0) at n0 = 0.1 cycles/m.",
            |m| m.iso_class,
            |m, x| m.iso_class = x,
        ),
        Var::<Self>::calculated_parameter(
            "iso8608.Gd_n0",
            "m3",
            "Gd(n0) of the selected class (0 if the profile is not iso8608*)",
            |m| m.gd_n0,
        ),
        Var::<Self>::parameter(
            "wong.Csp",
            "",
            "Level Csp of the Wong road PSD S(n) = Csp*n^-N (n in cycles/m, S in m2/(cycles/m); \
             Csp in the unit that makes S so); smooth highway 4.8e-7, highway with gravel 4.4e-6",
            |m| m.wong_csp,
            |m, x| m.wong_csp = x,
        ).min(0.0).max(1.0),
        Var::<Self>::parameter(
            "wong.N",
            "",
            "Exponent N (dimensionless) of the Wong road PSD (2.1 for both highway surfaces)",
            |m| m.wong_n,
            |m, x| m.wong_n = x,
        ).min(0.0).max(10.0),
        Var::<Self>::parameter(
            "bump.height",
            "m",
            "Height of the bump or depth of the pothole (> 0)",
            |m| m.bump_height,
            |m, x| m.bump_height = x,
        ).min(0.0).max(10.0),
        Var::<Self>::parameter(
            "bump.width",
            "m",
            "Length of the bump or pothole along the road",
            |m| m.bump_width,
            |m, x| m.bump_width = x,
        ).min(0.0).max(1e4),
        Var::<Self>::parameter(
            "bump.start",
            "m",
            "Road distance where the bump/pothole begins",
            |m| m.bump_start,
            |m, x| m.bump_start = x,
        ).min(-1e6).max(1e6),
        Var::<Self>::parameter(
            "t_start",
            "s",
            "Start of sine/step/sweep/pulse/noise in the wheel's local time tau",
            |m| m.t_start,
            |m, x| m.t_start = x,
        ).min(-1e6).max(1e6),
        Var::<Self>::parameter(
            "sine.amplitude",
            "m",
            "Sine amplitude: z = A sin(2 pi f tau)",
            |m| m.sine_amplitude,
            |m, x| m.sine_amplitude = x,
        ).min(-10.0).max(10.0),
        Var::<Self>::parameter(
            "sine.frequency",
            "Hz",
            "Sine frequency (in time)",
            |m| m.sine_frequency,
            |m, x| m.sine_frequency = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "step.height",
            "m",
            "Step height",
            |m| m.step_height,
            |m, x| m.step_height = x,
        ).min(-10.0).max(10.0),
        Var::<Self>::parameter(
            "step.rise_time",
            "s",
            "Duration of the half-cosine edge of the step (0 = ideal step, dz_road = 0)",
            |m| m.step_rise_time,
            |m, x| m.step_rise_time = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "sweep.amplitude",
            "m",
            "Swept-sine amplitude",
            |m| m.sweep_amplitude,
            |m, x| m.sweep_amplitude = x,
        ).min(-10.0).max(10.0),
        Var::<Self>::parameter(
            "sweep.f0",
            "Hz",
            "Sweep start frequency",
            |m| m.sweep_f0,
            |m, x| m.sweep_f0 = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "sweep.f1",
            "Hz",
            "Sweep end frequency (> f0); the signal continues at f1 after the sweep",
            |m| m.sweep_f1,
            |m, x| m.sweep_f1 = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "sweep.duration",
            "s",
            "Sweep duration",
            |m| m.sweep_duration,
            |m, x| m.sweep_duration = x,
        ).min(0.0).max(1e6),
        Var::<Self>::boolean_parameter(
            "sweep.log",
            "true: logarithmic (exponential) sweep, equal time per octave; false: linear",
            |m| m.sweep_log,
            |m, x| m.sweep_log = x,
        ),
        Var::<Self>::parameter(
            "pulse.height",
            "m",
            "Height of the raised-cosine pulse h(1 - cos(2 pi tau/D))/2",
            |m| m.pulse_height,
            |m, x| m.pulse_height = x,
        ).min(-10.0).max(10.0),
        Var::<Self>::parameter(
            "pulse.duration",
            "s",
            "Duration D of the pulse",
            |m| m.pulse_duration,
            |m, x| m.pulse_duration = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "noise.rms",
            "m",
            "RMS of the band-limited white noise (flat PSD over 0..bandwidth)",
            |m| m.noise_rms,
            |m, x| m.noise_rms = x,
        ).min(0.0).max(10.0),
        Var::<Self>::parameter(
            "noise.bandwidth",
            "Hz",
            "Upper frequency of the band-limited white noise",
            |m| m.noise_bandwidth,
            |m, x| m.noise_bandwidth = x,
        ).min(0.0).max(1e3),
        Var::<Self>::parameter(
            "noise.fade_in",
            "s",
            "Half-cosine fade-in duration of the noise (0 = none)",
            |m| m.noise_fade_in,
            |m, x| m.noise_fade_in = x,
        ).min(0.0).max(1e3),
        Var::<Self>::calculated_parameter(
            "rms_design",
            "m",
            "Design RMS of the random profile (sqrt of the PSD integral; 0 if deterministic)",
            |m| m.rms_design,
        ),
        Var::<Self>::output(
            "z_road",
            "m",
            "Road height under the wheel (positive up)",
            |m| m.z_road,
        )
        .at(|m| &m.z_road),
        Var::<Self>::output(
            "dz_road",
            "m/s",
            "Exact time derivative of z_road (analytic)",
            |m| m.dz_road,
        )
        .at(|m| &m.dz_road),
        Var::<Self>::output(
            "x",
            "m",
            "Road distance of this wheel, speed*t - offset",
            |m| m.x,
        )
        .at(|m| &m.x),
    ];
}

impl Model for Road {
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        let (signal, gd_n0, rms) = self.build()?;
        self.signal = signal;
        self.gd_n0 = gd_n0;
        self.rms_design = rms;
        self.x = self.signal.x(start_time);
        self.check_domain(start_time)?;
        self.set_outputs(start_time);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.x = self.signal.x(t + h);
        self.check_domain(t + h)?;
        self.signal.step_filter(t, h);
        self.set_outputs(t + h);
        Ok(())
    }
}

fmi_cs::export_fmus!(Road);
