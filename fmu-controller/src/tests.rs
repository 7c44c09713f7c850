//! Unit tests: switching truth tables, closed forms, timing, noise, chatter removal,
//! parameter checks and the swappability of the port set.

use crate::controller::{
    clip_damping, cubic_extrapolation_weights, gaussian, Controller, Demand, Law, Sensors,
    CHATTER_WINDOW, COMMON_ROWS, INPUT_NAMES,
};
use crate::fuzzy;
use crate::*;
use fmi_cs::model_description::{table_problems, Access, Causality, VarType};
use fmi_cs::Model;

// ----- helpers -------------------------------------------------------------------------

fn s(deflection: f64, v_rel: f64, v_body: f64, a_body: f64, v_wheel: f64) -> Sensors {
    Sensors {
        deflection,
        v_rel,
        v_body,
        a_body,
        v_wheel,
        ..Default::default()
    }
}

/// Set a Real variable by name through the table, as a master would.
fn set_real<M: Describe>(m: &mut M, name: &str, x: f64) {
    let v = M::VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"));
    match v.access {
        Access::Real(_, Some(set)) => set(m, x),
        _ => panic!("{name} is not a settable Real"),
    }
}

fn set_bool<M: Describe>(m: &mut M, name: &str, x: bool) {
    let v = M::VARIABLES.iter().find(|v| v.name == name).unwrap();
    match v.access {
        Access::Boolean(_, Some(set)) => set(m, x),
        _ => panic!("{name} is not a settable Boolean"),
    }
}

/// Signature of a variable as an importer sees it.
fn ports<M: Describe>() -> Vec<(String, Causality, VarType, String, usize)> {
    M::VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.causality, Causality::Input | Causality::Output))
        .map(|(i, v)| {
            (
                v.name.to_string(),
                v.causality,
                v.var_type(),
                v.unit.to_string(),
                i,
            )
        })
        .collect()
}

macro_rules! for_all_models {
    ($f:ident) => {{
        vec![
            (
                PassiveController::MODEL_IDENTIFIER,
                $f::<PassiveController>(),
            ),
            (
                SkyhookOnOffController::MODEL_IDENTIFIER,
                $f::<SkyhookOnOffController>(),
            ),
            (
                SkyhookContinuousController::MODEL_IDENTIFIER,
                $f::<SkyhookContinuousController>(),
            ),
            (
                GroundhookController::MODEL_IDENTIFIER,
                $f::<GroundhookController>(),
            ),
            (
                HybridSkyGroundController::MODEL_IDENTIFIER,
                $f::<HybridSkyGroundController>(),
            ),
            (AddController::MODEL_IDENTIFIER, $f::<AddController>()),
            (
                SkyhookAddController::MODEL_IDENTIFIER,
                $f::<SkyhookAddController>(),
            ),
            (
                BalanceController::MODEL_IDENTIFIER,
                $f::<BalanceController>(),
            ),
            (
                HybridBalanceController::MODEL_IDENTIFIER,
                $f::<HybridBalanceController>(),
            ),
            (FuzzyController::MODEL_IDENTIFIER, $f::<FuzzyController>()),
            (
                FuzzyVscController::MODEL_IDENTIFIER,
                $f::<FuzzyVscController>(),
            ),
        ]
    }};
}

/// Drive a controller like a master: set inputs, read outputs (update_outputs), step.
/// Returns the force demand read at each communication point before its step.
fn run<L: Law>(c: &mut Controller<L>, h: f64, inputs: &[Sensors]) -> Vec<(f64, bool, i32)>
where
    Controller<L>: Describe,
{
    c.initialize(0.0).unwrap();
    let mut out = Vec::with_capacity(inputs.len());
    let mut t = 0.0;
    for (n, u) in inputs.iter().enumerate() {
        c.u = *u;
        c.update_outputs();
        out.push((c.force_demand, c.damper_on, c.switch_count));
        c.do_step(t, h).unwrap();
        t = (n + 1) as f64 * h;
    }
    out
}

// ----- tables and swappability ----------------------------------------------------------

#[test]
fn every_table_is_conformant() {
    fn problems<M: Describe>() -> Vec<String> {
        table_problems::<M>()
    }
    for (id, p) in for_all_models!(problems) {
        assert!(p.is_empty(), "{id}: {p:?}");
    }
}

#[test]
fn every_controller_has_the_same_ports_and_value_references() {
    let all = for_all_models!(ports);
    let (id0, reference) = &all[0];
    assert_eq!(reference.len(), 12, "8 inputs + 4 outputs");
    let inputs: Vec<&str> = reference
        .iter()
        .filter(|p| p.1 == Causality::Input)
        .map(|p| p.0.as_str())
        .collect();
    assert_eq!(inputs, INPUT_NAMES);
    for (id, p) in &all {
        assert_eq!(p, reference, "{id} differs from {id0}");
    }
    // Model identifiers are unique (one .fmu each).
    let mut ids: Vec<&str> = all.iter().map(|(id, _)| *id).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 11);
}

