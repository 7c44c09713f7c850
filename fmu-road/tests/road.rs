//! Road FMU, model level: spectra, delayed copies, closed forms, determinism, bad parameters.

use fmi_cs::{model_description, Model};
use fmu_road::{iso8608, Road, PROFILE};
use std::f64::consts::{PI, TAU};

fn road(profile: &str) -> Road {
    Road {
        profile: fmu_road::profile(profile),
        ..Road::default()
    }
}

/// Every profile name, in item order.
fn profiles() -> impl Iterator<Item = &'static str> {
    PROFILE.items.iter().map(|it| it.name)
}

fn init(mut r: Road) -> Road {
    r.initialize(0.0).unwrap();
    r
}

// ---------------------------------------------------------------------------------------
// Welch PSD estimate (own radix-2 FFT: no dependency for a test helper).

fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two());
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -TAU / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let (xr, xi) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - xr;
                im[b] = im[a] - xi;
                re[a] += xr;
                im[a] += xi;
            }
        }
        len <<= 1;
    }
}

/// One-sided PSD by Welch's method: Hann window, 50% overlap, mean removed per segment.
/// Returns (frequency resolution, PSD per bin k = 0..seg/2).
fn welch(x: &[f64], dx: f64, seg: usize) -> (f64, Vec<f64>) {
    let w: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (TAU * i as f64 / seg as f64).cos())
        .collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let mut psd = vec![0.0; seg / 2 + 1];
    let mut count = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let s = &x[start..start + seg];
        let mean = s.iter().sum::<f64>() / seg as f64;
        let mut re: Vec<f64> = s.iter().zip(&w).map(|(v, w)| (v - mean) * w).collect();
        let mut im = vec![0.0; seg];
        fft(&mut re, &mut im);
        for k in 0..=seg / 2 {
            let scale = if k == 0 || k == seg / 2 { 1.0 } else { 2.0 };
            psd[k] += scale * (re[k] * re[k] + im[k] * im[k]) * dx / u;
        }
        count += 1;
        start += seg / 2;
    }
    assert!(count >= 50, "too few segments for a real estimate: {count}");
    for p in &mut psd {
        *p /= count as f64;
    }
    (1.0 / (seg as f64 * dx), psd)
}

/// Compare estimated and target PSD per band: ratio of the band sums over the same bins.
fn band_ratios(df: f64, psd: &[f64], edges: &[f64], target: impl Fn(f64) -> f64) -> Vec<f64> {
    edges
        .windows(2)
        .map(|e| {
            let (mut est, mut exp) = (0.0, 0.0);
            for (k, p) in psd.iter().enumerate() {
                let f = k as f64 * df;
                if f >= e[0] && f < e[1] {
                    est += p;
                    exp += target(f);
                }
            }
            est / exp
        })
        .collect()
}

/// Samples of the road r(x) on a grid of `n` points, spacing `dx` (speed 1 m/s: t = x).
fn sample_distance(r: &Road, dx: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| r.signal.eval(i as f64 * dx).0).collect()
}

fn octaves_005_to_64() -> Vec<f64> {
    (0..=7).map(|k| 0.05 * 2f64.powi(k)).collect()
}

#[test]
fn iso8608_psd_matches_gd_per_octave_band() {
    // 13.1 km of class-C road sampled every 5 cm, 127 Welch segments of 204.8 m.
    let r = init(Road {
        speed: 1.0,
        fade_in: 0.0,
        seed: 7,
        iso_class: fmu_road::iso_class("C"),
        ..road("iso8608")
    });
    let gd = iso8608::class_gd_n0("C").unwrap();
    assert_eq!(r.gd_n0, gd);
    let dx = 0.05;
    let z = sample_distance(&r, dx, 1 << 18);
    let (df, psd) = welch(&z, dx, 4096);
    let ratios = band_ratios(df, &psd, &octaves_005_to_64(), |n| iso8608::iso_psd(gd, n));
    println!("ISO 8608 C, estimated/target per octave from 0.05 cycles/m: {ratios:.3?}");
    for (i, q) in ratios.iter().enumerate() {
        assert!((0.85..=1.15).contains(q), "octave {i}: ratio {q}");
    }
    // Variance of the samples vs the design RMS (the n^-2 road is dominated by its lowest
    // harmonics near 0.011 cycles/m, ~150 of which fit in the record: loose bound).
    let m = z.iter().sum::<f64>() / z.len() as f64;
    let var = z.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / z.len() as f64;
    let design = r.rms_design * r.rms_design;
    assert!(
        (var / design - 1.0).abs() < 0.3,
        "variance {var} vs design {design}"
    );
}

