//! The six vehicles: parameters (defaults = the publications' sets) and how each becomes a
//! [`Mech`] (mass matrix + element list), with its corners and measuring points.
//!
//! Conventions (all vehicles): DOFs from static equilibrium, positive up; pitch `θ`
//! positive **nose up** (a point at distance `x` ahead of the centre of gravity moves by
//! `z + x·θ`); roll `φ` positive **left side up** (a point at `y` to the left moves by
//! `z + y·φ`). Small angles. Every body DOF is taken at the body's own centre of gravity,
//! so the mass matrix is diagonal; gravity acts on the heave DOFs only.

use crate::mech::{Element, Mech, Point, G};
use crate::plant::CornerMap;
use serde::{Deserialize, Serialize};

pub(crate) fn positive(name: &str, x: f64) -> Result<(), String> {
    if x > 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(format!("parameter '{name}' = {x}: must be > 0"))
    }
}

/// A lever arm that must be positive for the CG to lie between its supports.
fn inside(name: &str, x: f64, what: &str) -> Result<(), String> {
    if x > 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(format!("parameter '{name}' = {x}: {what}"))
    }
}

pub(crate) fn non_negative(name: &str, x: f64) -> Result<(), String> {
    if x >= 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(format!("parameter '{name}' = {x}: must be >= 0"))
    }
}

/// One wheel station: unsprung mass, suspension (spring, optional bilinear passive damper
/// and Coulomb friction) and tyre (spring and damper).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axle {
    pub m_u: f64,
    pub k_s: f64,
    /// Passive damping in compression (bound), N·s/m.
    pub c_bound: f64,
    /// Passive damping in extension (rebound), N·s/m.
    pub c_rebound: f64,
    /// Constant (Coulomb) suspension friction, N.
    pub f_r: f64,
    pub k_t: f64,
    pub c_t: f64,
}

impl Axle {
    fn check(&self, prefix: &str) -> Result<(), String> {
        let n = |s: &str| format!("{prefix}{s}");
        positive(&n("m_u"), self.m_u)?;
        positive(&n("k_s"), self.k_s)?;
        non_negative(&n("c_bound"), self.c_bound)?;
        non_negative(&n("c_rebound"), self.c_rebound)?;
        non_negative(&n("F_r"), self.f_r)?;
        positive(&n("k_t"), self.k_t)?;
        non_negative(&n("c_t"), self.c_t)
    }

    /// Suspension element between a body point and the wheel DOF.
    fn suspension(&self, body: Point, wheel: usize, ext: Option<u8>) -> Element {
        Element {
            upper: body,
            lower: Point::dof(wheel),
            k: self.k_s,
            c_bound: self.c_bound,
            c_rebound: self.c_rebound,
            friction: self.f_r,
            ext,
            ..Default::default()
        }
    }

    /// Tyre element between the wheel DOF and road input `road`; cannot pull.
    fn tyre(&self, wheel: usize, road: usize) -> Element {
        Element {
            upper: Point::dof(wheel),
            lower: Point::road(road),
            k: self.k_t,
            c_bound: self.c_t,
            c_rebound: self.c_t,
            unilateral: true,
            ..Default::default()
        }
    }
}

