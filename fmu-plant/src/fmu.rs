//! The six FMU models: variable tables (one row per variable, value reference = row) and
//! the [`fmi_cs::Model`] glue. Physics lives in `mech`, `plant` and `vehicles`.

use crate::mech::G;
use crate::plant::Plant;
use crate::vehicles::*;
use fmi_cs::{Describe, Model, Var};
use serde::{Deserialize, Serialize};

/// A Real parameter row bound to `m.p.<path>`.
macro_rules! par {
    ($name:expr, $unit:literal, $desc:expr, $($f:ident).+) => {
        Var::parameter($name, $unit, $desc, |m: &Self| m.p.$($f).+, |m: &mut Self, x| m.p.$($f).+ = x)
    };
}

/// A Real output that is a field of the model: its getter and its place
/// ([`Var::at`], read by the FMI layer without a call) from the one path, so that the two
/// cannot differ.
macro_rules! field_output {
    ($name:expr, $unit:expr, $desc:expr, $($path:tt)+) => {
        Var::output($name, $unit, $desc, |m: &Self| m.$($path)+).at(|m: &Self| &m.$($path)+)
    };
}

/// The paragraph every plant's notes end with: what the online metrics follow.
macro_rules! metrics_note {
    () => {
        "\n\nMetrics: <point>.aw is the ISO 2631-1 Wk-weighted RMS acceleration; <corner>.damage \
         is the fourth-power road-damage law of the truck study of [Guglielmino 2008] \
         (eq. 7.10): the mean of ((static + dynamic tyre force)/static load)^4."
    };
}

