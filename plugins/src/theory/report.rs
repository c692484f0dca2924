//! Printable table of every continuum-theory scalar (for `epivm theory`).

use super::bending::{
    bending_rigidity, saddle_splay_correction, saddle_splay_modulus,
    spontaneous_curvature_kc_consistent, spontaneous_curvature_paper, spontaneous_moment,
    spontaneous_moment_derived,
};
use super::bifurcation::{critical_strain, critical_stress, pitchfork_slope};
use super::buckling::plate_critical_stress;
use super::nonlinear::{BIAXIAL_SLOPES, POISSON_SLOPE, UNIAXIAL_SLOPES};
use super::post_buckling::PostBucklingParams;
use super::reference::{
    cell_area, h_min, reference_energy_density, reference_energy_per_cell, s_min,
};
use super::shells::{critical_fvk_radius, ICOSAHEDRAL_FVK_THRESHOLD};
use super::stretching::{bulk_modulus, lame_lambda, lame_mu, poisson_ratio, young_modulus};
use super::{DEFAULT_K_C, DEFAULT_K_ICO, DEFAULT_K_Y};

/// One row of the theory table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryLine {
    /// Short machine-friendly key.
    pub key: &'static str,
    /// Value in reduced units (Γ_l = V = 1).
    pub value: f64,
    /// Human-readable description with the paper's equation.
    pub description: &'static str,
}

const fn line(key: &'static str, value: f64, description: &'static str) -> TheoryLine {
    TheoryLine {
        key,
        value,
        description,
    }
}

/// Theory table with the paper's defaults k_c = 1.26, k_ico = 1/2, k_Y = 1/2.
pub fn report(gamma_apical: f64, gamma_basal: f64) -> Vec<TheoryLine> {
    report_with(
        gamma_apical,
        gamma_basal,
        DEFAULT_K_C,
        DEFAULT_K_ICO,
        DEFAULT_K_Y,
    )
}

/// Theory table for explicit correction factors k_c, k_ico and k_Y.
pub fn report_with(
    gamma_apical: f64,
    gamma_basal: f64,
    k_c: f64,
    k_ico: f64,
    k_y: f64,
) -> Vec<TheoryLine> {
    let (ga, gb) = (gamma_apical, gamma_basal);
    let g = ga + gb;
    let kappa = bending_rigidity(g, k_c);
    let c0 = spontaneous_curvature_paper(ga, gb);
    let p10 = plate_critical_stress(g, k_c, 10, 10);
    let p27 = plate_critical_stress(g, k_c, 27, 31);
    let post = PostBucklingParams::vm_plate(g, k_c, k_y, 27, 31, p27.sigma);
    vec![
        line("gamma_a", ga, "apical tension Γa"),
        line("gamma_b", gb, "basal tension Γb"),
        line("G", g, "G = Γa + Γb"),
        line("k_c", k_c, "bending non-affinity correction k_c"),
        line("h_min", h_min(g), "reference height, supp. Eq. (S4)"),
        line(
            "s_min",
            s_min(g),
            "reference edge length (2/(9G))^{1/3}, supp. Eq. (S4)",
        ),
        line(
            "A0",
            cell_area(g),
            "reference mid-plane cell area ζ s² = 1/h",
        ),
        line(
            "E0",
            reference_energy_per_cell(g),
            "reference energy per cell 3ζ(2/9)^{2/3} G^{1/3}",
        ),
        line(
            "e0",
            reference_energy_density(g),
            "reference energy density 3G (per mid-plane area)",
        ),
        line("mu", lame_mu(g), "Lamé μ = G/2, main Eq. (3)"),
        line("lambda", lame_lambda(g), "Lamé λ = G, main Eq. (3)"),
        line("Y", young_modulus(g), "Young's modulus 3/2 G, main Eq. (3)"),
        line("nu", poisson_ratio(g), "Poisson ratio 1/2, main Eq. (3)"),
        line("B", bulk_modulus(g), "bulk modulus λ + μ = 3/2 G"),
        line(
            "dY_energy/deps",
            UNIAXIAL_SLOPES.energy_secant * g,
            "uniaxial energy secant slope = paper Y_nl (−7/4 G)",
        ),
        line(
            "dY_stress/deps",
            UNIAXIAL_SLOPES.stress_secant * g,
            "uniaxial σ/ε (measured Y) slope (−21/8 G)",
        ),
        line(
            "dY_tangent/deps",
            UNIAXIAL_SLOPES.tangent * g,
            "uniaxial tangent dσ/dε slope (−21/4 G)",
        ),
        line(
            "dB_energy/deps",
            BIAXIAL_SLOPES.energy_secant * g,
            "isotropic energy secant slope = paper B_nl (−G)",
        ),
        line(
            "dB_stress/deps",
            BIAXIAL_SLOPES.stress_secant * g,
            "isotropic σ/2ε (measured B) slope (−3/2 G)",
        ),
        line(
            "dB_tangent/deps",
            BIAXIAL_SLOPES.tangent * g,
            "isotropic ½dσ/dε slope (−3 G)",
        ),
        line(
            "dnu/deps",
            POISSON_SLOPE,
            "exact Poisson-ratio slope, supp. Eq. (S26)",
        ),
        line(
            "kappa_kc1",
            bending_rigidity(g, 1.0),
            "bending rigidity without correction, supp. Eq. (S38)",
        ),
        line("kappa", kappa, "bending rigidity k_c κ, main Eq. (5)"),
        line(
            "kappa_G_kc1",
            saddle_splay_modulus(g, 1.0),
            "saddle splay without correction, supp. Eq. (S38)",
        ),
        line(
            "kappa_G",
            saddle_splay_modulus(g, k_c),
            "saddle splay k_G κ_G, main Eq. (5)",
        ),
        line(
            "k_G",
            saddle_splay_correction(g, k_c),
            "k_G = 1 + 2(1−k_c)κ/κ_G, supp. Eq. (S40)",
        ),
        line(
            "c0_paper",
            c0,
            "spontaneous curvature (k_0 = 1), main Eq. (5)",
        ),
        line(
            "c0_kc",
            spontaneous_curvature_kc_consistent(ga, gb, k_c),
            "k_c-consistent c0/k_c",
        ),
        line(
            "m0_derived",
            spontaneous_moment_derived(ga, gb),
            "spontaneous moment (Γb−Γa)h/2, supp. Eq. (S37)",
        ),
        line(
            "m0_paper",
            spontaneous_moment(kappa, c0),
            "paper's moment k_c κ c0 = k_c m0",
        ),
        line(
            "sigma_crit_10x10",
            p10.sigma,
            "Timoshenko σ_crit, (10,10) plate, supp. Eq. (S56)",
        ),
        line(
            "mode_10x10",
            f64::from(p10.mode),
            "half-waves m of the (10,10) threshold",
        ),
        line(
            "sigma_crit_27x31",
            p27.sigma,
            "Timoshenko σ_crit, (27,31) plate, supp. Eq. (S56)",
        ),
        line(
            "mode_27x31",
            f64::from(p27.mode),
            "half-waves m of the (27,31) threshold",
        ),
        line(
            "k_Y",
            k_y,
            "post-buckling stiffness factor Y_post = k_Y Y, supp. Eq. (S62)",
        ),
        line(
            "sigma_c_post_27x31",
            critical_stress(&post),
            "σ where A leaves 0 in supp. Eq. (S61)",
        ),
        line(
            "e_c_post_27x31",
            critical_strain(&post),
            "e = σ/Y_post where A leaves 0",
        ),
        line(
            "dA2_dsigma_27x31",
            pitchfork_slope(&post),
            "pitchfork slope d(A²)/dσ above threshold",
        ),
        line("k_ico", k_ico, "icosahedral nonlinearity correction"),
        line(
            "fvk_threshold",
            ICOSAHEDRAL_FVK_THRESHOLD,
            "k_ico Y R²/κ at faceting (Lidmar et al.)",
        ),
        line(
            "R_crit",
            critical_fvk_radius(g, k_c, k_ico),
            "critical shell radius √(154κ/(k_ico Y))",
        ),
    ]
}

