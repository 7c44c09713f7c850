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
                par!(concat!($apre, "m_u"), "kg", concat!("Unsprung mass (", $asrc, ")"), $afield.m_u).min(0.0),
                par!(concat!($apre, "k_s"), "N/m", concat!("Suspension spring stiffness (", $asrc, ")"), $afield.k_s).min(0.0),
                par!(concat!($apre, "c_bound"), "N.s/m", concat!("Optional passive suspension damping in bound/compression, v_rel < 0 (", $asrc, ")"), $afield.c_bound).min(0.0),
                par!(concat!($apre, "c_rebound"), "N.s/m", concat!("Optional passive suspension damping in rebound/extension, v_rel > 0 (", $asrc, ")"), $afield.c_rebound).min(0.0),
                par!(concat!($apre, "F_r"), "N", "Optional constant (Coulomb) suspension friction, F = -F_r*tanh(v_rel/v_eps) (seed 003 section 4.1; 0 = off)", $afield.f_r).min(0.0),
                par!(concat!($apre, "k_t"), "N/m", concat!("Tyre radial stiffness (", $asrc, ")"), $afield.k_t).min(0.0),
                par!(concat!($apre, "c_t"), "N.s/m", concat!("Tyre radial damping (", $asrc, ")"), $afield.c_t).min(0.0),
            )*
            $(
                Var::input(concat!($cn, ".z_road"), "m", "Road height under this tyre (floor height for the seat), from the static level, positive up",
                    |m: &Self| m.plant.inp.z_road[$ci], |m: &mut Self, x| m.plant.inp.z_road[$ci] = x),
                Var::input(concat!($cn, ".dz_road"), "m/s", "Rate of z_road; over a step the road height is z_road + dz_road*(time into the step)",
                    |m: &Self| m.plant.inp.dz_road[$ci], |m: &mut Self, x| m.plant.inp.dz_road[$ci] = x),
                $(
                    Var::input(concat!($cn, ".f_damper"), "N", "Controllable damper force ON THE BODY, positive up (opposite on the wheel); from a Damper FMU",
                        |m: &Self| m.plant.inp.u[$ui], |m: &mut Self, x| m.plant.inp.u[$ui] = x),
                )?
                Var::output(concat!($cn, ".deflection"), "m", "z_body_corner - z_wheel from static equilibrium (positive = extension)", |m: &Self| m.plant.out[$ci].deflection),
                Var::output(concat!($cn, ".v_rel"), "m/s", "Rate of deflection", |m: &Self| m.plant.out[$ci].v_rel),
                Var::output(concat!($cn, ".v_body"), "m/s", "Vertical velocity of the body at this corner", |m: &Self| m.plant.out[$ci].v_body),
                Var::output(concat!($cn, ".a_body"), "m/s2", "Vertical acceleration of the body at this corner", |m: &Self| m.plant.out[$ci].a_body),
                Var::output(concat!($cn, ".v_wheel"), "m/s", "Vertical velocity of the wheel (seat: of the floor)", |m: &Self| m.plant.out[$ci].v_wheel),
                Var::output(concat!($cn, ".a_wheel"), "m/s2", "Vertical acceleration of the wheel (seat: floor, 0 as its rate is held)", |m: &Self| m.plant.out[$ci].a_wheel),
                Var::output(concat!($cn, ".f_spring"), "N", "Dynamic suspension spring force on the body, -k_s*deflection (static part: f_spring_static)", |m: &Self| m.plant.out[$ci].f_spring),
                Var::output(concat!($cn, ".f_susp"), "N", "Total dynamic suspension force on the body (spring + passive damper + friction + f_damper)", |m: &Self| m.plant.out[$ci].f_susp),
                Var::output(concat!($cn, ".f_tyre_dyn"), "N", "Tyre force - static tyre load (positive = more load on the road; seat: on the floor)", |m: &Self| m.plant.out[$ci].f_tyre_dyn),
                Var::boolean_output(concat!($cn, ".lift_off"), "The tyre has left the road (carries no load)", |m: &Self| m.plant.out[$ci].lifted),
                Var::calculated_parameter(concat!($cn, ".static_load"), "N", "Static tyre load (seat: static floor load), from the static equilibrium", |m: &Self| m.plant.out[$ci].static_load),
                Var::calculated_parameter(concat!($cn, ".f_spring_static"), "N", "Static suspension spring force on the body", |m: &Self| m.plant.out[$ci].f_spring_static),
            )*
            $(
                Var::output(concat!($tn, ".f_tyre_rms"), "N", "Running RMS of f_tyre_dyn since metrics_start", |m: &Self| m.plant.tyre_metrics[$ti].rms()),
                Var::output(concat!($tn, ".f_tyre_max"), "N", "Maximum |f_tyre_dyn| since metrics_start", |m: &Self| m.plant.tyre_metrics[$ti].max_abs()),
                Var::output(concat!($tn, ".damage"), "", "Mean normalised fourth-power tyre force ((static+dynamic)/static)^4 since metrics_start (seed 001 eq. 7.10; 1 = static)", |m: &Self| m.plant.tyre_metrics[$ti].damage()),
            )*
            $(
                Var::output(concat!($pn, ".aw"), "m/s2", "Running ISO 2631-1 Wk-weighted RMS vertical acceleration at this measuring point since metrics_start", |m: &Self| m.plant.wk[$pi].rms()),
            )*
            $(
                Var::calculated_parameter($mn, "Hz", "Undamped natural frequency of the linear model (from M and K), ascending", |m: &Self| m.plant.f_nat[$mi]),
            )*
            $($xrow,)*
            Var::boolean_parameter("lift_off", "Tyres may leave the road (a tyre cannot pull); false = linear tyres", |m: &Self| m.plant.lift_off, |m: &mut Self, x| m.plant.lift_off = x),
            Var::parameter("dt_max", "s", "Largest internal RK4 sub-step; each communication step is split into ceil(h/dt_max) equal sub-steps", |m: &Self| m.plant.dt_max, |m: &mut Self, x| m.plant.dt_max = x).min(0.0),
            Var::parameter("v_eps", "m/s", "Velocity scale of the smoothed suspension friction F_r*tanh(v_rel/v_eps)", |m: &Self| m.plant.v_eps, |m: &mut Self, x| m.plant.v_eps = x).min(0.0),
            Var::parameter("metrics_start", "s", "Time from which the running RMS/max/damage metrics average", |m: &Self| m.plant.metrics_start, |m: &mut Self, x| m.plant.metrics_start = x),
            Var::integer_output("lift_off_count", "Number of tyre lift-off events (contact -> airborne, detected per RK4 sub-step) since the start", |m: &Self| m.plant.lift_off_count),
            Var::output("energy.stored", "J", "Kinetic + elastic energy of the motion about static equilibrium", |m: &Self| m.plant.energy_stored),
            Var::output("energy.road_work", "J", "Work done on the vehicle by the road (floor) motion since the start", |m: &Self| m.plant.road_work()),
            Var::output("energy.damper_work", "J", "Work done by the f_damper inputs since the start (negative = dissipated)", |m: &Self| m.plant.damper_work()),
            Var::output("energy.dissipated", "J", "Energy dissipated by the passive dampers and friction since the start", |m: &Self| m.plant.dissipated()),
        ]
    };
}