/// The whole variable table of a plant: vehicle parameters, per-axle parameters, per
/// corner inputs/outputs (port contract), measuring points, tyre metrics, common rows.
macro_rules! plant_table {
    (
        params [$($prow:expr),* $(,)?]
        axles [$(($apre:literal, $afield:ident, $asrc:literal)),* $(,)?]
        corners [$(($cn:literal, $ci:literal $(, $ui:literal)?)),* $(,)?]
        tyres [$(($tn:literal, $ti:literal)),* $(,)?]
        points [$(($pn:literal, $pi:literal)),* $(,)?]
        modes [$(($mn:literal, $mi:literal)),* $(,)?]
        extra [$($xrow:expr),* $(,)?]
    ) => {
        &[
            $($prow,)*
            $(
                par!(concat!($apre, "m_u"), "kg", concat!("Unsprung mass of ", $asrc, ": wheel, tyre, brake and the moving share of the suspension"), $afield.m_u).min(1.0).max(5000.0),
                par!(concat!($apre, "k_s"), "N/m", concat!("Suspension spring stiffness of ", $asrc, ": change of spring force per metre of deflection"), $afield.k_s).min(10.0).max(100000000.0),
                par!(concat!($apre, "c_bound"), "N.s/m", concat!("Passive suspension damping of ", $asrc, " in bound (compression, v_rel < 0): force per m/s of v_rel; 0 = none, a Damper FMU supplies the force"), $afield.c_bound).min(0.0).max(1000000.0),
                par!(concat!($apre, "c_rebound"), "N.s/m", concat!("Passive suspension damping of ", $asrc, " in rebound (extension, v_rel > 0): force per m/s of v_rel; 0 = none, a Damper FMU supplies the force"), $afield.c_rebound).min(0.0).max(1000000.0),
                par!(concat!($apre, "F_r"), "N", concat!("Coulomb friction force of the suspension of ", $asrc, ", smoothed as F = -F_r*tanh(v_rel/v_eps); 0 = off"), $afield.f_r).min(0.0).max(100000.0),
                par!(concat!($apre, "k_t"), "N/m", concat!("Tyre radial stiffness of ", $asrc, ": change of tyre force per metre of tyre compression"), $afield.k_t).min(1000.0).max(1000000000.0),
                par!(concat!($apre, "c_t"), "N.s/m", concat!("Tyre radial damping of ", $asrc, ": force per m/s of tyre compression rate"), $afield.c_t).min(0.0).max(1000000.0),
            )*
            $(
                Var::input(concat!($cn, ".z_road"), "m", "Road height under this tyre (floor height for the seat), from the static level, positive up",
                    |m: &Self| m.plant.inp.z_road[$ci], |m: &mut Self, x| m.plant.inp.z_road[$ci] = x).min(-100.0).max(100.0),
                Var::input(concat!($cn, ".dz_road"), "m/s", "Rate of z_road; over a step the road height is z_road + dz_road*(time into the step)",
                    |m: &Self| m.plant.inp.dz_road[$ci], |m: &mut Self, x| m.plant.inp.dz_road[$ci] = x).min(-1e5).max(1e5),
                $(
                    Var::input(concat!($cn, ".f_damper"), "N", "Controllable damper force ON THE BODY, positive up (opposite on the wheel); from a Damper FMU",
                        |m: &Self| m.plant.inp.u[$ui], |m: &mut Self, x| m.plant.inp.u[$ui] = x).min(-1e7).max(1e7),
                )?
                field_output!(concat!($cn, ".deflection"), "m", "z_body_corner - z_wheel from static equilibrium (positive = extension)", plant.out[$ci].deflection),
                field_output!(concat!($cn, ".v_rel"), "m/s", "Rate of deflection", plant.out[$ci].v_rel),
                field_output!(concat!($cn, ".v_body"), "m/s", "Vertical velocity of the body at this corner", plant.out[$ci].v_body),
                field_output!(concat!($cn, ".a_body"), "m/s2", "Vertical acceleration of the body at this corner", plant.out[$ci].a_body),
                field_output!(concat!($cn, ".v_wheel"), "m/s", "Vertical velocity of the wheel (seat: of the floor)", plant.out[$ci].v_wheel),
                field_output!(concat!($cn, ".a_wheel"), "m/s2", "Vertical acceleration of the wheel (seat: floor, 0 as its rate is held)", plant.out[$ci].a_wheel),
                field_output!(concat!($cn, ".f_spring"), "N", "Dynamic suspension spring force on the body, -k_s*deflection (static part: f_spring_static)", plant.out[$ci].f_spring),
                field_output!(concat!($cn, ".f_susp"), "N", "Total dynamic suspension force on the body (spring + passive damper + friction + f_damper)", plant.out[$ci].f_susp),
                field_output!(concat!($cn, ".f_tyre_dyn"), "N", "Tyre force - static tyre load (positive = more load on the road; seat: on the floor)", plant.out[$ci].f_tyre_dyn),
                Var::boolean_output(concat!($cn, ".lift_off"), "The tyre has left the road (carries no load)", |m: &Self| m.plant.out[$ci].lifted),
                Var::calculated_parameter(concat!($cn, ".static_load"), "N", "Static tyre load (seat: static floor load), from the static equilibrium", |m: &Self| m.plant.out[$ci].static_load),
                Var::calculated_parameter(concat!($cn, ".f_spring_static"), "N", "Static suspension spring force on the body", |m: &Self| m.plant.out[$ci].f_spring_static),
            )*
            $(
                field_output!(concat!($tn, ".f_tyre_rms"), "N", "Running RMS of f_tyre_dyn since metrics_start", plant.metric_out.tyre_rms[$ti]),
                Var::output(concat!($tn, ".f_tyre_max"), "N", "Maximum |f_tyre_dyn| since metrics_start", |m: &Self| m.plant.tyre_metrics[$ti].max_abs()),
                field_output!(concat!($tn, ".damage"), "", "Road-damage measure (dimensionless): mean of ((static + dynamic tyre force)/static load)^4 since metrics_start (fourth-power law; 1 = static load only)", plant.metric_out.damage[$ti]),
            )*
            $(
                field_output!(concat!($pn, ".aw"), "m/s2", "Running ISO 2631-1 Wk-weighted RMS vertical acceleration at this measuring point since metrics_start", plant.metric_out.aw[$pi]),
            )*
            $(
                Var::calculated_parameter($mn, "Hz", "Undamped natural frequency of the linear model (mass and stiffness matrices, passive dampers ignored), in ascending order", |m: &Self| m.plant.f_nat[$mi]),
            )*
            $($xrow,)*
            Var::boolean_parameter("lift_off", "Tyres may leave the road (a tyre cannot pull); false = linear tyres", |m: &Self| m.plant.lift_off, |m: &mut Self, x| m.plant.lift_off = x),
            Var::parameter("dt_max", "s", "Largest internal RK4 sub-step; each communication step is split into ceil(h/dt_max) equal sub-steps", |m: &Self| m.plant.dt_max, |m: &mut Self, x| m.plant.dt_max = x).min(crate::plant::DT_MIN).max(1.0),
            Var::parameter("v_eps", "m/s", "Velocity scale of the smoothed suspension friction F_r*tanh(v_rel/v_eps)", |m: &Self| m.plant.v_eps, |m: &mut Self, x| m.plant.v_eps = x).min(1e-6).max(10.0),
            Var::parameter("metrics_start", "s", "Time from which the running RMS/max/damage metrics average", |m: &Self| m.plant.metrics_start, |m: &mut Self, x| m.plant.metrics_start = x),
            Var::integer_output("lift_off_count", "Number of tyre lift-off events (contact -> airborne, detected per RK4 sub-step) since the start", |m: &Self| m.plant.lift_off_count),
            field_output!("energy.stored", "J", "Kinetic + elastic energy of the motion about static equilibrium", plant.energy_stored),
            field_output!("energy.road_work", "J", "Work done on the vehicle by the road (floor) motion since the start", plant.y[crate::mech::ROAD_WORK]),
            field_output!("energy.damper_work", "J", "Work done by the f_damper inputs since the start (negative = dissipated)", plant.y[crate::mech::DAMPER_WORK]),
            field_output!("energy.dissipated", "J", "Energy dissipated by the passive dampers and friction since the start", plant.y[crate::mech::DISSIPATED]),
        ]
    };
}

