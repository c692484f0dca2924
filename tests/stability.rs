//! A scene's `stability` analysis: the lowest eigenvalue of the constrained Hessian of a flat,
//! simply supported plate under uniaxial compression changes sign at the buckling load, and
//! its zero crossing agrees with Timoshenko's σ_crit (supplement Eq. S56).

mod common;

use common::*;
use epivm_plugins::theory::buckling::plate_critical_stress;
use epivm_plugins::theory::DEFAULT_K_C;

/// A flat (9, 11) plate at Γ = 0.7 (no seed, so it stays on the flat branch) under σxx.
fn flat_plate(sigma: f64) -> String {
    format!(
        r#"Scene(
    name: "flat_plate_stability",
    seed: 1,
    generator: (name: "hex_plate", params: (nx: 9, ny: 11, gamma_apical: 0.7, gamma_basal: 0.7)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [
        (name: "orthogonal_boundary"),
        (name: "edge_stress", params: (sigma_xx: {s:?})),
        (name: "simply_supported", params: (sides: "all")),
        (name: "straight_edges"),
    ],
    solver: (name: "lbfgs", stop: (max_force: 1e-9, max_steps: 5000)),
    stability: Some((modes: 2, tolerance: 1e-9)),
)"#,
        s = -sigma
    )
}

/// The lowest eigenvalue of the flat plate at σxx (and its summary).
fn lowest(sigma: f64) -> (f64, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "s.ron", &flat_plate(sigma));
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out);
    assert_eq!(s["converged"], true);
    assert_eq!(s["eigenvalues_converged"], true, "{s}");
    (s["lowest_eigenvalues"][0].as_f64().unwrap(), s)
}

#[test]
fn the_lowest_eigenvalue_of_a_compressed_flat_plate_crosses_zero_at_the_timoshenko_load() {
    let critical = plate_critical_stress(1.4, DEFAULT_K_C, 9, 11).sigma;
    let (below, summary_below) = lowest(0.8 * critical);
    let (above, summary_above) = lowest(1.2 * critical);
    assert!(
        below > 0.0 && summary_below["stable"] == true,
        "{summary_below}"
    );
    assert!(
        above < 0.0 && summary_above["stable"] == false,
        "{summary_above}"
    );
    // λ1 is nearly linear in σ across the threshold: the interpolated zero is σ_crit. The
    // continuum value carries the discreteness of a 9-cell-wide plate and the nonlinear
    // pre-buckling strain (a few %); 10% is the issue's bound.
    let zero = 0.8 * critical + 0.4 * critical * below / (below - above);
    let error = zero / critical - 1.0;
    println!(
        "σ_crit: Timoshenko {critical:.5}, Hessian zero crossing {zero:.5} ({:+.1}%)",
        100.0 * error
    );
    assert!(
        error.abs() < 0.10,
        "zero crossing {zero} vs Timoshenko {critical}"
    );
    // In-plane translations are tangent to the supports and deflated; the supports block the rest.
    assert_eq!(summary_below["rigid_modes_deflated"], 2);
    assert!(
        summary_below["stability_gradient_evaluations"]
            .as_u64()
            .unwrap()
            > 0
    );
}

/// Regression, "spurious zero modes on closed shells": the Lanczos recurrence of
/// `epivm_core::lanczos` removed the deflated rigid motions before the basis, so a basis vector
/// could carry them back in; being exact zero modes they grew step by step and returned as
/// 1e-11 "eigenvalues" (4 to 10 of them on shells of 42 to 252 cells). The dense spectrum of
/// the same operator has no zero beyond one per volume row and the 6 rigid motions.
#[test]
fn closed_shell_spectrum_has_no_spurious_zero_modes_once_rigid_motions_are_deflated() {
    use epivm_core::hessian::TangentHessian;
    use epivm_core::lanczos::LanczosOptions;
    use epivm_core::prelude::*;
    use epivm_core::scene::Scene;
    use epivm_core::simulation::Simulation;
    use epivm_core::stability::lowest_modes;
    use nalgebra::{DMatrix, SymmetricEigen};

    let text = r#"Scene(name: "shell_2_0", seed: 1,
        generator: (name: "caspar_klug", params: (h: 2, k: 0, gamma_apical: 1.0, gamma_basal: 1.0)),
        forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
        solver: (name: "lbfgs", stop: (max_force: 1e-10, max_steps: 20000)))"#;
    let mut simulation = Simulation::build(Scene::from_ron(text, "t").unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = simulation.run(dir.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none());
    let x = simulation.state.positions.clone();
    let system = &mut simulation.system;
    let cells = system.index.cell_count();

    // Dense P∇²L P: one product per coordinate (480 here), symmetrised.
    let mut hessian = TangentHessian::at(system, &x).unwrap();
    let n = 3 * x.len();
    let mut dense = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let mut unit = vec![Vector3::zeros(); x.len()];
        unit[j / 3][j % 3] = 1.0;
        let column = hessian.apply(system, &unit);
        for i in 0..n {
            dense[(i, j)] = column[i / 3][i % 3];
        }
    }
    let dense = (&dense + dense.transpose()) * 0.5;
    let mut exact: Vec<f64> = SymmetricEigen::new(dense)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    exact.sort_by(f64::total_cmp);
    let scale = exact.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    // Finite-difference products are good to ≈ 1e-10 of the scale: 1e-7 separates the zeros.
    let zeros = exact.iter().filter(|v| v.abs() < 1e-7 * scale).count();
    assert_eq!(
        zeros,
        cells + 6,
        "one zero per volume row and the 6 rigid motions"
    );
    let first = exact[zeros];
    assert!(first > 1e-3 * scale, "{first}");

    let options = LanczosOptions {
        count: 8,
        tolerance: 1e-10,
        ..Default::default()
    };
    let modes = lowest_modes(system, &x, &options).unwrap();
    assert_eq!(modes.rigid_modes, 6);
    assert!(modes.max_projected_gradient < 1e-9, "not an equilibrium");
    let found = &modes.eigenpairs.values;
    assert!(
        (found[0] - first).abs() < 1e-7 * scale,
        "{found:?} vs {first}"
    );
    assert!(found.iter().all(|v| *v > first - 1e-7 * scale), "{found:?}");
}