/// Struct, `Default` (with the seed defaults, already initialized) and `Model` glue.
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
    const DESCRIPTION: &'static str = "Quarter car plant (2 DOF: body and wheel), seed 004 eq. (4) and Table 2; controllable damper force as input";
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m_s", "kg", "Sprung (body) mass; seed 004 Table 2 M = 1280.1 kg (seed 003 Table 5.1 set: 375 kg)", m_s).min(0.0),
        ]
        axles [("", axle, "seed 004 Table 2: m = 89.9 kg, k = 6120 N/m, k_t = 268000 N/m, passive c 0 (controllable range 1910..11400 N.s/m); seed 003 set: 40 kg, 17000 N/m, 980 N.s/m, 170000 N/m")]
        corners [("front", 0, 0)]
        tyres [("front", 0)]
        points [("body", 0)]
        modes [("f_n1", 0), ("f_n2", 1)]
        extra [
            Var::output("body.a", "m/s2", "Body (sprung mass) vertical acceleration", |m: &Self| m.plant.acc[0]),
        ]
    };
}

impl Describe for HalfCar {
    const MODEL_IDENTIFIER: &'static str = "HalfCar";
    const DESCRIPTION: &'static str = "Pitch-plane half car plant (4 DOF: heave, pitch, front and rear wheel), seed 003 section 4.1.2 and Table 5.1, optional suspension friction F_r";
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m", "kg", "Sprung mass (half the vehicle), seed 003 Table 5.1: 600 kg", m).min(0.0),
            par!("I_pitch", "kg.m2", "Pitch inertia about the CG, seed 003 Table 5.1: 2700 kg.m2", i_pitch).min(0.0),
            par!("a", "m", "Distance CG to front axle (L1), seed 003 Table 5.1: 1.5 m", a),
            par!("b", "m", "Distance CG to rear axle (L2), seed 003 Table 5.1: 2.5 m", b),
        ]
        axles [
            ("front.", front, "seed 003 Table 5.1: 40 kg, 17000 N/m, 170000 N/m; passive damper 980 N.s/m in the seed, 0 by default"),
            ("rear.", rear, "seed 003 Table 5.1: 40 kg, 17000 N/m, 170000 N/m; passive damper 980 N.s/m in the seed, 0 by default"),
        ]
        corners [("front", 0, 0), ("rear", 1, 1)]
        tyres [("front", 0), ("rear", 1)]
        points [("cg", 0), ("front", 1), ("rear", 2)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3)]
        extra [
            Var::output("cg.a", "m/s2", "Heave acceleration at the CG", |m: &Self| m.plant.acc[0]),
            Var::output("cg.a_pitch", "rad/s2", "Pitch acceleration (positive nose up)", |m: &Self| m.plant.qdd[1]),
        ]
    };
}