/// Struct, `Default` (with the published defaults, already initialized) and `Model` glue.
macro_rules! plant_model {
    ($ty:ident, $params:ty, $default:expr) => {
        #[derive(Clone, Debug, Serialize, Deserialize)]
        pub struct $ty {
            pub p: $params,
            pub plant: Plant,
        }

        impl Default for $ty {
            fn default() -> Self {
                let mut m = $ty {
                    p: $default,
                    plant: Plant::default(),
                };
                m.init(0.0).expect("default parameters are valid");
                m
            }
        }

        impl $ty {
            /// Build the mechanism from the parameters and start at rest in equilibrium.
            pub fn init(&mut self, start_time: f64) -> Result<(), String> {
                let b = self.p.build()?;
                self.plant
                    .configure(start_time, b.mech, &b.corners, &b.points, b.inertia)
            }
        }

        impl Model for $ty {
            fn fresh() -> Self {
                // The published parameters, not yet built: initialization builds the
                // mechanism from the parameters as the master has set them, so building the
                // defaults here too (static equilibrium and eigenvalue analysis, ~15 µs for
                // the truck, and the first run of that code after every load: FMPy loads
                // the library for each instance) would be thrown away. Nothing reads the
                // model before then: every getter is refused in the Instantiated state.
                $ty {
                    p: $default,
                    plant: Plant::default(),
                }
            }
            fn initialize(&mut self, start_time: f64) -> Result<(), String> {
                self.init(start_time)
            }
            fn check_step(&self, h: f64) -> Result<(), String> {
                self.plant.check_step(h)
            }
            fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
                self.plant.step(t, h);
                Ok(())
            }
            fn check_finite(&self) -> Result<(), String> {
                self.plant.check_finite()
            }
            fn check_restored(&self, start_time: f64) -> Result<(), String> {
                // The mechanism, corners and measuring points are built from the
                // parameters: a restored plant must carry exactly what they build.
                let mut rebuilt = self.clone();
                rebuilt.init(start_time)?;
                let structure = |m: &Self| {
                    let p = &m.plant;
                    (
                        p.mech.clone(),
                        p.corners,
                        p.nc,
                        p.points,
                        p.np,
                        p.f_nat,
                        p.dt_stable.to_bits(),
                    )
                };
                if structure(&rebuilt) != structure(self) {
                    return Err("its built mechanism does not match its parameters".into());
                }
                Ok(())
            }
        }
    };
}

