//! Every law in closed loop with a quarter car (plain Rust, the co-simulation convention of
//! the set: 1 ms Gauss–Seidel steps, plant without feedthrough, controller with). This
//! checks the signs of the laws against real dynamics: a sign error shows up as a worse
//! or unstable response. Printed numbers are quoted in the closing note.

use fmi_cs::{Describe, Model};
use fmu_controller::controller::{gaussian, Controller, Law, Sensors};
use fmu_controller::laws::*;

// Quarter car (a generic passenger-car corner; assumption, not a table of the publications).
const MS: f64 = 300.0;
const MU: f64 = 40.0;
const K: f64 = 20000.0;
const KT: f64 = 200_000.0;
const H: f64 = 1e-3;
const T_END: f64 = 20.0;

/// State (z_s, v_s, z_u, v_u); derivative with damper force `fd` on the body and road `zr`.
fn deriv(y: [f64; 4], fd: f64, zr: f64) -> [f64; 4] {
    let fs = -K * (y[0] - y[2]);
    let ft = KT * (zr - y[2]);
    [y[1], (fs + fd) / MS, y[3], (-fs - fd + ft) / MU]
}

fn rk4(y: [f64; 4], fd: f64, zr: f64, h: f64) -> [f64; 4] {
    let add = |a: [f64; 4], b: [f64; 4], s: f64| {
        [
            a[0] + s * b[0],
            a[1] + s * b[1],
            a[2] + s * b[2],
            a[3] + s * b[3],
        ]
    };
    let k1 = deriv(y, fd, zr);
    let k2 = deriv(add(y, k1, h / 2.0), fd, zr);
    let k3 = deriv(add(y, k2, h / 2.0), fd, zr);
    let k4 = deriv(add(y, k3, h), fd, zr);
    let mut out = y;
    for i in 0..4 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// ISO 8608 class C road by the first-order forming filter ([Ceiling algorithm]), 20 m/s; deterministic.
fn road(n: usize) -> Vec<f64> {
    let v = 20.0;
    let (n0, n00, gq) = (0.1, 0.011, 256e-6);
    let mut z = vec![0.0; n];
    for k in 1..n {
        let w = gaussian(2026, k as u64, 0) / H.sqrt();
        let dz = -2.0 * std::f64::consts::PI * n00 * v * z[k - 1]
            + 2.0 * std::f64::consts::PI * n0 * (gq * v).sqrt() * w;
        z[k] = z[k - 1] + H * dz;
    }
    z
}

struct Metrics {
    rms_a_body: f64,
    rms_f_tyre: f64,
    max_deflection: f64,
    switches: i32,
}

fn closed_loop<L: Law>(mut c: Controller<L>) -> Metrics
where
    Controller<L>: Describe,
{
    let n = (T_END / H) as usize;
    let zr = road(n + 1);
    c.initialize(0.0).unwrap();
    let mut y = [0.0; 4];
    let mut fd = 0.0; // damper force held over the previous step
    let (mut sa, mut sf, mut maxd) = (0.0, 0.0, 0.0f64);
    for (k, &z_road) in zr.iter().take(n).enumerate() {
        let t = k as f64 * H;
        // Plant outputs at t (accelerations with the force held over the last step).
        let d = deriv(y, fd, z_road);
        let s = Sensors {
            deflection: y[0] - y[2],
            v_rel: y[1] - y[3],
            v_body: y[1],
            a_body: d[1],
            v_wheel: y[3],
            a_wheel: d[3],
            f_spring: -K * (y[0] - y[2]),
            f_tyre_dyn: KT * (z_road - y[2]),
        };
        sa += s.a_body * s.a_body;
        sf += s.f_tyre_dyn * s.f_tyre_dyn;
        maxd = maxd.max(s.deflection.abs());
        // Controller (feedthrough), then an ideal semi-active damper: it realises the
        // demand when dissipative and gives zero otherwise.
        c.u = s;
        c.update_outputs();
        let demand = c.force_demand;
        fd = if demand * s.v_rel <= 0.0 { demand } else { 0.0 };
        c.do_step(t, H).unwrap();
        y = rk4(y, fd, z_road, H);
        assert!(
            y.iter().all(|x| x.is_finite()) && y[0].abs() < 0.5 && y[2].abs() < 0.5,
            "unstable at t = {t}: {y:?} road {} fd {fd}",
            zr[k]
        );
    }
    Metrics {
        rms_a_body: (sa / n as f64).sqrt(),
        rms_f_tyre: (sf / n as f64).sqrt(),
        max_deflection: maxd,
        switches: c.switches(),
    }
}

const C_MIN: f64 = 300.0;
const C_MAX: f64 = 4000.0;

fn report(name: &str, m: &Metrics) {
    println!(
        "{name:<28} rms a_body {:6.3} m/s2   rms f_tyre_dyn {:7.1} N   max |defl| {:5.1} mm   switches {}",
        m.rms_a_body,
        m.rms_f_tyre,
        1e3 * m.max_deflection,
        m.switches
    );
}

#[test]
fn laws_in_closed_loop_with_a_quarter_car() {
    let hard = closed_loop(Controller::with_law(Passive { c: C_MAX }));
    let soft = closed_loop(Controller::with_law(Passive { c: C_MIN }));
    let mid = closed_loop(Controller::with_law(Passive { c: 1500.0 }));
    report("passive c_max", &hard);
    report("passive c_min", &soft);
    report("passive 1500", &mid);
    let sh = closed_loop(Controller::with_law(SkyhookOnOff {
        c_min: C_MIN,
        c_max: C_MAX,
    }));
    let shc = closed_loop(Controller::with_law(SkyhookContinuous {
        c_min: C_MIN,
        c_max: C_MAX,
        c_sky: 3000.0,
    }));
    let add = closed_loop(Controller::with_law(Add {
        c_min: C_MIN,
        c_max: C_MAX,
    }));
    let shadd = closed_loop(Controller::with_law(SkyhookAdd {
        c_min: C_MIN,
        c_max: C_MAX,
        f_cross: 2.0,
    }));
    let gh = closed_loop(Controller::with_law(Groundhook {
        c_min: C_MIN,
        c_max: C_MAX,
        c_gnd: 3000.0,
        continuous: false,
    }));
    let hy = closed_loop(Controller::with_law(HybridSkyGround {
        c_min: C_MIN,
        c_max: C_MAX,
        g: 3000.0,
        alpha: 0.5,
    }));
    let fz = closed_loop(Controller::with_law(Fuzzy {
        c_min: C_MIN,
        c_max: C_MAX,
        v_body_range: 0.3,
        v_rel_range: 0.5,
    }));
    let bal = closed_loop(Controller::with_law(Balance {
        k_spring: K,
        ..Balance::default()
    }));
    let mut bal_cr = Controller::with_law(Balance {
        k_spring: K,
        ..Balance::default()
    });
    bal_cr.chatter_removal = true;
    let bal_cr = closed_loop(bal_cr);
    let vsc = closed_loop(Controller::with_law(FuzzyVsc {
        eta: K,
        ..FuzzyVsc::default()
    }));
    let hb = closed_loop(Controller::with_law(HybridBalance {
        m_u: MU,
        c_crit: 2.0 * (K * MS).sqrt(),
        ..HybridBalance::default()
    }));
    report("SkyhookOnOff", &sh);
    report("SkyhookContinuous", &shc);
    report("ADD", &add);
    report("SkyhookADD", &shadd);
    report("Groundhook", &gh);
    report("HybridSkyGround", &hy);
    report("Fuzzy", &fz);
    report("Balance (X)", &bal);
    report("Balance + chatter removal", &bal_cr);
    report("FuzzyVSC", &vsc);
    report("HybridBalance", &hb);

    // Comfort laws beat the hard passive damper on body acceleration.
    for (name, m) in [
        ("SkyhookOnOff", &sh),
        ("SkyhookContinuous", &shc),
        ("ADD", &add),
        ("SkyhookADD", &shadd),
        ("Fuzzy", &fz),
    ] {
        assert!(
            m.rms_a_body < hard.rms_a_body,
            "{name}: {} vs {}",
            m.rms_a_body,
            hard.rms_a_body
        );
    }
    // ADD, the near-optimal comfort law, also beats the soft passive damper.
    assert!(
        add.rms_a_body < soft.rms_a_body,
        "{} vs {}",
        add.rms_a_body,
        soft.rms_a_body
    );
    // Groundhook is road-holding oriented: lower tyre-force fluctuation than the soft damper.
    assert!(gh.rms_f_tyre < soft.rms_f_tyre);
    // Chatter removal does not increase the number of switches in a real loop.
    assert!(bal_cr.switches <= bal.switches);
}