#[test]
fn wong_psd_matches_csp_per_octave_band() {
    let r = init(Road {
        speed: 1.0,
        fade_in: 0.0,
        seed: 3,
        wong_csp: iso8608::WONG_GRAVEL_HIGHWAY.0,
        wong_n: iso8608::WONG_GRAVEL_HIGHWAY.1,
        ..road("wong")
    });
    let dx = 0.05;
    let z = sample_distance(&r, dx, 1 << 18);
    let (df, psd) = welch(&z, dx, 4096);
    let (c, n) = iso8608::WONG_GRAVEL_HIGHWAY;
    let ratios = band_ratios(df, &psd, &octaves_005_to_64(), |f| c * f.powf(-n));
    println!("Wong gravel, estimated/target per octave: {ratios:.3?}");
    for (i, q) in ratios.iter().enumerate() {
        assert!((0.85..=1.15).contains(q), "octave {i}: ratio {q}");
    }
}

#[test]
fn noise_psd_is_flat_up_to_the_bandwidth() {
    let r = init(Road {
        speed: 0.0,
        noise_fade_in: 0.0,
        noise_rms: 0.004,
        ..road("noise")
    });
    assert!((r.rms_design - 0.004).abs() < 1e-15);
    let dt = 0.005;
    let z: Vec<f64> = (0..1 << 16)
        .map(|i| r.signal.eval(i as f64 * dt).0)
        .collect();
    let (df, psd) = welch(&z, dt, 1024);
    let level = 0.004 * 0.004 / 25.0;
    let edges: Vec<f64> = (0..=6).map(|k| 0.5 + 4.0 * k as f64).collect(); // 0.5..24.5 Hz
    let ratios = band_ratios(df, &psd, &edges, |_| level);
    println!("noise, estimated/target per 4 Hz band: {ratios:.3?}");
    for q in &ratios {
        assert!((0.85..=1.15).contains(q), "{ratios:?}");
    }
    // nothing above the band: 30..90 Hz carries < 1e-4 of the in-band level (leakage only)
    let above = band_ratios(df, &psd, &[30.0, 90.0], |_| level)[0];
    assert!(above < 1e-4, "content above 25 Hz: {above}");
}

// ---------------------------------------------------------------------------------------

/// Two wheels with the same seed, offsets differing by L, see the same road, the second
/// L/speed later — through `do_step` at 1 ms, as a master would drive them.
#[test]
fn rear_wheel_sees_a_delayed_copy() {
    let (v, h, lag_steps) = (20.0, 1e-3, 75); // L = 20 m/s · 75 ms = 1.5 m
    let l = v * h * lag_steps as f64;
    for p in [
        "iso8608",
        "wong",
        "double_bump",
        "bump",
        "sine",
        "sweep",
        "pulse",
        "noise",
        "step",
    ] {
        let mk = |offset: f64| {
            init(Road {
                speed: v,
                offset,
                seed: 42,
                // not on the 1 ms grid: sine and sweep start with a slope jump, where
                // round-off in τ may pick either side
                t_start: 0.2003,
                bump_start: 3.0,
                step_rise_time: 0.02,
                ..road(p)
            })
        };
        let (mut a, mut b) = (mk(0.4), mk(0.4 + l));
        let n = 5000;
        let mut za = Vec::with_capacity(n);
        let mut zb = Vec::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * h;
            a.do_step(t, h).unwrap();
            b.do_step(t, h).unwrap();
            za.push((a.z_road, a.dz_road));
            zb.push((b.z_road, b.dz_road));
        }
        let mut moved = 0.0f64;
        for k in 0..n - lag_steps {
            let (z1, d1) = za[k];
            let (z2, d2) = zb[k + lag_steps];
            assert!((z1 - z2).abs() < 1e-12, "{p} step {k}: z {z1} vs {z2}");
            assert!((d1 - d2).abs() < 1e-9, "{p} step {k}: dz {d1} vs {d2}");
            moved = moved.max(z1.abs());
        }
        assert!(moved > 1e-3, "{p}: the road never left zero ({moved})");
        // and the rear wheel really lags: not the same signal at the same time
        // (at least one lag's worth of samples must differ at equal times)
        let differ = (0..n).filter(|&k| za[k].0 != zb[k].0).count();
        assert!(
            differ >= lag_steps,
            "{p}: rear wheel not delayed ({differ})"
        );
    }
}