#[test]
fn law_rows_follow_the_common_rows_and_are_wired() {
    assert_eq!(PassiveController::VARIABLES[COMMON_ROWS].name, "c");
    let mut m = SkyhookOnOffController::default();
    set_real(&mut m, "c_max", 1234.0);
    set_real(&mut m, "c_min", 12.0);
    assert_eq!((m.law.c_min, m.law.c_max), (12.0, 1234.0));
    set_real(&mut m, "noise_std.a_wheel", 0.5);
    assert_eq!(m.noise_std.a_wheel, 0.5);
    set_real(&mut m, "f_tyre_dyn", 7.0);
    assert_eq!(m.u.f_tyre_dyn, 7.0);
}

#[test]
fn force_demand_declares_feedthrough_from_all_inputs() {
    for v in BalanceController::VARIABLES {
        if v.causality == Causality::Output {
            assert_eq!(v.depends_on, &INPUT_NAMES[..], "{}", v.name);
        }
    }
}

// ----- closed forms ---------------------------------------------------------------------

#[test]
fn clip_damping_is_the_coefficient_clip() {
    // Inside the band: unchanged; c = f/(-v).
    assert_eq!(
        clip_damping(-500.0, 0.1, 1000.0, 10000.0),
        -500.0f64.max(-1000.0)
    );
    assert_eq!(clip_damping(-5000.0, 0.1, 1000.0, 10000.0), -1000.0);
    assert_eq!(clip_damping(-5000.0, 1.0, 1000.0, 10000.0), -5000.0);
    assert_eq!(clip_damping(-50000.0, 1.0, 1000.0, 10000.0), -10000.0);
    // Non-dissipative desire -> c_min; v_rel < 0 mirrors.
    assert_eq!(clip_damping(300.0, 1.0, 1000.0, 10000.0), -1000.0);
    assert_eq!(clip_damping(5000.0, -1.0, 1000.0, 10000.0), 5000.0);
    assert_eq!(clip_damping(-300.0, -1.0, 1000.0, 10000.0), 1000.0);
    assert_eq!(clip_damping(123.0, 0.0, 1000.0, 10000.0), 0.0);
}

#[test]
fn cubic_weights_reproduce_cubics_exactly() {
    let w = cubic_extrapolation_weights();
    let sum: f64 = w.iter().sum();
    assert!((sum - 1.0).abs() < 1e-12, "constants reproduced: {sum}");
    // y = 3 − 2x + 0.5x² − 0.01x³ on x_j = j − 19, value at x = 1.
    let p = |x: f64| 3.0 - 2.0 * x + 0.5 * x * x - 0.01 * x * x * x;
    let y: Vec<f64> = (0..CHATTER_WINDOW).map(|j| p(j as f64 - 19.0)).collect();
    let est: f64 = w.iter().zip(&y).map(|(a, b)| a * b).sum();
    assert!((est - p(1.0)).abs() < 1e-9, "{est} vs {}", p(1.0));
    // A quartic is not reproduced (the fit is a real least-squares cubic, not interpolation).
    let q = |x: f64| x.powi(4);
    let est4: f64 = (0..CHATTER_WINDOW).map(|j| w[j] * q(j as f64 - 19.0)).sum();
    assert!((est4 - q(1.0)).abs() > 1.0);
}

