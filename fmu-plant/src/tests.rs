//! Closed-form and property tests of the six plants. Numbers are printed
//! (`cargo test -p fmu-plant -- --nocapture`) for the report.

use crate::fmu::*;
use crate::mech::{Point, G, NMAX};
use crate::plant::Plant;
use crate::vehicles::*;
use fmi_cs::model_description::{model_description_xml, table_problems};
use fmi_cs::{Describe, Model};
use std::f64::consts::PI;

const TWO_PI: f64 = 2.0 * PI;

fn with_c(mut a: Axle, c: f64) -> Axle {
    a.c_bound = c;
    a.c_rebound = c;
    a
}

/// Quarter-car closed forms (tyre undamped): natural frequencies from
/// `m_s m_u ω⁴ − (k_s (m_s + m_u) + k_t m_s) ω² + k_s k_t = 0`, and
/// `Z_b/Z_r = k_t (c s + k_s) / [(m_s s² + c s + k_s)(m_u s² + c s + k_s + k_t) − (c s + k_s)²]`.
fn qc_frequencies(p: &QuarterCarParams) -> (f64, f64) {
    let (ms, mu, ks, kt) = (p.m_s, p.axle.m_u, p.axle.k_s, p.axle.k_t);
    let a = ms * mu;
    let b = ks * (ms + mu) + kt * ms;
    let c = ks * kt;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w1 = ((b - disc) / (2.0 * a)).sqrt();
    let w2 = ((b + disc) / (2.0 * a)).sqrt();
    (w1 / TWO_PI, w2 / TWO_PI)
}

fn qc_transmissibility(p: &QuarterCarParams, f: f64) -> f64 {
    let (ms, mu, ks, kt, c) = (p.m_s, p.axle.m_u, p.axle.k_s, p.axle.k_t, p.axle.c_bound);
    let w = TWO_PI * f;
    // complex numbers as (re, im)
    let mul = |x: (f64, f64), y: (f64, f64)| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let ksc = (ks, c * w);
    let a = (ks - ms * w * w, c * w);
    let b = (ks + kt - mu * w * w, c * w);
    let ab = mul(a, b);
    let kk = mul(ksc, ksc);
    let den = (ab.0 - kk.0, ab.1 - kk.1);
    let num = (kt * ksc.0, kt * ksc.1);
    (num.0 * num.0 + num.1 * num.1).sqrt() / (den.0 * den.0 + den.1 * den.1).sqrt()
}

/// Run a sine of height `amp` at frequency `f` on road input `road` through the RK4 plant
/// (communication step 1 ms, inputs held), wait for steady state and return the complex
/// amplitude ratio of the displacement of `pt` (discrete Fourier coefficient over whole
/// periods).
fn sine_response(plant: &mut Plant, road: usize, pt: Point, f: f64, h: f64) -> (f64, f64) {
    let amp = 0.01;
    let w = TWO_PI * f;
    let settle: f64 = 15.0;
    let periods = (2.0 * f).ceil().max(2.0);
    let n_settle = (settle / h).round() as usize;
    let n_meas = (periods / f / h).round() as usize;
    let (mut sr, mut si) = (0.0, 0.0);
    for k in 0..(n_settle + n_meas) {
        let t = k as f64 * h;
        plant.inp.z_road[road] = amp * (w * t).sin();
        plant.inp.dz_road[road] = amp * w * (w * t).cos();
        plant.step(t, h);
        if k >= n_settle {
            let t1 = t + h;
            let x = pt.dot(&plant.y[..NMAX]);
            sr += x * (w * t1).sin();
            si += x * (w * t1).cos();
        }
    }
    // x = X_s sin + X_c cos  ->  complex amplitude relative to sin input: (X_s, X_c)
    let n = n_meas as f64;
    (2.0 * sr / n / amp, 2.0 * si / n / amp)
}

fn mag(c: (f64, f64)) -> f64 {
    (c.0 * c.0 + c.1 * c.1).sqrt()
}

/// Frequency response of point `pt` from the generic linear analysis (the analytic
/// transfer function of the linear ODE).
fn analytic_point(plant: &Plant, road: usize, pt: Point, f: f64) -> (f64, f64) {
    let x = plant
        .mech
        .frequency_response(TWO_PI * f, road)
        .expect("regular dynamic stiffness");
    let mut re = 0.0;
    let mut im = 0.0;
    for i in 0..NMAX {
        re += pt.c[i] * x[i].0;
        im += pt.c[i] * x[i].1;
    }
    (re, im)
}

const FREQS: [f64; 5] = [0.5, 1.0, 2.0, 4.0, 8.0];

fn check_transmissibility(name: &str, plant: &mut Plant, road: usize, pt: Point, h: f64) {
    plant.lift_off = false;
    plant.dt_max = 2.5e-4;
    let saved = plant.clone();
    for f in FREQS {
        let mut p = saved.clone();
        let sim = sine_response(&mut p, road, pt, f, h);
        let ana = analytic_point(&saved, road, pt, f);
        let err = (mag(sim) - mag(ana)).abs() / mag(ana);
        println!(
            "{name} (step {h} s): |H({f} Hz)| simulated {:.6} analytic {:.6} rel.err {:.2e}",
            mag(sim),
            mag(ana),
            err
        );
        assert!(err < 0.01, "{name} at {f} Hz: {err}");
    }
}

#[test]
fn tables_are_valid_and_render() {
    fn check<M: Describe>() {
        let p = table_problems::<M>();
        assert!(p.is_empty(), "{}: {p:?}", M::MODEL_IDENTIFIER);
        let xml = model_description_xml::<M>();
        assert!(xml.contains(M::MODEL_IDENTIFIER));
        println!("{}: {} variables", M::MODEL_IDENTIFIER, M::VARIABLES.len());
    }
    check::<QuarterCar>();
    check::<HalfCar>();
    check::<Motorcycle>();
    check::<FullCar>();
    check::<HalfTruck>();
    check::<Seat>();
}

#[test]
fn natural_frequencies_are_reported() {
    let all = [
        ("QuarterCar", QuarterCar::default().plant),
        ("HalfCar", HalfCar::default().plant),
        ("Motorcycle", Motorcycle::default().plant),
        ("FullCar", FullCar::default().plant),
        ("HalfTruck", HalfTruck::default().plant),
        ("Seat", Seat::default().plant),
    ];
    for (name, p) in all {
        let f = &p.f_nat[..p.mech.n];
        println!("{name}: natural frequencies {f:.3?} Hz");
        assert!(f.windows(2).all(|w| w[0] <= w[1]) && f[0] > 0.0);
    }
}

#[test]
fn quarter_car_eigenfrequencies_closed_form() {
    for (name, p) in [
        (
            "default (Ceiling algorithm, k_s 61200)",
            QuarterCarParams::default(),
        ),
        ("Zamahsari 2010", QuarterCarParams::zamahsari_2010()),
    ] {
        let b = p.build().unwrap();
        let f = b.mech.natural_frequencies();
        let (f1, f2) = qc_frequencies(&p);
        println!("quarter car {name}: body {:.4} Hz (closed {f1:.4}), wheel hop {:.4} Hz (closed {f2:.4})", f[0], f[1]);
        assert!((f[0] - f1).abs() < 1e-9 * f1);
        assert!((f[1] - f2).abs() < 1e-9 * f2);
    }
    let (f1, f2) = qc_frequencies(&QuarterCarParams::zamahsari_2010());
    assert!((0.9..1.2).contains(&f1) && (9.5..11.5).contains(&f2));
    // The default spring is 61200 N/m: a car's 0.99 Hz body mode. The 6120 N/m Table 2
    // prints would give 0.344 Hz.
    let default = QuarterCarParams::default();
    let (f1, f2) = qc_frequencies(&default);
    assert!(
        (f1 - 0.9917).abs() < 1e-4 && (f2 - 9.6428).abs() < 1e-4,
        "{f1} {f2}"
    );
    let printed = QuarterCarParams {
        axle: Axle {
            k_s: 6120.0,
            ..default.axle
        },
        ..default
    };
    assert!((qc_frequencies(&printed).0 - 0.3441).abs() < 1e-4);
}