#[test]
fn double_bump_at_40_kmh_through_the_fmu() {
    // front wheel at 40 km/h sees [Riazian & Zarkandy] eq. (12) in time; rear wheel 1.4 m behind it
    // sees the same, 1.4/v later.
    let v = 40.0 / 3.6;
    let mut front = init(Road {
        speed: v,
        ..road("double_bump")
    });
    let mut rear = init(Road {
        speed: v,
        offset: 1.4,
        ..road("double_bump")
    });
    let h = 1e-3;
    let mut peak = (0.0f64, 0.0f64);
    for k in 0..4000 {
        let t = k as f64 * h;
        front.do_step(t, h).unwrap();
        rear.do_step(t, h).unwrap();
        let t1 = t + h;
        let w = 8.0 * PI * t1;
        let amp = if (0.5..=0.75).contains(&t1) {
            0.035
        } else if (3.0..=3.25).contains(&t1) {
            0.025
        } else {
            0.0
        };
        assert!(
            (front.z_road - amp * (1.0 - w.cos())).abs() < 1e-12,
            "t={t1}"
        );
        assert!(
            (front.dz_road - amp * 8.0 * PI * w.sin()).abs() < 1e-9,
            "t={t1}"
        );
        let tr = t1 - 1.4 / v;
        let wr = 8.0 * PI * tr;
        let amp_r = if (0.5..=0.75).contains(&tr) {
            0.035
        } else if (3.0..=3.25).contains(&tr) {
            0.025
        } else {
            0.0
        };
        assert!(
            (rear.z_road - amp_r * (1.0 - wr.cos())).abs() < 1e-12,
            "t={t1}"
        );
        peak = (peak.0.max(front.z_road), peak.1.max(rear.z_road));
    }
    assert!(peak.0 > 0.0699 && peak.1 > 0.0699);
}

/// Bump, pothole, pulse, sine, step values and derivatives through the model, against the
/// closed forms written out here independently.
#[test]
fn closed_forms_through_the_model() {
    let v = 10.0; // Table 7.6: 10 m/s, a = 0.008 m, width 1 m
    let mut n_checked = 0;
    for (p, sign) in [("bump", 1.0), ("pothole", -1.0)] {
        let r = init(Road {
            speed: v,
            offset: 0.5,
            bump_start: 2.0,
            ..road(p)
        });
        for k in 0..400 {
            let t = k as f64 * 1e-3;
            let s = v * t - 0.5 - 2.0;
            let (ze, dze) = if (0.0..=1.0).contains(&s) {
                (
                    sign * 0.004 * (1.0 - (TAU * s).cos()),
                    sign * 0.004 * TAU * (TAU * s).sin() * v,
                )
            } else {
                (0.0, 0.0)
            };
            let (z, dz) = r.signal.eval(t);
            assert!(
                (z - ze).abs() < 1e-15 && (dz - dze).abs() < 1e-12,
                "{p} t={t}"
            );
            n_checked += 1;
        }
    }
    // pulse: 5 mm raised cosine of 50 ms starting at tau = 0.1 s
    let r = init(Road {
        t_start: 0.1,
        speed: 0.0,
        ..road("pulse")
    });
    for k in 0..300 {
        let t = k as f64 * 1e-3;
        let s = t - 0.1;
        let (ze, dze) = if (0.0..=0.05).contains(&s) {
            let u = TAU * s / 0.05;
            (0.0025 * (1.0 - u.cos()), 0.0025 * TAU / 0.05 * u.sin())
        } else {
            (0.0, 0.0)
        };
        let (z, dz) = r.signal.eval(t);
        assert!(
            (z - ze).abs() < 1e-15 && (dz - dze).abs() < 1e-12,
            "pulse t={t}"
        );
        n_checked += 1;
    }
    // sine 5 mm, 2 Hz ([Guglielmino 2008] Figs. 7.40–7.42), rear wheel 3 m back at 15 m/s
    let r = init(Road {
        speed: 15.0,
        offset: 3.0,
        ..road("sine")
    });
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let tau = t - 3.0 / 15.0;
        let (ze, dze) = if tau >= 0.0 {
            (
                0.005 * (4.0 * PI * tau).sin(),
                0.005 * 4.0 * PI * (4.0 * PI * tau).cos(),
            )
        } else {
            (0.0, 0.0)
        };
        let (z, dz) = r.signal.eval(t);
        assert!(
            (z - ze).abs() < 1e-15 && (dz - dze).abs() < 1e-13,
            "sine t={t}"
        );
        n_checked += 1;
    }
    // step of 1 cm with a 20 ms half-cosine edge
    let r = init(Road {
        speed: 0.0,
        step_rise_time: 0.02,
        ..road("step")
    });
    for k in 0..100 {
        let t = k as f64 * 1e-3;
        let (ze, dze) = if t < 0.02 {
            (
                0.005 * (1.0 - (PI * t / 0.02).cos()),
                0.005 * PI / 0.02 * (PI * t / 0.02).sin(),
            )
        } else {
            (0.01, 0.0)
        };
        let (z, dz) = r.signal.eval(t);
        assert!(
            (z - ze).abs() < 1e-15 && (dz - dze).abs() < 1e-12,
            "step t={t}"
        );
        n_checked += 1;
    }
    println!("{n_checked} closed-form points checked");
}

