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
/// The centroid is exact, not sampled: in `y = (c − c_min)/h ∈ [0, 2]` the aggregate
/// `μ(y) = max_o min(s_o, T_o(y))` is piecewise linear with breakpoints only at the set
/// vertices (0, 1, 2), at the edge crossings S×M (0.5) and M×L (1.5), and where an edge
/// meets a firing strength (`1 − s`, `s`, `2 − s`, `1 + s` for each `s`). Between breakpoints
/// both `∫μ` and `∫y·μ` have closed forms.
pub fn table_4_1(vb: f64, vr: f64, c_min: f64, c_max: f64) -> f64 {
    let w = c_max - c_min;
    if w.is_nan() || w <= 0.0 {
        return c_min;
    }
    let (mb, mr) = (nzp(vb), nzp(vr));
    let mut st = [0.0f64; 3];
    for (i, &b) in mb.iter().enumerate() {
        for (j, &r) in mr.iter().enumerate() {
            let o = RULES_4_1[i][j];
            st[o] = st[o].max(b.min(r));
        }
    }
    let mu = |y: f64| {
        let s = (1.0 - y).max(0.0).min(st[0]);
        let m = (1.0 - (y - 1.0).abs()).max(0.0).min(st[1]);
        let l = (y - 1.0).max(0.0).min(st[2]);
        s.max(m).max(l)
    };
    // Vertices, edge crossings, and every point where an edge (S falling 1 − y, M rising y,
    // M falling 2 − y, L rising y − 1) meets a firing strength, whichever set's plateau
    // that strength tops.
    let mut bp = [0.0f64; 17];
    bp[..5].copy_from_slice(&[0.0, 0.5, 1.0, 1.5, 2.0]);
    for (o, &s) in st.iter().enumerate() {
        bp[5 + 4 * o..9 + 4 * o].copy_from_slice(&[1.0 - s, s, 2.0 - s, 1.0 + s]);
    }
    // Insertion sort of 17 numbers, all in [0, 2].
    for i in 1..bp.len() {
        let mut j = i;
        while j > 0 && bp[j - 1] > bp[j] {
            bp.swap(j - 1, j);
            j -= 1;
        }
    }
    let (mut area, mut moment) = (0.0, 0.0);
    let (mut a, mut ma) = (bp[0], mu(bp[0]));
    for &b in &bp[1..] {
        let mb = mu(b);
        let d = b - a;
        if d > 0.0 {
            // μ linear on [a, b]: ∫μ = d(μa + μb)/2, ∫yμ = d(2aμa + aμb + bμa + 2bμb)/6.
            area += 0.5 * d * (ma + mb);
            moment += d * (2.0 * a * ma + a * mb + b * ma + 2.0 * b * mb) / 6.0;
        }
        a = b;
        ma = mb;
    }
    let h = 0.5 * w;
    if area > 0.0 {
        c_min + h * (moment / area)
    } else {
        c_min + h
    }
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
