//! The harmonic roads advance their phasors by a constant rotation per step
//! (`spectral::Rotor`). Held to the direct sum (`RoadSignal::eval`, exact phase) over an
//! hour of simulated time, for several speeds, steps, classes and both clocks a master
//! keeps (`t = k·h` like libcosim's integer nanoseconds, `t += h` like FMPy).

use fmi_cs::Model;
use fmu_road::Road;

const TOL: f64 = 1e-12;

/// Largest |z − z_direct| and |dz − dz_direct| over `duration` of simulated time, comparing
/// every `every`-th step (and every step of the first 20 000): the error is largest just
/// before a re-anchor, and `every` (a prime) is coprime with the run lengths, so those
/// steps are met. (Comparing every step would spend most of the test in the direct sum.)
fn drift(mut r: Road, h: f64, duration: f64, accumulate: bool, every: usize) -> (f64, f64) {
    r.initialize(0.0).unwrap();
    let steps = (duration / h).round() as usize;
    let (mut ez, mut edz) = (0.0f64, 0.0f64);
    let mut t = 0.0;
    for k in 0..steps {
        r.do_step(t, h).unwrap();
        // the outputs are those at t + h, rounded as the FMU rounds it
        let t_out = t + h;
        t = if accumulate {
            t_out
        } else {
            (k + 1) as f64 * h
        };
        if k < 20_000 || k.is_multiple_of(every) || k + 1 == steps {
            let (z, dz) = r.signal.eval(t_out);
            ez = ez.max((r.z_road - z).abs());
            edz = edz.max((r.dz_road - dz).abs());
        }
    }
    (ez, edz)
}

fn road(profile: &str, speed: f64) -> Road {
    Road {
        profile: fmu_road::profile(profile),
        speed,
        offset: 1.3,
        ..Road::default()
    }
}

#[test]
fn recurrence_stays_within_1e_12_of_the_direct_sum_for_an_hour() {
    let hour = 3600.0;
    let cases: &[(&str, Road, f64, bool, f64)] = &[
        (
            "iso8608 B, 20 m/s, 1 ms, t=k*h",
            road("iso8608", 20.0),
            1e-3,
            false,
            hour,
        ),
        (
            "iso8608 B, 20 m/s, 1 ms, t+=h",
            road("iso8608", 20.0),
            1e-3,
            true,
            hour,
        ),
        // 36 million steps for an hour: ten minutes keep the test short
        (
            "iso8608 B, 40 m/s, 0.1 ms, 600 s",
            road("iso8608", 40.0),
            1e-4,
            true,
            600.0,
        ),
        (
            "iso8608 B, 0.5 m/s, 10 ms",
            road("iso8608", 0.5),
            1e-2,
            true,
            hour,
        ),
        (
            "iso8608 D, 30 m/s, 2 ms",
            Road {
                iso_class: fmu_road::iso_class("D"),
                ..road("iso8608", 30.0)
            },
            2e-3,
            false,
            hour,
        ),
        ("wong, 25 m/s, 5 ms", road("wong", 25.0), 5e-3, true, hour),
        ("noise, 1 ms", road("noise", 20.0), 1e-3, true, hour),
    ];
    let mut failed = Vec::new();
    for (label, r, h, acc, duration) in cases {
        let (ez, edz) = drift(r.clone(), *h, *duration, *acc, 101);
        println!("{label:<36} max |dz_road err| {edz:.2e} m/s, max |z_road err| {ez:.2e} m");
        if !(ez <= TOL && edz <= TOL) {
            failed.push(format!("{label}: {ez:e} m, {edz:e} m/s"));
        }
    }
    assert!(failed.is_empty(), "{failed:?}");
}

#[test]
fn variable_steps_are_the_direct_sum() {
    let mut r = road("iso8608", 20.0);
    r.initialize(0.0).unwrap();
    let mut t = 0.0;
    for k in 0..2000 {
        let h = if k % 2 == 0 { 1e-3 } else { 1.7e-3 };
        r.do_step(t, h).unwrap();
        t += h;
        let (z, dz) = r.signal.eval(t);
        assert_eq!(
            (r.z_road.to_bits(), r.dz_road.to_bits()),
            (z.to_bits(), dz.to_bits())
        );
    }
}