#[test]
fn quarter_car_transmissibility_closed_form() {
    let p = QuarterCarParams::zamahsari_2010();
    let mut m = QuarterCar {
        p,
        ..Default::default()
    };
    m.initialize(0.0).unwrap();
    // generic linear analysis == closed form
    for f in FREQS {
        let ana = mag(analytic_point(&m.plant, 0, Point::dof(0), f));
        let closed = qc_transmissibility(&p, f);
        assert!(
            (ana - closed).abs() < 1e-10 * closed,
            "{f}: {ana} vs {closed}"
        );
    }
    // RK4 time domain vs closed form
    m.plant.lift_off = false;
    m.plant.dt_max = 2.5e-4;
    for f in FREQS {
        let mut q = m.plant.clone();
        let sim = mag(sine_response(&mut q, 0, Point::dof(0), f, 1e-3));
        let closed = qc_transmissibility(&p, f);
        let err = (sim - closed).abs() / closed;
        println!("quarter car Zamahsari 2010: |Zb/Zr|({f} Hz) sim {sim:.6} closed form {closed:.6} rel.err {err:.2e}");
        assert!(err < 0.01);
    }
}

#[test]
fn transmissibility_all_vehicles() {
    let mut hc = HalfCar::default();
    hc.p.front = with_c(hc.p.front, 980.0);
    hc.p.rear = with_c(hc.p.rear, 980.0);
    hc.init(0.0).unwrap();
    check_transmissibility(
        "HalfCar cg/front road",
        &mut hc.plant,
        0,
        Point::dof(0),
        1e-3,
    );

    let mut mc = Motorcycle::default();
    mc.p.front = with_c(mc.p.front, 550.0);
    mc.p.rear = with_c(mc.p.rear, 1100.0);
    mc.init(0.0).unwrap();
    check_transmissibility(
        "Motorcycle cg/rear road",
        &mut mc.plant,
        1,
        Point::dof(0),
        1e-3,
    );

    let mut fc = FullCar::default();
    fc.p.front = with_c(fc.p.front, 980.0);
    fc.p.rear = with_c(fc.p.rear, 980.0);
    fc.init(0.0).unwrap();
    let fl_body = fc.plant.mech.elems[0].upper;
    check_transmissibility("FullCar fl corner/fl road", &mut fc.plant, 0, fl_body, 1e-3);

    let mut tr = HalfTruck::default();
    tr.p.drive = with_c(tr.p.drive, 27627.0);
    tr.p.trailer = with_c(tr.p.trailer, 44506.0);
    tr.init(0.0).unwrap();
    check_transmissibility(
        "HalfTruck trailer/drive road",
        &mut tr.plant,
        1,
        Point::dof(2),
        1e-3,
    );

    let mut st = Seat::default();
    st.p.c_bound = 180.0;
    st.p.c_rebound = 180.0;
    st.init(0.0).unwrap();
    // The seat damper acts directly on the floor motion, whose rate is held over a step
    // (a zero-order hold: half a step of delay, an error of first order in ω·h, ~1 % at
    // 8 Hz with 1 ms); the tyres of the other vehicles are undamped (as the publications give them), so
    // there only the second-order error of the road extrapolation shows. Both steps shown.
    check_transmissibility(
        "Seat upper/floor",
        &mut st.plant.clone(),
        0,
        Point::dof(1),
        2.5e-4,
    );
    let mut p1 = st.plant.clone();
    p1.lift_off = false;
    let sim = mag(sine_response(&mut p1, 0, Point::dof(1), 8.0, 1e-3));
    let ana = mag(analytic_point(&st.plant, 0, Point::dof(1), 8.0));
    println!(
        "Seat upper/floor (step 0.001 s): |H(8 Hz)| rel.err {:.2e}",
        (sim - ana).abs() / ana
    );
    assert!((sim - ana).abs() < 0.02 * ana);
}

#[test]
fn motorcycle_with_dynamic_index_one_decouples_into_quarter_cars() {
    // Default I = m a b: front and rear are two independent quarter cars with sprung
    // masses m b/L and m a/L (closed form).
    let p = PitchPlaneParams::motorcycle();
    let f = p.build().unwrap().mech.natural_frequencies();
    let l = p.a + p.b;
    let qf = QuarterCarParams {
        m_s: p.m * p.b / l,
        axle: p.front,
    };
    let qr = QuarterCarParams {
        m_s: p.m * p.a / l,
        axle: p.rear,
    };
    let (a1, a2) = qc_frequencies(&qf);
    let (b1, b2) = qc_frequencies(&qr);
    let mut closed = [a1, a2, b1, b2];
    closed.sort_by(|x, y| x.partial_cmp(y).unwrap());
    println!(
        "motorcycle modes {:?} Hz, closed form {:?} Hz",
        &f[..4],
        closed
    );
    for i in 0..4 {
        assert!((f[i] - closed[i]).abs() < 1e-9 * closed[i]);
    }
}

#[test]
fn full_car_contains_half_car_modes_and_symmetric_road_gives_no_roll() {
    // The default full car is the [Zamahsari 2010] half car doubled: its heave/pitch modes are
    // exactly those of the half car.
    let fc = FullCarParams::default()
        .build()
        .unwrap()
        .mech
        .natural_frequencies();
    let hc = PitchPlaneParams::half_car()
        .build()
        .unwrap()
        .mech
        .natural_frequencies();
    println!(
        "full car modes {:?}\nhalf car modes {:?}",
        &fc[..7],
        &hc[..4]
    );
    for f in &hc[..4] {
        assert!(
            fc[..7].iter().any(|g| (g - f).abs() < 1e-9 * f),
            "half car mode {f} missing"
        );
    }
    // Symmetric road: left = right on each axle -> roll stays zero. Sub-stepped, every
    // operation is mirrored left/right, so the claim is exact; composed, the left and right
    // rows of the step matrix sum in different orders and roll stays at rounding level.
    let (sub_roll, sub_heave, sub_asym) = symmetric_road_roll(true);
    println!("symmetric road, sub-stepped: max |roll| {sub_roll:e} (heave {sub_heave:e}), max |left - right| deflection {sub_asym:e}");
    assert!(sub_heave > 1e-3);
    assert!(sub_roll < 1e-15);
    assert_eq!(sub_asym, 0.0);
    let (com_roll, com_heave, com_asym) = symmetric_road_roll(false);
    println!("symmetric road, composed: max |roll| {com_roll:e} (heave {com_heave:e}), max |left - right| deflection {com_asym:e}");
    assert!(com_heave > 1e-3);
    assert!(com_roll < 1e-13, "{com_roll:e}");
    assert!(com_asym < 1e-15, "{com_asym:e}");
}

