//! ISO 8608 road classes and the Wong PSD.
//!
//! ISO 8608 ([Ceiling algorithm] eq. (1), Table 1; the paper's exponent sign is garbled, the standard
//! is) `Gd(n) = Gd(n0)·(n/n0)^−w`, `w = 2`, `n0 = 0.1 cycles/m`, `Gd` one-sided in
//! m³ = m²/(cycles/m). Class geometric means `Gd(n0)`: A 16, B 64, C 256, D 1024 ([Ceiling algorithm]
//! Table 1, first four), continuing ×4 per class: E 4096, F 16384, G 65536, H 262144
//! (×10⁻⁶ m³) — ISO 8608 Table 1.
//!
//! Wong ([Guglielmino 2008] §7.6.2, after Wong, *Theory of Ground Vehicles*): `S_g(Ω) = Csp·Ω^−N`.
//! We take Ω in **cycles/m** and `S_g` one-sided in m²/(cycles/m), the units of Wong's
//! table the Csp values come from. Check: smooth highway, Csp = 4.8e-7, N = 2.1 gives
//! `S_g(0.1) = 6.0e-5 m³`, right at ISO class B (64e-6) — a plausible smooth highway; read
//! with Ω in rad/m the same numbers would give an implausibly smooth class-A road.
//! Gravel highway Csp = 4.4e-6: `S_g(0.1) = 5.5e-4 m³`, class C/D.

/// Reference spatial frequency n0 [cycles/m].
pub const N0: f64 = crate::filter::N0;

/// Waviness exponent of ISO 8608's simplified PSD.
pub const W: f64 = 2.0;

/// `Gd(n0)` [m³] of class "A".."H" (geometric mean of the class), `None` otherwise.
pub fn class_gd_n0(class: &str) -> Option<f64> {
    let i = ["A", "B", "C", "D", "E", "F", "G", "H"]
        .iter()
        .position(|c| *c == class)?;
    Some(16e-6 * 4f64.powi(i as i32))
}

/// `∫_a^b Gd(n) dn` [m²] of an ISO road with `Gd(n0)` = `gd_n0`.
pub fn iso_band_power(gd_n0: f64, a: f64, b: f64) -> f64 {
    crate::spectral::power_law_band(gd_n0 * N0.powf(W), W, a, b)
}

/// ISO PSD `Gd(n)` [m³].
pub fn iso_psd(gd_n0: f64, n: f64) -> f64 {
    gd_n0 * (n / N0).powf(-W)
}

/// Wong smooth highway and highway with gravel ([Guglielmino 2008] §7.6.2).
pub const WONG_SMOOTH_HIGHWAY: (f64, f64) = (4.8e-7, 2.1);
pub const WONG_GRAVEL_HIGHWAY: (f64, f64) = (4.4e-6, 2.1);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_table() {
        let expect = [
            16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6, 16384e-6, 65536e-6, 262144e-6,
        ];
        for (c, e) in ["A", "B", "C", "D", "E", "F", "G", "H"].iter().zip(expect) {
            let g = class_gd_n0(c).unwrap();
            assert!(((g - e) / e).abs() < 1e-15, "{c}");
        }
        assert!(class_gd_n0("I").is_none());
        assert!(class_gd_n0("b").is_none());
        assert!(class_gd_n0("").is_none());
    }

    #[test]
    fn psd_and_band_power() {
        assert!((iso_psd(64e-6, 0.1) - 64e-6).abs() < 1e-20);
        assert!((iso_psd(64e-6, 0.2) - 16e-6).abs() < 1e-20);
        // ∫ 64e-6·0.01/n² from 0.1 to 0.2 = 64e-8·5
        assert!((iso_band_power(64e-6, 0.1, 0.2) - 64e-8 * 5.0).abs() < 1e-18);
        let (c, n) = WONG_SMOOTH_HIGHWAY;
        let s = c * 0.1f64.powf(-n);
        assert!(s > 5.5e-5 && s < 6.5e-5);
    }
}