#[test]
fn gaussian_noise_is_deterministic_and_standard() {
    assert_eq!(gaussian(7, 123, 3).to_bits(), gaussian(7, 123, 3).to_bits());
    assert_ne!(gaussian(7, 123, 3), gaussian(8, 123, 3));
    assert_ne!(gaussian(7, 123, 3), gaussian(7, 124, 3));
    assert_ne!(gaussian(7, 123, 3), gaussian(7, 123, 4));
    let n = 200_000u64;
    let (mut m1, mut m2) = (0.0, 0.0);
    for k in 0..n {
        let z = gaussian(42, k, 1);
        m1 += z;
        m2 += z * z;
    }
    let mean = m1 / n as f64;
    let var = m2 / n as f64 - mean * mean;
    // 5-sigma bounds for mean (1/sqrt(n)) and variance (sqrt(2/n)).
    assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
    assert!(
        (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
        "var {var}"
    );
    // Successive samples uncorrelated.
    let mut r = 0.0;
    for k in 0..n - 1 {
        r += gaussian(42, k, 1) * gaussian(42, k + 1, 1);
    }
    assert!((r / n as f64).abs() < 5.0 / (n as f64).sqrt());
}

// ----- truth tables over sign quadrants -------------------------------------------------

const SIGNS: [f64; 2] = [1.0, -1.0];

#[test]
fn passive_truth_table() {
    let mut l = Passive { c: 2000.0 };
    for vr in SIGNS {
        let d = l.demand(&s(0.0, 0.3 * vr, 0.0, 0.0, 0.0));
        assert_eq!(d.force, -2000.0 * 0.3 * vr);
        assert!(d.on);
    }
}

#[test]
fn skyhook_on_off_truth_table() {
    let mut l = SkyhookOnOff {
        c_min: 100.0,
        c_max: 1000.0,
    };
    for vb in SIGNS {
        for vr in SIGNS {
            let d = l.demand(&s(0.0, 0.2 * vr, 0.5 * vb, 0.0, 0.0));
            let on = vb * vr > 0.0;
            assert_eq!(d.on, on, "vb {vb} vr {vr}");
            let c = if on { 1000.0 } else { 100.0 };
            assert_eq!(d.force, -c * 0.2 * vr);
            assert!(d.force * vr <= 0.0, "dissipative");
        }
    }
}

#[test]
fn skyhook_continuous_truth_table_and_clip() {
    let mut l = SkyhookContinuous {
        c_min: 100.0,
        c_max: 10000.0,
        c_sky: 2000.0,
    };
    for vb in SIGNS {
        for vr in SIGNS {
            let d = l.demand(&s(0.0, 0.5 * vr, 0.25 * vb, 0.0, 0.0));
            if vb * vr > 0.0 {
                assert!(d.on);
                // c = c_sky·v_body/v_rel = 1000 inside [c_min, c_max]: f = −c_sky·v_body.
                assert!((d.force - (-2000.0 * 0.25 * vb)).abs() < 1e-12);
            } else {
                assert!(!d.on);
                assert_eq!(d.force, -100.0 * 0.5 * vr);
            }
        }
    }
    // Clipped at c_max: c_sky·v_body/v_rel = 2000·1/0.01 = 2e5 > c_max.
    let d = l.demand(&s(0.0, 0.01, 1.0, 0.0, 0.0));
    assert_eq!(d.force, -10000.0 * 0.01);
}

#[test]
fn groundhook_truth_table() {
    for continuous in [false, true] {
        let mut l = Groundhook {
            c_min: 100.0,
            c_max: 10000.0,
            c_gnd: 3000.0,
            continuous,
        };
        for vw in SIGNS {
            for vr in SIGNS {
                let d = l.demand(&s(0.0, 0.5 * vr, 0.0, 0.0, 0.2 * vw));
                let on = vw * vr < 0.0;
                assert_eq!(d.on, on, "vw {vw} vr {vr}");
                let expect = match (on, continuous) {
                    (true, false) => -10000.0 * 0.5 * vr,
                    (true, true) => 3000.0 * 0.2 * vw, // ideal groundhook, c = 1200
                    (false, _) => -100.0 * 0.5 * vr,
                };
                assert!((d.force - expect).abs() < 1e-12, "{continuous} {vw} {vr}");
                assert!(d.force * vr <= 0.0);
            }
        }
    }
}

#[test]
fn hybrid_truth_table_and_limits() {
    let mut l = HybridSkyGround {
        c_min: 0.0,
        c_max: 1e6,
        g: 1000.0,
        alpha: 0.25,
    };
    for vb in SIGNS {
        for vw in SIGNS {
            for vr in SIGNS {
                let (b, w, r) = (0.4 * vb, 0.2 * vw, 0.5 * vr);
                let d = l.demand(&s(0.0, r, b, 0.0, w));
                let sky = vb * vr > 0.0;
                let gnd = vw * vr < 0.0;
                let expect =
                    -1000.0 * (0.25 * if sky { b } else { 0.0 } - 0.75 * if gnd { w } else { 0.0 });
                assert!((d.force - expect).abs() < 1e-12, "{vb} {vw} {vr}");
                assert_eq!(d.on, sky || gnd);
                assert!(d.force * r <= 0.0);
            }
        }
    }
    // alpha = 1 is continuous skyhook with c_sky = g.
    let mut h = HybridSkyGround {
        c_min: 100.0,
        c_max: 5000.0,
        g: 2000.0,
        alpha: 1.0,
    };
    let mut sh = SkyhookContinuous {
        c_min: 100.0,
        c_max: 5000.0,
        c_sky: 2000.0,
    };
    for x in [
        s(0.0, 0.3, 0.2, 0.0, -0.4),
        s(0.0, -0.05, -0.7, 0.0, 0.1),
        s(0.0, 0.1, -0.2, 0.0, 0.3),
    ] {
        assert_eq!(h.demand(&x).force, sh.demand(&x).force);
    }
}

#[test]
fn add_truth_table() {
    let mut l = Add {
        c_min: 100.0,
        c_max: 1000.0,
    };
    for ab in SIGNS {
        for vr in SIGNS {
            // v_body deliberately of either sign: ADD must ignore it.
            for vb in SIGNS {
                let d = l.demand(&s(0.0, 0.2 * vr, vb, 3.0 * ab, 0.0));
                assert_eq!(d.on, ab * vr > 0.0);
                let c = if d.on { 1000.0 } else { 100.0 };
                assert_eq!(d.force, -c * 0.2 * vr);
            }
        }
    }
}

#[test]
fn skyhook_add_switches_between_regions() {
    let mut l = SkyhookAdd {
        c_min: 100.0,
        c_max: 1000.0,
        f_cross: 1.0 / std::f64::consts::TAU, // alpha = 1 s
    };
    for vb in SIGNS {
        for ab in SIGNS {
            for vr in SIGNS {
                // Skyhook region: |v_body| = 1 > alpha·|a_body| = 0.5.
                let d = l.demand(&s(0.0, 0.1 * vr, 1.0 * vb, 0.5 * ab, 0.0));
                assert_eq!(d.on, vb * vr > 0.0, "SH region {vb} {ab} {vr}");
                // ADD region: |v_body| = 0.1 < alpha·|a_body| = 2.
                let d = l.demand(&s(0.0, 0.1 * vr, 0.1 * vb, 2.0 * ab, 0.0));
                assert_eq!(d.on, ab * vr > 0.0, "ADD region {vb} {ab} {vr}");
            }
        }
    }
}

#[test]
fn balance_truth_table_x_xv_xvv() {
    let k = 20000.0;
    for (z1, z2) in [(0.0, 0.0), (0.0, 0.1), (0.1, 0.1)] {
        let mut l = Balance {
            b: 2.5,
            mu: 0.4,
            z1,
            z2,
            k_spring: k,
        };
        for x in SIGNS {
            for vr in SIGNS {
                let (dx, v) = (0.02 * x, 0.3 * vr);
                let mut sens = s(dx, v, 0.0, 0.0, 0.0);
                sens.f_spring = -k * dx; // linear spring, force on the body
                let d = l.demand(&sens);
                let on = x * vr < 0.0; // returning toward equilibrium
                assert_eq!(d.on, on, "x {x} vr {vr}");
                let expect = if on {
                    k * dx - z1 * k * v // cancels the spring (b·mu = 1) + z1 viscous
                } else {
                    -z2 * k * v
                };
                assert!((d.force - expect).abs() < 1e-9, "{z1} {z2} {x} {vr}");
                assert!(d.force * v <= 0.0, "dissipative");
            }
        }
    }
    // Partial cancellation with b = 2 at mu = 0.4: 80 %.
    let mut l = Balance {
        b: 2.0,
        ..Balance::default()
    };
    let mut sens = s(0.01, -0.1, 0.0, 0.0, 0.0);
    sens.f_spring = -200.0;
    assert!((l.demand(&sens).force - 0.8 * 200.0).abs() < 1e-12);
}

#[test]
fn hybrid_balance_truth_table() {
    let mut l = HybridBalance {
        b_r: 0.5,
        m_u: 500.0,
        b_2: 0.2,
        b_3: 0.1,
        c_crit: 10000.0,
    };
    // The cancelling force −F_s − m_u·a_w: pick its sign by f_spring, a_wheel = 0.
    for fsign in SIGNS {
        for vr in SIGNS {
            let v = 0.01 * vr;
            let mut x = s(0.0, v, 0.0, 0.0, 0.0);
            x.f_spring = -1000.0 * fsign; // cancel force = +1000·fsign
            let d = l.demand(&x);
            let fc = 0.5 * 1000.0 * fsign + 0.2 * (-10000.0 * v);
            if fc * v < 0.0 {
                assert!(d.on);
                assert!((d.force - fc).abs() < 1e-9);
            } else {
                assert!(!d.on);
                assert!((d.force - 0.1 * (-10000.0 * v)).abs() < 1e-12);
            }
            assert_eq!(d.on, fsign * vr < 0.0, "{fsign} {vr}");
        }
    }
    // Full cancellation makes the dynamic tyre force zero when on:
    // f_tyre_dyn = m_u·a_w + f_spring + f_damper.
    let mut full = HybridBalance {
        b_r: 1.0,
        b_2: 0.0,
        ..HybridBalance::default()
    };
    let mut x = s(0.0, 0.2, 0.0, 0.0, 0.0);
    x.f_spring = 3000.0; // cancel force −3000 − 1040 < 0 against v_rel > 0: on
    x.a_wheel = 2.0;
    let d = full.demand(&x);
    assert!(d.on);
    assert!((full.m_u * x.a_wheel + x.f_spring + d.force).abs() < 1e-9);
}

#[test]
fn fuzzy_surface_is_symmetric_and_large_where_signs_agree() {
    let (cmin, cmax) = (1000.0, 9000.0);
    let grid: Vec<f64> = (-12..=12).map(|i| i as f64 / 8.0).collect();
    for &vb in &grid {
        for &vr in &grid {
            let c = fuzzy::table_4_1(vb, vr, cmin, cmax);
            let c_rev = fuzzy::table_4_1(-vb, -vr, cmin, cmax);
            assert_eq!(c.to_bits(), c_rev.to_bits(), "symmetry at {vb} {vr}");
            assert!((cmin..=cmax).contains(&c));
            let mid = 0.5 * (cmin + cmax);
            if vb * vr > 0.0 {
                assert!(c > mid, "agree -> above Medium at {vb} {vr}: {c}");
            } else if vb * vr < 0.0 {
                assert!(c < mid, "disagree -> below Medium at {vb} {vr}: {c}");
            } else {
                assert!(
                    (c - mid).abs() < 1e-6,
                    "a Zero input -> Medium at {vb} {vr}: {c}"
                );
            }
        }
    }
    // Saturated corners: Large alone fires; its centroid over the cut triangle
    // (c_max − h .. c_max) is c_max − h/3.
    let h = 0.5 * (cmax - cmin);
    let c = fuzzy::table_4_1(2.0, 2.0, cmin, cmax);
    assert!((c - (cmax - h / 3.0)).abs() < 0.01 * h, "{c}");
    let c = fuzzy::table_4_1(-2.0, 2.0, cmin, cmax);
    assert!((c - (cmin + h / 3.0)).abs() < 0.01 * h, "{c}");
    // The exact piecewise-linear centroid agrees with a dense sampled Mamdani centroid.
    let tri = |x: f64, a: f64, b: f64, c: f64| {
        if x <= a || x >= c {
            0.0
        } else if x <= b {
            (x - a) / (b - a)
        } else {
            (c - x) / (c - b)
        }
    };
    let sampled = |vb: f64, vr: f64| {
        let (mb, mr) = (fuzzy::nzp(vb), fuzzy::nzp(vr));
        let mut st = [0.0f64; 3];
        for (i, b) in mb.iter().enumerate() {
            for (j, r) in mr.iter().enumerate() {
                let o = fuzzy::RULES_4_1[i][j];
                st[o] = st[o].max(b.min(*r));
            }
        }
        let mid = cmin + h;
        let sets = [
            (cmin - h, cmin, cmin + h),
            (cmin, mid, cmax),
            (cmax - h, cmax, cmax + h),
        ];
        let n = 200_000;
        let (mut num, mut den) = (0.0, 0.0);
        for p in 0..n {
            let c = cmin + (p as f64 + 0.5) * (cmax - cmin) / n as f64;
            let mu = (0..3).fold(0.0f64, |m, o| {
                m.max(st[o].min(tri(c, sets[o].0, sets[o].1, sets[o].2)))
            });
            num += mu * c;
            den += mu;
        }
        num / den
    };
    for (vb, vr) in [
        (0.3, 0.7),
        (-0.2, 0.9),
        (1.5, -0.1),
        (0.05, 0.05),
        (-0.6, -0.4),
        (0.0, 0.8),
    ] {
        let exact = fuzzy::table_4_1(vb, vr, cmin, cmax);
        let num = sampled(vb, vr);
        assert!((exact - num).abs() < 1e-3, "({vb}, {vr}): {exact} vs {num}");
    }
    // Through the law: f = −c·v_rel, dissipative.
    let mut l = Fuzzy::default();
    let d = l.demand(&s(0.0, 0.2, 0.2, 0.0, 0.0));
    assert!(d.on && d.force < 0.0);
}

#[test]
fn fuzzy_vsc_truth_table_and_crisp_limit() {
    let mut l = FuzzyVsc {
        eta: 20000.0,
        x_width: 0.01,
        v_width: 0.05,
    };
    for x in SIGNS {
        for vr in SIGNS {
            // Far outside the ramps: the crisp law (7.4).
            let (dx, v) = (0.05 * x, 0.5 * vr);
            let d = l.demand(&s(dx, v, 0.0, 0.0, 0.0));
            if x * vr < 0.0 {
                assert!(d.on);
                assert!((d.force - 20000.0 * dx).abs() < 1e-9, "balance force");
            } else {
                assert!(!d.on);
                assert_eq!(d.force, 0.0);
            }
            assert!(d.force * v <= 0.0);
        }
    }
    // Inside the ramps the weight is strictly between 0 and 1 and continuous.
    let u = fuzzy::vsc_weight(0.2, -0.2);
    assert!(u > 0.5 && u < 1.0, "{u}");
    assert_eq!(fuzzy::vsc_weight(0.0, 0.0), 0.5);
}

// ----- timing, idempotence, noise -------------------------------------------------------

fn sine_inputs(n: usize, h: f64) -> Vec<Sensors> {
    (0..n)
        .map(|i| {
            let t = i as f64 * h;
            let w = std::f64::consts::TAU * 1.3;
            Sensors {
                deflection: 0.02 * (w * t).sin(),
                v_rel: 0.02 * w * (w * t).cos(),
                v_body: 0.1 * (w * t + 0.7).sin(),
                a_body: -0.1 * w * (w * t + 0.7).cos(),
                v_wheel: 0.2 * (2.0 * w * t).cos(),
                a_wheel: 3.0 * (2.0 * w * t).sin(),
                f_spring: -20000.0 * 0.02 * (w * t).sin(),
                f_tyre_dyn: 500.0 * (w * t).cos(),
            }
        })
        .collect()
}

#[test]
fn zero_order_hold_between_samples() {
    let h = 1e-3;
    let inputs = sine_inputs(200, h);
    let mut c = Controller::with_law(Passive { c: 1000.0 });
    c.sample_period = 10e-3;
    let out = run(&mut c, h, &inputs);
    for (n, (f, _, _)) in out.iter().enumerate() {
        let k = n / 10; // sample taken at point 10k from the inputs there
        let expect = -1000.0 * inputs[10 * k].v_rel;
        assert_eq!(*f, expect, "point {n}");
    }
    // Default: a sample at every 1 ms step, feedthrough with no delay.
    let mut c = Controller::with_law(Passive { c: 1000.0 });
    let out = run(&mut c, h, &inputs);
    for (n, (f, _, _)) in out.iter().enumerate() {
        assert_eq!(*f, -1000.0 * inputs[n].v_rel);
    }
}

#[test]
fn update_outputs_is_idempotent_and_uses_the_latest_inputs() {
    let h = 1e-3;
    let inputs = sine_inputs(300, h);
    let mut a = BalanceController::default();
    a.chatter_removal = true;
    a.noise_std.v_rel = 0.01;
    a.noise_std.f_spring = 50.0;
    let mut b = a.clone();
    let ra = run(&mut a, h, &inputs);
    // b: at each point, first set garbage inputs and read, then call update_outputs
    // several times with the real ones: nothing may leak into the committed state.
    b.initialize(0.0).unwrap();
    let mut rb = Vec::new();
    for (n, u) in inputs.iter().enumerate() {
        b.u = Sensors::from_array([9.0, -9.0, 9.0, 9.0, -9.0, 9.0, 9e3, 9e3]);
        b.update_outputs();
        b.u = *u;
        b.update_outputs();
        b.update_outputs();
        rb.push((b.force_demand, b.damper_on, b.switch_count));
        b.do_step(n as f64 * h, h).unwrap();
    }
    assert_eq!(ra, rb);
}

#[test]
fn do_step_without_reading_outputs_takes_the_current_inputs() {
    // A master may set inputs and step without a get: the sample must still see them.
    let h = 1e-3;
    let mut c = Controller::with_law(Passive { c: 1000.0 });
    c.initialize(0.0).unwrap();
    c.u.v_rel = 0.5;
    c.do_step(0.0, h).unwrap();
    // Held inputs at t + h give the same demand.
    assert_eq!(c.force_demand, -500.0);
    c.u.v_rel = -0.25;
    c.update_outputs();
    assert_eq!(c.force_demand, 250.0);
}

#[test]
fn noise_is_deterministic_per_seed_and_has_the_set_std() {
    let h = 1e-3;
    let n = 20_000;
    let inputs = vec![Sensors::default(); n];
    let mk = |seed| {
        let mut c = Controller::with_law(Passive { c: 1.0 });
        c.noise_std.v_rel = 0.05;
        c.noise_seed = seed;
        c
    };
    let r1 = run(&mut mk(3), h, &inputs);
    let r2 = run(&mut mk(3), h, &inputs);
    let r3 = run(&mut mk(4), h, &inputs);
    let bits = |r: &Vec<(f64, bool, i32)>| r.iter().map(|x| x.0.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&r1), bits(&r2));
    assert_ne!(bits(&r1), bits(&r3));
    // f = −1·(v_rel + noise): std 0.05.
    let var = r1.iter().map(|x| x.0 * x.0).sum::<f64>() / n as f64;
    assert!(
        (var.sqrt() - 0.05).abs() < 0.05 * 5.0 / (2.0 * n as f64).sqrt(),
        "{}",
        var.sqrt()
    );
    // Noise off on other channels: a pure skyhook with noise only on a_wheel is unaffected.
    let mut q = Controller::with_law(SkyhookOnOff::default());
    q.noise_std.a_wheel = 10.0;
    let sine = sine_inputs(500, h);
    let mut q0 = Controller::with_law(SkyhookOnOff::default());
    assert_eq!(run(&mut q, h, &sine), run(&mut q0, h, &sine));
}