/// Largest |roll angle or acceleration|, largest |heave| and largest left/right difference
/// of the front deflections over 3 s of a left/right symmetric road.
fn symmetric_road_roll(force_substepping: bool) -> (f64, f64, f64) {
    let mut m = FullCar::default();
    m.plant.force_substepping = force_substepping;
    m.p.front = with_c(m.p.front, 980.0);
    m.p.rear = with_c(m.p.rear, 1500.0);
    m.p.front.k_s = 20000.0; // asymmetric front/rear, still left/right symmetric
    m.init(0.0).unwrap();
    let h = 1e-3;
    let mut max_roll: f64 = 0.0;
    let mut max_heave: f64 = 0.0;
    let mut max_asymmetry: f64 = 0.0;
    for k in 0..3000 {
        let t = k as f64 * h;
        let zf = 0.02 * (TWO_PI * 1.3 * t).sin();
        let zr = 0.02 * (TWO_PI * 1.3 * (t - 0.2)).sin();
        let dzf = 0.02 * TWO_PI * 1.3 * (TWO_PI * 1.3 * t).cos();
        let dzr = 0.02 * TWO_PI * 1.3 * (TWO_PI * 1.3 * (t - 0.2)).cos();
        m.plant.inp.z_road = [zf, zf, zr, zr];
        m.plant.inp.dz_road = [dzf, dzf, dzr, dzr];
        m.plant.inp.u = [-30.0, -30.0, 10.0, 10.0];
        m.do_step(t, h).unwrap();
        max_roll = max_roll.max(m.plant.y[2].abs()).max(m.plant.qdd[2].abs());
        max_heave = max_heave.max(m.plant.y[0].abs());
        max_asymmetry =
            max_asymmetry.max((m.plant.out[0].deflection - m.plant.out[1].deflection).abs());
    }
    (max_roll, max_heave, max_asymmetry)
}