impl Describe for Motorcycle {
    const MODEL_IDENTIFIER: &'static str = "Motorcycle";
    const DESCRIPTION: &'static str = "Motorcycle plant (4 DOF: heave, pitch, front and rear wheel), seed 000 eqs. (3)-(8); parameters of Sharp's 1994 motorcycle";
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m", "kg", "Sprung mass with rider (Sharp 1994 set: 250 kg)", m).min(0.0),
            par!("I_pitch", "kg.m2", "Pitch inertia about the CG; default computed m*a*b = 143.3 kg.m2 (mass over the axles, see README)", i_pitch).min(0.0),
            par!("a", "m", "Distance CG to front axle (Sharp 1994 set: 0.907 m)", a),
            par!("b", "m", "Distance CG to rear axle (wheelbase 1.539 m - 0.907 m = 0.632 m)", b),
        ]
        axles [
            ("front.", front, "Sharp 1994 set: 43 kg, fork 9000 N/m (passive 550 N.s/m, 0 by default), tyre k1 = 115 kN/m, c1 = 0"),
            ("rear.", rear, "Sharp 1994 set: 26 kg, 25700 N/m (passive 1100 N.s/m, 0 by default), tyre k2 = 170 kN/m, c2 = 0"),
        ]
        corners [("front", 0, 0), ("rear", 1, 1)]
        tyres [("front", 0), ("rear", 1)]
        points [("cg", 0), ("front", 1), ("rear", 2)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3)]
        extra [
            Var::output("cg.a", "m/s2", "Heave acceleration at the CG (seed 000 measuring point)", |m: &Self| m.plant.acc[0]),
            Var::output("cg.a_pitch", "rad/s2", "Pitch acceleration (positive nose up)", |m: &Self| m.plant.qdd[1]),
        ]
    };
}