#[test]
fn state_round_trips_through_serialization() {
    let h = 1e-3;
    let inputs = sine_inputs(400, h);
    let mut a = BalanceController::default();
    a.chatter_removal = true;
    let full = run(&mut a.clone(), h, &inputs);
    // Run half, snapshot with postcard (as fmi2SerializeFMUstate), restore, continue.
    let mut b = a.clone();
    b.initialize(0.0).unwrap();
    for (n, u) in inputs[..200].iter().enumerate() {
        b.u = *u;
        b.update_outputs();
        b.do_step(n as f64 * h, h).unwrap();
    }
    let bytes = postcard::to_allocvec(&b).unwrap();
    let mut c: BalanceController = postcard::from_bytes(&bytes).unwrap();
    for (n, u) in inputs[200..].iter().enumerate() {
        c.u = *u;
        c.update_outputs();
        assert_eq!(c.force_demand, full[200 + n].0);
        assert_eq!(c.switch_count, full[200 + n].2);
        c.do_step((200 + n) as f64 * h, h).unwrap();
    }
}

// ----- switch counting and chatter removal ----------------------------------------------

/// Synthetic chatter around the balance switching axis: a slow suspension oscillation
/// (1 Hz, ±20 mm) with a small alternating velocity ripple (±2 mm/s at the 1 kHz sample
/// rate) — near every zero crossing of v_rel the sign of deflection·v_rel flips each
/// sample, as in [Riazian & Zarkandy] Fig. 3.
fn chatter_inputs(n: usize, h: f64) -> Vec<Sensors> {
    let k = 20000.0;
    (0..n)
        .map(|i| {
            let t = i as f64 * h;
            let w = std::f64::consts::TAU;
            let x = 0.02 * (w * t).sin();
            let ripple = if i.is_multiple_of(2) { 0.002 } else { -0.002 };
            Sensors {
                deflection: x,
                v_rel: 0.02 * w * (w * t).cos() + ripple,
                f_spring: -k * x,
                ..Default::default()
            }
        })
        .collect()
}

