//! A communication step of a linear plant as one composition of matrices.
//!
//! Over a communication step the inputs are held and the road height moves on with its
//! held rate. A plant without friction, whose dampers have the same coefficient in bound
//! and rebound, and whose tyres all stay on the road, is then a linear time-invariant
//! system in the augmented vector `x = [q, q̇, z_road, dz_road, u]` (`ż_road = dz_road`, the
//! rest constant): `ẋ = Â x`. Classical RK4 applied to a linear system is linear too: one
//! sub-step is `x⁺ = T x` with `T = I + hs/6·(Â + 2ÂS₂ + 2ÂS₃ + ÂS₄)`, its stage points are
//! `S_j x` (`S₁ = I`, `S₂ = I + hs/2·Â`, `S₃ = I + hs/2·ÂS₂`, `S₄ = I + hs·ÂS₃`), and the
//! state after `s` sub-steps is `Φ_s x₀` with `Φ_s = T^s`. So everything a step computes is
//! a fixed function of the vector `x₀` at the start of the step:
//!
//! - the positions and velocities at its end: rows of `Φ_n`;
//! - the signals the metrics sample after every inner sub-step (the accelerations of the
//!   measuring points, the dynamic tyre forces): rows of `C·Φ_s`;
//! - the three energy integrals (road work, damper work, dissipation): RK4 integrates
//!   powers that are products of two linear quantities (force × road rate, external force ×
//!   velocity, `c·v²`) at every stage point, so each integral grows by a quadratic form
//!   `x₀ᵀ Q x₀` with `Q = Σ_s Φ_sᵀ (hs/6·Σ_j w_j S_jᵀ P S_j) Φ_s`. A road rate and an
//!   external force are held over the step, so the two works are each such constant times
//!   a linear form of `x₀` (their `Q` has rows and columns only for those constants, which
//!   the build checks); the dissipation is a full quadratic form.
//!
//! These are built once for a step size (a fraction of a millisecond), after which a step
//! is a few hundred independent multiply-adds instead of a chain of forty derivative
//! evaluations. In exact arithmetic the numbers are those of the RK4 sub-stepping; in
//! floating point they differ by rounding only (the same method, its operations in a
//! different order): `tests::composed_step_agrees_with_substepping` bounds the difference.
//!
//! Where a step might not be linear, the plant sub-steps as before ([`Composed::build`]
//! refuses friction, bilinear damping, more than [`MAX_COMPOSED_SUBSTEPS`] sub-steps or a
//! non-finite composition; [`Composed::stays_in_contact`] refuses a step in which a tyre's
//! total force could come near zero at any RK4 stage point).
//!
//! Written on fixed arrays rather than nalgebra's types for the per-step part: the rows are
//! laid out column by column so that one loop over `x₀` updates all rows at once in vector
//! registers, each row's sum in the same order on every platform. The build uses nalgebra.

use crate::mech::{Mech, Point, Shape, EMAX, NMAX, NY, RMAX, UMAX};
use crate::plant::{CornerMap, CMAX, PMAX};
use nalgebra::{SMatrix, SVector};

/// Most sub-steps per communication step the composition covers (the reference systems
/// take 10); a step needing more sub-steps is sub-stepped.
pub const MAX_COMPOSED_SUBSTEPS: usize = 20;
/// Steps of one size a plant takes by sub-stepping before it composes that size: a master
/// that varies its step never pays for a build it cannot reuse.
pub const STEPS_BEFORE_COMPOSING: u32 = 3;