// The compiled force loops of the vehicles below, one element per row in the order the
// builders push them: (upper DOF bits, lower DOF bits, road input, damper input,
// unilateral); -1 = none. A builder whose elements do not fit runs the generic loop
// (`Mech::use_layout`; `tests::every_vehicle_runs_its_compiled_layout` checks they fit).
// `pair`: this row's force law and the next one's side by side in vector registers
// (`Mech::element_pair`, the same numbers). Which pairs, chosen by instruction counts of
// `examples/count_plant.rs`: the full car's four pairs took its exchange from 24 919 to
// 22 910 instructions, the truck's drive + trailer suspensions and steer + drive tyres
// 22 962 -> 22 715 (other pairings of the truck: 22 798-22 849); pairing the pitch-plane
// suspensions as well made the half car dearer (15 410 -> 16 783), its tyres alone 15 384.
crate::layout!(
    /// Quarter car: body 0, wheel 1.
    QuarterCarLayout, QuarterCar, n = 2, [
        (0b01, 0b10, -1, 0, false),
        (0b10, 0, 0, -1, true),
    ]
);
crate::layout!(
    /// Half car and motorcycle: heave 0, pitch 1, wheels 2 (front) and 3 (rear).
    PitchPlaneLayout, PitchPlane, n = 4, [
        (0b0011, 0b0100, -1, 0, false),
        (0b0011, 0b1000, -1, 1, false),
        (0b0100, 0, 0, -1, true, pair),
        (0b1000, 0, 1, -1, true),
    ]
);
crate::layout!(
    /// Full car: heave 0, pitch 1, roll 2, wheels 3–6.
    FullCarLayout, FullCar, n = 7, [
        (0b000_0111, 0b000_1000, -1, 0, false, pair),
        (0b000_0111, 0b001_0000, -1, 1, false),
        (0b000_0111, 0b010_0000, -1, 2, false, pair),
        (0b000_0111, 0b100_0000, -1, 3, false),
        (0b000_1000, 0, 0, -1, true, pair),
        (0b001_0000, 0, 1, -1, true),
        (0b010_0000, 0, 2, -1, true, pair),
        (0b100_0000, 0, 3, -1, true),
    ]
);
crate::layout!(
    /// Half truck: tractor heave 0 and pitch 1, trailer heave 2 and pitch 3, wheels 4–6;
    /// the articulation last.
    HalfTruckLayout, HalfTruck, n = 7, [
        (0b000_0011, 0b001_0000, -1, -1, false),
        (0b000_0011, 0b010_0000, -1, 0, false, pair),
        (0b000_1100, 0b100_0000, -1, 1, false),
        (0b001_0000, 0, 0, -1, true, pair),
        (0b010_0000, 0, 1, -1, true),
        (0b100_0000, 0, 2, -1, true),
        (0b000_1100, 0b000_0011, -1, -1, false),
    ]
);
crate::layout!(
    /// Seat: frame 0 on the floor, upper 1 and lower 2 body masses on the frame.
    SeatLayout, Seat, n = 3, [
        (0b001, 0, 0, 0, false),
        (0b010, 0b001, -1, -1, false, pair),
        (0b100, 0b001, -1, -1, false),
    ]
);

/// The built system of one vehicle.
pub struct Built {
    pub mech: Mech,
    pub corners: Vec<CornerMap>,
    pub points: Vec<Point>,
    /// The parameter that carries the inertia of each DOF, to name it when the motion of
    /// that DOF is too fast for the integrator.
    pub inertia: &'static [&'static str],
}

// ------------------------------------------------------------------------------------------
// Quarter car (2 DOF)
// ------------------------------------------------------------------------------------------

/// Quarter car, [Ceiling algorithm] eq. (4), Table 2 ("front suspension model
/// parameter"). DOFs `[z_body, z_wheel]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuarterCarParams {
    pub m_s: f64,
    pub axle: Axle,
}

impl Default for QuarterCarParams {
    /// [Ceiling algorithm] Table 2: M = 1280.1 kg, m = 89.9 kg, k_t = 268000 N/m
    /// (c_min = 1910, c_max = 11400 N·s/m is the range of the controllable damper, which
    /// comes in as `front.f_damper`; the optional passive damper is 0). No tyre damping
    /// in the paper. The spring is 61200 N/m where the table prints 6120 N/m: the printed
    /// value gives a 0.34 Hz body mode and 2 m of static deflection, and puts the table's own
    /// damper range at 0.34..2.04 of critical; 61200 N/m gives 0.99 Hz and 0.11..0.64.
    fn default() -> Self {
        QuarterCarParams {
            m_s: 1280.1,
            axle: Axle {
                m_u: 89.9,
                k_s: 61200.0,
                c_bound: 0.0,
                c_rebound: 0.0,
                f_r: 0.0,
                k_t: 268000.0,
                c_t: 0.0,
            },
        }
    }
}

impl QuarterCarParams {
    /// The second documented set: [Zamahsari 2010] Table 5.1, front corner
    /// (equivalent front sprung mass 375 kg, unsprung 40 kg, k = 17000 N/m,
    /// k_t = 170000 N/m, passive c = 980 N·s/m).
    pub fn zamahsari_2010() -> Self {
        QuarterCarParams {
            m_s: 375.0,
            axle: Axle {
                m_u: 40.0,
                k_s: 17000.0,
                c_bound: 980.0,
                c_rebound: 980.0,
                f_r: 0.0,
                k_t: 170000.0,
                c_t: 0.0,
            },
        }
    }