/// `dz_road` against a central difference of `z_road`, for every stateless profile
/// (the forming filter has a white-noise input; see its own tests).
#[test]
fn dz_road_is_the_derivative_of_z_road_for_every_profile() {
    let d = 1e-7;
    for p in profiles().filter(|p| *p != "iso8608_filter") {
        let r = init(Road {
            speed: 13.0,
            offset: 0.7,
            t_start: 0.3,
            bump_start: 2.0,
            step_rise_time: 0.05,
            sweep_duration: 3.0,
            sweep_f1: 20.0,
            harmonics: 200,
            ..road(p)
        });
        let mut worst = 0.0f64;
        for k in 0..600 {
            let t = 0.0123 + k as f64 * 0.00977;
            let fd = (r.signal.eval(t + d).0 - r.signal.eval(t - d).0) / (2.0 * d);
            let dz = r.signal.eval(t).1;
            let err = (fd - dz).abs() / (1e-3 + dz.abs());
            worst = worst.max(err);
            assert!(err < 1e-5, "{p} at t={t}: fd {fd} vs dz {dz}");
        }
        println!("{p}: worst relative FD mismatch {worst:.1e}");
    }
}

#[test]
fn lead_in_is_flat_and_continuous() {
    // iso8608 without fade-in: z = r(0) for x < 0, continuous at x = 0
    let r = init(Road {
        offset: 10.0,
        fade_in: 0.0,
        ..road("iso8608")
    });
    let t0 = 10.0 / r.speed;
    let before = r.signal.eval(0.1);
    let at = r.signal.eval(t0 + 1e-9);
    assert_eq!(before.1, 0.0);
    assert!(before.0 != 0.0 && (before.0 - at.0).abs() < 1e-9);
    // The lead-in holds r(0) as the direct sum gives it at x = 0 exactly (kept once, not
    // summed every step): bit for bit.
    let r = init(Road {
        offset: 10.0,
        speed: 10.0,
        fade_in: 0.0,
        ..road("iso8608")
    });
    assert_eq!(r.signal.x(1.0), 0.0);
    assert_eq!(
        r.signal.eval(0.5).0.to_bits(),
        r.signal.eval(1.0).0.to_bits()
    );
    // with the default fade-in the road starts at 0
    let r = init(Road {
        offset: 10.0,
        ..road("iso8608")
    });
    assert_eq!(r.signal.eval(0.1), (0.0, 0.0));
    assert!(r.signal.eval(t0 + 1e-6).0.abs() < 1e-12);
    assert!(r.signal.eval(t0 + 1.0).0 != 0.0);
}