impl Describe for FullCar {
    const MODEL_IDENTIFIER: &'static str = "FullCar";
    const DESCRIPTION: &'static str = "Full car plant (7 DOF: heave, pitch, roll, four wheels), equations of seed 002 re-derived (see README)";
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m", "kg", "Sprung mass (seed 003 Table 5.1 vehicle: 2 x 600 kg)", m).min(0.0),
            par!("I_pitch", "kg.m2", "Pitch inertia about the CG (2 x 2700 kg.m2)", i_pitch).min(0.0),
            par!("I_roll", "kg.m2", "Roll inertia about the CG (assumed 1200 kg x (0.6 m)^2)", i_roll).min(0.0),
            par!("a", "m", "Distance CG to front axle (1.5 m)", a),
            par!("b", "m", "Distance CG to rear axle (2.5 m)", b),
            par!("track_f", "m", "Front track width (assumed 1.5 m)", track_f).min(0.0),
            par!("track_r", "m", "Rear track width (assumed 1.5 m)", track_r).min(0.0),
        ]
        axles [
            ("front.", front, "both front corners; seed 003 Table 5.1: 40 kg, 17000 N/m, 170000 N/m, passive 980 N.s/m in the seed, 0 by default"),
            ("rear.", rear, "both rear corners; seed 003 Table 5.1: 40 kg, 17000 N/m, 170000 N/m, passive 980 N.s/m in the seed, 0 by default"),
        ]
        corners [("fl", 0, 0), ("fr", 1, 1), ("rl", 2, 2), ("rr", 3, 3)]
        tyres [("fl", 0), ("fr", 1), ("rl", 2), ("rr", 3)]
        points [("cg", 0)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3), ("f_n5", 4), ("f_n6", 5), ("f_n7", 6)]
        extra [
            Var::output("cg.a", "m/s2", "Heave acceleration at the CG", |m: &Self| m.plant.acc[0]),
            Var::output("cg.a_pitch", "rad/s2", "Pitch acceleration (positive nose up)", |m: &Self| m.plant.qdd[1]),
            Var::output("cg.a_roll", "rad/s2", "Roll acceleration (positive left side up)", |m: &Self| m.plant.qdd[2]),
        ]
    };
}

/// Benchmark passive damping of a truck corner from an equivalent damping ratio:
/// `c = 2·ζ·sqrt(k_s·m_corner)`, `m_corner` = static spring load / g (seed 001 §7.6.2:
/// bound 0.15, rebound 0.35). Check: ζ = 0.2 gives Table 7.4's c_r = 27627 N·s/m for
/// the drive axle.
fn truck_bench(m: &HalfTruck, corner: usize, zeta: f64) -> f64 {
    let k = [m.p.steer.k_s, m.p.drive.k_s, m.p.trailer.k_s][corner];
    let load = m.plant.out[corner].f_spring_static / G;
    2.0 * zeta * (k * load.max(0.0)).sqrt()
}

impl Describe for HalfTruck {
    const MODEL_IDENTIFIER: &'static str = "HalfTruck";
    const DESCRIPTION: &'static str = "Tractor-semitrailer half truck plant (7 DOF, 3 axles, articulated), seed 001 section 7.6.2 and Table 7.4";
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m_c", "kg", "Tractor chassis mass (Table 7.4: 4400 kg)", m_c).min(0.0),
            par!("J_c", "kg.m2", "Tractor pitch inertia (18311 kg.m2)", j_c).min(0.0),
            par!("m_t", "kg", "Trailer chassis mass, laden (12500 kg)", m_t).min(0.0),
            par!("J_t", "kg.m2", "Trailer pitch inertia (251900 kg.m2)", j_t).min(0.0),
            par!("l1", "m", "Steer axle to tractor CG (1.2 m)", l1),
            par!("l2", "m", "Tractor CG to drive axle (4.8 m)", l2),
            par!("l4", "m", "Tractor CG to articulation point, rearwards (4.134 m)", l4),
            par!("l5", "m", "Articulation point to trailer CG (6.973 m)", l5),
            par!("l6", "m", "Trailer CG to trailer axle (4 m)", l6),
            par!("k5", "N/m", "Stiffness of the articulated connection (20 MN/m)", k5).min(0.0),
            par!("c5", "N.s/m", "Damping of the articulated connection (200 kN.s/m)", c5).min(0.0),
        ]
        axles [
            ("steer.", steer, "Table 7.4: 270 kg, k_f = 300 kN/m, passive c_f = 10 kN.s/m, k_tf = 847 kN/m"),
            ("drive.", drive, "Table 7.4: 520 kg, k_r = 967430 N/m, passive c_r = 27627 N.s/m in the seed (0 by default), k_tr = 2 MN/m"),
            ("trailer.", trailer, "Table 7.4: 340 kg, k_t = 155800 N/m, passive c_t = 44506 N.s/m in the seed (0 by default), k_tt = 2 MN/m"),
        ]
        corners [("steer", 0), ("drive", 1, 0), ("trailer", 2, 1)]
        tyres [("steer", 0), ("drive", 1), ("trailer", 2)]
        points [("tractor", 0), ("semitrailer", 1)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2), ("f_n4", 3), ("f_n5", 4), ("f_n6", 5), ("f_n7", 6)]
        extra [
            Var::output("tractor.a", "m/s2", "Tractor chassis heave acceleration at its CG", |m: &Self| m.plant.acc[0]),
            Var::output("tractor.a_pitch", "rad/s2", "Tractor chassis pitch acceleration (nose up)", |m: &Self| m.plant.qdd[1]),
            Var::output("semitrailer.a", "m/s2", "Trailer chassis heave acceleration at its CG", |m: &Self| m.plant.acc[1]),
            Var::output("semitrailer.a_pitch", "rad/s2", "Trailer chassis pitch acceleration (nose up)", |m: &Self| m.plant.qdd[3]),
            Var::calculated_parameter("fifth_wheel.static_load", "N", "Static load the trailer puts on the fifth wheel", |m: &Self| m.plant.mech.elems[TRUCK_ARTICULATION].preload),
            Var::calculated_parameter("drive.c_bound_benchmark", "N.s/m", "Benchmark passive bound damping, damping ratio 0.15 (seed 001 section 7.6.2)", |m: &Self| truck_bench(m, 1, 0.15)),
            Var::calculated_parameter("drive.c_rebound_benchmark", "N.s/m", "Benchmark passive rebound damping, damping ratio 0.35", |m: &Self| truck_bench(m, 1, 0.35)),
            Var::calculated_parameter("trailer.c_bound_benchmark", "N.s/m", "Benchmark passive bound damping, damping ratio 0.15", |m: &Self| truck_bench(m, 2, 0.15)),
            Var::calculated_parameter("trailer.c_rebound_benchmark", "N.s/m", "Benchmark passive rebound damping, damping ratio 0.35", |m: &Self| truck_bench(m, 2, 0.35)),
        ]
    };
}