pub(crate) fn chatter_counts() -> (i32, i32, f64, f64, f64, f64) {
    let h = 1e-3;
    let inputs = chatter_inputs(4000, h);
    let mut raw = BalanceController::default();
    let mut smooth = BalanceController::default();
    set_bool(&mut smooth, "chatter_removal", true);
    set_real(&mut smooth, "chatter_band", 0.01);
    let r = run(&mut raw, h, &inputs);
    let s = run(&mut smooth, h, &inputs);
    let range = |v: &Vec<(f64, bool, i32)>| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x.0), hi.max(x.0))
            })
    };
    let (rlo, rhi) = range(&r);
    let (slo, shi) = range(&s);
    (raw.switches(), smooth.switches(), rlo, rhi, slo, shi)
}

#[test]
fn chatter_removal_reduces_switches_within_the_unsmoothed_range() {
    let (n_raw, n_smooth, rlo, rhi, slo, shi) = chatter_counts();
    println!("chatter test: switches without removal {n_raw}, with removal {n_smooth}");
    println!("demand range raw [{rlo:.1}, {rhi:.1}] N, smoothed [{slo:.1}, {shi:.1}] N");
    // 4 s at 1 Hz: 8 zero crossings of v_rel, each chattering over several samples.
    assert!(n_raw > 40, "the synthetic signal must chatter: {n_raw}");
    assert!(n_smooth * 2 < n_raw, "{n_smooth} vs {n_raw}");
    assert!(slo >= rlo && shi <= rhi);
}