plant_model!(QuarterCar, QuarterCarParams, QuarterCarParams::default());
plant_model!(HalfCar, PitchPlaneParams, PitchPlaneParams::half_car());
plant_model!(Motorcycle, PitchPlaneParams, PitchPlaneParams::motorcycle());
plant_model!(FullCar, FullCarParams, FullCarParams::default());
plant_model!(HalfTruck, HalfTruckParams, HalfTruckParams::default());
plant_model!(Seat, SeatParams, SeatParams::default());

impl Describe for QuarterCar {
    const MODEL_IDENTIFIER: &'static str = "QuarterCar";
    const DESCRIPTION: &'static str =
        "Quarter car plant (2 DOF: body and wheel) with the controllable damper force as input";
    const NOTES: &'static str = concat!(
        "Defaults from [Ceiling algorithm], eq. (4) and Table 2 (front suspension model): body \
         mass M = 1280.1 kg, unsprung mass m = 89.9 kg, tyre stiffness k_t = 268000 N/m, no tyre \
         damping.\n\n\
         Suspension spring k_s: 61200 N/m. Table 2 prints k = 6120 N/m, which puts the body mode \
         at 0.34 Hz (an unusually soft car); with 61200 N/m it is at 0.99 Hz (wheel hop 9.64 Hz), the usual car value, \
         and the controllable damper range of the same table (1910..11400 N.s/m, in the damper \
         and controller FMUs) lies between 0.11 and 0.64 of critical damping. The reference \
         systems use 61200 N/m. The passive damper here is 0: a Damper FMU supplies the force.\n\n\
         A second documented set, [Zamahsari 2010] Table 5.1 (front corner): m_s = 375 kg, \
         m_u = 40 kg, k_s = 17000 N/m, k_t = 170000 N/m, passive c_bound = c_rebound = 980 N.s/m \
         (body mode 1.02 Hz, wheel hop 10.89 Hz).",
        metrics_note!()
    );
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m_s", "kg", "Sprung (body) mass carried by this corner", m_s).min(10.0).max(100000.0),
        ]
        axles [("", axle, "the corner")]
        corners [("front", 0, 0)]
        tyres [("front", 0)]
        points [("body", 0)]
        modes [("f_n1", 0), ("f_n2", 1)]
        extra [
            field_output!("body.a", "m/s2", "Body (sprung mass) vertical acceleration", plant.acc[0]),
        ]
    };
}

impl Describe for HalfCar {
    const MODEL_IDENTIFIER: &'static str = "HalfCar";
    const DESCRIPTION: &'static str = "Pitch-plane half car plant (4 DOF: heave, pitch, front and rear wheel), optional suspension friction F_r";
    const NOTES: &'static str = concat!(
        "Defaults from [Zamahsari 2010], section 4.1.2 and Table 5.1: sprung mass 600 kg (half \
         the vehicle), pitch inertia 2700 kg.m2, CG to front axle L1 = 1.5 m, to rear axle \
         L2 = 2.5 m; per axle unsprung mass 40 kg, spring 17000 N/m, tyre 170000 N/m. The \
         thesis's passive damper (980 N.s/m) is for a passive run: c_bound and c_rebound are 0 \
         here because a Damper FMU supplies the force. The thesis gives no friction value: \
         F_r = 0 (off).",
        metrics_note!()
    );
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m", "kg", "Sprung mass of the half vehicle (one side of the body)", m).min(10.0).max(100000.0),
            par!("I_pitch", "kg.m2", "Pitch moment of inertia of the sprung mass about its centre of gravity (CG)", i_pitch).min(0.1).max(10000000.0),
            par!("a", "m", "Horizontal distance from the CG to the front axle", a).min(0.01).max(10.0),
            par!("b", "m", "Horizontal distance from the CG to the rear axle", b).min(0.01).max(10.0),
        ]
        axles [
            ("front.", front, "the front axle"),
            ("rear.", rear, "the rear axle"),
        ]
        corners [("front", 0, 0), ("rear", 1, 1)]
        tyres [("front", 0), ("rear", 1)]
        points [("cg", 0), ("front", 1), ("rear", 2)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3)]
        extra [
            field_output!("cg.a", "m/s2", "Heave acceleration at the CG", plant.acc[0]),
            field_output!("cg.a_pitch", "rad/s2", "Pitch acceleration (positive nose up)", plant.qdd[1]),
        ]
    };
}