    pub fn build(&self) -> Result<Built, String> {
        positive("m_s", self.m_s)?;
        self.axle.check("")?;
        let a = &self.axle;
        let mut m = Mech::new(&[self.m_s, a.m_u], &[-self.m_s * G, -a.m_u * G]);
        let s = m.push(a.suspension(Point::dof(0), 1, Some(0)));
        let t = m.push(a.tyre(1, 0));
        m.use_layout::<QuarterCarLayout>();
        Ok(Built {
            mech: m,
            corners: vec![CornerMap {
                susp: s as u8,
                tyre: Some(t as u8),
            }],
            points: vec![Point::dof(0)],
            inertia: &["m_s", "m_u"],
        })
    }
}

// ------------------------------------------------------------------------------------------
// Pitch-plane vehicles: half car and motorcycle (4 DOF)
// ------------------------------------------------------------------------------------------

/// Pitch-plane half vehicle, DOFs `[z (CG heave), θ (pitch, nose up), z_front_wheel,
/// z_rear_wheel]`. Front body point `z + a·θ`, rear body point `z − b·θ`.
///
/// Equations (free-body diagram of the body and of each wheel; `F_f`, `F_r` suspension
/// forces on the body, `P_f`, `P_r` dynamic tyre forces on the wheels):
/// `m z̈ = F_f + F_r`, `I θ̈ = a·F_f − b·F_r`, `m_uf z̈_f = −F_f + P_f`,
/// `m_ur z̈_r = −F_r + P_r`, with `F = −k_s·d − c(ḋ)·ḋ − F_r·sgn(ḋ) + f_damper`,
/// `d = z_body_corner − z_wheel`, and `P = −k_t (z_wheel − z_road) − c_t (ż_wheel − ż_road)`.
/// This is [Zamahsari 2010] §4.1.2 (eqs. (1)–(4)) and [Riazian & Zarkandy] eqs. (3)–(8), rewritten in the
/// sign convention of the port contract (the publications measure displacements downwards and
/// include gravity; here displacements are from the static equilibrium).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PitchPlaneParams {
    pub m: f64,
    pub i_pitch: f64,
    /// Distance CG → front axle.
    pub a: f64,
    /// Distance CG → rear axle.
    pub b: f64,
    pub front: Axle,
    pub rear: Axle,
}

impl PitchPlaneParams {
    /// [Zamahsari 2010] Table 5.1 (half car): sprung mass 600 kg (half the vehicle), pitch inertia
    /// 2700 kg·m², L1 = 1.5 m, L2 = 2.5 m, unsprung 40 kg, k = 17000 N/m,
    /// k_t = 170000 N/m; passive c = 980 N·s/m is the thesis's passive damper (the optional
    /// passive damper defaults to 0 because the damper force comes in from a Damper FMU).
    /// Check of the table: front static sprung load 600·2.5/4 = 375 kg = its `m_s1`.
    pub fn half_car() -> Self {
        let axle = Axle {
            m_u: 40.0,
            k_s: 17000.0,
            c_bound: 0.0,
            c_rebound: 0.0,
            f_r: 0.0,
            k_t: 170000.0,
            c_t: 0.0,
        };
        PitchPlaneParams {
            m: 600.0,
            i_pitch: 2700.0,
            a: 1.5,
            b: 2.5,
            front: axle,
            rear: axle,
        }
    }

    /// Motorcycle ([Riazian & Zarkandy] eqs. (3)–(8); its parameter table was lost in extraction).
    /// Public set of Sharp's 1994 motorcycle as given in the issue: wheelbase 1.539 m, CG
    /// 0.907 m behind the front axle (so b = 0.632 m), sprung mass with rider 250 kg, front
    /// unsprung 43 kg, rear 26 kg, front fork 9000 N/m (passive 550 N·s/m), rear
    /// 25700 N/m (passive 1100 N·s/m), tyres 115 kN/m front and 170 kN/m rear, no tyre
    /// damping given (0).
    ///
    /// Pitch inertia, computed (not guessed): the only mass-distribution data of the set
    /// are the total mass and the CG position; the distribution that reproduces both (and
    /// the static axle loads) with the sprung mass concentrated over the two axles gives
    /// `I = m·a·b = 250·0.907·0.632 = 143.3 kg·m²` (dynamic index `I/(m a b)` = 1, the
    /// usual decoupling idealisation). Set `I_pitch` for a measured value.
    pub fn motorcycle() -> Self {
        let a = 0.907;
        let b = 1.539 - 0.907;
        let m = 250.0;
        PitchPlaneParams {
            m,
            i_pitch: m * a * b,
            a,
            b,
            front: Axle {
                m_u: 43.0,
                k_s: 9000.0,
                c_bound: 0.0,
                c_rebound: 0.0,
                f_r: 0.0,
                k_t: 115000.0,
                c_t: 0.0,
            },
            rear: Axle {
                m_u: 26.0,
                k_s: 25700.0,
                c_bound: 0.0,
                c_rebound: 0.0,
                f_r: 0.0,
                k_t: 170000.0,
                c_t: 0.0,
            },
        }
    }

