//! The lowest eigenvalues of the constrained Hessian come with their multiplicity (issue 14):
//! the relaxed (5, 0) shell is icosahedral, so its spectrum is full of degenerate levels, and a
//! single Lanczos sequence saw each level once (`modes: 4` listed the lowest three times, then
//! the next level). Checked against the dense spectrum of the same operator.

use epivm_core::hessian::TangentHessian;
use epivm_core::lanczos::LanczosOptions;
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_core::stability::lowest_modes;
use nalgebra::DMatrix;

// Links the plugins' registrations (generator, force, constraint, solver of the scene).
extern crate epivm_plugins;

#[test]
fn lowest_ten_eigenvalues_of_the_relaxed_5_0_shell_match_the_dense_spectrum_with_multiplicities() {
    let text = r#"Scene(name: "shell_5_0", seed: 1,
        generator: (name: "caspar_klug", params: (h: 5, k: 0, gamma_apical: 1.0, gamma_basal: 1.0)),
        forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
        solver: (name: "lbfgs", stop: (max_force: 1e-10, max_steps: 20000)))"#;
    let mut simulation = Simulation::build(Scene::from_ron(text, "t").unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = simulation.run(dir.path(), |_| {}).unwrap();
    assert!(outcome.summary.converged && outcome.diagnosis.is_none());
    let x = simulation.state.positions.clone();
    let system = &mut simulation.system;
    let cells = system.index.cell_count();
    assert_eq!(cells, 252);

    // Dense P∇²L P: one product per coordinate (3000), symmetrised; eigenvalues only.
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
    let mut exact: Vec<f64> = dense.symmetric_eigenvalues().iter().copied().collect();
    exact.sort_by(f64::total_cmp);
    let scale = exact.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    // Finite-difference products are good to ≈ 1e-10 of the scale (the (2, 0) test): the
    // zeros (one per volume row, six rigid motions) sit below 1e-7, the first mode far above.
    let zeros = exact.iter().filter(|v| v.abs() < 1e-7 * scale).count();
    assert_eq!(zeros, cells + 6);
    let lowest: Vec<f64> = exact[zeros..zeros + 10].to_vec();
    assert!(lowest[0] > 1e-4 * scale, "{lowest:?}");
    // The test means something only if the spectrum is degenerate: icosahedral levels of
    // dimension 3, 4 or 5 (a relative split below 1e-6 is one level).
    let same = |a: f64, b: f64| (a - b).abs() < 1e-6 * a.abs();
    let first_level = lowest.iter().take_while(|v| same(**v, lowest[0])).count();
    assert!(
        first_level >= 3,
        "lowest level {first_level}-fold: {lowest:?}"
    );

    let options = LanczosOptions {
        count: 10,
        tolerance: 1e-10,
        ..Default::default()
    };
    let modes = lowest_modes(system, &x, &options).unwrap();
    assert_eq!(modes.rigid_modes, 6);
    let found = &modes.eigenpairs.values;
    assert!(modes.eigenpairs.converged, "{found:?}");
    assert_eq!(found.len(), 10);
    // Value by value: the k-th lowest, so every level appears as often as its multiplicity.
    for (k, (f, e)) in found.iter().zip(&lowest).enumerate() {
        assert!(
            (f - e).abs() < 1e-7 * scale,
            "{k}: {f} vs {e}\n{found:?}\n{lowest:?}"
        );
    }
}
