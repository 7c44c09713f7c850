//! Generic linear multibody mechanics shared by all six vehicles.
//!
//! Every plant of this crate is a set of rigid bodies / point masses with small vertical
//! motions (heave, pitch, roll, wheel hop), joined by spring–damper elements and excited by
//! prescribed road (or floor) motion. So the mechanics is written once:
//!
//! - a DOF vector `q` (at most [`NMAX`] entries), measured **from static equilibrium**,
//!   positive up (pitch positive nose up, roll positive left side up), with a *diagonal*
//!   mass matrix (every DOF is the heave of a point mass or the heave/rotation of a body
//!   about its own centre of gravity, so no inertia coupling appears);
//! - a list of [`Element`]s; each joins an `upper` and a `lower` [`Point`], a point being a
//!   linear combination of DOFs plus (for the lower point only) one road input, e.g. a
//!   body corner `z + a·θ` or a tyre contact `z_road[r]`;
//! - element force on the upper point (positive up, the opposite on the lower point):
//!   `f = −k·d − c(ḋ)·ḋ − F_r·tanh(ḋ/v_eps) + u_ext` with `d = z_upper − z_lower`
//!   (positive = extension), `c = c_rebound` when `ḋ > 0` (extension), `c_bound` otherwise.
//!   A unilateral element (a tyre) cannot pull: its total force `preload + f` is clamped at
//!   zero (lift-off), where `preload` is its static load;
//! - equations of motion `M q̈ = Σ_e f_e (∂z_upper/∂q − ∂z_lower/∂q)`; gravity only sets the
//!   static equilibrium, which is solved once (`K q_s = g`) to get the static element
//!   loads (also for the statically indeterminate full car and articulated truck).
//!
//! Integration: classical RK4 with a fixed internal sub-step. Over one communication step
//! the inputs are held: the external forces are constant, and the road height is taken as
//! `z_road + dz_road·τ` (the held height moved on with the held rate, so that road height
//! and rate stay consistent inside the step). Three extra states integrate the input work
//! of the road, the work of the external forces and the passive dissipation with the same
//! RK4 stages, which gives an energy balance that is exact up to the integrator's error.

use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Maximum number of DOFs of any vehicle (full car and half truck: 7).
pub const NMAX: usize = 7;
/// Maximum number of elements (half truck: 3 suspensions, 3 tyres, 1 articulation; full
/// car: 8; seat: 3).
pub const EMAX: usize = 8;
/// Maximum number of road inputs.
pub const RMAX: usize = 4;
/// Maximum number of external (damper) force inputs.
pub const UMAX: usize = 4;
// The velocities start at index NMAX = 7, so in the 7-DOF plants the last position and the
// first velocity share a 16-byte slot: the half truck's compiled stage reads `k[6..8]` with
// one 16-byte load that the previous stage wrote with two 8-byte stores, which the CPU
// cannot forward (perf: the hottest sample of the half truck follows that load). Why the
// velocities are nevertheless not padded to index 8 (measured for issue 14): padding the
// whole state (NMAX = 8, which changes the FMU state's byte image) gained ~3 % CPU time on
// the half truck and nothing on the other plants; padding only working copies of the state
// inside a step (byte image kept) cost 1-5 % more instructions and 2-12 % more CPU time in
// every plant but the half truck, which it left flat.
/// Length of the integrated state: q, q̇, and three energy integrals.
pub const NY: usize = 2 * NMAX + 3;
/// Where in the integrated state the three energy integrals are: the work of the road, of
/// the external damper forces, and the passive dissipation.
pub const ROAD_WORK: usize = 2 * NMAX;
pub const DAMPER_WORK: usize = 2 * NMAX + 1;
pub const DISSIPATED: usize = 2 * NMAX + 2;
/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;

/// A vertical position on the vehicle: `Σ c_i q_i (+ z_road[road])`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub c: [f64; NMAX],
    pub road: Option<u8>,
}

impl Point {
    pub const fn dof(i: usize) -> Self {
        let mut c = [0.0; NMAX];
        c[i] = 1.0;
        Point { c, road: None }
    }
    /// Body point at lever arm `x` of the rotation DOF `j` (positive `x` moves up with
    /// positive rotation): `q_i + x·q_j`.
    pub const fn lever(i: usize, j: usize, x: f64) -> Self {
        let mut p = Self::dof(i);
        p.c[j] = x;
        p
    }
    pub const fn with(mut self, j: usize, x: f64) -> Self {
        self.c[j] = x;
        self
    }
    pub const fn road(r: usize) -> Self {
        Point {
            c: [0.0; NMAX],
            road: Some(r as u8),
        }
    }
    #[inline]
    pub fn dot(&self, q: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..NMAX {
            s += self.c[i] * q[i];
        }
        s
    }
}

/// A spring–damper (with optional friction, external force and unilateral contact).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Element {
    pub upper: Point,
    pub lower: Point,
    pub k: f64,
    /// Damping in extension (ḋ > 0).
    pub c_rebound: f64,
    /// Damping in compression (ḋ ≤ 0).
    pub c_bound: f64,
    /// Coulomb friction amplitude (smoothed by `tanh(ḋ/v_eps)`).
    pub friction: f64,
    /// Index of the external force input acting on this element.
    pub ext: Option<u8>,
    /// Cannot transmit tension (tyre): total force `preload + f ≥ 0`.
    pub unilateral: bool,
    /// Static force on the upper point (set by [`Mech::solve_static`]).
    pub preload: f64,
}

/// What one element does at one instant.
#[derive(Clone, Copy, Debug, Default)]
pub struct ElementState {
    pub d: f64,
    pub v: f64,
    /// Spring part `−k·d`.
    pub f_spring: f64,
    /// Total force on the upper point (dynamic part, excluding `preload`).
    pub f: f64,
    pub lifted: bool,
    p_ext: f64,
    p_diss: f64,
}

/// What a derivative evaluation keeps of each element's state (the `REC` parameter of the
/// force loops).
pub mod rec {
    /// Nothing (the inner RK4 stages).
    pub const NONE: u8 = 0;
    /// Only the force and the lift-off flag: all the metrics and the lift-off counter read
    /// after an inner sub-step (a third of the stores of [`ALL`]).
    pub const FORCES: u8 = 1;
    /// Everything (the outputs at the end of a step).
    pub const ALL: u8 = 2;
}