/// Steps of size `h_bits` in a row before that size is composed, when `sizes_composed`
/// sizes have been composed before, the last of them `last_composed_bits`: the last size
/// after [`STEPS_BEFORE_COMPOSING`]; a new one after twice as many as the one before it
/// (up to 1536), so that a master that alternates between step sizes in runs of a few steps
/// pays for a build (~0.5 ms, the cost of some hundred sub-stepped steps) only when the run
/// at the new size can repay it.
pub fn steps_before_composing(h_bits: u64, last_composed_bits: u64, sizes_composed: u32) -> u32 {
    if sizes_composed == 0 || h_bits == last_composed_bits {
        STEPS_BEFORE_COMPOSING
    } else {
        STEPS_BEFORE_COMPOSING << sizes_composed.min(9)
    }
}
/// DOFs, road inputs and external forces of a mechanism of `n` DOFs whose elements have
/// these shapes, as [`Composed::build`] counts them from the elements (the highest road
/// and force index + 1).
pub const fn sizes(n: usize, shapes: &[Shape]) -> (usize, usize, usize) {
    let (mut roads, mut forces, mut i) = (0, 0, 0);
    while i < shapes.len() {
        let s = shapes[i];
        if s.road >= 0 && s.road as usize + 1 > roads {
            roads = s.road as usize + 1;
        }
        if s.ext >= 0 && s.ext as usize + 1 > forces {
            forces = s.ext as usize + 1;
        }
        i += 1;
    }
    (n, roads, forces)
}

/// Columns of `x₀` for these [`sizes`]: `2n + 2·roads + forces`.
pub const fn columns((n, roads, forces): (usize, usize, usize)) -> usize {
    2 * n + 2 * roads + forces
}

/// Length of the augmented start vector `x₀` at most (its columns).
const W: usize = 2 * NMAX + 2 * RMAX + UMAX;
/// Signals sampled after every sub-step: the measuring points' accelerations, then each
/// corner's dynamic tyre force (at most 3 + 4, padded to 8 lanes).
pub const SIG: usize = 8;
/// Linear forms of the two works: one per road rate and one per external force.
const WORK: usize = RMAX + UMAX;
/// A tyre's total force must stay above this fraction of its static load at every stage
/// point of the bound: far above the rounding of the bound itself (~1e-15 of the terms).
const CONTACT_MARGIN: f64 = 1e-6;

type Mat = SMatrix<f64, W, W>;
type Vector = SVector<f64, W>;

/// The composition of one step size for one mechanism.
///
/// Cache-line aligned: the step reads its rows four lanes at a time (AVX), and on the heap
/// with malloc's 16-byte alignment half of those 32-byte loads would straddle two lines.
#[derive(Clone)]
#[repr(align(64))]
pub struct Composed {
    /// Bits of the step size built for (`None`: nothing built).
    h_bits: Option<u64>,
    /// The build for `h_bits` applies (else the plant sub-steps at that size).
    usable: bool,
    n_sub: usize,
    n: usize,
    roads: usize,
    forces: usize,
    /// `end[k][r]`: coefficient of `x₀[k]` in row `r` of the end state, laid out as the
    /// plant's state (`q` in `[..NMAX]`, `q̇` in `[NMAX..]`; the rows of unused DOFs 0, as
    /// their state always is), so that the plant takes it with one fixed-length copy.
    end: [[f64; 2 * NMAX]; W],
    /// `signals[s][k][j]`: coefficient of `x₀[k]` in signal `j` after sub-step `s + 1`.
    signals: [[[f64; SIG]; W]; MAX_COMPOSED_SUBSTEPS - 1],
    /// `dissipation[i][j]`: coefficient of the product `x_i x_j`, `i ≤ j`, in the step's
    /// growth of the dissipated energy (0 for `i > j`): the upper triangle of its quadratic
    /// form by rows, read along a row or combined lane-parallel ([`quadratic`]).
    dissipation: [[f64; W]; W],
    /// `work[k][l]`: coefficient of `x₀[k]` in linear form `l` of the works; the step's
    /// road work is `Σ x₀[work_column[l]]·form_l` over the first `roads` forms, the
    /// damper work the same over the next `forces`.
    work: [[f64; WORK]; W],
    work_column: [usize; WORK],
    /// Signals in use (measuring points + corners).
    signal_count: usize,
    /// Tyres checked for contact.
    tyres: usize,
    /// Per column `k`: the tyre's dynamic force at the start of the step (`contact_f0`),
    /// and the most its coefficient moves at any stage point of the step (`contact_dev`).
    contact_f0: [[f64; CMAX]; W],
    contact_dev: [[f64; CMAX]; W],
    /// The dynamic force each checked tyre must stay above, `−(1 − margin)·static load`
    /// (its total force then stays above `margin·static load`); −∞ for unused lanes.
    contact_floor: [f64; CMAX],
}