    pub fn build(&self) -> Result<Built, String> {
        positive("m", self.m)?;
        positive("I_pitch", self.i_pitch)?;
        inside("a", self.a, "the CG must lie between the axles (a > 0)")?;
        inside("b", self.b, "the CG must lie between the axles (b > 0)")?;
        self.front.check("front.")?;
        self.rear.check("rear.")?;
        let (f, r) = (&self.front, &self.rear);
        let mut m = Mech::new(
            &[self.m, self.i_pitch, f.m_u, r.m_u],
            &[-self.m * G, 0.0, -f.m_u * G, -r.m_u * G],
        );
        let front_body = Point::lever(0, 1, self.a);
        let rear_body = Point::lever(0, 1, -self.b);
        let sf = m.push(f.suspension(front_body, 2, Some(0)));
        let sr = m.push(r.suspension(rear_body, 3, Some(1)));
        let tf = m.push(f.tyre(2, 0));
        let tr = m.push(r.tyre(3, 1));
        m.use_layout::<PitchPlaneLayout>();
        Ok(Built {
            mech: m,
            corners: vec![
                CornerMap {
                    susp: sf as u8,
                    tyre: Some(tf as u8),
                },
                CornerMap {
                    susp: sr as u8,
                    tyre: Some(tr as u8),
                },
            ],
            points: vec![Point::dof(0), front_body, rear_body],
            inertia: &["m", "I_pitch", "front.m_u", "rear.m_u"],
        })
    }
}

// ------------------------------------------------------------------------------------------
// Full car (7 DOF)
// ------------------------------------------------------------------------------------------

/// Full car, DOFs `[z, θ (pitch, nose up), φ (roll, left up), z_fl, z_fr, z_rl, z_rr]`.
/// Body corners: `fl = z + a·θ + (t_f/2)·φ`, `fr = z + a·θ − (t_f/2)·φ`,
/// `rl = z − b·θ + (t_r/2)·φ`, `rr = z − b·θ − (t_r/2)·φ`.
///
/// Equations (derived from the free-body diagrams). [Full vehicle] eqs. (1)–(7) cannot be used
/// as printed: the lever-arm signs of one corner differ between the body and the wheel
/// equations (corner 1: `Z − θa` in (1), `Z + θa` in (2) and (4)); the suspension forces
/// enter the heave equation with mixed signs (`−F1 + F2 + F3 − F4`, they must all act
/// alike); single damping terms flip sign (`+(…)c3 a` in (2)); the roll equation ends with
/// `c4 b` for `c4 w`; eq. (4) repeats a velocity term with `k1`, and eq. (5) is garbled.
/// with `F_i` the suspension force on the body at corner `i` and `P_i` the dynamic tyre
/// force on wheel `i`,
/// `m z̈ = F_fl + F_fr + F_rl + F_rr`,
/// `I_y θ̈ = a (F_fl + F_fr) − b (F_rl + F_rr)`,
/// `I_x φ̈ = (t_f/2)(F_fl − F_fr) + (t_r/2)(F_rl − F_rr)`,
/// `m_ui z̈_i = −F_i + P_i`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FullCarParams {
    pub m: f64,
    pub i_pitch: f64,
    pub i_roll: f64,
    pub a: f64,
    pub b: f64,
    pub track_f: f64,
    pub track_r: f64,
    pub front: Axle,
    pub rear: Axle,
}