/// Keep what `REC` asks for of `s` in `to`.
#[inline(always)]
fn record<const REC: u8>(to: &mut ElementState, s: &ElementState) {
    if REC == rec::ALL {
        *to = *s;
    } else if REC == rec::FORCES {
        to.f = s.f;
        to.lifted = s.lifted;
    }
}

/// The held inputs over one communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub z_road: [f64; RMAX],
    pub dz_road: [f64; RMAX],
    pub u: [f64; UMAX],
}

/// The assembled mechanical system of one vehicle.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mech {
    pub n: usize,
    pub ne: usize,
    pub mass: [f64; NMAX],
    inv_mass: [f64; NMAX],
    /// Generalized gravity force on each DOF (`−m·g` for a heave DOF, 0 for rotations
    /// about the centre of gravity).
    pub gravity: [f64; NMAX],
    pub elems: [Element; EMAX],
    /// Allow tyre lift-off (else the tyres stay linear, also in tension).
    pub lift_off: bool,
    /// Velocity scale of the smoothed Coulomb friction.
    pub v_eps: f64,
    /// Static equilibrium positions (absolute, from the unloaded springs), set by
    /// [`Mech::solve_static`].
    pub q_static: [f64; NMAX],
    /// Which DOFs each element's upper / lower point involves (bit i = DOF i), set by
    /// [`Mech::push`]: a point touches 1–3 of the up to 7 DOFs, so the force loop visits
    /// only those (the sums run in the same order as the dense ones and skip only exact
    /// zero terms, so the result is bit-identical).
    upper_dofs: [u8; EMAX],
    lower_dofs: [u8; EMAX],
    /// `upper.c − lower.c` of each element: how its force acts on each DOF (set by
    /// [`Mech::push`]).
    lever: [[f64; NMAX]; EMAX],
    /// Which compiled force loop the mechanism runs (set by [`Mech::use_layout`] when the
    /// elements fit the layout's pattern; [`LayoutId::Generic`] otherwise).
    pub layout: LayoutId,
}

/// The compiled force loops: one per vehicle topology, and the generic loop that reads
/// the element pattern at run time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum LayoutId {
    #[default]
    Generic,
    QuarterCar,
    PitchPlane,
    FullCar,
    HalfTruck,
    Seat,
}

/// The pattern of one element as a layout declares it: DOF bits of its upper and lower
/// point (a superset of the nonzero coefficients: a lever arm may be 0), its road input
/// and external force input (-1 = none), whether it is unilateral. The first DOF of each
/// point's bits must have coefficient exactly 1 (the point's own DOF, as [`Point::dof`]
/// and [`Point::lever`] build it): the compiled loop leaves out that product `1·x = x`,
/// and where the other point does not involve that DOF, the force's product with its
/// lever `±1` (`g + f·1 = g + f`, `g + f·(−1) = g − f`, exact in IEEE arithmetic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    pub up: u8,
    pub lo: u8,
    pub road: i8,
    pub ext: i8,
    pub unilateral: bool,
}

/// A vehicle topology known at compile time, so that its force loop is straight-line code:
/// every DOF index, road and force input is a constant, nothing is looked up or branched
/// on per element but the force law's own cases (bound/rebound, friction, lift-off).
///
/// Why it leaves every number unchanged: each element sums exactly the terms of the
/// generic loop in the same order; the terms a layout adds where a coefficient happens to
/// be 0 (`0·x`, `f·0`) are signed zeros, which leave a sum of finite numbers bit for bit
/// as it was (a sum that starts at +0 never becomes −0 by adding ±0).
pub trait Layout {
    const ID: LayoutId;
    /// Number of DOFs: the integrator touches only these (the others stay 0).
    const N: usize;
    const SHAPES: &'static [Shape];
    /// DOFs, road inputs and external forces of a mechanism of this layout
    /// ([`crate::composed::sizes`]); `None`: known only at run time (the generic loop).
    /// Constants let the composed step's loops over the columns of `x₀` unroll whole.
    const SIZES: Option<(usize, usize, usize)> =
        Some(crate::composed::sizes(Self::N, Self::SHAPES));
    /// The element loop: forces on the DOFs `gen`, powers `[road, external, dissipated]`
    /// and what `REC` asks for (see [`rec`]) of the state of every element.
    ///
    /// Without `FRICTION` no element is evaluated with friction (the caller knows that
    /// none has any): the loop then calls no `tanh` and keeps its values in registers
    /// (every vector register is clobbered by a call).
    fn forces<const REC: u8, const FRICTION: bool>(
        m: &Mech,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        gen: &mut [f64; NMAX],
        pw: &mut [f64; 3],
        rec: &mut [ElementState; EMAX],
    );
}

/// Declare a [`Layout`]: `layout!(Name, Id, n = DOFs, [(up, lo, road, ext, unilateral), …])`.
/// A row ending in `, pair` is evaluated together with the next row
/// ([`Mech::element_pair`]: the two force laws side by side, in two-lane vector
/// operations); both must have the same `unilateral`.
#[macro_export]
macro_rules! layout {
    ($(#[$doc:meta])* $name:ident, $id:ident, n = $n:expr, [$(($up:expr, $lo:expr, $road:expr, $ext:expr, $uni:expr $(, $pair:ident)?)),* $(,)?]) => {
        $(#[$doc])*
        pub struct $name;
        impl $crate::mech::Layout for $name {
            const ID: $crate::mech::LayoutId = $crate::mech::LayoutId::$id;
            const N: usize = $n;
            const SHAPES: &'static [$crate::mech::Shape] = &[$($crate::mech::Shape {
                up: $up,
                lo: $lo,
                road: $road,
                ext: $ext,
                unilateral: $uni,
            }),*];
            #[inline(always)]
            fn forces<const REC: u8, const FRICTION: bool>(
                m: &$crate::mech::Mech,
                y: &[f64; $crate::mech::NY],
                inp: &$crate::mech::Inputs,
                tau: f64,
                gen: &mut [f64; $crate::mech::NMAX],
                pw: &mut [f64; 3],
                rec: &mut [$crate::mech::ElementState; $crate::mech::EMAX],
            ) {
                $crate::__layout_rows!((m, y, inp, tau, gen, pw, rec) 0usize; $(($up, $lo, $road, $ext, $uni $(, $pair)?)),*);
            }
        }
    };
}