impl Default for Composed {
    fn default() -> Self {
        Composed {
            h_bits: None,
            usable: false,
            n_sub: 0,
            n: 0,
            roads: 0,
            forces: 0,
            end: [[0.0; 2 * NMAX]; W],
            signals: [[[0.0; SIG]; W]; MAX_COMPOSED_SUBSTEPS - 1],
            dissipation: [[0.0; W]; W],
            work: [[0.0; WORK]; W],
            work_column: [0; WORK],
            signal_count: 0,
            tyres: 0,
            contact_f0: [[0.0; CMAX]; W],
            contact_dev: [[0.0; CMAX]; W],
            contact_floor: [f64::NEG_INFINITY; CMAX],
        }
    }
}

// The matrices are a cache rebuilt from the parameters: what identifies it is enough.
impl std::fmt::Debug for Composed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Composed")
            .field("h", &self.h_bits.map(f64::from_bits))
            .field("usable", &self.usable)
            .field("n_sub", &self.n_sub)
            .finish_non_exhaustive()
    }
}

/// `Σ_k cols[k]·x[k]` over the first `w` columns: every lane's sum in column order.
#[inline(always)]
fn combine<const L: usize>(cols: &[[f64; L]; W], x: &[f64; W], w: usize) -> [f64; L] {
    combine_first::<L, L>(cols, x, w)
}

/// [`combine`] of the first `F` of the `L` lanes only (the others are 0): a plant with
/// fewer rows than the arrays hold does no work for the padding.
#[inline(always)]
fn combine_first<const F: usize, const L: usize>(
    cols: &[[f64; L]; W],
    x: &[f64; W],
    w: usize,
) -> [f64; L] {
    let mut acc = [0.0; L];
    for k in 0..w.min(W) {
        let (c, xk) = (&cols[k], x[k]);
        for r in 0..F.min(L) {
            acc[r] += c[r] * xk;
        }
    }
    acc
}

/// [`combine`] over as many lanes as `rows` needs, in steps of 4 (the rows beyond are 0).
#[inline(always)]
fn combine_rows<const L: usize>(
    cols: &[[f64; L]; W],
    x: &[f64; W],
    w: usize,
    rows: usize,
) -> [f64; L] {
    match rows {
        0..=4 => combine_first::<4, L>(cols, x, w),
        5..=8 => combine_first::<8, L>(cols, x, w),
        _ => combine(cols, x, w),
    }
}

/// `Σ_{i≤j} q_ij x_i x_j` over the first `w` entries of `x`, from the upper triangle `q` by
/// rows (0 below the diagonal and beyond `w`): `Σ_j x_j·(Σ_i x_i·q_i)_j`, the rows combined
/// lane-parallel in as many lanes as `w` needs (in steps of 4), then the products with `x`
/// in four interleaved partial sums.
///
/// Up to 8 columns (QuarterCar's 7) row by row instead, each row in two interleaved partial
/// sums, which unrolls whole where `w` is a constant: measured faster there (QuarterCar
/// 448 against 482 ns an exchange), slower above (Seat's 9 columns: 573–678 against
/// 514–536 ns; FullCar's 26: 1 235–1 265 against 1 159–1 169).
#[inline(always)]
fn quadratic(q: &[[f64; W]; W], x: &[f64; W], w: usize) -> f64 {
    match w {
        0..=8 => quadratic_by_rows(q, x, w),
        9..=12 => quadratic_in::<12>(q, x, w),
        13..=16 => quadratic_in::<16>(q, x, w),
        17..=20 => quadratic_in::<20>(q, x, w),
        21..=24 => quadratic_in::<24>(q, x, w),
        _ => quadratic_in::<W>(q, x, w),
    }
}