#[test]
fn same_seed_bit_identical_different_seed_different() {
    for p in ["iso8608", "iso8608_filter", "wong", "noise"] {
        let run = |seed: i32| {
            let mut r = init(Road {
                seed,
                noise_fade_in: 0.0,
                ..road(p)
            });
            let mut out = Vec::new();
            for k in 0..3000 {
                r.do_step(k as f64 * 1e-3, 1e-3).unwrap();
                out.push((r.z_road.to_bits(), r.dz_road.to_bits()));
            }
            out
        };
        let a = run(5);
        assert_eq!(a, run(5), "{p}: same seed must be bit-identical");
        let b = run(6);
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert!(
            differ > 2900,
            "{p}: seeds 5 and 6 differ at only {differ} steps"
        );
    }
}

#[test]
fn initialize_is_idempotent_and_state_round_trips() {
    for p in profiles() {
        let mut r = road(p);
        r.initialize(0.0).unwrap();
        let first = r.clone();
        r.initialize(0.0).unwrap();
        assert_eq!(r, first, "{p}: initialize not idempotent");
        for k in 0..500 {
            r.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        // FMU state: serialize mid-run, restore, continue: identical to the original
        let bytes = postcard::to_allocvec(&r).unwrap();
        let mut s: Road = postcard::from_bytes(&bytes).unwrap();
        for k in 500..1000 {
            r.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            s.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            assert_eq!(r.z_road.to_bits(), s.z_road.to_bits(), "{p}");
            assert_eq!(r.dz_road.to_bits(), s.dz_road.to_bits(), "{p}");
        }
    }
}

#[test]
fn forming_filter_through_the_model() {
    // class B at 20 m/s, variable steps: stationary σ² = π n0² Gd / (2 n_c)
    let mut r = init(Road {
        speed: 20.0,
        ..road("iso8608_filter")
    });
    let var = PI * 0.01 * 64e-6 / (2.0 * 0.011);
    assert!((r.rms_design * r.rms_design - var).abs() < 1e-15);
    assert_eq!((r.z_road, r.dz_road), (0.0, 0.0)); // starts level
    let (mut t, mut s2, mut tw) = (0.0, 0.0, 0.0);
    let mut k = 0u64;
    while t < 3000.0 {
        let h = [1e-3, 4e-3, 2.5e-2][(k % 3) as usize];
        r.do_step(t, h).unwrap();
        t += h;
        k += 1;
        if t > 20.0 {
            s2 += r.z_road * r.z_road * h;
            tw += h;
        }
    }
    let est = s2 / tw;
    assert!((est / var - 1.0).abs() < 0.1, "variance {est:e} vs {var:e}");
    // a rear wheel 2 m back starts 0.1 s later, level
    let mut rear = init(Road {
        speed: 20.0,
        offset: 2.0,
        ..road("iso8608_filter")
    });
    for k in 0..100 {
        rear.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        assert_eq!(rear.z_road, 0.0);
    }
    rear.do_step(0.1, 1e-3).unwrap();
    assert!(rear.z_road != 0.0);
}

#[test]
fn bad_parameters_are_refused_naming_the_parameter() {
    type Case = (&'static str, fn(&mut Road), &'static str);
    let cases: &[Case] = &[
        ("iso8608", |r| r.speed = -1.0, "'speed'"),
        ("flat", |r| r.speed = f64::NAN, "'speed'"),
        ("flat", |r| r.offset = f64::INFINITY, "'offset'"),
        ("flat", |r| r.profile = 0, "'profile'"),
        ("flat", |r| r.profile = 13, "'profile'"),
        ("iso8608", |r| r.iso_class = 9, "'iso8608.class'"),
        ("iso8608_filter", |r| r.iso_class = 0, "'iso8608.class'"),
        ("iso8608", |r| r.harmonics = 0, "'random.harmonics'"),
        ("noise", |r| r.harmonics = -5, "'random.harmonics'"),
        ("iso8608", |r| r.n_min = 0.0, "'random.n_min'"),
        ("iso8608_filter", |r| r.n_min = -0.01, "'random.n_min'"),
        ("wong", |r| r.n_max = 0.005, "'random.n_max'"),
        ("iso8608", |r| r.fade_in = -1.0, "'random.fade_in'"),
        ("wong", |r| r.wong_csp = 0.0, "'wong.Csp'"),
        ("wong", |r| r.wong_n = f64::NAN, "'wong.N'"),
        ("bump", |r| r.bump_width = 0.0, "'bump.width'"),
        ("pothole", |r| r.bump_height = -0.008, "'bump.height'"),
        ("bump", |r| r.bump_start = f64::NAN, "'bump.start'"),
        ("sine", |r| r.sine_frequency = 0.0, "'sine.frequency'"),
        ("sine", |r| r.t_start = f64::NAN, "'t_start'"),
        ("step", |r| r.step_rise_time = -0.1, "'step.rise_time'"),
        ("sweep", |r| r.sweep_f1 = 0.005, "'sweep.f1'"),
        ("sweep", |r| r.sweep_f0 = 0.0, "'sweep.f0'"),
        ("sweep", |r| r.sweep_duration = 0.0, "'sweep.duration'"),
        ("pulse", |r| r.pulse_duration = 0.0, "'pulse.duration'"),
        ("pulse", |r| r.pulse_height = f64::NAN, "'pulse.height'"),
        ("noise", |r| r.noise_bandwidth = 0.0, "'noise.bandwidth'"),
        ("noise", |r| r.noise_rms = -1.0, "'noise.rms'"),
        ("noise", |r| r.noise_fade_in = f64::NAN, "'noise.fade_in'"),
    ];
    for (p, set, name) in cases {
        let mut r = road(p);
        set(&mut r);
        let e = r
            .initialize(0.0)
            .expect_err(&format!("{p}: {name} accepted"));
        assert!(e.contains(name), "{p}: error '{e}' does not name {name}");
    }
    // a parameter the selected profile does not use is not checked
    let mut r = road("sine");
    r.bump_width = 0.0;
    r.initialize(0.0).unwrap();
    println!("{} bad-parameter cases refused", cases.len());
}

#[test]
fn variable_table_is_conformant() {
    let problems = model_description::table_problems::<Road>();
    assert!(problems.is_empty(), "{problems:?}");
    let xml = model_description::model_description_xml::<Road>();
    for name in [
        "z_road",
        "dz_road",
        "iso8608.class",
        "random.harmonics",
        "sweep.log",
    ] {
        assert!(xml.contains(&format!("name=\"{name}\"")), "{name} missing");
    }
    // every profile initializes with the defaults
    for p in profiles() {
        init(road(p));
    }
}

/// Issue 10: far along the road (large offset, late start) the harmonic profiles either
/// are exact — the same height as the same road point reached from nearby — or refuse.
#[test]
fn far_roads_are_exact_or_refused() {
    for offset in [-5e15, -2e16, -1e18] {
        let mut r = Road {
            offset,
            ..road("iso8608")
        };
        let e = r.initialize(0.0).unwrap_err();
        assert!(e.contains("offset"), "{e}");
    }
    let mut r = road("noise");
    let e = r.initialize(1e15).unwrap_err();
    assert!(e.contains("time t"), "{e}");
    // Inside the limit: a wheel 1e7 m behind sees the road point x at the time a wheel
    // with offset 0 does when it is at x (exact to the documented 1.5e-6 of amplitude).
    let speed = 20.0;
    let far = Road {
        offset: -1e7,
        speed,
        ..road("iso8608")
    };
    let mut far = far;
    far.initialize(0.0).unwrap();
    let mut near = road("iso8608");
    near.initialize(1e7 / speed).unwrap();
    let (a, b) = (far.z_road, near.z_road);
    let rms = far.rms_design;
    assert!(
        (a - b).abs() <= 1.5e-6 * rms * 10.0,
        "{a} vs {b}, rms {rms}"
    );
    // Stepping past the limit is refused, not garbage.
    let mut r = Road {
        offset: -(fmu_road::MAX_PHASE_TURNS / 10.0) + 1.0,
        ..road("iso8608")
    };
    r.initialize(0.0).unwrap();
    assert!(r.do_step(0.0, 1.0).unwrap_err().starts_with("x = "));
}