/// The element calls of [`layout!`], row by row (a row marked `pair` takes the next one
/// with it).
#[doc(hidden)]
#[macro_export]
macro_rules! __layout_rows {
    ($a:tt $idx:expr;) => {};
    (($m:ident, $y:ident, $inp:ident, $tau:ident, $gen:ident, $pw:ident, $rec:ident) $idx:expr;
     ($up:expr, $lo:expr, $road:expr, $ext:expr, $uni:expr, pair),
     ($up2:expr, $lo2:expr, $road2:expr, $ext2:expr, $uni2:expr $(, $p2:ident)?) $(, $($rest:tt)*)?) => {
        const _: () = assert!($uni == $uni2, "a pair must be both unilateral or both not");
        $m.element_pair::<REC, FRICTION, { $up }, { $lo }, { $road }, { $ext }, { $up2 }, { $lo2 }, { $road2 }, { $ext2 }, { $uni }>($idx, $y, $inp, $tau, $gen, $pw, $rec);
        $crate::__layout_rows!(($m, $y, $inp, $tau, $gen, $pw, $rec) $idx + 2; $($($rest)*)?);
    };
    (($m:ident, $y:ident, $inp:ident, $tau:ident, $gen:ident, $pw:ident, $rec:ident) $idx:expr;
     ($up:expr, $lo:expr, $road:expr, $ext:expr, $uni:expr) $(, $($rest:tt)*)?) => {
        $m.element_fixed::<REC, FRICTION, { $up }, { $lo }, { $road }, { $ext }, { $uni }>($idx, $y, $inp, $tau, $gen, $pw, $rec);
        $crate::__layout_rows!(($m, $y, $inp, $tau, $gen, $pw, $rec) $idx + 1; $($($rest)*)?);
    };
}

/// The generic loop: the element pattern read at run time (any mechanism).
pub struct Generic;

impl Layout for Generic {
    const ID: LayoutId = LayoutId::Generic;
    const N: usize = NMAX;
    const SHAPES: &'static [Shape] = &[];
    const SIZES: Option<(usize, usize, usize)> = None;
    #[inline(always)]
    fn forces<const REC: u8, const FRICTION: bool>(
        m: &Mech,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        gen: &mut [f64; NMAX],
        pw: &mut [f64; 3],
        rec: &mut [ElementState; EMAX],
    ) {
        let (q, vel) = (&y[..NMAX], &y[NMAX..2 * NMAX]);
        for (idx, e) in m.elems[..m.ne.min(EMAX)].iter().enumerate() {
            let (mu, ml) = (m.upper_dofs[idx], m.lower_dofs[idx]);
            let mut d = sparse_dot(&e.upper.c, mu, q) - sparse_dot(&e.lower.c, ml, q);
            let mut v = sparse_dot(&e.upper.c, mu, vel) - sparse_dot(&e.lower.c, ml, vel);
            if let Some(r) = e.lower.road {
                let r = r as usize & (RMAX - 1);
                d -= inp.z_road[r] + inp.dz_road[r] * tau;
                v -= inp.dz_road[r];
            }
            let u = e.ext.map(|j| inp.u[j as usize & (UMAX - 1)]);
            let s = m.force_law::<FRICTION>(e, d, v, u, e.unilateral);
            // Only the DOFs the element touches: elsewhere the dense loop added `f·0`,
            // which leaves the sum unchanged.
            let mut mask = (mu | ml) & ((1u8 << NMAX) - 1);
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                gen[i] += s.f * m.lever[idx][i];
                mask &= mask - 1;
            }
            record::<REC>(&mut rec[idx], &s);
            if let Some(r) = e.lower.road {
                pw[0] += s.f * inp.dz_road[r as usize & (RMAX - 1)];
            }
            pw[1] += s.p_ext;
            pw[2] += s.p_diss;
        }
    }
}

/// Every state index the integrator advances for layout `L`: its positions, velocities
/// and the three energy integrals.
#[inline(always)]
fn for_active<L: Layout>(mut f: impl FnMut(usize)) {
    for i in 0..L::N.min(NMAX) {
        f(i);
    }
    for i in NMAX..NMAX + L::N.min(NMAX) {
        f(i);
    }
    for i in 2 * NMAX..NY {
        f(i);
    }
}

/// Whether the first DOF of the pattern `bits` has coefficient exactly 1 in `p` (a point's
/// own DOF, as [`Point::dof`] and [`Point::lever`] build it); true for an empty pattern.
fn unit_first(p: &Point, bits: u8) -> bool {
    let i = bits.trailing_zeros() as usize;
    i >= NMAX || p.c[i] == 1.0
}

/// Bits of the DOFs a point's coefficients involve.
pub fn dof_mask(p: &Point) -> u8 {
    (0..NMAX)
        .filter(|&i| p.c[i] != 0.0)
        .fold(0, |m, i| m | 1 << i)
}

/// `Σ c_i x_i` over the DOFs in `mask`, ascending (exactly the dense sum without its zero
/// terms). Bits beyond [`NMAX`] are ignored (a crafted FMU state cannot index out of range).
#[inline(always)]
pub fn sparse_dot(c: &[f64; NMAX], mask: u8, x: &[f64]) -> f64 {
    let mut s = 0.0;
    let mut m = mask & ((1u8 << NMAX) - 1);
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        s += c[i] * x[i];
        m &= m - 1;
    }
    s
}

impl Mech {
    pub fn new(mass: &[f64], gravity: &[f64]) -> Self {
        let mut m = Mech {
            n: mass.len(),
            v_eps: 0.01,
            lift_off: true,
            ..Default::default()
        };
        for i in 0..mass.len() {
            m.mass[i] = mass[i];
            m.inv_mass[i] = 1.0 / mass[i];
            m.gravity[i] = gravity[i];
        }
        m
    }

