//! `epivm reproduce fig2|fig3 --quick`: the reduced sweeps write their CSV and PNG and agree
//! with the continuum theory within loose bounds (the full sweeps are run by hand, see
//! src/reproduce/).

mod common;

use std::path::Path;

use common::*;

fn reproduce(figure: &str, out: &Path) -> String {
    let stdout = reproduce_quick(figure, out);
    for file in [format!("{figure}.csv"), format!("{figure}.png")] {
        let bytes = std::fs::read(out.join(&file)).unwrap_or_default();
        assert!(bytes.len() > 1000, "{file} missing or empty");
    }
    assert_eq!(
        &std::fs::read(out.join(format!("{figure}.png"))).unwrap()[1..4],
        b"PNG"
    );
    stdout
}

#[test]
fn quick_fig2_follows_the_linear_theory_at_small_strain_and_the_exact_law_at_large() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = reproduce("fig2", dir.path());
    assert!(
        stdout.contains("Fig. 2") && stdout.contains("Y0 ="),
        "{stdout}"
    );
    let rows = read_csv(&dir.path().join("fig2.csv"));
    assert_eq!(
        rows.len(),
        3 * 2 * 2 * 2,
        "3 Γ × 2 sizes × 2 modes × 2 strains"
    );
    for row in &rows {
        let measured = num(row, "measured_stress_secant");
        let uniaxial = row["mode"].starts_with("uniaxial");
        assert_eq!(num(row, "converged"), 1.0);
        if num(row, "target_strain") < 0.05 {
            // Y, B within 10 % of 3/2 (Γa + Γb); ν within 0.05 of 1/2.
            let linear = num(row, "theory_linear");
            assert!((measured / linear - 1.0).abs() < 0.1, "{row:?}");
            if uniaxial {
                assert!((num(row, "measured_poisson") - 0.5).abs() < 0.05, "{row:?}");
            }
        } else {
            // At ε ≈ 0.1 the measured ratio is the exact law's stress secant, within 5 %.
            let exact = num(row, "theory_exact_stress_secant");
            assert!((measured / exact - 1.0).abs() < 0.05, "{row:?}");
            assert!(measured < num(row, "theory_linear"), "softening: {row:?}");
        }
    }
}

// The free edges' share of a ratio falls as 1/√A; extrapolated over the (6, 6) and (8, 8)
// plates it goes, and the stress secant follows the exact law of an infinite sheet within 1.5 %
// (measured: ≤ 0.8 % here, ≤ 0.21 % over the full run's (10, 10) … (24, 28); the plates
// themselves are up to 1.7 % off at ε = 0.1).
#[test]
fn quick_fig2_edge_extrapolation_recovers_the_exact_stress_secant() {
    let dir = tempfile::tempdir().unwrap();
    reproduce("fig2", dir.path());
    let bulk = read_csv(&dir.path().join("fig2_bulk.csv"));
    assert_eq!(bulk.len(), 3 * 2 * 2, "3 Γ × 2 modes × 2 strains");
    for row in &bulk {
        assert_eq!(num(row, "sizes"), 2.0, "{row:?}");
        let deviation = num(row, "bulk_stress_secant_vs_exact");
        assert!(deviation.abs() < 0.015, "{row:?}");
    }
}

#[test]
fn quick_fig3_fits_k_c_near_the_papers_value_and_matches_kappa() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = reproduce("fig3", dir.path());
    assert!(stdout.contains("fitted k_c"), "{stdout}");
    let rows = read_csv(&dir.path().join("fig3.csv"));
    assert_eq!(rows.len(), 3 * 2 * 2, "3 Γ × 2 shapes × 2 curvatures");
    let k_c = num(&rows[0], "k_c_fit");
    assert!((1.1..1.4).contains(&k_c), "k_c = {k_c} (paper 1.26)");
    for row in &rows {
        assert_eq!(num(row, "converged"), 1.0);
        assert!(num(row, "max_volume_error") < 1e-10, "{row:?}");
        if row["shape"] == "cylinder" {
            // κ within 15 % of Eq. (5) with the fitted k_c on the small quick plate.
            let ratio = num(row, "measured_kappa") / num(row, "theory_kappa_kc_fit");
            assert!((ratio - 1.0).abs() < 0.15, "{row:?}");
        } else {
            let kappa_g = num(row, "measured_kappa_g");
            assert!(kappa_g.is_finite() && num(row, "fem_stretching_energy") > 0.0);
            assert!(num(row, "delta_energy") > 0.0, "{row:?}");
        }
    }
}