impl Default for FullCarParams {
    /// [Full vehicle] prints no parameter table. Defaults: the [Zamahsari 2010] Table 5.1 vehicle as a
    /// whole (the half car doubled: 1200 kg, pitch inertia 2·2700 = 5400 kg·m², a = 1.5 m,
    /// b = 2.5 m, per corner 40 kg, 17000 N/m, 170000 N/m), with an assumed track of 1.5 m
    /// and an assumed roll radius of gyration of 0.6 m (I_x = 1200·0.6² = 432 kg·m²).
    fn default() -> Self {
        let hc = PitchPlaneParams::half_car();
        FullCarParams {
            m: 1200.0,
            i_pitch: 5400.0,
            i_roll: 1200.0 * 0.6 * 0.6,
            a: 1.5,
            b: 2.5,
            track_f: 1.5,
            track_r: 1.5,
            front: hc.front,
            rear: hc.rear,
        }
    }
}

impl FullCarParams {
    pub fn build(&self) -> Result<Built, String> {
        positive("m", self.m)?;
        positive("I_pitch", self.i_pitch)?;
        positive("I_roll", self.i_roll)?;
        inside("a", self.a, "the CG must lie between the axles (a > 0)")?;
        inside("b", self.b, "the CG must lie between the axles (b > 0)")?;
        positive("track_f", self.track_f)?;
        positive("track_r", self.track_r)?;
        self.front.check("front.")?;
        self.rear.check("rear.")?;
        let (f, r) = (&self.front, &self.rear);
        let mut m = Mech::new(
            &[
                self.m,
                self.i_pitch,
                self.i_roll,
                f.m_u,
                f.m_u,
                r.m_u,
                r.m_u,
            ],
            &[
                -self.m * G,
                0.0,
                0.0,
                -f.m_u * G,
                -f.m_u * G,
                -r.m_u * G,
                -r.m_u * G,
            ],
        );
        let (yf, yr) = (0.5 * self.track_f, 0.5 * self.track_r);
        let body = [
            Point::lever(0, 1, self.a).with(2, yf),
            Point::lever(0, 1, self.a).with(2, -yf),
            Point::lever(0, 1, -self.b).with(2, yr),
            Point::lever(0, 1, -self.b).with(2, -yr),
        ];
        let axles = [f, f, r, r];
        let mut corners = Vec::new();
        let mut susp = [0usize; 4];
        for i in 0..4 {
            susp[i] = m.push(axles[i].suspension(body[i], 3 + i, Some(i as u8)));
        }
        for i in 0..4 {
            let t = m.push(axles[i].tyre(3 + i, i));
            corners.push(CornerMap {
                susp: susp[i] as u8,
                tyre: Some(t as u8),
            });
        }
        m.use_layout::<FullCarLayout>();
        Ok(Built {
            mech: m,
            corners,
            points: vec![Point::dof(0)],
            inertia: &[
                "m",
                "I_pitch",
                "I_roll",
                "front.m_u",
                "front.m_u",
                "rear.m_u",
                "rear.m_u",
            ],
        })
    }
}

// ------------------------------------------------------------------------------------------
// Half truck: tractor–semitrailer (7 DOF)
// ------------------------------------------------------------------------------------------

/// Tractor–semitrailer in the pitch plane, [Guglielmino 2008] §7.6.2 and Table 7.4. DOFs
/// `[z_c, θ_c, z_t, θ_t, z_1 (steer), z_2 (drive), z_3 (trailer axle)]` (tractor and
/// trailer chassis heave/pitch at their own CGs).
///
/// Points: steer body `z_c + l1 θ_c`, drive body `z_c − l2 θ_c`, fifth wheel on the
/// tractor `z_c − l4 θ_c`, king pin on the trailer `z_t + l5 θ_t`, trailer-axle body
/// `z_t − l6 θ_t`. The articulation is a stiff spring–damper (k5, c5) between king pin
/// and fifth wheel (the study: "stiffness/damping of articulated connection"). With `F_1..F_3`
/// the suspension forces on the chassis, `F_5` the articulation force on the trailer
/// (its opposite on the tractor) and `P_i` the dynamic tyre forces:
/// `m_c z̈_c = F_1 + F_2 − F_5`, `J_c θ̈_c = l1 F_1 − l2 F_2 + l4 F_5`,
/// `m_t z̈_t = F_3 + F_5`, `J_t θ̈_t = l5 F_5 − l6 F_3`, `m_ui z̈_i = −F_i + P_i`,
/// `F_5 = −k5 (z_t + l5 θ_t − z_c + l4 θ_c) − c5 (…)˙`.
/// Static loads follow from `K q_s = g` (the articulated system is statically
/// indeterminate through k5 only in the limit; the linear solve handles it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HalfTruckParams {
    pub m_c: f64,
    pub j_c: f64,
    pub m_t: f64,
    pub j_t: f64,
    pub l1: f64,
    pub l2: f64,
    pub l4: f64,
    pub l5: f64,
    pub l6: f64,
    pub k5: f64,
    pub c5: f64,
    pub steer: Axle,
    pub drive: Axle,
    pub trailer: Axle,
}