#[test]
fn static_equilibrium_stays_at_rest() {
    fn rest<M: Model>(mut m: M, get: fn(&M) -> &Plant) {
        m.initialize(0.0).unwrap();
        for k in 0..2000 {
            m.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        let p = get(&m);
        assert!(p.y.iter().all(|&x| x == 0.0), "{:?}", p.y);
        for c in 0..p.nc {
            assert_eq!(p.out[c].f_tyre_dyn, 0.0);
            assert_eq!(p.out[c].a_body, 0.0);
        }
    }
    rest(QuarterCar::default(), |m| &m.plant);
    rest(HalfCar::default(), |m| &m.plant);
    rest(Motorcycle::default(), |m| &m.plant);
    rest(FullCar::default(), |m| &m.plant);
    rest(HalfTruck::default(), |m| &m.plant);
    rest(Seat::default(), |m| &m.plant);
}

#[test]
fn static_loads() {
    // Quarter car: tyre carries everything, spring the body.
    let q = QuarterCar::default();
    let o = q.plant.out[0];
    assert!((o.static_load - (1280.1 + 89.9) * G).abs() < 1e-8);
    assert!((o.f_spring_static - 1280.1 * G).abs() < 1e-8);
    // Half car: front axle share b/L of the sprung mass ([Zamahsari 2010]: 375 kg).
    let h = HalfCar::default();
    let front_sprung = h.plant.out[0].f_spring_static / G;
    println!("half car front sprung load {front_sprung:.6} kg");
    assert!((front_sprung - 375.0).abs() < 1e-9);
    // Truck: sum of axle loads = total weight; hand statics of the determinate layout.
    let t = HalfTruck::default();
    let p = t.p;
    let total = (p.m_c + p.m_t + p.steer.m_u + p.drive.m_u + p.trailer.m_u) * G;
    let sum: f64 = (0..3).map(|c| t.plant.out[c].static_load).sum();
    let king = p.m_t * G * p.l6 / (p.l5 + p.l6);
    let steer_spring = (p.m_c * G * p.l2 + king * (p.l2 - p.l4)) / (p.l1 + p.l2);
    let fifth = t.plant.mech.elems[TRUCK_ARTICULATION].preload;
    println!(
        "truck static loads: steer {:.1} N, drive {:.1} N, trailer {:.1} N, sum {:.1} N = weight {:.1} N; fifth wheel {:.1} N",
        t.plant.out[0].static_load,
        t.plant.out[1].static_load,
        t.plant.out[2].static_load,
        sum,
        total,
        fifth
    );
    assert!((sum - total).abs() < 1e-8 * total);
    assert!((fifth - king).abs() < 1e-7 * king);
    assert!((t.plant.out[0].f_spring_static - steer_spring).abs() < 1e-7 * steer_spring);
    // Table 7.4's passive drive damping is damping ratio 0.2 of the static drive load.
    let c02 = fmu_bench(&t, 1, 0.2);
    println!("drive damping at zeta 0.2: {c02:.1} N.s/m (Table 7.4: 27627)");
    assert!((c02 - 27627.0).abs() < 0.005 * 27627.0);
    // The trailer's Table 7.4 damping 44506 N.s/m is the same ratio 0.2 with the default
    // spring 1.558 MN/m; with the printed 155800 N/m it would be 0.63.
    let t02 = fmu_bench(&t, 2, 0.2);
    println!("trailer damping at zeta 0.2: {t02:.1} N.s/m (Table 7.4: 44506)");
    assert!((t02 - 44506.0).abs() < 0.001 * 44506.0);
    let zeta_printed = 44506.0 / fmu_bench(&t, 2, 1.0) * (t.p.trailer.k_s / 155800.0).sqrt();
    assert!((zeta_printed - 0.63).abs() < 0.01, "{zeta_printed}");
    // Seat: floor carries everything.
    let s = Seat::default();
    assert!((s.plant.out[0].static_load - 50.1 * G).abs() < 1e-9);
}

fn fmu_bench(t: &HalfTruck, corner: usize, zeta: f64) -> f64 {
    let k = [t.p.steer.k_s, t.p.drive.k_s, t.p.trailer.k_s][corner];
    2.0 * zeta * (k * t.plant.out[corner].f_spring_static / G).sqrt()
}

/// Energy balance of a passive run with an external (dissipative, velocity-feedback)
/// damper force: stored(T) = road work + damper work − dissipated. The road is fed as a
/// continuous piecewise-linear profile (z advances by the held rate times the step), the
/// form in which the plant sees the road inside a step; a road sample that jumps away from
/// the extrapolated value would change the tyre's elastic energy without work.
fn energy_run(name: &str, plant: &mut Plant, roads: usize, with_ext: &[usize]) {
    plant.lift_off = false;
    let h = 1e-3;
    let mut wsum: f64 = 0.0;
    let mut z = [0.0; 4];
    for k in 0..3000 {
        let t = k as f64 * h;
        for r in 0..roads {
            let ph = r as f64 * 0.7;
            let tm = t + 0.5 * h;
            let dz = 0.01 * TWO_PI * 1.1 * (TWO_PI * 1.1 * tm + ph).cos()
                + 0.003 * TWO_PI * 9.0 * (TWO_PI * 9.0 * tm + ph).cos();
            plant.inp.z_road[r] = z[r];
            plant.inp.dz_road[r] = dz;
            z[r] += dz * h;
        }
        for (j, &c) in with_ext.iter().enumerate() {
            plant.inp.u[j] = -500.0 * plant.out[c].v_rel;
        }
        plant.step(t, h);
        wsum = wsum.max(plant.road_work().abs());
    }
    let bal = plant.energy_stored - (plant.road_work() + plant.damper_work() - plant.dissipated());
    println!(
        "{name}: stored {:.6e} J, road work {:.6e}, damper work {:.6e}, dissipated {:.6e}, imbalance {:.2e} (rel {:.2e})",
        plant.energy_stored,
        plant.road_work(),
        plant.damper_work(),
        plant.dissipated(),
        bal,
        bal.abs() / wsum
    );
    assert!(plant.dissipated() > 0.0 && plant.damper_work() <= 0.0);
    assert!(bal.abs() < 1e-9 * wsum, "{name}: {bal}");
}

#[test]
fn energy_balance_all_vehicles() {
    let mut q = QuarterCar {
        p: QuarterCarParams::zamahsari_2010(),
        ..Default::default()
    };
    q.init(0.0).unwrap();
    energy_run("QuarterCar", &mut q.plant, 1, &[0]);
    let mut h = HalfCar::default();
    h.p.front = with_c(h.p.front, 980.0);
    h.p.rear.c_bound = 600.0;
    h.p.rear.c_rebound = 1500.0; // bilinear
    h.p.front.c_t = 100.0;
    h.p.front.f_r = 40.0; // Coulomb friction ([Zamahsari 2010]), dissipates too
    h.init(0.0).unwrap();
    energy_run("HalfCar", &mut h.plant, 2, &[0, 1]);
    let mut m = Motorcycle::default();
    m.p.front = with_c(m.p.front, 550.0);
    m.init(0.0).unwrap();
    energy_run("Motorcycle", &mut m.plant, 2, &[0, 1]);
    let mut f = FullCar::default();
    f.p.front = with_c(f.p.front, 980.0);
    f.init(0.0).unwrap();
    energy_run("FullCar", &mut f.plant, 4, &[0, 1, 2, 3]);
    let mut t = HalfTruck::default();
    t.init(0.0).unwrap();
    energy_run("HalfTruck", &mut t.plant, 3, &[1, 2]);
    let mut s = Seat::default();
    s.init(0.0).unwrap();
    energy_run("Seat", &mut s.plant, 1, &[0]);
}

#[test]
fn rk4_converges_with_order_four() {
    let run = |nsub: usize| {
        let mut q = QuarterCar {
            p: QuarterCarParams::zamahsari_2010(),
            ..Default::default()
        };
        q.init(0.0).unwrap();
        q.plant.lift_off = false;
        let h = 0.02;
        q.plant.dt_max = h / nsub as f64;
        // The integrator's own order, with the sub-step the stiffest motion would ask for
        // (shorter than h/2 here) switched off.
        q.plant.dt_stable = f64::INFINITY;
        for k in 0..50 {
            let t = k as f64 * h;
            q.plant.inp.z_road[0] = 0.02 * (TWO_PI * 2.0 * t).sin();
            q.plant.inp.dz_road[0] = 0.02 * TWO_PI * 2.0 * (TWO_PI * 2.0 * t).cos();
            q.plant.inp.u[0] = 50.0 * (TWO_PI * 3.0 * t).cos();
            q.do_step(t, h).unwrap();
        }
        q.plant.y
    };
    let reference = run(1024);
    let err = |n: usize| {
        let y = run(n);
        (0..2 * NMAX)
            .map(|i| (y[i] - reference[i]).abs())
            .fold(0.0, f64::max)
    };
    let e: Vec<f64> = [2, 4, 8, 16].iter().map(|&n| err(n)).collect();
    for w in e.windows(2) {
        let order = (w[0] / w[1]).log2();
        println!(
            "RK4 errors {:.3e} -> {:.3e}: observed order {order:.3}",
            w[0], w[1]
        );
        assert!((3.7..4.3).contains(&order), "order {order}");
    }
}

#[test]
fn tyre_lift_off_is_counted_and_tyre_never_pulls() {
    let mut q = QuarterCar {
        p: QuarterCarParams::zamahsari_2010(),
        ..Default::default()
    };
    q.init(0.0).unwrap();
    let stat = q.plant.out[0].static_load;
    let h = 1e-3;
    // road drops 10 cm suddenly (a pothole edge): the wheel falls free for a moment
    let mut lifted_seen = false;
    for k in 0..1000 {
        let t = k as f64 * h;
        q.plant.inp.z_road[0] = if t >= 0.1 { -0.1 } else { 0.0 };
        q.do_step(t, h).unwrap();
        let o = q.plant.out[0];
        assert!(o.f_tyre_dyn >= -stat - 1e-9, "tyre pulls: {}", o.f_tyre_dyn);
        lifted_seen |= o.lifted;
    }
    println!("lift-off events: {}", q.plant.lift_off_count);
    assert!(lifted_seen && q.plant.lift_off_count >= 1);
    // without lift-off the same tyre pulls
    let mut r = QuarterCar {
        p: QuarterCarParams::zamahsari_2010(),
        ..Default::default()
    };
    r.plant.lift_off = false;
    r.init(0.0).unwrap();
    let mut min_f: f64 = 0.0;
    for k in 0..1000 {
        let t = k as f64 * h;
        r.plant.inp.z_road[0] = if t >= 0.1 { -0.1 } else { 0.0 };
        r.do_step(t, h).unwrap();
        min_f = min_f.min(r.plant.out[0].f_tyre_dyn);
    }
    assert!(min_f < -stat);
    assert_eq!(r.plant.lift_off_count, 0);
}

#[test]
fn bilinear_damper_and_sign_convention() {
    let mut q = QuarterCar {
        p: QuarterCarParams::zamahsari_2010(),
        ..Default::default()
    };
    q.p.axle.c_bound = 500.0;
    q.p.axle.c_rebound = 2000.0;
    q.init(0.0).unwrap();
    let inp = q.plant.inp;
    let ext = q.plant.mech.element_state(0, 0.0, 0.1, &inp);
    let cmp = q.plant.mech.element_state(0, 0.0, -0.1, &inp);
    assert!((ext.f + 200.0).abs() < 1e-12, "rebound: f = -c_rebound v");
    assert!((cmp.f - 50.0).abs() < 1e-12, "bound: f = -c_bound v");
    assert!(ext.f * ext.v <= 0.0 && cmp.f * cmp.v <= 0.0);
    // positive f_damper pushes the body up and the wheel down
    q.plant.inp.u[0] = 1000.0;
    q.plant.update(0.0);
    assert!(q.plant.out[0].a_body > 0.0 && q.plant.out[0].a_wheel < 0.0);
    // road up -> tyre compressed -> positive dynamic tyre force
    q.plant.inp.u[0] = 0.0;
    q.plant.inp.z_road[0] = 0.001;
    q.plant.update(0.0);
    assert!((q.plant.out[0].f_tyre_dyn - 170.0).abs() < 1e-9);
    assert!(q.plant.out[0].a_wheel > 0.0);
    // body up relative to wheel -> positive deflection, spring pulls body down
    let mut y = q.plant.y;
    y[0] = 0.01;
    q.plant.y = y;
    q.plant.inp.z_road[0] = 0.0;
    q.plant.update(0.0);
    assert!(q.plant.out[0].deflection > 0.0 && q.plant.out[0].f_spring < 0.0);
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    fn err<M: Model>(mut m: M, set: fn(&mut M), name: &str) {
        set(&mut m);
        let e = m.initialize(0.0).unwrap_err();
        assert!(e.contains(&format!("'{name}'")), "{e}");
    }
    err(QuarterCar::default(), |m| m.p.m_s = 0.0, "m_s");
    err(
        QuarterCar::default(),
        |m| m.p.axle.c_bound = -1.0,
        "c_bound",
    );
    err(QuarterCar::default(), |m| m.plant.dt_max = 0.0, "dt_max");
    err(HalfCar::default(), |m| m.p.a = -0.1, "a");
    err(HalfCar::default(), |m| m.p.rear.k_t = 0.0, "rear.k_t");
    err(Motorcycle::default(), |m| m.p.i_pitch = 0.0, "I_pitch");
    err(Motorcycle::default(), |m| m.p.b = 0.0, "b");
    err(FullCar::default(), |m| m.p.i_roll = -5.0, "I_roll");
    err(FullCar::default(), |m| m.p.front.m_u = 0.0, "front.m_u");
    err(HalfTruck::default(), |m| m.p.l2 = -1.0, "l2");
    err(HalfTruck::default(), |m| m.p.l6 = 0.0, "l6");
    err(HalfTruck::default(), |m| m.p.k5 = 0.0, "k5");
    err(
        HalfTruck::default(),
        |m| m.p.steer.c_rebound = -3.0,
        "steer.c_rebound",
    );
    err(Seat::default(), |m| m.p.m2 = 0.0, "m2");
    err(Seat::default(), |m| m.p.b3 = -1.0, "B3");
}

#[test]
fn seat_natural_frequency_near_the_study_design() {
    // [Guglielmino 2008]: "suspension stiffness chosen so its natural frequency is around 1.5 Hz"
    // (rigid body: sqrt(K1/(m1+m2+m3))/2π = 1.51 Hz).
    let f = SeatParams::default()
        .build()
        .unwrap()
        .mech
        .natural_frequencies();
    let rigid = (4500.0f64 / 50.1).sqrt() / TWO_PI;
    println!(
        "seat modes {:?} Hz, rigid-body estimate {rigid:.3} Hz",
        &f[..3]
    );
    assert!((f[0] - rigid).abs() < 0.1 * rigid);
}

#[test]
fn metrics_are_wired() {
    let mut m = Motorcycle::default();
    m.plant.metrics_start = 0.5;
    m.init(0.0).unwrap();
    let h = 1e-3;
    for k in 0..3000 {
        let t = k as f64 * h;
        let w = TWO_PI * 4.0;
        m.plant.inp.z_road[0] = 0.005 * (w * t).sin();
        m.plant.inp.dz_road[0] = 0.005 * w * (w * t).cos();
        m.do_step(t, h).unwrap();
    }
    let aw = m.plant.wk[0].rms();
    let frms = m.plant.tyre_metrics[0].rms();
    let dmg = m.plant.tyre_metrics[0].damage();
    println!("motorcycle 4 Hz front road: cg aw {aw:.4} m/s2, front tyre rms {frms:.1} N, damage {dmg:.4}");
    assert!(aw > 0.0 && frms > 0.0 && dmg > 1.0);
    assert!(m.plant.tyre_metrics[1].damage() >= 1.0);
}

#[test]
fn fmu_state_is_a_clone_and_deterministic() {
    let mut a = HalfTruck::default();
    a.init(0.0).unwrap();
    for k in 0..100 {
        a.plant.inp.z_road[0] = 0.001 * k as f64;
        a.plant.inp.dz_road[0] = 1.0;
        a.do_step(k as f64 * 1e-3, 1e-3).unwrap();
    }
    let mut b = a.clone();
    for k in 100..200 {
        for m in [&mut a, &mut b] {
            m.plant.inp.z_road[1] = 0.0005 * k as f64;
            m.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
    }
    assert_eq!(a.plant.y, b.plant.y);
}

#[test]
fn suspension_friction_stiffens_small_motions() {
    // [Zamahsari 2010]'s constant friction F_r: a 1 mm, 1 Hz road barely moves a suspension
    // held by 300 N of friction, and the friction force never exceeds F_r.
    let run = |f_r: f64| {
        let mut m = HalfCar::default();
        m.p.front.f_r = f_r;
        m.p.front = with_c(m.p.front, 200.0);
        m.init(0.0).unwrap();
        let h = 1e-3;
        let mut max_defl: f64 = 0.0;
        for k in 0..4000 {
            let t = k as f64 * h;
            m.plant.inp.z_road[0] = 0.001 * (TWO_PI * t).sin();
            m.plant.inp.dz_road[0] = 0.001 * TWO_PI * (TWO_PI * t).cos();
            m.do_step(t, h).unwrap();
            let o = m.plant.out[0];
            let friction = o.f_susp - o.f_spring + 200.0 * o.v_rel;
            assert!(friction.abs() <= f_r + 1e-9);
            max_defl = max_defl.max(o.deflection.abs());
        }
        max_defl
    };
    let (free, stuck) = (run(0.0), run(300.0));
    println!(
        "half car front deflection amplitude: no friction {free:.3e} m, F_r = 300 N {stuck:.3e} m"
    );
    assert!(stuck < 0.2 * free);
}

/// Issue 10: the sub-step follows the stiffest motion, but for every default parameter set
/// `dt_max` still decides it (the reference numbers depend on that).
#[test]
fn default_substeps_are_set_by_dt_max() {
    fn check<M: Model + Default>(name: &str, plant: impl Fn(&M) -> &Plant) {
        let m = M::default();
        let p = plant(&m);
        println!(
            "{name}: stiffest-motion sub-step {:.3e} s, dt_max {:.0e} s",
            p.dt_stable, p.dt_max
        );
        assert!(p.dt_stable > p.dt_max, "{name}");
        for h in [1e-4, 1e-3, 2.5e-3, 0.1, 1.0] {
            assert_eq!(
                p.substeps(h),
                ((h / p.dt_max) * (1.0 - 1e-12)).ceil() as usize
            );
        }
    }
    check::<QuarterCar>("QuarterCar", |m| &m.plant);
    check::<HalfCar>("HalfCar", |m| &m.plant);
    check::<Motorcycle>("Motorcycle", |m| &m.plant);
    check::<FullCar>("FullCar", |m| &m.plant);
    check::<HalfTruck>("HalfTruck", |m| &m.plant);
    check::<Seat>("Seat", |m| &m.plant);
}

/// Issue 10: a stiff tyre on a light wheel is followed with shorter sub-steps (finite and
/// right), and one the integrator cannot follow is refused naming the mass.
#[test]
fn stiff_parameters_get_short_substeps_or_are_refused() {
    // k_s = 1e12 N/m went NaN after 4 steps with ceil(h/dt_max) sub-steps.
    let mut q = QuarterCar::default();
    q.p.axle.k_t = 1e8;
    q.p.axle.m_u = 1.0;
    // 1 % tyre damping, so the 1.6 kHz wheel hop decays instead of piling up phase error.
    q.p.axle.c_t = 200.0;
    // Linear tyre: with lift-off a 1 cm road step makes this 1 kg wheel bounce
    // chaotically, and two sub-step sizes would part ways for that reason alone.
    q.plant.lift_off = false;
    q.init(0.0).unwrap();
    assert!(q.plant.dt_stable < q.plant.dt_max);
    let mut fine = q.clone();
    fine.plant.dt_stable /= 4.0;
    for m in [&mut q, &mut fine] {
        m.plant.inp.z_road[0] = 0.01;
        for k in 0..1000 {
            m.plant.step(k as f64 * 1e-3, 1e-3);
        }
    }
    assert!(q.plant.y.iter().all(|x| x.is_finite()));
    let (a, b) = (q.plant.out[0].deflection, fine.plant.out[0].deflection);
    assert!((a - b).abs() < 1e-6 * b.abs().max(1e-3), "{a} vs {b}");

    // k_s = 1e12 N/m (went NaN after 4 steps): 420 sub-steps per 1 ms step, finite.
    let mut q = QuarterCar::default();
    q.p.axle.k_s = 1e12;
    q.init(0.0).unwrap();
    q.plant.inp.z_road[0] = 0.01;
    for k in 0..100 {
        q.plant.step(k as f64 * 1e-3, 1e-3);
    }
    println!("k_s = 1e12: {} sub-steps per ms", q.plant.substeps(1e-3));
    assert!(q.plant.y.iter().all(|x| x.is_finite()));
    // FullCar front.m_u = 4e-5 kg (NaN after 47 steps): followed, finite.
    let mut f = FullCar::default();
    f.p.front.m_u = 4e-5;
    f.init(0.0).unwrap();
    f.plant.inp.z_road = [0.01; 4];
    for k in 0..100 {
        f.plant.step(k as f64 * 1e-3, 1e-3);
    }
    assert!(f.plant.y.iter().all(|x| x.is_finite()));
    for (m_u, k_s) in [(1e-300, 6120.0), (89.9, 1e16)] {
        let mut q = QuarterCar::default();
        q.p.axle.m_u = m_u;
        q.p.axle.k_s = k_s;
        let e = q.init(0.0).unwrap_err();
        println!("m_u = {m_u:e}, k_s = {k_s:e}: {e}");
        assert!(e.contains("'m_u'") || e.contains("'m_s'"), "{e}");
    }
    // dt_max = 0.1 at h = 0.1: the sub-step is shortened to what the tyre mode needs
    // (was: 52 m of deflection at t = 10 s).
    let mut q = QuarterCar::default();
    q.plant.dt_max = 0.1;
    q.init(0.0).unwrap();
    let mut r = QuarterCar::default();
    q.plant.inp.z_road[0] = 0.01;
    r.plant.inp.z_road[0] = 0.01;
    for k in 0..100 {
        q.plant.step(k as f64 * 0.1, 0.1);
        for j in 0..100 {
            r.plant.step(k as f64 * 0.1 + j as f64 * 1e-3, 1e-3);
        }
    }
    let (a, b) = (q.plant.out[0].deflection, r.plant.out[0].deflection);
    println!("dt_max = 0.1, h = 0.1: deflection {a:e} m vs {b:e} m at h = 1 ms");
    assert!((a - b).abs() < 0.02 * b.abs(), "{a} vs {b}");
    // dt_max below what is ever needed is refused; a step needing more than 10 000
    // sub-steps is refused before any work.
    let mut q = QuarterCar::default();
    q.plant.dt_max = 1e-9;
    assert!(q.init(0.0).unwrap_err().contains("dt_max"));
    let q = QuarterCar::default();
    assert!(q.check_step(1.0).is_ok());
    let e = q.check_step(1e6).unwrap_err();
    assert!(e.contains("at most 1.000000e0 s"), "{e}");
}

/// Issue 10: NaN from overflowing parameters never panics inside the linear solve.
#[test]
fn overflowing_parameters_are_refused_not_panicking() {
    let mut t = HalfTruck::default();
    t.p.l6 = 1e308;
    println!("l6 = 1e308: {:?}", t.init(0.0));
    let mut f = FullCar::default();
    f.p.track_f = 1e308;
    println!("track_f = 1e308: {:?}", f.init(0.0));
    let mut f = FullCar::default();
    f.p.front.m_u = 5e-324;
    assert!(f.init(0.0).unwrap_err().contains("front.m_u"));
}

/// FNV-1a over the bits of every Real, Integer and Boolean output (read through the
/// variable table, as the C ABI reads them) after each of 3000 steps of 1 ms, with every
/// input driven: road heights and rates (large enough that tyres lift off), damper forces.
/// `setup` changes parameters before initialization (friction, passive damping).
fn output_fingerprint<M: Model>(setup: impl Fn(&mut M)) -> (u64, i64) {
    use fmi_cs::model_description::{Access, Causality};
    let mut m = M::default();
    setup(&mut m);
    m.initialize(0.0).unwrap();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bits: u64| {
        for b in bits.to_le_bytes() {
            hash = (hash ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let mut lift_offs = 0;
    let h = 1e-3;
    for k in 0..3000 {
        let t = k as f64 * h;
        for (i, v) in M::VARIABLES.iter().enumerate() {
            if v.causality != Causality::Input {
                continue;
            }
            let Access::Real(_, Some(set)) = v.access else {
                continue;
            };
            let (w, ph) = (TWO_PI * (1.3 + 0.9 * i as f64), 0.7 * i as f64);
            let x = if v.name.ends_with(".z_road") {
                0.04 * (w * t + ph).sin()
            } else if v.name.ends_with(".dz_road") {
                0.04 * w * (w * t + ph).cos()
            } else {
                800.0 * (0.5 * w * t + ph).sin()
            };
            set(&mut m, x);
        }
        m.do_step(t, h).unwrap();
        for v in M::VARIABLES {
            if v.causality != Causality::Output {
                continue;
            }
            match v.access {
                Access::Real(get, _) => eat(get(&m).to_bits()),
                Access::Integer(get, _) => {
                    lift_offs = get(&m) as i64;
                    eat(get(&m) as u64)
                }
                Access::Boolean(get, _) => eat(get(&m) as u64),
                Access::String(..) => {}
            }
        }
    }
    (hash, lift_offs)
}

/// The outputs of all six plants over 3000 steps, bit for bit. With the composed step of
/// issue 14 switched off (`force_substepping`) they are those computed before the step-cost
/// work (the mechanics, metrics and outputs were restructured for speed without changing a
/// number). The default path composes the sub-steps of linear plants into one matrix
/// product per step: the same RK4 in exact arithmetic, different rounding (checked against
/// sub-stepping in `composed_step_agrees_with_substepping`); its bits are pinned separately
/// so that a change to it shows. HalfCar, FullCar and Seat are set up with friction, which
/// never composes, so their two hashes are the same. Hashes of libm results (sin, tanh,
/// exp): pinned for the platform CI runs on.
#[test]
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn outputs_bit_identical_over_3000_steps() {
    fn fingerprints(substep: bool) -> [(&'static str, (u64, i64)); 6] {
        let with_friction = |a: Axle| Axle {
            f_r: 60.0,
            c_bound: 700.0,
            c_rebound: 1900.0,
            c_t: 150.0,
            ..a
        };
        [
            (
                "QuarterCar",
                output_fingerprint::<QuarterCar>(|m| m.plant.force_substepping = substep),
            ),
            (
                "HalfCar",
                output_fingerprint::<HalfCar>(|m| {
                    m.plant.force_substepping = substep;
                    m.p.front = with_friction(m.p.front)
                }),
            ),
            (
                "Motorcycle",
                output_fingerprint::<Motorcycle>(|m| m.plant.force_substepping = substep),
            ),
            (
                "FullCar",
                output_fingerprint::<FullCar>(|m| {
                    m.plant.force_substepping = substep;
                    m.p.rear = with_friction(m.p.rear)
                }),
            ),
            (
                "HalfTruck",
                output_fingerprint::<HalfTruck>(|m| m.plant.force_substepping = substep),
            ),
            (
                "Seat",
                output_fingerprint::<Seat>(|m| {
                    m.plant.force_substepping = substep;
                    m.p.f_r = 20.0;
                    m.p.c_bound = 150.0;
                    m.p.c_rebound = 300.0;
                }),
            ),
        ]
    }
    let substepped = fingerprints(true);
    let composed = fingerprints(false);
    for ((name, (sub, lifts)), (_, (com, com_lifts))) in substepped.iter().zip(&composed) {
        println!(
            "{name}: sub-stepped {sub:#018x} ({lifts} lift-offs), composed {com:#018x} ({com_lifts} lift-offs)"
        );
    }
    let want_substepped: [u64; 6] = [
        0xf207811d641438b0,
        0x7a5ed3d5783c49e4,
        0x3cd3f831202b92e2,
        0xeb25ac47de33b011,
        0x806dd8355e80afcf,
        0x0df332c54167324b,
    ];
    let want_composed: [u64; 6] = [
        0xb52a63edadc5c7f6,
        0x7a5ed3d5783c49e4,
        0xc79625d7777a67be,
        0xeb25ac47de33b011,
        // (HalfTruck's composed bits moved on 2026-12-22 in `energy.dissipated` alone, by
        // ~1e-15 relative: its quadratic form is now summed lane-parallel)
        0xc95fddbb294ea23c,
        0x0df332c54167324b,
    ];
    for ((name, (hash, _)), want) in substepped.iter().zip(want_substepped) {
        assert_eq!(*hash, want, "{name}: sub-stepped outputs changed");
    }
    for ((name, (hash, _)), want) in composed.iter().zip(want_composed) {
        assert_eq!(*hash, want, "{name}: composed outputs changed");
    }
}

/// Every vehicle runs its compiled force loop, with the default parameters and with a
/// lever arm of 0 (a pattern entry whose coefficient is 0 still fits), and the compiled
/// loop gives the generic loop's outputs bit for bit.
#[test]
fn every_vehicle_runs_its_compiled_layout() {
    use crate::mech::LayoutId;
    let layouts = [
        QuarterCar::default().plant.mech.layout,
        HalfCar::default().plant.mech.layout,
        Motorcycle::default().plant.mech.layout,
        FullCar::default().plant.mech.layout,
        HalfTruck::default().plant.mech.layout,
        Seat::default().plant.mech.layout,
    ];
    assert_eq!(
        layouts,
        [
            LayoutId::QuarterCar,
            LayoutId::PitchPlane,
            LayoutId::PitchPlane,
            LayoutId::FullCar,
            LayoutId::HalfTruck,
            LayoutId::Seat
        ]
    );
    let mut t = HalfTruck::default();
    t.p.l4 = 0.0;
    t.init(0.0).unwrap();
    assert_eq!(t.plant.mech.layout, LayoutId::HalfTruck);
    let mut generic = t.clone();
    generic.plant.mech.layout = LayoutId::Generic;
    for k in 0..2000 {
        let time = k as f64 * 1e-3;
        for m in [&mut t, &mut generic] {
            m.plant.inp.z_road = [
                0.06 * (60.0 * time).sin(),
                0.0,
                0.02 * (23.0 * time).cos(),
                0.0,
            ];
            m.plant.inp.dz_road = [
                3.6 * (60.0 * time).cos(),
                0.0,
                -0.46 * (23.0 * time).sin(),
                0.0,
            ];
            m.plant.inp.u = [300.0 * (5.0 * time).sin(), -200.0, 0.0, 0.0];
            m.do_step(time, 1e-3).unwrap();
        }
        assert_eq!(
            t.plant.y.map(f64::to_bits),
            generic.plant.y.map(f64::to_bits)
        );
        assert_eq!(
            t.plant.energy_stored.to_bits(),
            generic.plant.energy_stored.to_bits()
        );
    }
    assert!(t.plant.lift_off_count > 0, "the run should lift a tyre off");
}

/// A compiled force loop leaves out the product with each point's first DOF (its
/// coefficient is 1 in every vehicle), so a layout accepts a mechanism only where that
/// coefficient is exactly 1; any other runs the generic loop.
#[test]
fn compiled_layout_requires_unit_first_coefficients() {
    use crate::mech::LayoutId;
    let b = HalfTruckParams::default().build().unwrap();
    assert_eq!(b.mech.layout, LayoutId::HalfTruck);
    // (element, upper point?): suspension body point, articulation on both sides, tyre
    // wheel point, suspension wheel point
    for (elem, upper) in [(0, true), (6, true), (6, false), (3, true), (1, false)] {
        let mut m = b.mech.clone();
        let p = if upper {
            &mut m.elems[elem].upper
        } else {
            &mut m.elems[elem].lower
        };
        let i = p.c.iter().position(|&c| c != 0.0).unwrap();
        assert_eq!(p.c[i], 1.0);
        p.c[i] = 0.5;
        assert!(
            !m.use_layout::<HalfTruckLayout>(),
            "element {elem} ({}) with first coefficient 0.5",
            if upper { "upper" } else { "lower" }
        );
        assert_eq!(m.layout, LayoutId::Generic);
    }
    let mut m = b.mech.clone();
    assert!(m.use_layout::<HalfTruckLayout>());
}

/// Drive every Real input of `m` at time `t` as [`output_fingerprint`] does, the road
/// heights with amplitude `road` [m], the damper forces with `force` [N].
fn drive_inputs<M: Model>(m: &mut M, t: f64, road: f64, force: f64) {
    use fmi_cs::model_description::{Access, Causality};
    for (i, v) in M::VARIABLES.iter().enumerate() {
        if v.causality != Causality::Input {
            continue;
        }
        let Access::Real(_, Some(set)) = v.access else {
            continue;
        };
        let (w, ph) = (TWO_PI * (1.3 + 0.9 * i as f64), 0.7 * i as f64);
        let x = if v.name.ends_with(".z_road") {
            road * (w * t + ph).sin()
        } else if v.name.ends_with(".dz_road") {
            road * w * (w * t + ph).cos()
        } else {
            force * (0.5 * w * t + ph).sin()
        };
        set(m, x);
    }
}

/// Largest difference of every Real output between the composed step and the RK4
/// sub-stepping over `steps` steps of `h`, each relative to that output's largest
/// magnitude over the run; and how many steps were composed.
fn composed_against_substepped<M: Model>(
    plant: fn(&mut M) -> &mut Plant,
    (road, force): (f64, f64),
    h: f64,
    steps: usize,
) -> (f64, String, u64, i32) {
    use fmi_cs::model_description::{Access, Causality};
    let (mut a, mut b) = (M::default(), M::default());
    // The metrics start between two sub-steps of step 12: that step's samples straddle the
    // start and take the metrics' plain path, in the composed step too.
    plant(&mut a).metrics_start = 0.01234;
    plant(&mut b).metrics_start = 0.01234;
    a.initialize(0.0).unwrap();
    b.initialize(0.0).unwrap();
    plant(&mut b).force_substepping = true;
    let outputs: Vec<_> = M::VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .filter_map(|v| match v.access {
            Access::Real(get, _) => Some((v.name, get)),
            _ => None,
        })
        .collect();
    let mut largest = vec![0.0f64; outputs.len()];
    let mut diff = vec![0.0f64; outputs.len()];
    for k in 0..steps {
        let t = k as f64 * h;
        drive_inputs(&mut a, t, road, force);
        drive_inputs(&mut b, t, road, force);
        a.do_step(t, h).unwrap();
        b.do_step(t, h).unwrap();
        for (o, (_, get)) in outputs.iter().enumerate() {
            let (x, y) = (get(&a), get(&b));
            largest[o] = largest[o].max(y.abs());
            diff[o] = diff[o].max((x - y).abs());
        }
    }
    let (mut worst, mut name) = (0.0, String::new());
    for o in 0..outputs.len() {
        let rel = if largest[o] > 0.0 {
            diff[o] / largest[o]
        } else {
            diff[o]
        };
        if rel > worst {
            (worst, name) = (rel, outputs[o].0.to_string());
        }
    }
    let composed = plant(&mut a).composed_steps;
    assert_eq!(plant(&mut b).composed_steps, 0);
    assert_eq!(
        plant(&mut a).lift_off_count,
        plant(&mut b).lift_off_count,
        "{}: lift-offs",
        M::MODEL_IDENTIFIER
    );
    (worst, name, composed, plant(&mut b).lift_off_count)
}

/// The composed step ([`crate::composed`]) gives the RK4 sub-stepping's outputs up to
/// rounding, for every plant the composition applies to (the defaults: no friction, no
/// bilinear damping):
/// The metrics start inside a step (0.01234 s), so one composed step feeds them by their
/// plain path.
/// - tyres on the road (roads of 1 mm at the fingerprint's frequencies, damper forces of
///   20 N: no lift-off), 100 s of 1 ms steps and 20 s of 0.5 ms and 2 ms steps, all but the first
///   steps composed: every Real output within `2e-15 × steps` of its largest magnitude over
///   the run. The difference grows with the number of steps, not with the motion: the
///   default plants without their damper input are undamped or nearly so, and in an
///   undamped oscillation a rounding difference of the step map accumulates as a phase
///   difference (measured on the quarter car: 1.8e-13 after 1 000 steps, 1.4e-12 after
///   10 000, 1.5e-11 after 100 000, ~1.5e-16 per step). RK4's own phase error per step at
///   these sub-steps is ~1e-13 (`(ω·hs)⁵/120` per sub-step at the 10 Hz wheel hop), some
///   hundred times more;
/// - tyres leaving the road (the fingerprint's 4 cm and 800 N): over 2 s, within 1e-9, the
///   same lift-offs. Repeated lift-off makes the motion sensitive to its start: over longer
///   runs any rounding difference grows (measured: the quarter car's 1e-15 m became 1e-5 m
///   after 40 s and 200 lift-offs), as it would between two compilers.
#[test]
fn composed_step_agrees_with_substepping() {
    fn check<M: Model>(plant: fn(&mut M) -> &mut Plant) {
        let on_road = (0.001, 20.0);
        let lifting = (0.04, 800.0);
        for (drive, h, steps, tolerance) in [
            (on_road, 1e-3, 100_000, 2e-15 * 100_000.0),
            (on_road, 5e-4, 40_000, 2e-15 * 40_000.0),
            (on_road, 2e-3, 10_000, 2e-15 * 10_000.0),
            (lifting, 1e-3, 2_000, 1e-9),
        ] {
            let (worst, name, composed, lifts) =
                composed_against_substepped::<M>(plant, drive, h, steps);
            println!(
                "{:<10} road {} m, h {h} s: {composed} of {steps} steps composed, {lifts} \
                 lift-offs, largest difference {worst:.2e} ({name})",
                M::MODEL_IDENTIFIER,
                drive.0
            );
            let id = M::MODEL_IDENTIFIER;
            assert!(worst < tolerance, "{id}: {name} differs by {worst:e}");
            if drive == on_road {
                assert!(composed as usize >= steps - 10, "{id}: {composed} composed");
                assert_eq!(lifts, 0, "{id}");
            } else {
                assert!(composed > 0, "{id}: none composed");
            }
        }
    }
    check::<QuarterCar>(|m| &mut m.plant);
    check::<HalfCar>(|m| &mut m.plant);
    check::<Motorcycle>(|m| &mut m.plant);
    check::<FullCar>(|m| &mut m.plant);
    check::<HalfTruck>(|m| &mut m.plant);
    check::<Seat>(|m| &mut m.plant);
}

/// A step size is composed after 3 steps of it; a new size after twice as many steps as the
/// size before it, so that a master alternating between sizes in short runs does not pay
/// for a build at every change (and the same size after a break is composed again after 3).
#[test]
fn composition_waits_longer_for_each_new_step_size() {
    let mut m = QuarterCar::default();
    m.init(0.0).unwrap();
    let mut t = 0.0;
    let mut run = |m: &mut QuarterCar, h: f64, steps: usize| {
        let before = m.plant.composed_steps;
        for _ in 0..steps {
            drive_inputs(m, t, 0.001, 20.0);
            m.do_step(t, h).unwrap();
            t += h;
        }
        m.plant.composed_steps - before
    };
    // Steps 4..=10 of the first size.
    assert_eq!(run(&mut m, 1e-3, 10), 7);
    // A second size: after 6 steps.
    assert_eq!(run(&mut m, 5e-4, 10), 4);
    // Back to the first (no longer the last composed): after 12, counted across both runs.
    assert_eq!(run(&mut m, 1e-3, 10), 0);
    assert_eq!(run(&mut m, 1e-3, 10), 8);
    // A break of 2 steps of another size, then the last composed size again: after 3.
    assert_eq!(run(&mut m, 2e-3, 2), 0);
    assert_eq!(run(&mut m, 1e-3, 10), 7);
    assert_eq!(m.plant.sizes_composed, 3);
}

/// The composed step gives the same bits with AVX as with the baseline SSE2 (no FMA on
/// either path, every lane the same operations in the same order): every Real output of
/// all six plants after every step of 3 s of the fingerprint's drive (composed and
/// sub-stepped steps) and 20 s on the road. On a processor without AVX both runs take the
/// baseline path and the test says so.
#[test]
fn composed_step_is_the_same_with_and_without_avx() {
    fn check<M: Model>(plant: fn(&mut M) -> &mut Plant) {
        use fmi_cs::model_description::{Access, Causality};
        for ((road, force), steps) in [((0.04, 800.0), 3_000), ((0.001, 20.0), 20_000)] {
            let (mut a, mut b) = (M::default(), M::default());
            a.initialize(0.0).unwrap();
            b.initialize(0.0).unwrap();
            plant(&mut b).force_baseline_simd = true;
            for k in 0..steps {
                let t = k as f64 * 1e-3;
                drive_inputs(&mut a, t, road, force);
                drive_inputs(&mut b, t, road, force);
                a.do_step(t, 1e-3).unwrap();
                b.do_step(t, 1e-3).unwrap();
                for v in M::VARIABLES {
                    if let (Causality::Output, Access::Real(get, _)) = (v.causality, &v.access) {
                        let id = M::MODEL_IDENTIFIER;
                        assert_eq!(
                            get(&a).to_bits(),
                            get(&b).to_bits(),
                            "{id} {} step {k}",
                            v.name
                        );
                    }
                }
            }
            assert!(plant(&mut a).composed_steps > 0, "{}", M::MODEL_IDENTIFIER);
        }
    }
    #[cfg(target_arch = "x86_64")]
    println!("AVX: {}", std::arch::is_x86_feature_detected!("avx"));
    check::<QuarterCar>(|m| &mut m.plant);
    check::<HalfCar>(|m| &mut m.plant);
    check::<Motorcycle>(|m| &mut m.plant);
    check::<FullCar>(|m| &mut m.plant);
    check::<HalfTruck>(|m| &mut m.plant);
    check::<Seat>(|m| &mut m.plant);
}

/// A layout's sizes (DOFs, road inputs, forces) are its mechanism's: where they differed,
/// the composed step would refuse every step (and the plant would sub-step, slower, with
/// the same numbers).
#[test]
fn every_layout_has_the_sizes_of_its_composition() {
    use crate::mech::Layout;
    fn check<L: Layout, M: Model>(plant: fn(&mut M) -> &mut Plant) {
        let mut m = M::default();
        m.initialize(0.0).unwrap();
        for k in 0..10 {
            drive_inputs(&mut m, k as f64 * 1e-3, 0.001, 20.0);
            m.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        let p = plant(&mut m);
        let built = p.composed.as_ref().expect("a composition");
        let id = M::MODEL_IDENTIFIER;
        assert_eq!(Some(built.sizes()), L::SIZES, "{id}");
        assert!(p.composed_steps > 0, "{}", M::MODEL_IDENTIFIER);
    }
    check::<QuarterCarLayout, QuarterCar>(|m| &mut m.plant);
    check::<PitchPlaneLayout, HalfCar>(|m| &mut m.plant);
    check::<PitchPlaneLayout, Motorcycle>(|m| &mut m.plant);
    check::<FullCarLayout, FullCar>(|m| &mut m.plant);
    check::<HalfTruckLayout, HalfTruck>(|m| &mut m.plant);
    check::<SeatLayout, Seat>(|m| &mut m.plant);
}
