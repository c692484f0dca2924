//! `epivm reproduce fig5 --quick`: shells facet once k_ico·γ crosses the threshold, patterning
//! with the curvature-concentrating sign of ΔΓ raises α, a Γ = 3 shell's apical membrane
//! collapses, and a killed run resumes without redoing its finished points.

mod common;

use std::collections::HashMap;
use std::path::Path;
use std::time::SystemTime;

use common::*;

fn find<'a>(rows: &'a [CsvRow], set: &str, test: impl Fn(&CsvRow) -> bool) -> &'a CsvRow {
    rows.iter()
        .find(|r| r["set"] == set && test(r))
        .unwrap_or_else(|| panic!("no {set} row"))
}

/// summary.json modification times of every point.
fn mtimes(out: &Path) -> HashMap<String, SystemTime> {
    std::fs::read_dir(out.join("points"))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let time = std::fs::metadata(e.path().join("summary.json"))
                .and_then(|m| m.modified())
                .expect("every point has a summary");
            (e.file_name().to_string_lossy().into_owned(), time)
        })
        .collect()
}

#[test]
fn quick_fig5_facets_patterns_collapses_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let stdout = reproduce_quick("fig5", out);
    assert!(stdout.contains("k_ico ="), "{stdout}");
    let png = std::fs::read(out.join("fig5.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let rows = read_csv(&out.join("fig5.csv"));

    // (a) Across the threshold k_ico·γ = 154 (with the paper's k_ico = 1/2) α jumps: (3, 0) is
    // round to the lattice floor, (10, 0) faceted.
    let size = |h: f64| move |r: &CsvRow| num(r, "h") == h && num(r, "k") == 0.0;
    let small = find(&rows, "faceting", size(3.0));
    let large = find(&rows, "faceting", size(10.0));
    assert!(0.5 * num(small, "fvk_number") < 154.0 && 0.5 * num(large, "fvk_number") > 154.0);
    assert!(
        num(large, "asphericity") > 10.0 * num(small, "asphericity"),
        "{small:?} {large:?}"
    );
    assert!(num(large, "converged") == 1.0 && num(large, "max_volume_error") < 1e-10);
    assert!(rows.iter().any(|r| r["model"] == "reference"));

    // fig5_kico.csv: the main fit (all Γ, T ≥ 25, against the largest reference) comes first.
    let fits = read_csv(&out.join("fig5_kico.csv"));
    assert_eq!(fits[0]["gammas"], "all");
    assert!(
        num(&fits[0], "k_ico") > 0.0 && num(&fits[0], "points") >= 1.0,
        "{:?}",
        fits[0]
    );
    assert_eq!(num(&fits[0], "k_ico"), num(&rows[0], "k_ico"));

    // Stability: the relaxed (3, 0) shell is a minimum, its lowest deformation eigenvalue
    // (measured 0.060) far above the products' finite-difference noise (≈ 1e-9 here).
    let stable = find(&rows, "stability", size(3.0));
    assert!(num(stable, "lowest_eigenvalue") > 1e-2, "{stable:?}");

    // (d) ΔΓ > 0 (apical = inner side contracts) moves the defects out to corners; on that side
    // α grows with ΔΓ. ΔΓ < 0 pushes them in instead.
    let dg = |d: f64| move |r: &CsvRow| (num(r, "delta_gamma") - d).abs() < 1e-9;
    let (minus, zero, plus) = (
        find(&rows, "patterning", dg(-0.3)),
        find(&rows, "patterning", dg(0.0)),
        find(&rows, "patterning", dg(0.3)),
    );
    assert!(num(plus, "defect_radius_excess") > num(zero, "defect_radius_excess"));
    assert!(num(minus, "defect_radius_excess") < 0.0);
    assert!(num(plus, "asphericity") > 3.0 * num(zero, "asphericity"));

    // (c) At Γ = 3 the apical (inner) faces of the (5, 0) shell shrink to nothing: reported as
    // detector events in the CSV and a `collapsed` cell flag in the written VTK.
    let collapse = find(&rows, "collapse", |_| true);
    assert!(
        num(collapse, "min_apical_area_fraction") < 0.05,
        "{collapse:?}"
    );
    assert!(!collapse["events"].is_empty());
    let folder = std::fs::read_dir(out.join("points"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("set_collapse"))
        .unwrap();
    let vtu = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtu"))
        .max()
        .expect("a VTK frame");
    assert!(std::fs::read_to_string(vtu)
        .unwrap()
        .contains("Name=\"collapsed\""));

    // Resume: delete one finished point; the rerun redoes it and leaves the others untouched.
    let before = mtimes(out);
    let victim = before
        .keys()
        .find(|k| k.contains("set_patterning") && k.contains("delta_gamma_0.0"))
        .unwrap()
        .clone();
    std::fs::remove_dir_all(out.join("points").join(&victim)).unwrap();
    reproduce_quick("fig5", out);
    let after = mtimes(out);
    assert_eq!(after.len(), before.len());
    for (id, time) in &before {
        if *id == victim {
            assert!(after[id] > *time, "the deleted point was rerun");
        } else {
            assert_eq!(after[id], *time, "{id} was rerun");
        }
    }
    let again = read_csv(&out.join("fig5.csv"));
    let zero_again = find(&again, "patterning", dg(0.0));
    assert_eq!(
        zero_again["asphericity"], zero["asphericity"],
        "deterministic"
    );
}