impl Describe for Motorcycle {
    const MODEL_IDENTIFIER: &'static str = "Motorcycle";
    const DESCRIPTION: &'static str =
        "Motorcycle plant (4 DOF: heave, pitch, front and rear wheel) with rider";
    const NOTES: &'static str = concat!(
        "Equations of [Riazian & Zarkandy] eqs. (3)-(8), in the sign convention of these FMUs \
         (displacements up from static equilibrium). Its parameter table did not survive in the \
         document; the defaults are Sharp's 1994 motorcycle set: 250 kg with rider, CG \
         a = 0.907 m behind the front axle, wheelbase 1.539 m (b = 0.632 m), unsprung masses \
         43 kg front and 26 kg rear, fork spring 9000 N/m, rear spring 25700 N/m, tyres \
         115 kN/m and 170 kN/m, no tyre damping. The set's passive dampers (front 550, rear \
         1100 N.s/m) are for a passive run: 0 here because a Damper FMU supplies the force.\n\n\
         The pitch inertia is computed, not given: with the mass distributed over the axles, \
         I = m*a*b = 143.3 kg.m2 (dynamic index 1: front and rear then move as two independent \
         quarter cars, 1.433, 1.956, 8.556 and 13.829 Hz). cg.a is the rider's comfort \
         measuring point of [Riazian & Zarkandy].",
        metrics_note!()
    );
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m", "kg", "Sprung mass including the rider", m).min(10.0).max(100000.0),
            par!("I_pitch", "kg.m2", "Pitch moment of inertia of the sprung mass (with rider) about its centre of gravity (CG)", i_pitch).min(0.1).max(10000000.0),
            par!("a", "m", "Horizontal distance from the CG to the front wheel axle", a).min(0.01).max(10.0),
            par!("b", "m", "Horizontal distance from the CG to the rear wheel axle", b).min(0.01).max(10.0),
        ]
        axles [
            ("front.", front, "the front wheel (fork)"),
            ("rear.", rear, "the rear wheel (swing arm)"),
        ]
        corners [("front", 0, 0), ("rear", 1, 1)]
        tyres [("front", 0), ("rear", 1)]
        points [("cg", 0), ("front", 1), ("rear", 2)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3)]
        extra [
            field_output!("cg.a", "m/s2", "Heave acceleration at the CG (the rider's comfort measuring point)", plant.acc[0]),
            field_output!("cg.a_pitch", "rad/s2", "Pitch acceleration (positive nose up)", plant.qdd[1]),
        ]
    };
}