#[test]
fn chatter_is_detected_only_near_the_axis() {
    // Same ripple, but a velocity offset keeps |v_rel| > band: never smoothed.
    let h = 1e-3;
    let inputs: Vec<Sensors> = (0..500usize)
        .map(|i| Sensors {
            deflection: -0.01,
            v_rel: 0.05 + if i.is_multiple_of(2) { 0.002 } else { -0.002 },
            f_spring: 200.0,
            ..Default::default()
        })
        .collect();
    let mut c = BalanceController::default();
    c.chatter_removal = true;
    c.initialize(0.0).unwrap();
    for (n, u) in inputs.iter().enumerate() {
        c.u = *u;
        c.update_outputs();
        assert!(!c.chatter_active);
        assert_eq!(c.force_demand, -200.0);
        c.do_step(n as f64 * h, h).unwrap();
    }
}

#[test]
fn switch_count_counts_on_off_transitions() {
    let h = 1e-3;
    // Skyhook on-off with v_body·v_rel alternating sign every 3 samples: 1 switch per 3.
    let inputs: Vec<Sensors> = (0..30)
        .map(|i| {
            s(
                0.0,
                0.1,
                if (i / 3) % 2 == 0 { 1.0 } else { -1.0 },
                0.0,
                0.0,
            )
        })
        .collect();
    let mut c = Controller::with_law(SkyhookOnOff::default());
    let out = run(&mut c, h, &inputs);
    assert_eq!(c.switches(), 9);
    assert_eq!(out.last().unwrap().2, 9);
    // The output count at a point includes that point's sample (feedthrough).
    assert_eq!(out[2].2, 0);
    assert_eq!(out[3].2, 1);
}