impl Default for HalfTruckParams {
    /// [Guglielmino 2008] Table 7.4. The steer axle keeps its passive damper c_f = 10 kN·s/m; the
    /// drive (c_r = 27627 N·s/m) and trailer (c_t = 44506 N·s/m) passive values are the
    /// table's passive reference, here 0 by default because those corners get their force
    /// from a Damper FMU. No tyre damping in the table.
    fn default() -> Self {
        HalfTruckParams {
            m_c: 4400.0,
            j_c: 18311.0,
            m_t: 12500.0,
            j_t: 251900.0,
            l1: 1.2,
            l2: 4.8,
            l4: 4.134,
            l5: 6.973,
            l6: 4.0,
            k5: 20e6,
            c5: 200e3,
            steer: Axle {
                m_u: 270.0,
                k_s: 300e3,
                c_bound: 10e3,
                c_rebound: 10e3,
                f_r: 0.0,
                k_t: 847e3,
                c_t: 0.0,
            },
            drive: Axle {
                m_u: 520.0,
                k_s: 967430.0,
                c_bound: 0.0,
                c_rebound: 0.0,
                f_r: 0.0,
                k_t: 2e6,
                c_t: 0.0,
            },
            trailer: Axle {
                m_u: 340.0,
                // Table 7.4 prints 155800 N/m; its passive trailer damping 44506 N·s/m is
                // damping ratio 0.2 (as the drive axle's) only with 1.558 MN/m.
                k_s: 1.558e6,
                c_bound: 0.0,
                c_rebound: 0.0,
                f_r: 0.0,
                k_t: 2e6,
                c_t: 0.0,
            },
        }
    }
}

impl HalfTruckParams {
    pub fn build(&self) -> Result<Built, String> {
        positive("m_c", self.m_c)?;
        positive("J_c", self.j_c)?;
        positive("m_t", self.m_t)?;
        positive("J_t", self.j_t)?;
        let tractor = "the tractor CG must lie between steer and drive axle";
        inside("l1", self.l1, tractor)?;
        inside("l2", self.l2, tractor)?;
        let trailer = "the trailer CG must lie between king pin and trailer axle";
        inside("l5", self.l5, trailer)?;
        inside("l6", self.l6, trailer)?;
        if !self.l4.is_finite() {
            return Err(format!("parameter 'l4' = {}: must be finite", self.l4));
        }
        positive("k5", self.k5)?;
        non_negative("c5", self.c5)?;
        self.steer.check("steer.")?;
        self.drive.check("drive.")?;
        self.trailer.check("trailer.")?;
        let (s, d, t) = (&self.steer, &self.drive, &self.trailer);
        let mut m = Mech::new(
            &[self.m_c, self.j_c, self.m_t, self.j_t, s.m_u, d.m_u, t.m_u],
            &[
                -self.m_c * G,
                0.0,
                -self.m_t * G,
                0.0,
                -s.m_u * G,
                -d.m_u * G,
                -t.m_u * G,
            ],
        );
        let steer_body = Point::lever(0, 1, self.l1);
        let drive_body = Point::lever(0, 1, -self.l2);
        let trailer_body = Point::lever(2, 3, -self.l6);
        let ss = m.push(s.suspension(steer_body, 4, None));
        let sd = m.push(d.suspension(drive_body, 5, Some(0)));
        let st = m.push(t.suspension(trailer_body, 6, Some(1)));
        let ts = m.push(s.tyre(4, 0));
        let td = m.push(d.tyre(5, 1));
        let tt = m.push(t.tyre(6, 2));
        m.push(Element {
            upper: Point::lever(2, 3, self.l5),
            lower: Point::lever(0, 1, -self.l4),
            k: self.k5,
            c_bound: self.c5,
            c_rebound: self.c5,
            ..Default::default()
        });
        let c = |s: usize, t: usize| CornerMap {
            susp: s as u8,
            tyre: Some(t as u8),
        };
        m.use_layout::<HalfTruckLayout>();
        Ok(Built {
            mech: m,
            corners: vec![c(ss, ts), c(sd, td), c(st, tt)],
            points: vec![Point::dof(0), Point::dof(2)],
            inertia: &[
                "m_c",
                "J_c",
                "m_t",
                "J_t",
                "steer.m_u",
                "drive.m_u",
                "trailer.m_u",
            ],
        })
    }
}