/// `value` to 10 significant digits, written as a reader expects it: `1`, `0.4807498568`,
/// `109.2963864`, and in exponent form only outside [1e-4, 1e9): `1.5e-5`. Parsing the text
/// gives `value` to 5e-10 relative.
pub fn readable(value: f64) -> String {
    if !value.is_finite() {
        return value.to_string();
    }
    let rounded: f64 = format!("{value:.9e}").parse().unwrap_or(value);
    let magnitude = rounded.abs();
    if rounded == 0.0 || (1e-4..1e9).contains(&magnitude) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// Fixed-width text rendering of a theory table, one row per line.
pub fn format_report(lines: &[TheoryLine]) -> String {
    lines
        .iter()
        .map(|l| {
            let value = readable(l.value);
            format!("{:<20} {value:>16}  {}\n", l.key, l.description)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::assert_rel;
    use super::*;

    /// Regression (issue 16): `theory` printed `1.000000000e0`.
    #[test]
    fn readable_numbers_are_plain_and_round_trip() {
        assert_eq!(readable(1.0), "1");
        assert_eq!(readable(0.0), "0");
        assert_eq!(readable(-3.5), "-3.5");
        assert_eq!(readable(0.4807498568123), "0.4807498568");
        assert_eq!(readable(154.0), "154");
        assert_eq!(readable(1.5e-5), "1.5e-5");
        assert_eq!(readable(2.5e12), "2.5e12");
        for v in [
            std::f64::consts::PI,
            -1.0 / 3.0,
            6.02e23,
            1e-300,
            123456.789,
        ] {
            let back: f64 = readable(v).parse().unwrap();
            assert!(((back - v) / v).abs() <= 5e-10, "{v}: {}", readable(v));
        }
    }

    fn value(lines: &[TheoryLine], key: &str) -> f64 {
        lines
            .iter()
            .find(|l| l.key == key)
            .map(|l| l.value)
            .unwrap()
    }

    #[test]
    fn keys_are_unique_and_values_finite() {
        let r = report(1.0, 1.0);
        for (i, l) in r.iter().enumerate() {
            assert!(l.value.is_finite(), "{}", l.key);
            assert!(
                r[i + 1..].iter().all(|m| m.key != l.key),
                "duplicate {}",
                l.key
            );
        }
        assert_eq!(format_report(&r).lines().count(), r.len());
    }

    #[test]
    fn symmetric_tensions_match_hand_values() {
        // Hand-evaluated from the closed forms for Γa = Γb = 1 (G = 2), 9 digits.
        let r = report(1.0, 1.0);
        assert_rel(value(&r, "E0"), 3.602_810_866, 1e-9);
        assert_rel(value(&r, "h_min"), 1.665_366_355, 1e-9);
        assert_rel(value(&r, "s_min"), 0.480_749_857, 1e-9);
        assert_rel(value(&r, "kappa"), 0.327_613_202, 1e-9);
        assert_eq!(value(&r, "c0_paper"), 0.0);
        // Post-buckling threshold is Timoshenko's m = 1 value (rounding only).
        assert_rel(
            value(&r, "sigma_c_post_27x31"),
            value(&r, "sigma_crit_27x31"),
            1e-12,
        );
    }
}