impl Describe for FullCar {
    const MODEL_IDENTIFIER: &'static str = "FullCar";
    const DESCRIPTION: &'static str = "Full car plant (7 DOF: heave, pitch, roll, four wheels)";
    const NOTES: &'static str = concat!(
        "Equations: the 7-DOF full vehicle of [Full vehicle], re-derived from free-body \
         diagrams (its printed equations are not consistent with each other; see the fmu-plant \
         README). That paper prints no parameters, so the defaults are the vehicle of \
         [Zamahsari 2010] Table 5.1 as a whole: 1200 kg, pitch inertia 5400 kg.m2, a = 1.5 m, \
         b = 2.5 m; per corner 40 kg unsprung, spring 17000 N/m, tyre 170000 N/m. Assumed (no \
         source): track widths 1.5 m and a roll radius of gyration of 0.6 m (roll inertia \
         432 kg.m2). Passive dampers 0 (a Damper FMU supplies the force; the thesis's passive \
         value is 980 N.s/m).",
        metrics_note!()
    );
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m", "kg", "Sprung (body) mass of the whole vehicle", m).min(10.0).max(100000.0),
            par!("I_pitch", "kg.m2", "Pitch moment of inertia of the body about its centre of gravity (CG)", i_pitch).min(0.1).max(10000000.0),
            par!("I_roll", "kg.m2", "Roll moment of inertia of the body about the longitudinal axis through the CG", i_roll).min(0.1).max(10000000.0),
            par!("a", "m", "Horizontal distance from the CG to the front axle", a).min(0.01).max(10.0),
            par!("b", "m", "Horizontal distance from the CG to the rear axle", b).min(0.01).max(10.0),
            par!("track_f", "m", "Front track width: lateral distance between the front wheel centres", track_f).min(0.1).max(5.0),
            par!("track_r", "m", "Rear track width: lateral distance between the rear wheel centres", track_r).min(0.1).max(5.0),
        ]
        axles [
            ("front.", front, "each front corner (fl and fr)"),
            ("rear.", rear, "each rear corner (rl and rr)"),
        ]
        corners [("fl", 0, 0), ("fr", 1, 1), ("rl", 2, 2), ("rr", 3, 3)]
        tyres [("fl", 0), ("fr", 1), ("rl", 2), ("rr", 3)]
        points [("cg", 0)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3), ("f_n5", 4), ("f_n6", 5), ("f_n7", 6)]
        extra [
            field_output!("cg.a", "m/s2", "Heave acceleration at the CG", plant.acc[0]),
            field_output!("cg.a_pitch", "rad/s2", "Pitch acceleration (positive nose up)", plant.qdd[1]),
            field_output!("cg.a_roll", "rad/s2", "Roll acceleration (positive left side up)", plant.qdd[2]),
        ]
    };
}

/// Benchmark passive damping of a truck corner from an equivalent damping ratio:
/// `c = 2·ζ·sqrt(k_s·m_corner)`, `m_corner` = static spring load / g ([Guglielmino 2008] §7.6.2:
/// bound 0.15, rebound 0.35). Check: ζ = 0.2 gives Table 7.4's c_r = 27627 N·s/m for
/// the drive axle.
fn truck_bench(m: &HalfTruck, corner: usize, zeta: f64) -> f64 {
    let k = [m.p.steer.k_s, m.p.drive.k_s, m.p.trailer.k_s][corner];
    let load = m.plant.out[corner].f_spring_static / G;
    2.0 * zeta * (k * load.max(0.0)).sqrt()
}

