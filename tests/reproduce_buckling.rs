//! `epivm reproduce fig4|table-s1 --quick`: one shared sweep of a (12, 13) plate writes both
//! CSVs and PNGs; the plate is flat below σ_crit and buckled towards +z well above it, and the
//! pre-buckling slope is Young's modulus (the full (27, 31) run is made by hand, see
//! src/reproduce/buckling.rs).

mod common;

use std::path::Path;

use common::*;

fn reproduce(figure: &str, out: &Path) -> String {
    let stdout = reproduce_quick(figure, out);
    let name = figure.replace('-', "_");
    for file in [format!("{name}.csv"), format!("{name}.png")] {
        let bytes = std::fs::read(out.join(&file)).unwrap_or_default();
        assert!(bytes.len() > 300, "{file} missing or empty");
        if file.ends_with(".png") {
            assert_eq!(&bytes[1..4], b"PNG");
        }
    }
    stdout
}

#[test]
fn quick_buckling_is_a_pitchfork_and_table_s1_reuses_its_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = reproduce("fig4", dir.path());
    assert!(stdout.contains("Fig. 4"), "{stdout}");
    let rows = read_csv(&dir.path().join("fig4.csv"));
    assert_eq!(rows.len(), 3 * 4, "3 Γ × 4 stresses");
    for row in &rows {
        assert_eq!(num(row, "converged"), 1.0, "{row:?}");
        assert!(num(row, "max_volume_error") < 1e-10, "{row:?}");
        // simply_supported holds the outermost nodes on the mid-plane to 1e-12.
        assert!(num(row, "max_support_residual") < 1e-10, "{row:?}");
        let (ratio, a) = (
            num(row, "sigma_xx") / num(row, "sigma_crit_timoshenko"),
            num(row, "amplitude_sim"),
        );
        let h = num(row, "mean_height");
        if ratio < 1.0 {
            // Stable flat plate: the 0.1 h seed relaxes away.
            assert!(a.abs() < 1e-3 * h, "{row:?}");
        } else if ratio > 1.7 {
            // Well above threshold the plate is buckled towards the seed's side (+z) by
            // about a cell height or more (theory: ≈ 1.3–1.7 here).
            assert!(a > 0.5 * h, "{row:?}");
        }
    }
    // σ_crit from stability, not sweeps: the flat plate's lowest Hessian eigenvalue changes sign
    // where the sweep's plates start to buckle (A² → 0): within 10% (measured: 0.1–0.5%).
    // Against Timoshenko a finite 3D VM plate is stiffer, the more so the smaller and thicker it
    // is (this (12, 13) plate: +6%, +20%, +36% for Γ = 0.7, 1.0, 1.3; the full run's (40, 46)
    // +3%, +9%, +15%; extrapolated to an infinite plate −0.4%, −0.2%, +0.6%, docs/reproduce/):
    // 45% bounds it here.
    let spectra = read_csv(&dir.path().join("fig4_threshold.csv"));
    assert_eq!(spectra.len(), 3 * 2, "3 Γ × 2 flat-plate loads");
    for row in &spectra {
        assert_eq!(num(row, "eigenvalues_converged"), 1.0, "{row:?}");
        let zero = num(row, "sigma_zero_hessian");
        // Well below σ_crit the flat plate is a stable minimum.
        if num(row, "sigma_xx") < 0.85 * num(row, "sigma_crit_timoshenko") {
            assert!(num(row, "lowest_eigenvalue") > 0.0, "{row:?}");
        }
        assert!(
            (zero / num(row, "sigma_onset_sweep") - 1.0).abs() < 0.1,
            "{row:?}"
        );
        assert!(
            (zero / num(row, "sigma_crit_timoshenko") - 1.0).abs() < 0.45,
            "{row:?}"
        );
    }
    // Compression softens the buckling mode: λ1 falls with σ for every Γ.
    for gamma in ["7.0000000000e-1", "1.0000000000e0", "1.3000000000e0"] {
        let mut mine: Vec<(f64, f64)> = spectra
            .iter()
            .filter(|r| r["gamma"] == gamma)
            .map(|r| (num(r, "sigma_xx"), num(r, "lowest_eigenvalue")))
            .collect();
        mine.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(
            mine.len() == 2 && mine[1].1 < mine[0].1,
            "Γ = {gamma}: {mine:?}"
        );
    }
    // The second command runs nothing new: it reads the finished points.
    let start = std::time::Instant::now();
    let stdout = reproduce("table-s1", dir.path());
    assert!(
        start.elapsed().as_secs_f64() < 20.0,
        "table-s1 reran the sweep"
    );
    assert!(stdout.contains("Table S1"), "{stdout}");
    assert!(dir.path().join("table_s1.md").exists());
    for row in read_csv(&dir.path().join("table_s1.csv")) {
        // Pre-buckling slope: Y = 3/2 (Γa + Γb) within 10 % (+5 % measured on this small
        // plate: strain from the edge nodes and the compressive stiffening the paper's 2.144
        // vs 2.1 shows); post-buckling it drops to about half.
        let (pre, young) = (num(&row, "pre_slope"), num(&row, "young_linear"));
        assert!((pre / young - 1.0).abs() < 0.1, "{row:?}");
        let k_y = num(&row, "k_y");
        assert!((0.3..0.75).contains(&k_y), "{row:?}");
    }
}