    pub fn push(&mut self, e: Element) -> usize {
        assert!(self.ne < EMAX, "too many elements");
        self.upper_dofs[self.ne] = dof_mask(&e.upper);
        self.lower_dofs[self.ne] = dof_mask(&e.lower);
        for i in 0..NMAX {
            self.lever[self.ne][i] = e.upper.c[i] - e.lower.c[i];
        }
        self.layout = LayoutId::Generic;
        self.elems[self.ne] = e;
        self.ne += 1;
        self.ne - 1
    }

    /// Relative displacement and velocity of element `idx` at state `y`, `τ` into the step.
    #[inline(always)]
    fn rel(&self, idx: usize, y: &[f64; NY], inp: &Inputs, tau: f64) -> (f64, f64) {
        let e = &self.elems[idx];
        let (mu, ml) = (self.upper_dofs[idx], self.lower_dofs[idx]);
        let q = &y[..NMAX];
        let v = &y[NMAX..2 * NMAX];
        let mut d = sparse_dot(&e.upper.c, mu, q) - sparse_dot(&e.lower.c, ml, q);
        let mut dv = sparse_dot(&e.upper.c, mu, v) - sparse_dot(&e.lower.c, ml, v);
        if let Some(r) = e.lower.road {
            let r = r as usize;
            d -= inp.z_road[r] + inp.dz_road[r] * tau;
            dv -= inp.dz_road[r];
        }
        (d, dv)
    }

    /// Run the compiled force loop of layout `L` if the elements fit its pattern (else the
    /// generic one); call after the last [`Mech::push`]. Returns whether it fits.
    pub fn use_layout<L: Layout>(&mut self) -> bool {
        let fits = L::N == self.n
            && L::SHAPES.len() == self.ne
            && L::SHAPES.iter().enumerate().all(|(i, s)| {
                let e = &self.elems[i];
                self.upper_dofs[i] & !s.up == 0
                    && self.lower_dofs[i] & !s.lo == 0
                    && e.lower.road.map_or(-1, |r| r as i8) == s.road
                    && e.ext.map_or(-1, |j| j as i8) == s.ext
                    && e.unilateral == s.unilateral
                    && unit_first(&e.upper, s.up)
                    && unit_first(&e.lower, s.lo)
            });
        self.layout = if fits { L::ID } else { LayoutId::Generic };
        fits
    }

    /// A tyre lifts off where its total force `preload + f` is below this: 0 with lift-off
    /// enabled, −∞ (never) without. One comparison per tyre instead of a test of the flag
    /// beside it (in a branch-free loop the flag became a mask built for every tyre).
    #[inline(always)]
    fn lift_threshold(&self) -> f64 {
        if self.lift_off {
            0.0
        } else {
            f64::NEG_INFINITY
        }
    }

    /// Whether any element has friction (else the force loops can leave it out).
    pub fn has_friction(&self) -> bool {
        self.elems[..self.ne.min(EMAX)]
            .iter()
            .any(|e| e.friction > 0.0)
    }

    /// The force law of one element.
    #[inline]
    pub fn element_state(&self, idx: usize, d: f64, v: f64, inp: &Inputs) -> ElementState {
        let e = &self.elems[idx];
        self.force_law::<true>(e, d, v, e.ext.map(|j| inp.u[j as usize]), e.unilateral)
    }

    /// The force law of element `e` at extension `d` and rate `v`, with the external force
    /// `u` if it has one (`unilateral` is `e.unilateral`, a constant in a compiled layout).
    #[inline(always)]
    fn force_law<const FRICTION: bool>(
        &self,
        e: &Element,
        d: f64,
        v: f64,
        u: Option<f64>,
        unilateral: bool,
    ) -> ElementState {
        let c = if v > 0.0 { e.c_rebound } else { e.c_bound };
        let f_spring = -e.k * d;
        let mut f = f_spring - c * v;
        let mut p_diss = c * v * v;
        if FRICTION && e.friction > 0.0 {
            let ff = e.friction * (v / self.v_eps).tanh();
            f -= ff;
            p_diss += ff * v;
        }
        let mut p_ext = 0.0;
        if let Some(u) = u {
            f += u;
            p_ext = u * v;
        }
        // The tyre leaves the road: it carries no load. (The energy integrals are not
        // meaningful across a lift-off; the balance is only asserted without it.) Written
        // as a select, not a branch: the compiled force loops stay one basic block.
        let lifted = unilateral && e.preload + f < self.lift_threshold();
        let f = if lifted { -e.preload } else { f };
        ElementState {
            d,
            v,
            f_spring,
            f,
            lifted,
            p_ext,
            p_diss,
        }
    }

    /// One element of a compiled layout (pattern in the const parameters): the generic
    /// loop's arithmetic with constant DOF indices. Only the layouts' `forces` call it.
    #[doc(hidden)]
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn element_fixed<
        const REC: u8,
        const FRICTION: bool,
        const UP: u8,
        const LO: u8,
        const ROAD: i8,
        const EXT: i8,
        const UNI: bool,
    >(
        &self,
        idx: usize,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        gen: &mut [f64; NMAX],
        pw: &mut [f64; 3],
        rec: &mut [ElementState; EMAX],
    ) {
        let (d, v) = self.rel_fixed::<UP, LO, ROAD>(idx, y, inp, tau);
        let u = (EXT >= 0).then(|| inp.u[EXT as usize & (UMAX - 1)]);
        let s = self.force_law::<FRICTION>(&self.elems[idx], d, v, u, UNI);
        self.accumulate_fixed::<REC, UP, LO, ROAD, EXT>(idx, &s, inp, gen, pw, rec);
    }