// ----- bad parameters ---------------------------------------------------------------------

#[test]
fn bad_parameters_are_refused_naming_the_parameter() {
    fn err<L: Law>(c: &mut Controller<L>) -> String
    where
        Controller<L>: Describe,
    {
        c.initialize(0.0).expect_err("must refuse")
    }
    let mut c = SkyhookOnOffController::default();
    c.law.c_min = 5000.0;
    c.law.c_max = 1000.0;
    assert!(err(&mut c).contains("'c_min'"));
    let mut c = PassiveController::default();
    c.sample_period = 0.0;
    assert!(err(&mut c).contains("'sample_period'"));
    c.sample_period = -1.0;
    assert!(err(&mut c).contains("'sample_period'"));
    let mut c = PassiveController::default();
    c.law.c = -1.0;
    assert!(err(&mut c).contains("'c'"));
    let mut c = BalanceController::default();
    c.law.b = f64::NAN;
    assert!(err(&mut c).contains("'b'"));
    let mut c = FuzzyController::default();
    c.law.v_rel_range = 0.0;
    assert!(err(&mut c).contains("'v_rel_range'"));
    let mut c = HybridSkyGroundController::default();
    c.law.alpha = 1.5;
    assert!(err(&mut c).contains("'alpha'"));
    let mut c = HybridBalanceController::default();
    c.law.m_u = -3.0;
    assert!(err(&mut c).contains("'m_u'"));
    let mut c = FuzzyVscController::default();
    c.noise_std.f_spring = -1.0;
    assert!(err(&mut c).contains("'noise_std.f_spring'"));
    let mut c = SkyhookAddController::default();
    c.law.f_cross = 0.0;
    assert!(err(&mut c).contains("'f_cross'"));
    // Defaults of every model initialize.
    fn ok<M: Model>() -> Result<(), String> {
        M::default().initialize(0.0)
    }
    for (id, r) in for_all_models!(ok) {
        assert!(r.is_ok(), "{id}: {r:?}");
    }
}

