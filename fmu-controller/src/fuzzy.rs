//! Fuzzy inference used by the `Fuzzy` and `FuzzyVSC` laws. No allocation, fixed cost.

/// Negative / Zero / Positive on a normalised input (±1 = the documented range). N and P
/// are shoulders (saturate at 1 beyond ±1), Z the triangle (−1, 0, 1); they sum to 1.
pub fn nzp(x: f64) -> [f64; 3] {
    [
        (-x).clamp(0.0, 1.0),
        (1.0 - x.abs()).max(0.0),
        x.clamp(0.0, 1.0),
    ]
}

/// Rule base of [Zamahsari 2010] Table 4.1, indexed `[body][relative]` over (N, Z, P);
/// 0 = Small, 1 = Medium, 2 = Large. Large where the velocities agree in sign (the skyhook
/// idea), Small where they disagree, Medium when either is Zero.
pub const RULES_4_1: [[usize; 3]; 3] = [[2, 1, 0], [1, 1, 1], [0, 1, 2]];

/// Damping coefficient from normalised body velocity `vb` and relative velocity `vr`
/// (Mamdani: min for AND, max for aggregation, centroid defuzzification). Output sets on the
/// universe `[c_min, c_max]`: Small = tri(c_min − h, c_min, c_min + h), Medium =
/// tri(c_min, mid, c_max), Large = tri(c_max − h, c_max, c_max + h), `h = (c_max − c_min)/2`
/// (the shoulders are cut by the universe; assumption: [Zamahsari 2010] only names the sets).
///
/// The centroid is exact, not sampled. In `y = (c − c_min)/h ∈ [0, 2]` the aggregate
/// `μ(y) = max_o min(s_o, T_o(y))` is, on each half, the larger of a falling and a rising
/// clipped edge: on `[0, 1]` `max(min(1 − y, s_S), min(y, s_M))` (Large is 0 there), on
/// `[1, 2]` the same form in `y − 1` with `(s_M, s_L)` (Small is 0 there). A non-increasing
/// and a non-decreasing function cross once, so each half is the falling edge up to the
/// crossing and the rising one after it, and `∫μ`, `∫y·μ` are sums of a few polynomial
/// pieces ([`half_integrals`]): about 40 flops and no sorting, for what a
/// piecewise-linear quadrature over all 17 candidate breakpoints gives (to rounding; the
/// test keeps that quadrature as the reference).
pub fn table_4_1(vb: f64, vr: f64, c_min: f64, c_max: f64) -> f64 {
    let w = c_max - c_min;
    if w.is_nan() || w <= 0.0 {
        return c_min;
    }
    let st = strengths(vb, vr);
    let (area_low, moment_low) = half_integrals(st[0], st[1]);
    let (area_high, moment_high) = half_integrals(st[1], st[2]);
    // the upper half is shifted by 1: ∫(1 + t)μ = ∫μ + ∫tμ
    let area = area_low + area_high;
    let moment = moment_low + moment_high + area_high;
    let h = 0.5 * w;
    if area > 0.0 {
        c_min + h * (moment / area)
    } else {
        c_min + h
    }
}

/// Firing strengths (Small, Medium, Large) of the rules of Table 4.1 (min for AND, max for
/// aggregation), the rule table written out: Small where the signs disagree, Large where
/// they agree, Medium wherever one input is Zero.
#[inline]
pub fn strengths(vb: f64, vr: f64) -> [f64; 3] {
    let [nb, zb, pb] = nzp_fast(vb);
    let [nr, zr, pr] = nzp_fast(vr);
    [
        max(min(nb, pr), min(pb, nr)),
        max(min(zb, max(max(nr, pr), zr)), min(zr, max(nb, pb))),
        max(min(nb, nr), min(pb, pr)),
    ]
}

/// [`nzp`] with plain comparisons: `f64::min`/`max`/`clamp` also order NaNs, which costs
/// a few instructions each, and the inputs are finite (the FMI layer refuses others).
#[inline]
fn nzp_fast(x: f64) -> [f64; 3] {
    let unit = |v: f64| min(max(v, 0.0), 1.0);
    [unit(-x), max(1.0 - x.abs(), 0.0), unit(x)]
}

#[inline]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// `(∫g, ∫t·g)` over `t ∈ [0, 1]` of `g(t) = max(min(1 − t, f), min(t, r))`, `f, r ∈ [0, 1]`:
/// a falling edge clipped at `f` and a rising edge clipped at `r`.
///
/// They cross at `t* = min(f, ½)` when `f ≤ r` (the falling plateau meets the rising edge,
/// or the edges meet at ½) and at `t* = max(1 − r, ½)` otherwise; `g` is the falling
/// edge on `[0, t*]` (plateau `f` up to `1 − f`, then `1 − t`) and the rising edge on
/// `[t*, 1]` (`t` up to `r`, then plateau `r`).
#[inline]
fn half_integrals(f: f64, r: f64) -> (f64, f64) {
    let t = if f <= r {
        min(f, 0.5)
    } else {
        max(1.0 - r, 0.5)
    };
    let (t2, t3) = (t * t, t * t * t);
    // falling: plateau f on [0, p], then 1 − s on [p, t]
    let p = min(1.0 - f, t);
    let (p2, p3) = (p * p, p * p * p);
    let mut area = f * p + (t - p) - 0.5 * (t2 - p2);
    let mut moment = 0.5 * f * p2 + 0.5 * (t2 - p2) - (t3 - p3) * (1.0 / 3.0);
    // rising: s on [t, q], then plateau r on [q, 1]
    let q = max(r, t);
    let (q2, q3) = (q * q, q * q * q);
    area += 0.5 * (q2 - t2) + r * (1.0 - q);
    moment += (q3 - t3) * (1.0 / 3.0) + 0.5 * r * (1.0 - q2);
    (area, moment)
}