/// [`quadratic`] as `Σ_i x_i·(Σ_{j≥i} q_ij x_j)`, row by row.
#[inline(always)]
fn quadratic_by_rows(q: &[[f64; W]; W], x: &[f64; W], w: usize) -> f64 {
    let w = w.min(W);
    let mut sum = 0.0;
    for (i, row) in q.iter().enumerate().take(w) {
        let (mut even, mut odd) = (0.0, 0.0);
        let mut j = i;
        while j + 1 < w {
            even += row[j] * x[j];
            odd += row[j + 1] * x[j + 1];
            j += 2;
        }
        let tail = if j < w { row[j] * x[j] } else { 0.0 };
        sum += x[i] * ((even + odd) + tail);
    }
    sum
}

/// [`quadratic`] in the first `F` lanes.
#[inline(always)]
fn quadratic_in<const F: usize>(q: &[[f64; W]; W], x: &[f64; W], w: usize) -> f64 {
    // the even and the odd rows in two sums: two chains of additions half as long
    let mut lanes = [[0.0; F]; 2];
    for i in 0..w.min(W) {
        let (row, xi) = (&q[i], x[i]);
        for j in 0..F.min(W) {
            lanes[i % 2][j] += row[j] * xi;
        }
    }
    let mut partial = [0.0; 4];
    for j in 0..F.min(W) {
        partial[j % 4] += x[j] * (lanes[0][j] + lanes[1][j]);
    }
    (partial[0] + partial[1]) + (partial[2] + partial[3])
}

/// The sum of `S_jᵀ P S_j` over the RK4 stages with their weights, times `hs/6`: the
/// quadratic form of one sub-step's growth of an integral whose rate is `xᵀ P x`.
fn stage_form(p: &Mat, stages: &[Mat; 4], hs: f64) -> Mat {
    let mut sum = Mat::zeros();
    for (j, s) in stages.iter().enumerate() {
        let weight = if j == 1 || j == 2 { 2.0 } else { 1.0 };
        sum += s.transpose() * p * s * weight;
    }
    sum * (hs / 6.0)
}

/// `(a bᵀ + b aᵀ) / 2`: the symmetric form of the product `(a·x)(b·x)`.
fn product_form(a: &Vector, b: &Vector) -> Mat {
    (a * b.transpose() + b * a.transpose()) * 0.5
}

impl Composed {
    /// Whether a composition for step `h` is built (usable or not).
    pub fn built_for(&self, h: f64) -> bool {
        self.h_bits == Some(h.to_bits())
    }

    /// Whether the composition built applies.
    pub fn usable(&self) -> bool {
        self.usable
    }

    /// Forget what was built (the mechanism changed).
    pub fn clear(&mut self) {
        self.h_bits = None;
        self.usable = false;
    }