// ----- reuse of the committed sample's demand (Law::STATELESS) ---------------------------

/// A law asked every time: the same demand as `L`, but not declared stateless.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
struct AlwaysAsked<L>(L);

impl<L: Law> Law for AlwaysAsked<L> {
    fn check(&self) -> Result<(), String> {
        self.0.check()
    }
    fn demand(&mut self, s: &Sensors) -> Demand {
        self.0.demand(s)
    }
}

crate::controller_fmu!(AlwaysAsked<Fuzzy>, "AlwaysAskedFuzzy", "test", "test", []);
crate::controller_fmu!(
    AlwaysAsked<Balance>,
    "AlwaysAskedBalance",
    "test",
    "test",
    []
);

/// Issue 14: `do_step` reuses the demand of the sample it has just committed for the
/// outputs at `t + h` instead of asking a stateless law again. Every output an importer can
/// read (before and after each step, with and without reading in between) and the whole
/// serialized state are bit-identical to a law that is asked every time, for sample periods
/// shorter than, equal to and longer than the step, with noise and with chatter removal.
#[test]
fn reusing_the_committed_demand_changes_no_output_and_no_state() {
    fn compare<L: Law>(configure: impl Fn(&mut Controller<L>) + Copy)
    where
        Controller<L>: Describe,
        Controller<AlwaysAsked<L>>: Describe,
    {
        let h = 1e-3;
        let inputs = chatter_inputs(600, h);
        for period in [4e-4, 1e-3, 2.5e-3, 1e-2] {
            for noise in [false, true] {
                let mut a = Controller::<L>::default();
                configure(&mut a);
                a.sample_period = period;
                if noise {
                    a.noise_std.v_rel = 1e-3;
                }
                let mut b = Controller::with_law(AlwaysAsked(a.law.clone()));
                b.sample_period = a.sample_period;
                b.noise_std = a.noise_std;
                b.chatter_removal = a.chatter_removal;
                a.initialize(0.0).unwrap();
                b.initialize(0.0).unwrap();
                for (n, u) in inputs.iter().enumerate() {
                    let t = n as f64 * h;
                    (a.u, b.u) = (*u, *u);
                    // every third point the master steps without reading first
                    if n % 3 != 0 {
                        a.update_outputs();
                        b.update_outputs();
                        assert_eq!(
                            (a.force_demand.to_bits(), a.switch_count),
                            (b.force_demand.to_bits(), b.switch_count),
                            "read before the step, period {period} noise {noise} point {n}"
                        );
                    }
                    a.do_step(t, h).unwrap();
                    b.do_step(t, h).unwrap();
                    assert_eq!(
                        (
                            a.force_demand.to_bits(),
                            a.damper_on,
                            a.switch_count,
                            a.chatter_active
                        ),
                        (
                            b.force_demand.to_bits(),
                            b.damper_on,
                            b.switch_count,
                            b.chatter_active
                        ),
                        "period {period} noise {noise} point {n}"
                    );
                    assert_eq!(
                        postcard::to_allocvec(&a).unwrap(),
                        postcard::to_allocvec(&b).unwrap(),
                        "state, period {period} noise {noise} point {n}"
                    );
                }
                assert!(a.switch_count > 0, "the run switches");
            }
        }
    }
    compare::<Fuzzy>(|_| {});
    compare::<Balance>(|c| c.chatter_removal = true);
    compare::<Balance>(|_| {});
}