impl Describe for Seat {
    const MODEL_IDENTIFIER: &'static str = "Seat";
    const DESCRIPTION: &'static str = "Seat suspension with seated body (3 DOF, base-excited by the floor), seed 001 section 7.5 eq. (7.2) and Table 7.1";
    const VARIABLES: &'static [Var<Self>] = plant_table! {
        params [
            par!("m1", "kg", "Seat (frame) mass, Table 7.1: 6 kg", m1).min(0.0),
            par!("m2", "kg", "Body upper mass, Table 7.1: 33.4 kg", m2).min(0.0),
            par!("m3", "kg", "Body lower mass, Table 7.1: 10.7 kg", m3).min(0.0),
            par!("K1", "N/m", "Seat suspension stiffness, Table 7.1: 4500 N/m", k1).min(0.0),
            par!("seat.c_bound", "N.s/m", "Optional passive seat damping in compression (Table 7.1 passive B1 = 180 N.s/m; 0 by default)", c_bound).min(0.0),
            par!("seat.c_rebound", "N.s/m", "Optional passive seat damping in extension (Table 7.1 passive B1 = 180 N.s/m; 0 by default)", c_rebound).min(0.0),
            par!("seat.F_r", "N", "Optional seat suspension Coulomb friction (0 = off)", f_r).min(0.0),
            par!("K2", "N/m", "Body upper stiffness, Table 7.1: 35776 N/m", k2).min(0.0),
            par!("B2", "N.s/m", "Body upper damping, Table 7.1: 761 N.s/m", b2).min(0.0),
            par!("K3", "N/m", "Body lower stiffness, Table 7.1: 38374 N/m", k3).min(0.0),
            par!("B3", "N.s/m", "Body lower damping, Table 7.1: 458 N.s/m", b3).min(0.0),
        ]
        axles []
        corners [("seat", 0, 0)]
        tyres []
        points [("upper", 0), ("lower", 1)]
        modes [("f_n1", 0), ("f_n2", 1), ("f_n3", 2)]
        extra [
            Var::output("upper.a", "m/s2", "Upper body mass acceleration", |m: &Self| m.plant.acc[0]),
            Var::output("lower.a", "m/s2", "Lower body mass acceleration", |m: &Self| m.plant.acc[1]),
        ]
    };
}