    /// Build the composition of `n_sub` RK4 sub-steps over a step `h` for `mech`, its
    /// measuring `points` and `corners`; afterwards [`Composed::usable`] says whether it
    /// applies. No allocation (fixed-size matrices).
    pub fn build(
        &mut self,
        mech: &Mech,
        points: &[Point],
        corners: &[CornerMap],
        h: f64,
        n_sub: usize,
    ) {
        self.h_bits = Some(h.to_bits());
        self.usable = false;
        let elems = &mech.elems[..mech.ne.min(EMAX)];
        let linear = !mech.has_friction()
            && elems.iter().all(|e| e.c_bound == e.c_rebound)
            && (1..=MAX_COMPOSED_SUBSTEPS).contains(&n_sub)
            && points.len() + corners.len() <= SIG
            && points.len() <= PMAX
            && corners.len() <= CMAX;
        if !linear {
            return;
        }
        let n = mech.n.min(NMAX);
        let roads = elems
            .iter()
            .filter_map(|e| e.lower.road)
            .map(|r| r as usize + 1)
            .max()
            .unwrap_or(0)
            .min(RMAX);
        let forces = elems
            .iter()
            .filter_map(|e| e.ext)
            .map(|j| j as usize + 1)
            .max()
            .unwrap_or(0)
            .min(UMAX);
        let (col_z, col_dz, col_u) = (2 * n, 2 * n + roads, 2 * n + 2 * roads);
        let w = col_u + forces;

        // Â, and each element's extension rate and dynamic force as rows of x.
        let mut a = Mat::zeros();
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        for r in 0..roads {
            a[(col_z + r, col_dz + r)] = 1.0;
        }
        let mut rate = [Vector::zeros(); EMAX];
        let mut force = [Vector::zeros(); EMAX];
        let mut generalized = [Vector::zeros(); NMAX];
        for (idx, e) in elems.iter().enumerate() {
            let (mut d, mut v) = (Vector::zeros(), Vector::zeros());
            for i in 0..n {
                let lever = e.upper.c[i] - e.lower.c[i];
                d[i] = lever;
                v[n + i] = lever;
            }
            if let Some(r) = e.lower.road {
                d[col_z + r as usize] -= 1.0;
                v[col_dz + r as usize] -= 1.0;
            }
            let mut f = d * -e.k - v * e.c_bound;
            if let Some(j) = e.ext {
                f[col_u + j as usize] += 1.0;
            }
            for i in 0..n {
                generalized[i] += f * (e.upper.c[i] - e.lower.c[i]);
            }
            rate[idx] = v;
            force[idx] = f;
        }
        for i in 0..n {
            let row = generalized[i] / mech.mass[i];
            for k in 0..w {
                a[(n + i, k)] = row[k];
            }
        }

        // One RK4 sub-step.
        let hs = h / n_sub as f64;
        let id = Mat::identity();
        let k1 = a;
        let s2 = id + k1 * (0.5 * hs);
        let k2 = a * s2;
        let s3 = id + k2 * (0.5 * hs);
        let k3 = a * s3;
        let s4 = id + k3 * hs;
        let k4 = a * s4;
        let t = id + (k1 + (k2 + k3) * 2.0 + k4) * (hs / 6.0);
        let stages = [id, s2, s3, s4];

        // The powers as quadratic forms: road, external forces, passive dissipation.
        let mut power = [Mat::zeros(); 3];
        for (idx, e) in elems.iter().enumerate() {
            if let Some(r) = e.lower.road {
                let mut dz = Vector::zeros();
                dz[col_dz + r as usize] = 1.0;
                power[0] += product_form(&force[idx], &dz);
            }
            if let Some(j) = e.ext {
                let mut u = Vector::zeros();
                u[col_u + j as usize] = 1.0;
                power[1] += product_form(&u, &rate[idx]);
            }
            power[2] += rate[idx] * rate[idx].transpose() * e.c_bound;
        }
        let per_substep = power.map(|p| stage_form(&p, &stages, hs));

        // The signals: accelerations of the measuring points, dynamic forces of the corners'
        // tyres (or, for the seat, of its suspension).
        let mut signal = [Vector::zeros(); SIG];
        for (p, pt) in points.iter().enumerate() {
            for i in 0..n {
                signal[p] += a.row(n + i).transpose() * pt.c[i];
            }
        }
        for (c, map) in corners.iter().enumerate() {
            signal[points.len() + c] = force[map.tyre.unwrap_or(map.susp) as usize];
        }

        // The tyres that may lift off, and their force rows at every stage point.
        let mut tyres = 0;
        let mut contact = [(Vector::zeros(), 0.0); CMAX];
        if mech.lift_off {
            for (idx, e) in elems.iter().enumerate() {
                if e.unilateral {
                    if tyres == CMAX {
                        return;
                    }
                    contact[tyres] = (force[idx], e.preload);
                    tyres += 1;
                }
            }
        }
        let stage_rows = |f: &Vector| stages.map(|s| s.transpose() * f);
        let contact_stages: [[Vector; 4]; CMAX] = contact.map(|(f, _)| stage_rows(&f));
        let mut deviation = [Vector::zeros(); CMAX];

        let mut energy = [Mat::zeros(); 3];
        let mut phi = id;
        for s in 0..=n_sub {
            // (phi = Φ_s)
            for c in 0..tyres {
                let last = if s == n_sub { 1 } else { 4 };
                for row in &contact_stages[c][..last] {
                    let moved = phi.transpose() * row - contact[c].0;
                    deviation[c] = deviation[c].zip_map(&moved, |m, x| m.max(x.abs()));
                }
            }
            if s == n_sub {
                break;
            }
            for m in 0..3 {
                energy[m] += phi.transpose() * per_substep[m] * phi;
            }
            if s > 0 {
                for j in 0..SIG {
                    let row = phi.transpose() * signal[j];
                    for k in 0..W {
                        self.signals[s - 1][k][j] = row[k];
                    }
                }
            }
            phi = t * phi;
        }

        let finite = |m: &Mat| m.iter().all(|x| x.is_finite());
        if !finite(&phi)
            || !energy.iter().all(finite)
            || !self.signals[..n_sub - 1]
                .iter()
                .flatten()
                .flatten()
                .all(|x| x.is_finite())
            || !deviation[..tyres]
                .iter()
                .all(|d| d.iter().all(|x| x.is_finite()))
        {
            return;
        }
        for k in 0..W {
            for r in 0..2 * NMAX {
                self.end[k][r] = 0.0;
            }
            for i in 0..n {
                self.end[k][i] = phi[(i, k)];
                self.end[k][NMAX + i] = phi[(n + i, k)];
            }
        }
        let dissipation = &energy[2];
        self.dissipation = [[0.0; W]; W];
        for j in 0..w {
            for i in 0..=j {
                self.dissipation[i][j] = if i == j {
                    dissipation[(i, i)]
                } else {
                    dissipation[(i, j)] + dissipation[(j, i)]
                };
            }
        }
        // x₀ᵀQx₀ = Σ_{d∈D} x_d·(Σ_{j∉D} (q_dj + q_jd)·x_j + Σ_{d'∈D} q_dd'·x_d') where Q has
        // entries only in the rows and columns D of the held quantities; in floating point
        // too, those rows of every Φ_s and S_j are exact unit rows, so the rest is exactly 0.
        let held = [(0, col_dz, roads), (1, col_u, forces)];
        for (m, first, count) in held {
            let q = &energy[m];
            let in_d = |k: usize| (first..first + count).contains(&k);
            if (0..w).any(|i| (0..w).any(|j| !in_d(i) && !in_d(j) && q[(i, j)] != 0.0)) {
                return;
            }
        }
        self.work = [[0.0; WORK]; W];
        let mut form = 0;
        for (m, first, count) in held {
            let q = &energy[m];
            let in_d = |k: usize| (first..first + count).contains(&k);
            for d in first..first + count {
                for j in 0..w {
                    self.work[j][form] = if in_d(j) {
                        q[(d, j)]
                    } else {
                        q[(d, j)] + q[(j, d)]
                    };
                }
                self.work_column[form] = d;
                form += 1;
            }
        }
        for c in 0..CMAX {
            for k in 0..W {
                let used = c < tyres;
                self.contact_f0[k][c] = if used { contact[c].0[k] } else { 0.0 };
                self.contact_dev[k][c] = if used { deviation[c][k] } else { 0.0 };
            }
            self.contact_floor[c] = if c < tyres {
                -(1.0 - CONTACT_MARGIN) * contact[c].1
            } else {
                f64::NEG_INFINITY
            };
        }
        self.tyres = tyres;
        self.signal_count = points.len() + corners.len();
        self.n_sub = n_sub;
        self.n = n;
        self.roads = roads;
        self.forces = forces;
        self.usable = true;
    }