    /// Two consecutive elements of a compiled layout (patterns `A` and `B`, the same
    /// `UNI`): their relative motions, then both force laws side by side (two-lane vector
    /// operations, each lane the scalar IEEE operation of [`Mech::force_law`]), then their
    /// forces and powers added in element order, as two [`Mech::element_fixed`] calls
    /// would: the same numbers. Two elements at a time keep two values in one vector
    /// register, where one element at a time ran out of registers and spilled.
    #[doc(hidden)]
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn element_pair<
        const REC: u8,
        const FRICTION: bool,
        const UP_A: u8,
        const LO_A: u8,
        const ROAD_A: i8,
        const EXT_A: i8,
        const UP_B: u8,
        const LO_B: u8,
        const ROAD_B: i8,
        const EXT_B: i8,
        const UNI: bool,
    >(
        &self,
        idx: usize,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        gen: &mut [f64; NMAX],
        pw: &mut [f64; 3],
        rec: &mut [ElementState; EMAX],
    ) {
        let (da, va) = self.rel_fixed::<UP_A, LO_A, ROAD_A>(idx, y, inp, tau);
        let (db, vb) = self.rel_fixed::<UP_B, LO_B, ROAD_B>(idx + 1, y, inp, tau);
        let u = [
            (EXT_A >= 0).then(|| inp.u[EXT_A as usize & (UMAX - 1)]),
            (EXT_B >= 0).then(|| inp.u[EXT_B as usize & (UMAX - 1)]),
        ];
        let [sa, sb] = self.force_law_pair::<FRICTION, UNI>(
            [&self.elems[idx], &self.elems[idx + 1]],
            [da, db],
            [va, vb],
            u,
        );
        self.accumulate_fixed::<REC, UP_A, LO_A, ROAD_A, EXT_A>(idx, &sa, inp, gen, pw, rec);
        self.accumulate_fixed::<REC, UP_B, LO_B, ROAD_B, EXT_B>(idx + 1, &sb, inp, gen, pw, rec);
    }

    /// [`Mech::force_law`] of two elements, lane by lane, written without branches so
    /// that it compiles to two-lane vector operations: every lane computes exactly the
    /// scalar law's numbers. A lane without external force adds −0, the exact identity of
    /// IEEE addition (`x + (−0) = x` for every `x`, also ±0), instead of skipping the
    /// addition.
    #[inline(always)]
    fn force_law_pair<const FRICTION: bool, const UNI: bool>(
        &self,
        e: [&Element; 2],
        d: [f64; 2],
        v: [f64; 2],
        u: [Option<f64>; 2],
    ) -> [ElementState; 2] {
        let lanes = |f: &dyn Fn(usize) -> f64| [f(0), f(1)];
        let c = lanes(&|i| {
            if v[i] > 0.0 {
                e[i].c_rebound
            } else {
                e[i].c_bound
            }
        });
        let f_spring = lanes(&|i| -e[i].k * d[i]);
        let cv = lanes(&|i| c[i] * v[i]);
        let mut f = lanes(&|i| f_spring[i] - cv[i]);
        let mut p_diss = lanes(&|i| cv[i] * v[i]);
        if FRICTION {
            for i in 0..2 {
                if e[i].friction > 0.0 {
                    let ff = e[i].friction * (v[i] / self.v_eps).tanh();
                    f[i] -= ff;
                    p_diss[i] += ff * v[i];
                }
            }
        }
        let ue = lanes(&|i| u[i].unwrap_or(-0.0));
        let f = lanes(&|i| f[i] + ue[i]);
        let p_ext = lanes(&|i| if u[i].is_some() { ue[i] * v[i] } else { 0.0 });
        let lim = self.lift_threshold();
        let lifted = [0, 1].map(|i| UNI && e[i].preload + f[i] < lim);
        let f = lanes(&|i| if lifted[i] { -e[i].preload } else { f[i] });
        [0, 1].map(|i| ElementState {
            d: d[i],
            v: v[i],
            f_spring: f_spring[i],
            f: f[i],
            lifted: lifted[i],
            p_ext: p_ext[i],
            p_diss: p_diss[i],
        })
    }

    /// Extension and its rate of element `idx` of pattern (`UP`, `LO`, `ROAD`).
    #[inline(always)]
    fn rel_fixed<const UP: u8, const LO: u8, const ROAD: i8>(
        &self,
        idx: usize,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
    ) -> (f64, f64) {
        let e = &self.elems[idx];
        // The first DOF of each point has coefficient exactly 1 ([`Mech::use_layout`]
        // checks it): `1·x` is `x`, so that product is left out.
        //
        // Each point's sums start with that first term instead of adding it to +0: `+0 + x`
        // is `x` for every `x` but −0, which no state the integrator reaches holds (it
        // starts at +0, and in round-to-nearest a sum `y + a·k` is −0 only if `y` already
        // is), so the sums are the generic loop's bit for bit, one addition per sum fewer.
        let (u0, l0) = (UP.trailing_zeros() as usize, LO.trailing_zeros() as usize);
        let first = |bits: u8, i0: usize| {
            if bits != 0 && i0 < NMAX {
                (y[i0], y[NMAX + i0])
            } else {
                (0.0, 0.0)
            }
        };
        let ((mut du, mut vu), (mut dl, mut vl)) = (first(UP, u0), first(LO, l0));
        for i in 0..NMAX {
            if UP >> i & 1 == 1 && i != u0 {
                let c = e.upper.c[i];
                (du, vu) = (du + c * y[i], vu + c * y[NMAX + i]);
            }
        }
        for i in 0..NMAX {
            if LO >> i & 1 == 1 && i != l0 {
                let c = e.lower.c[i];
                (dl, vl) = (dl + c * y[i], vl + c * y[NMAX + i]);
            }
        }
        let (mut d, mut v) = (du - dl, vu - vl);
        let r = ROAD as usize & (RMAX - 1);
        if ROAD >= 0 {
            d -= inp.z_road[r] + inp.dz_road[r] * tau;
            v -= inp.dz_road[r];
        }
        (d, v)
    }