impl Describe for HalfTruck {
    const MODEL_IDENTIFIER: &'static str = "HalfTruck";
    const DESCRIPTION: &'static str =
        "Tractor-semitrailer half truck plant (7 DOF, 3 axles, articulated)";
    const NOTES: &'static str = concat!(
        "Defaults from the truck study of [Guglielmino 2008], section 7.6.2 and Table 7.4: \
         tractor chassis 4400 kg and 18311 kg.m2, laden semitrailer 12500 kg and 251900 kg.m2, \
         l1 = 1.2 m, l2 = 4.8 m, l4 = 4.134 m, l5 = 6.973 m, l6 = 4 m, articulation 20 MN/m and \
         200 kN.s/m; steer axle 270 kg, spring 300 kN/m, passive damper 10 kN.s/m (kept: the \
         steer corner has no damper port), tyre 847 kN/m; drive axle 520 kg, spring \
         967430 N/m, tyre 2 MN/m; trailer axle 340 kg, tyre 2 MN/m. No tyre damping in the \
         table.\n\n\
         Trailer spring trailer.k_s: 1.558 MN/m. Table 7.4 prints 155800 N/m, but its passive \
         trailer damping 44506 N.s/m is damping ratio 0.2 of the corner's critical damping with \
         1.558 MN/m (to 0.02 %), as the drive axle's 27627 N.s/m is with its spring; the printed \
         value lost a digit. The reference systems use 1.558 MN/m.\n\n\
         The table's passive drive and trailer dampers (27627 and 44506 N.s/m) are for a passive \
         run: 0 here because Damper FMUs supply those forces. The *_benchmark calculated \
         parameters give the study's passive benchmark damper: damping ratio 0.15 in bound and \
         0.35 in rebound of 2*sqrt(k_s*m_corner).",
        metrics_note!()
    );
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m_c", "kg", "Tractor chassis (sprung) mass", m_c).min(100.0).max(100000.0),
            par!("J_c", "kg.m2", "Pitch moment of inertia of the tractor chassis about its centre of gravity (CG)", j_c).min(10.0).max(10000000.0),
            par!("m_t", "kg", "Semitrailer chassis (sprung) mass, laden", m_t).min(100.0).max(100000.0),
            par!("J_t", "kg.m2", "Pitch moment of inertia of the laden semitrailer chassis about its CG", j_t).min(10.0).max(10000000.0),
            par!("l1", "m", "Horizontal distance from the steer axle to the tractor CG", l1).min(0.01).max(20.0),
            par!("l2", "m", "Horizontal distance from the tractor CG to the drive axle", l2).min(0.01).max(20.0),
            par!("l4", "m", "Horizontal distance from the tractor CG rearwards to the articulation point (fifth wheel)", l4).min(-20.0).max(20.0),
            par!("l5", "m", "Horizontal distance from the articulation point to the semitrailer CG", l5).min(0.01).max(20.0),
            par!("l6", "m", "Horizontal distance from the semitrailer CG to the trailer axle", l6).min(0.01).max(20.0),
            par!("k5", "N/m", "Vertical stiffness of the articulated connection (fifth wheel): force per metre of relative displacement", k5).min(1000.0).max(10000000000.0),
            par!("c5", "N.s/m", "Vertical damping of the articulated connection (fifth wheel): force per m/s of relative velocity", c5).min(0.0).max(10000000.0),
        ]
        axles [
            ("steer.", steer, "the steer axle"),
            ("drive.", drive, "the drive axle"),
            ("trailer.", trailer, "the trailer axle"),
        ]
        corners [("steer", 0), ("drive", 1, 0), ("trailer", 2, 1)]
        tyres [("steer", 0), ("drive", 1), ("trailer", 2)]
        points [("tractor", 0), ("semitrailer", 1)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3), ("f_n5", 4), ("f_n6", 5), ("f_n7", 6)]
        extra [
            field_output!("tractor.a", "m/s2", "Tractor chassis heave acceleration at its CG", plant.acc[0]),
            field_output!("tractor.a_pitch", "rad/s2", "Tractor chassis pitch acceleration (nose up)", plant.qdd[1]),
            field_output!("semitrailer.a", "m/s2", "Trailer chassis heave acceleration at its CG", plant.acc[1]),
            field_output!("semitrailer.a_pitch", "rad/s2", "Trailer chassis pitch acceleration (nose up)", plant.qdd[3]),
            Var::calculated_parameter("fifth_wheel.static_load", "N", "Static load the trailer puts on the fifth wheel", |m: &Self| m.plant.mech.elems[TRUCK_ARTICULATION].preload),
            Var::calculated_parameter("drive.c_bound_benchmark", "N.s/m", "Benchmark passive bound damping of the drive axle: damping ratio 0.15 of its critical damping 2*sqrt(k_s*m_corner)", |m: &Self| truck_bench(m, 1, 0.15)),
            Var::calculated_parameter("drive.c_rebound_benchmark", "N.s/m", "Benchmark passive rebound damping of the drive axle: damping ratio 0.35", |m: &Self| truck_bench(m, 1, 0.35)),
            Var::calculated_parameter("trailer.c_bound_benchmark", "N.s/m", "Benchmark passive bound damping of the trailer axle: damping ratio 0.15 of its critical damping 2*sqrt(k_s*m_corner)", |m: &Self| truck_bench(m, 2, 0.15)),
            Var::calculated_parameter("trailer.c_rebound_benchmark", "N.s/m", "Benchmark passive rebound damping of the trailer axle: damping ratio 0.35", |m: &Self| truck_bench(m, 2, 0.35)),
        ]
    };
}