    /// `x₀` of the step from the state and the held inputs.
    ///
    /// `sizes` are [`Composed::sizes`], passed in so that a caller who knows them as
    /// constants (a layout) has the copies compiled to fixed moves instead of `memcpy`
    /// calls of a run-time length (five per step, each with its `vzeroupper`).
    #[inline(always)]
    pub fn start_vector(
        &self,
        y: &[f64; NY],
        z_road: &[f64],
        dz_road: &[f64],
        u: &[f64],
        (n, roads, forces): (usize, usize, usize),
    ) -> [f64; W] {
        let mut x = [0.0; W];
        let (n, roads, forces) = (n.min(NMAX), roads.min(RMAX), forces.min(UMAX));
        x[..n].copy_from_slice(&y[..n]);
        x[n..2 * n].copy_from_slice(&y[NMAX..NMAX + n]);
        x[2 * n..2 * n + roads].copy_from_slice(&z_road[..roads]);
        x[2 * n + roads..2 * n + 2 * roads].copy_from_slice(&dz_road[..roads]);
        x[2 * n + 2 * roads..2 * n + 2 * roads + forces].copy_from_slice(&u[..forces]);
        x
    }

    /// DOFs, road inputs and external forces of the mechanism built for: the columns of
    /// `x₀` are `2n + 2·roads + forces`.
    pub fn sizes(&self) -> (usize, usize, usize) {
        (self.n, self.roads, self.forces)
    }