    /// Add the force and powers of element `idx` (pattern `UP`, `LO`, `ROAD`, `EXT`) in
    /// state `s` to the DOFs and the power sums; keep what `REC` asks for of `s`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn accumulate_fixed<
        const REC: u8,
        const UP: u8,
        const LO: u8,
        const ROAD: i8,
        const EXT: i8,
    >(
        &self,
        idx: usize,
        s: &ElementState,
        inp: &Inputs,
        gen: &mut [f64; NMAX],
        pw: &mut [f64; 3],
        rec: &mut [ElementState; EMAX],
    ) {
        let (u0, l0) = (UP.trailing_zeros() as usize, LO.trailing_zeros() as usize);
        for i in 0..NMAX {
            if (UP | LO) >> i & 1 == 1 {
                // lever = upper − lower coefficient: exactly 1 or −1 at a point's first
                // DOF when the other point does not involve it (`f·1 = f`, `g + f·(−1) =
                // g − f`)
                let only_up = UP >> i & 1 == 1 && LO >> i & 1 == 0;
                let only_lo = LO >> i & 1 == 1 && UP >> i & 1 == 0;
                if only_up && i == u0 {
                    gen[i] += s.f;
                } else if only_lo && i == l0 {
                    gen[i] -= s.f;
                } else {
                    gen[i] += s.f * self.lever[idx][i];
                }
            }
        }
        record::<REC>(&mut rec[idx], s);
        if ROAD >= 0 {
            pw[0] += s.f * inp.dz_road[ROAD as usize & (RMAX - 1)];
        }
        // (an element without external force adds p_ext = +0, which changes no sum)
        if EXT >= 0 {
            pw[1] += s.p_ext;
        }
        pw[2] += s.p_diss;
    }

    /// State derivative with the force loop of layout `L`. `dy[NMAX..2NMAX]` are the
    /// accelerations; only the DOFs of `L` are written (the others are left as they are:
    /// 0). What `REC` asks for of the state of every element is kept in `rec` (the plant's metrics
    /// and outputs need the tyre forces at exactly this state, and recomputing them would
    /// cost a sixth of a sub-step).
    #[inline(always)]
    pub fn derivative_with<L: Layout, const REC: u8, const FRICTION: bool>(
        &self,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        dy: &mut [f64; NY],
        rec: &mut [ElementState; EMAX],
    ) {
        let mut gen = [0.0; NMAX];
        let mut pw = [0.0; 3];
        L::forces::<REC, FRICTION>(self, y, inp, tau, &mut gen, &mut pw, rec);
        for i in 0..L::N.min(NMAX) {
            dy[i] = y[NMAX + i];
            dy[NMAX + i] = gen[i] * self.inv_mass[i];
        }
        dy[2 * NMAX..].copy_from_slice(&pw);
    }

    /// One inner RK4 stage: `f(y + a·k)` without recording. A function of its own (not
    /// inlined into the sub-step), so that its registers are allocated for one force loop
    /// and the stage state `y + a·k` never goes through memory. Only the positions and
    /// velocities of the stage state are formed: the force loop does not read the energy
    /// integrals.
    #[inline(never)]
    fn stage<L: Layout, const FRICTION: bool>(
        &self,
        y: &[f64; NY],
        k: &[f64; NY],
        a: f64,
        inp: &Inputs,
        tau: f64,
    ) -> [f64; NY] {
        let mut tmp = [0.0; NY];
        for i in 0..L::N.min(NMAX) {
            tmp[i] = y[i] + a * k[i];
            tmp[NMAX + i] = y[NMAX + i] + a * k[NMAX + i];
        }
        let mut dy = [0.0; NY];
        let mut unused = [ElementState::default(); EMAX];
        self.derivative_with::<L, { rec::NONE }, FRICTION>(&tmp, inp, tau, &mut dy, &mut unused);
        dy
    }

    /// [`Mech::derivative_with`] recording (`REC` = [`rec::FORCES`] or [`rec::ALL`]), as a
    /// function of its own (see [`Mech::stage`]).
    #[inline(never)]
    pub fn derivative_recorded<L: Layout, const REC: u8, const FRICTION: bool>(
        &self,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        dy: &mut [f64; NY],
        rec: &mut [ElementState; EMAX],
    ) {
        self.derivative_with::<L, REC, FRICTION>(y, inp, tau, dy, rec)
    }

    /// Accelerations at state `y` with the inputs `inp` at the end of the step (`τ = h`).
    pub fn accelerations(&self, y: &[f64; NY], inp: &Inputs, tau: f64) -> [f64; NMAX] {
        let mut dy = [0.0; NY];
        self.derivative(y, inp, tau, &mut dy);
        let mut a = [0.0; NMAX];
        a.copy_from_slice(&dy[NMAX..2 * NMAX]);
        a
    }

    /// State derivative `dy = f(y)` at `τ` into the held step (`dy[NMAX..2NMAX]` are the
    /// accelerations), by the generic loop.
    #[inline]
    pub fn derivative(&self, y: &[f64; NY], inp: &Inputs, tau: f64, dy: &mut [f64; NY]) {
        let mut unused = [ElementState::default(); EMAX];
        self.derivative_with::<Generic, { rec::NONE }, true>(y, inp, tau, dy, &mut unused)
    }

    /// [`Mech::derivative`], keeping the state of every element at `y` in `elements`.
    #[inline]
    pub fn derivative_recording(
        &self,
        y: &[f64; NY],
        inp: &Inputs,
        tau: f64,
        dy: &mut [f64; NY],
        elements: &mut [ElementState; EMAX],
    ) {
        self.derivative_with::<Generic, { rec::ALL }, true>(y, inp, tau, dy, elements)
    }

    /// One classical RK4 step of length `hs` from `τ`, with `k1 = f(y, τ)` given (the
    /// caller has it: it is the derivative at the end of the previous sub-step, which the
    /// outputs need anyway — this saves one of five evaluations per sub-step). Generic
    /// loop; [`Mech::rk4_substep_with`] for a compiled layout.
    ///
    /// Written here rather than taken from an ODE crate (ode_solvers, etc.): it is twenty
    /// lines, and a crate's stepper evaluates `k1` itself, cannot hand back the element
    /// forces of its last evaluation (which the metrics reuse), and would tie the FMU
    /// state's byte image to its types.
    pub fn rk4_substep(&self, y: &mut [f64; NY], inp: &Inputs, tau: f64, hs: f64, k1: &[f64; NY]) {
        self.rk4_substep_with::<Generic, true>(y, inp, tau, hs, k1)
    }