/// Index of the articulation element in the half truck.
pub const TRUCK_ARTICULATION: usize = 6;

// ------------------------------------------------------------------------------------------
// Seat with seated body (3 DOF, base-excited)
// ------------------------------------------------------------------------------------------

/// Seat suspension with the Wei & Griffin seated-body model, [Guglielmino 2008] §7.5, eq. (7.2),
/// Table 7.1. DOFs `[x1 (seat frame), x2 (upper body mass), x3 (lower body mass)]`; the
/// floor (seat base) is the prescribed input `seat.z_road` / `seat.dz_road`.
///
/// Eq. (7.2) rewritten with `x = x1 − x0` (x0 floor) in the port-contract convention
/// (the printed `+K1 x` is a sign slip: the spring pulls the seat back):
/// `m2 ẍ2 = B2 (ẋ1 − ẋ2) + K2 (x1 − x2) = f2`, `m3 ẍ3 = B3 (ẋ1 − ẋ3) + K3 (x1 − x3) = f3`,
/// `m1 ẍ1 = −K1 x − c(ẋ)·ẋ + f_damper − f2 − f3`.
/// Table 7.1 labels: index 2 = "upper" (33.4 kg, K2 = 35776 N/m, B2 = 761 N·s/m), index
/// 3 = "lower" (10.7 kg, K3 = 38374 N/m, B3 = 458 N·s/m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeatParams {
    pub m1: f64,
    pub m2: f64,
    pub m3: f64,
    pub k1: f64,
    pub c_bound: f64,
    pub c_rebound: f64,
    pub f_r: f64,
    pub k2: f64,
    pub b2: f64,
    pub k3: f64,
    pub b3: f64,
}

impl Default for SeatParams {
    /// [Guglielmino 2008] Table 7.1; the passive linear seat damper B1 = 180 N·s/m is the passive
    /// reference, 0 by default (the MR damper comes in as `seat.f_damper`).
    fn default() -> Self {
        SeatParams {
            m1: 6.0,
            m2: 33.4,
            m3: 10.7,
            k1: 4500.0,
            c_bound: 0.0,
            c_rebound: 0.0,
            f_r: 0.0,
            k2: 35776.0,
            b2: 761.0,
            k3: 38374.0,
            b3: 458.0,
        }
    }
}

impl SeatParams {
    pub fn build(&self) -> Result<Built, String> {
        positive("m1", self.m1)?;
        positive("m2", self.m2)?;
        positive("m3", self.m3)?;
        positive("K1", self.k1)?;
        non_negative("seat.c_bound", self.c_bound)?;
        non_negative("seat.c_rebound", self.c_rebound)?;
        non_negative("seat.F_r", self.f_r)?;
        positive("K2", self.k2)?;
        non_negative("B2", self.b2)?;
        positive("K3", self.k3)?;
        non_negative("B3", self.b3)?;
        let mut m = Mech::new(
            &[self.m1, self.m2, self.m3],
            &[-self.m1 * G, -self.m2 * G, -self.m3 * G],
        );
        let s = m.push(Element {
            upper: Point::dof(0),
            lower: Point::road(0),
            k: self.k1,
            c_bound: self.c_bound,
            c_rebound: self.c_rebound,
            friction: self.f_r,
            ext: Some(0),
            ..Default::default()
        });
        for (dof, k, c) in [(1, self.k2, self.b2), (2, self.k3, self.b3)] {
            m.push(Element {
                upper: Point::dof(dof),
                lower: Point::dof(0),
                k,
                c_bound: c,
                c_rebound: c,
                ..Default::default()
            });
        }
        m.use_layout::<SeatLayout>();
        Ok(Built {
            mech: m,
            corners: vec![CornerMap {
                susp: s as u8,
                tyre: None,
            }],
            points: vec![Point::dof(1), Point::dof(2)],
            inertia: &["m1", "m2", "m3"],
        })
    }
}