    /// Whether every tyre keeps a total force above its margin at every RK4 stage point of
    /// the step from `x₀`: its force at the start less the most the stage points can move
    /// it, `Σ_k dev_k·|x₀_k|`.
    #[inline(always)]
    pub fn stays_in_contact(&self, x: &[f64; W], w: usize) -> bool {
        if self.tyres == 0 {
            return true;
        }
        let f0 = combine(&self.contact_f0, x, w);
        let mut magnitude = [0.0; W];
        for k in 0..w.min(W) {
            magnitude[k] = x[k].abs();
        }
        let dev = combine(&self.contact_dev, &magnitude, w);
        // (an unused lane has floor −∞: it passes)
        (0..CMAX).all(|c| f0[c] - dev[c] > self.contact_floor[c])
    }

    /// Positions and velocities at the end of the step (`q` in `[..NMAX]`, `q̇` in
    /// `[NMAX..]`, as in the plant's state), and the growth of the three energy integrals.
    #[inline(always)]
    pub fn end_state(&self, x: &[f64; W], w: usize) -> ([f64; 2 * NMAX], [f64; 3]) {
        let state = combine(&self.end, x, w);
        let w = w.min(W);
        let (roads, forces) = (self.roads.min(RMAX), self.forces.min(UMAX));
        let forms = combine_rows(&self.work, x, w, roads + forces);
        let held = |l: usize| x[self.work_column[l].min(W - 1)] * forms[l];
        let road_work = (0..roads).map(held).fold(0.0, |sum, v| sum + v);
        let damper_work = (roads..roads + forces)
            .map(held)
            .fold(0.0, |sum, v| sum + v);
        // Σ_i x_i·(Σ_{j≥i} q_ij x_j) lane-parallel: it used to be a loop over the packed
        // triangle row by row, whose overhead cost HalfCar ~880 instructions per step.
        let dissipated = quadratic(&self.dissipation, x, w);
        (state, [road_work, damper_work, dissipated])
    }

    /// The signals after inner sub-step `s + 1` (`s + 1 < n_sub`): the points'
    /// accelerations, then the corners' dynamic tyre forces.
    #[inline(always)]
    pub fn signals(&self, s: usize, x: &[f64; W], w: usize) -> [f64; SIG] {
        combine_rows(
            &self.signals[s.min(MAX_COMPOSED_SUBSTEPS - 2)],
            x,
            w,
            self.signal_count,
        )
    }
}