    /// [`Mech::rk4_substep`] with the force loop of layout `L`, over its DOFs only (the
    /// state entries of absent DOFs stay as they are).
    #[inline(always)]
    pub fn rk4_substep_with<L: Layout, const FRICTION: bool>(
        &self,
        y: &mut [f64; NY],
        inp: &Inputs,
        tau: f64,
        hs: f64,
        k1: &[f64; NY],
    ) {
        let k2 = self.stage::<L, FRICTION>(y, k1, 0.5 * hs, inp, tau + 0.5 * hs);
        let k3 = self.stage::<L, FRICTION>(y, &k2, 0.5 * hs, inp, tau + 0.5 * hs);
        let k4 = self.stage::<L, FRICTION>(y, &k3, hs, inp, tau + hs);
        for_active::<L>(|i| y[i] += hs / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }

    /// Advance `y` by `h` with `nsub` RK4 sub-steps, starting `tau0` into the held
    /// communication step (the road height is extrapolated with the held rate from the
    /// start of the communication step). No allocation.
    pub fn step(&self, y: &mut [f64; NY], inp: &Inputs, tau0: f64, h: f64, nsub: usize) {
        let hs = h / nsub as f64;
        let mut k1 = [0.0; NY];
        for s in 0..nsub {
            let tau = tau0 + s as f64 * hs;
            self.derivative(y, inp, tau, &mut k1);
            self.rk4_substep(y, inp, tau, hs, &k1);
        }
    }

    /// State of element `idx` at `y` (`τ` into the step).
    pub fn element_at(&self, idx: usize, y: &[f64; NY], inp: &Inputs, tau: f64) -> ElementState {
        let (d, v) = self.rel(idx, y, inp, tau);
        self.element_state(idx, d, v, inp)
    }

    /// Position and velocity of a point at state `y`, and its acceleration from `qdd`
    /// (a road point has the held rate and zero acceleration).
    pub fn point_motion(
        &self,
        p: &Point,
        y: &[f64; NY],
        qdd: &[f64; NMAX],
        inp: &Inputs,
    ) -> (f64, f64) {
        let mut v = p.dot(&y[NMAX..2 * NMAX]);
        if let Some(r) = p.road {
            v += inp.dz_road[r as usize];
        }
        (v, p.dot(qdd))
    }

    /// Stiffness matrix (road fixed) `K = Σ k (a−b)(a−b)ᵀ`.
    pub fn stiffness(&self) -> [[f64; NMAX]; NMAX] {
        self.assemble(|e| e.k)
    }

    /// Damping matrix of the linearized system (mean of bound and rebound damping).
    pub fn damping(&self) -> [[f64; NMAX]; NMAX] {
        self.assemble(|e| 0.5 * (e.c_bound + e.c_rebound))
    }

    fn assemble(&self, coef: impl Fn(&Element) -> f64) -> [[f64; NMAX]; NMAX] {
        let mut k = [[0.0; NMAX]; NMAX];
        for e in &self.elems[..self.ne] {
            let w = coef(e);
            for i in 0..self.n {
                let ai = e.upper.c[i] - e.lower.c[i];
                for j in 0..self.n {
                    k[i][j] += w * ai * (e.upper.c[j] - e.lower.c[j]);
                }
            }
        }
        k
    }

    /// `K` of the `n` DOFs as a nalgebra matrix (the analyses below run once at
    /// initialization; the per-step code stays on fixed arrays).
    fn stiffness_matrix(&self) -> DMatrix<f64> {
        let k = self.stiffness();
        DMatrix::from_fn(self.n, self.n, |i, j| k[i][j])
    }

    /// Solve the static equilibrium `K q_s = g` and store each element's static force as
    /// its `preload` (tyre static load, static spring force). Works for statically
    /// indeterminate layouts (full car, articulated truck) because it uses the stiffnesses.
    ///
    /// `K` is symmetric; it restrains every DOF exactly when it is positive definite, which
    /// its eigenvalues tell with a tolerance relative to the largest (a nearly free DOF
    /// would otherwise give a huge, meaningless static deflection); the solve itself is a
    /// Cholesky factorization. Non-finite parameters are refused before any factorization.
    pub fn solve_static(&mut self) -> Result<(), String> {
        let n = self.n;
        let k = self.stiffness_matrix();
        let g = DVector::from_fn(n, |i, _| self.gravity[i]);
        if !(k.iter().all(|x| x.is_finite()) && g.iter().all(|x| x.is_finite())) {
            return Err("stiffness or weight not finite (check the masses and stiffnesses)".into());
        }
        const SINGULAR: &str =
            "the springs do not restrain every degree of freedom (singular stiffness)";
        let ev = k
            .clone()
            .try_symmetric_eigen(f64::EPSILON, 10_000)
            .ok_or("stiffness eigenvalues did not converge")?
            .eigenvalues;
        let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &e| {
            (lo.min(e), hi.max(e.abs()))
        });
        // (false for a NaN eigenvalue as well)
        let restrained = lo > 1e-13 * hi;
        if !restrained {
            return Err(SINGULAR.into());
        }
        let x = k.cholesky().ok_or(SINGULAR)?.solve(&g);
        let mut q = [0.0; NMAX];
        for i in 0..n {
            q[i] = x[i];
        }
        if !q.iter().all(|x| x.is_finite()) {
            return Err(SINGULAR.into());
        }
        self.q_static = q;
        for e in self.elems[..self.ne].iter_mut() {
            let d = e.upper.dot(&q) - e.lower.dot(&q);
            e.preload = -e.k * d;
        }
        Ok(())
    }

    /// Kinetic + elastic energy of the dynamic motion (about equilibrium). Exact for the
    /// linear system: gravity and the static preloads cancel to first order and exactly at
    /// second order because the static state is an equilibrium.
    pub fn stored_energy(&self, y: &[f64; NY], inp: &Inputs, tau: f64) -> f64 {
        let mut e = 0.0;
        for i in 0..self.n {
            e += 0.5 * self.mass[i] * y[NMAX + i] * y[NMAX + i];
        }
        for (idx, el) in self.elems[..self.ne].iter().enumerate() {
            let (d, _) = self.rel(idx, y, inp, tau);
            e += 0.5 * el.k * d * d;
        }
        e
    }

    /// [`Mech::stored_energy`] from the element states at `y` (their `d`).
    pub fn stored_energy_of(&self, y: &[f64; NY], elements: &[ElementState; EMAX]) -> f64 {
        let mut e = 0.0;
        for i in 0..self.n.min(NMAX) {
            e += 0.5 * self.mass[i] * y[NMAX + i] * y[NMAX + i];
        }
        for (el, s) in self.elems[..self.ne.min(EMAX)].iter().zip(elements) {
            e += 0.5 * el.k * s.d * s.d;
        }
        e
    }