/// Fuzzified variable-structure switch of [Guglielmino 2008] eq. (7.4) (Table 7.2 not extracted;
/// rebuilt by fuzzifying (7.4)): inputs normalised deflection `x` and relative velocity `v`,
/// memberships neg/pos as complementary ramps over [−1, 1] (Fig. 7.35 not extracted:
/// assumption). Rules: x neg ∧ v pos → Big, x pos ∧ v neg → Big (x·ẋ ≤ 0: balance on),
/// x pos ∧ v pos → Small, x neg ∧ v neg → Small. Output singletons Small = 0, Big = 1,
/// centroid = weighted mean. Returns `u ∈ [0, 1]`; the crisp law is the limit of zero widths.
pub fn vsc_weight(x: f64, v: f64) -> f64 {
    let pos = |s: f64| (0.5 + 0.5 * s).clamp(0.0, 1.0);
    let (px, pv) = (pos(x), pos(v));
    let (nx, nv) = (1.0 - px, 1.0 - pv);
    let big = nx.min(pv).max(px.min(nv));
    let small = px.min(pv).max(nx.min(nv));
    // big + small > 0 always (complementary memberships).
    big / (big + small)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The centroid as it was computed before the closed form: piecewise-linear quadrature
    /// of `μ` between all 17 candidate breakpoints (set vertices, edge crossings, and every
    /// point where an edge meets a firing strength), sorted.
    fn quadrature_centroid(vb: f64, vr: f64, c_min: f64, c_max: f64) -> f64 {
        let st = strengths_by_rule_loop(vb, vr);
        let mu = |y: f64| {
            let s = (1.0 - y).max(0.0).min(st[0]);
            let m = (1.0 - (y - 1.0).abs()).max(0.0).min(st[1]);
            let l = (y - 1.0).max(0.0).min(st[2]);
            s.max(m).max(l)
        };
        let mut bp = vec![0.0, 0.5, 1.0, 1.5, 2.0];
        for &s in &st {
            bp.extend([1.0 - s, s, 2.0 - s, 1.0 + s]);
        }
        bp.sort_by(f64::total_cmp);
        let (mut area, mut moment) = (0.0, 0.0);
        for w in bp.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (ma, mb) = (mu(a), mu(b));
            let d = b - a;
            area += 0.5 * d * (ma + mb);
            moment += d * (2.0 * a * ma + a * mb + b * ma + 2.0 * b * mb) / 6.0;
        }
        let h = 0.5 * (c_max - c_min);
        if area > 0.0 {
            c_min + h * (moment / area)
        } else {
            c_min + h
        }
    }

    /// The strengths as the rule loop over [`nzp`] and [`RULES_4_1`] gives them.
    fn strengths_by_rule_loop(vb: f64, vr: f64) -> [f64; 3] {
        let (mb, mr) = (nzp(vb), nzp(vr));
        let mut st = [0.0f64; 3];
        for (i, &b) in mb.iter().enumerate() {
            for (j, &r) in mr.iter().enumerate() {
                let o = RULES_4_1[i][j];
                st[o] = st[o].max(b.min(r));
            }
        }
        st
    }

    #[test]
    fn closed_form_centroid_is_the_piecewise_linear_quadrature() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = |lo: f64, hi: f64| {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            lo + (hi - lo) * (x.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64
                / (1u64 << 53) as f64
        };
        let (c_min, c_max) = (1910.0, 11400.0);
        let h = 0.5 * (c_max - c_min);
        // a grid with exact ties (0, ±½, ±1, beyond ±1) and random inputs
        let grid: Vec<f64> = (-12..=12).map(|i| i as f64 / 8.0).collect();
        let mut cases: Vec<(f64, f64)> = grid
            .iter()
            .flat_map(|&b| grid.iter().map(move |&r| (b, r)))
            .collect();
        cases.extend((0..200_000).map(|_| (uniform(-1.3, 1.3), uniform(-1.3, 1.3))));
        let (mut worst, mut identical, n): (f64, usize, usize) = (0.0, 0, cases.len());
        for (vb, vr) in cases {
            let (fast, reference) = (
                table_4_1(vb, vr, c_min, c_max),
                quadrature_centroid(vb, vr, c_min, c_max),
            );
            assert_eq!(
                strengths(vb, vr),
                strengths_by_rule_loop(vb, vr),
                "{vb} {vr}"
            );
            worst = worst.max((fast - reference).abs() / h);
            identical += (fast.to_bits() == reference.to_bits()) as usize;
        }
        eprintln!(
            "closed form vs quadrature: worst {worst:e} of h, {identical} of {n} bit-identical"
        );
        // rounding only: both are exact for the piecewise-linear aggregate
        assert!(worst < 1e-13, "{worst:e} of h");
    }
}