impl Describe for Seat {
    const MODEL_IDENTIFIER: &'static str = "Seat";
    const DESCRIPTION: &'static str = "Seat suspension with a seated occupant (3 DOF: seat frame, upper and lower body mass), excited by the floor";
    const NOTES: &'static str = concat!(
        "Defaults from the seat study of [Guglielmino 2008], section 7.5, eq. (7.2) and \
         Table 7.1 (seated-body model of Wei and Griffin): seat frame 6 kg, seat spring \
         4500 N/m; occupant upper body 33.4 kg (35776 N/m, 761 N.s/m), lower body 10.7 kg \
         (38374 N/m, 458 N.s/m). The table's labels are read as index 2 = upper, 3 = lower; \
         eq. (7.2) prints +K1 x, a sign slip (the spring restores). The table's passive seat \
         damper B1 = 180 N.s/m is for a passive run: 0 here because a Damper FMU supplies the \
         force. First mode 1.46 Hz (the study: around 1.5 Hz).",
        metrics_note!()
    );
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m1", "kg", "Seat frame mass (moves on the seat suspension)", m1).min(0.1).max(500.0),
            par!("m2", "kg", "Upper body mass of the seated occupant, coupled to the seat frame by K2, B2", m2).min(0.1).max(500.0),
            par!("m3", "kg", "Lower body mass of the seated occupant, coupled to the seat frame by K3, B3", m3).min(0.1).max(500.0),
            par!("K1", "N/m", "Seat suspension stiffness: change of spring force per metre of seat deflection", k1).min(10.0).max(10000000.0),
            par!("seat.c_bound", "N.s/m", "Passive seat suspension damping in compression (v_rel < 0): force per m/s of v_rel; 0 = none, a Damper FMU supplies the force", c_bound).min(0.0).max(100000.0),
            par!("seat.c_rebound", "N.s/m", "Passive seat suspension damping in extension (v_rel > 0): force per m/s of v_rel; 0 = none, a Damper FMU supplies the force", c_rebound).min(0.0).max(100000.0),
            par!("seat.F_r", "N", "Coulomb friction force of the seat suspension, smoothed as -F_r*tanh(v_rel/v_eps); 0 = off", f_r).min(0.0).max(10000.0),
            par!("K2", "N/m", "Stiffness between the upper body mass and the seat frame: force per metre of relative displacement", k2).min(10.0).max(10000000.0),
            par!("B2", "N.s/m", "Damping between the upper body mass and the seat frame: force per m/s of relative velocity", b2).min(0.0).max(100000.0),
            par!("K3", "N/m", "Stiffness between the lower body mass and the seat frame: force per metre of relative displacement", k3).min(10.0).max(10000000.0),
            par!("B3", "N.s/m", "Damping between the lower body mass and the seat frame: force per m/s of relative velocity", b3).min(0.0).max(100000.0),
        ]
        axles []
        corners [("seat", 0, 0)]
        tyres []
        points [("upper", 0), ("lower", 1)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2)]
        extra [
            field_output!("upper.a", "m/s2", "Upper body mass acceleration", plant.acc[0]),
            field_output!("lower.a", "m/s2", "Lower body mass acceleration", plant.acc[1]),
        ]
    };
}
