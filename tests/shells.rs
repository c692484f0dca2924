//! Closed Caspar–Klug shells relax to the shapes of the paper's Fig. 5: a small (5, 0) shell stays
//! spherical (α < 1e-4); apico-basal patterning ΔΓ > 0 at the defects makes it facet, with α
//! growing with ΔΓ and the defects moving out to the corners.

use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_core::summary::Summary;

use epivm_plugins as _;

fn relax_shell(gamma: f64, delta_gamma: f64) -> Summary {
    let scene = format!(
        r#"Scene(
            name: "shell",
            generator: (name: "caspar_klug", params: (h: 5, k: 0, gamma_apical: {gamma}, gamma_basal: {gamma})),
            forces: [(name: "surface_tension")],
            constraints: [(name: "volume_constraint")],
            modifiers: [(name: "defect_patterning", params: (delta_gamma: {delta_gamma})), (name: "shell_observables")],
            solver: (name: "overdamped_euler", params: (dt: 0.1), stop: (max_force: 1e-6, max_steps: 5000)),
        )"#
    );
    let mut simulation = Simulation::build(Scene::from_ron(&scene, "test").unwrap()).unwrap();
    let out = tempfile::tempdir().unwrap();
    let outcome = simulation.run(out.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none());
    assert!(
        outcome.summary.converged,
        "ΔΓ = {delta_gamma} did not converge"
    );
    assert!(
        outcome.summary.observables["max_volume_error"]
            .as_f64()
            .unwrap()
            < 1e-10
    );
    outcome.summary
}

fn observable(summary: &Summary, key: &str) -> f64 {
    summary.observables[key].as_f64().unwrap()
}

#[test]
fn a_small_shell_stays_spherical_and_patterning_facets_it() {
    let round = relax_shell(1.0, 0.0);
    let alpha = observable(&round, "asphericity");
    assert!(alpha < 1e-4, "(5,0), Γ = 1: α = {alpha}");
    // Below threshold: k_ico·γ = ½·γ well under 154.
    assert!(0.5 * observable(&round, "fvk_number") < 154.0);

    let alphas: Vec<f64> = [0.0, 0.1, 0.2]
        .iter()
        .map(|&dg| observable(&relax_shell(1.1, dg), "asphericity"))
        .collect();
    assert!(
        alphas[1] > 3.0 * alphas[0] && alphas[2] > 1.5 * alphas[1],
        "α(ΔΓ) = {alphas:?}"
    );
    let patterned = relax_shell(1.1, 0.2);
    assert!(
        observable(&patterned, "defect_radius_excess") > 0.0,
        "defects are the outermost cells"
    );
}