    /// Undamped natural frequencies [Hz] from M and K, ascending: the eigenvalues of the
    /// symmetric `M^-1/2 K M^-1/2` (M is diagonal). NaN where they cannot be computed
    /// (non-finite parameters); [`Mech::solve_static`] refuses those first.
    pub fn natural_frequencies(&self) -> [f64; NMAX] {
        let n = self.n;
        let k = self.stiffness();
        let a = DMatrix::from_fn(n, n, |i, j| k[i][j] / (self.mass[i] * self.mass[j]).sqrt());
        let mut f = [f64::NAN; NMAX];
        if !a.iter().all(|x| x.is_finite()) {
            return f;
        }
        let Some(eigen) = a.try_symmetric_eigen(f64::EPSILON, 10_000) else {
            return f;
        };
        let mut ev = [0.0; NMAX];
        ev[..n].copy_from_slice(eigen.eigenvalues.as_slice());
        ev[..n].sort_by(f64::total_cmp);
        for i in 0..n {
            f[i] = ev[i].max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
        }
        for x in f[n..].iter_mut() {
            *x = 0.0;
        }
        f
    }

    /// The stiffest damping matrix the motion can see: the larger of bound and rebound
    /// damping plus the friction's slope at v = 0, `F_r/v_eps`.
    pub fn damping_bound(&self) -> [[f64; NMAX]; NMAX] {
        self.assemble(|e| e.c_bound.max(e.c_rebound) + e.friction / self.v_eps)
    }

    /// A bound on the magnitude of every eigenvalue of the linearized motion
    /// `M q̈ + C q̇ + K q = 0` [1/s], and the DOF that dominates it.
    ///
    /// For a mode with Rayleigh quotients `m, c, k` of M, C, K, `λ = (−c ± √(c² − 4mk))/2m`:
    /// an oscillating mode has `|λ| = √(k/m) ≤ ω_max` (highest undamped natural frequency),
    /// an overdamped one `|λ| < c/m ≤ ρ_C` (largest eigenvalue of `M^-½ C M^-½`). So
    /// `|λ| ≤ max(ω_max, ρ_C)`. C takes the larger of bound and rebound damping and the
    /// smoothed friction's slope `F_r/v_eps` (its stiffest point, at v = 0). Returns
    /// `(bound, dof, damping_dominated)`; the DOF is the one whose own diagonal rate
    /// `max(√(K_ii/m_i), C_ii/m_i)` is largest (the mass to change to slow that motion).
    pub fn rate_bound(&self) -> (f64, usize, bool) {
        self.rate_bound_with(&self.natural_frequencies())
    }

    /// [`Mech::rate_bound`] with the [`Mech::natural_frequencies`] already computed.
    pub fn rate_bound_with(&self, f_nat: &[f64; NMAX]) -> (f64, usize, bool) {
        let n = self.n;
        let k = self.stiffness();
        let c = self.damping_bound();
        let a = DMatrix::from_fn(n, n, |i, j| c[i][j] / (self.mass[i] * self.mass[j]).sqrt());
        // A NaN (from an overflowing product) counts as infinitely fast: f64::max would
        // drop it.
        let worst = |m: f64, x: f64| {
            if x.is_nan() || m.is_nan() {
                f64::INFINITY
            } else {
                m.max(x)
            }
        };
        // Not finite, or no convergence: infinitely fast (the diagonal rates below still
        // name the DOF).
        let rho_c = if a.iter().all(|x| x.is_finite()) {
            a.try_symmetric_eigen(f64::EPSILON, 10_000)
                .map_or(f64::INFINITY, |e| {
                    e.eigenvalues.iter().fold(0.0_f64, |m, x| worst(m, x.abs()))
                })
        } else {
            f64::INFINITY
        };
        let omega_max =
            2.0 * std::f64::consts::PI * f_nat[..n].iter().fold(0.0_f64, |m, x| worst(m, *x));
        let (mut dof, mut fastest, mut damped) = (0, -1.0, false);
        for i in 0..n {
            let (wk, wc) = ((k[i][i] / self.mass[i]).sqrt(), c[i][i] / self.mass[i]);
            let w = worst(wk, wc);
            if w > fastest {
                (dof, fastest, damped) = (i, w, wc > wk);
            }
        }
        // The diagonal rates are Rayleigh quotients, so never above the bound; they only
        // matter when the eigenvalues could not be computed.
        (worst(worst(omega_max, rho_c), fastest), dof, damped)
    }

    /// Complex frequency response of the DOFs to a unit sinusoidal height of road input
    /// `road` (linear system: mean damping, no lift-off): solves
    /// `(K − ω²M + jωC) X = Σ_{e on road} (k_e + jωc_e)(a_e − b_e)` by a complex LU
    /// factorization. `None` if the dynamic stiffness is singular or not finite.
    pub fn frequency_response(&self, omega: f64, road: usize) -> Option<[(f64, f64); NMAX]> {
        let n = self.n;
        let k = self.stiffness();
        let c = self.damping();
        let a = DMatrix::from_fn(n, n, |i, j| {
            let mass = if i == j {
                omega * omega * self.mass[i]
            } else {
                0.0
            };
            Complex::new(k[i][j] - mass, omega * c[i][j])
        });
        let mut b = DVector::from_element(n, Complex::new(0.0, 0.0));
        for e in &self.elems[..self.ne] {
            if e.lower.road == Some(road as u8) {
                let cm = 0.5 * (e.c_bound + e.c_rebound);
                for i in 0..n {
                    let ai = e.upper.c[i] - e.lower.c[i];
                    b[i] += Complex::new(e.k * ai, omega * cm * ai);
                }
            }
        }
        if !(a
            .iter()
            .chain(b.iter())
            .all(|z| z.re.is_finite() && z.im.is_finite()))
        {
            return None;
        }
        let x = a.lu().solve(&b)?;
        let mut out = [(0.0, 0.0); NMAX];
        for i in 0..n {
            out[i] = (x[i].re, x[i].im);
        }
        out.iter()
            .all(|z| z.0.is_finite() && z.1.is_finite())
            .then_some(out)
    }
}
