//! The run lifecycle: a modifier changes the population between steps (here `gamma_schedule`
//! ramps Γa of a patch) and the forces, constraints and solver see the change on the next step.
//! Volumes stay exact through every change, and a ramp's plateaus relax to the shapes of the
//! same tensions set statically.

use epivm_core::geometry::{area, cell_volume};
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;

use epivm_plugins as _;

/// The patch: six cells of the (3,0) shell (dense indices of the generated mesh).
const PATCH: &str = "cells: [0, 1, 2, 3, 4, 5]";

/// The (3,0) shell (92 cells, a closed surface with a unique relaxed shape) with `modifiers`,
/// relaxed by L-BFGS to max force 1e-9 (or `max_steps`).
fn shell(modifiers: &str, max_steps: usize) -> String {
    format!(
        r#"Scene(
            name: "ramp",
            generator: (name: "caspar_klug", params: (h: 3, k: 0, gamma_apical: 1.0, gamma_basal: 1.0)),
            forces: [(name: "surface_tension")],
            constraints: [(name: "volume_constraint")],
            modifiers: [{modifiers}],
            solver: (name: "lbfgs", stop: (max_force: 1e-9, max_steps: {max_steps})),
        )"#
    )
}

fn schedule(knots: &str) -> String {
    format!("(name: \"gamma_schedule\", params: ({PATCH}, knots: [{knots}]))")
}

/// A relaxed run: its summary, the final positions and each cell's apical and basal area
/// (rotation-invariant shape measures, in dense order).
struct Relaxed {
    summary: Summary,
    simulation: Simulation,
    areas: Vec<[f64; 2]>,
}

fn relax(text: &str) -> Relaxed {
    let mut simulation = Simulation::build(Scene::from_ron(text, "test").unwrap()).unwrap();
    let out = tempfile::tempdir().unwrap();
    let outcome = simulation.run(out.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none(), "{:?}", outcome.diagnosis);
    let (index, x) = (&simulation.system.index, simulation.positions());
    let mut points = Vec::new();
    let mut sheet = |c: usize, kind: FaceKind| {
        let (f, _) = index.cell_face_of_kind(c, kind).unwrap();
        index.face_points(f, x, &mut points);
        area(&points)
    };
    let areas = (0..index.cell_count())
        .map(|c| [sheet(c, FaceKind::Apical), sheet(c, FaceKind::Basal)])
        .collect();
    Relaxed {
        summary: outcome.summary,
        simulation,
        areas,
    }
}

fn largest_difference(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(p, q)| [(p[0] - q[0]).abs(), (p[1] - q[1]).abs()])
        .fold(0.0, f64::max)
}

/// Each plateau of a ramp 1.0 → 1.3 → 1.6 (20-step ramps, 400-step plateaus) relaxes to the
/// shape of a static relaxation with that Γa, and the shape changes from plateau to plateau.
/// Tolerance: both runs stop at max force 1e-9; areas differ from the common minimum by
/// O(F/λ_min) with λ_min ~ 1e-2 on this shell, so 1e-6 leaves a margin of 10.
#[test]
fn gamma_ramp_plateaus_match_static_relaxations_and_the_shape_follows_the_ramp() {
    let knots = "(0, 1.0), (400, 1.0), (420, 1.3), (820, 1.3), (840, 1.6)";
    let mut previous: Option<Vec<[f64; 2]>> = None;
    for (end, gamma) in [(400, 1.0), (820, 1.3), (1400, 1.6)] {
        let ramped = relax(&shell(&schedule(knots), end));
        let fixed = relax(&shell(&schedule(&format!("(0, {gamma})")), 2000));
        assert!(fixed.summary.converged, "static Γa = {gamma}");
        assert!(
            ramped.summary.max_force < 1e-9,
            "ramp at step {end}: {}",
            ramped.summary.max_force
        );
        let volume_error = ramped.summary.observables["max_volume_error"]
            .as_f64()
            .unwrap();
        assert!(volume_error < 1e-10, "{volume_error}");
        let shape = largest_difference(&ramped.areas, &fixed.areas);
        let energy = (ramped.summary.energy - fixed.summary.energy).abs() / fixed.summary.energy;
        println!("Γa = {gamma}: ramp vs static: areas {shape:.2e}, energy {energy:.2e} (relative)");
        assert!(
            shape < 1e-6 && energy < 1e-10,
            "Γa = {gamma}: {shape:.2e}, {energy:.2e}"
        );
        if let Some(before) = previous {
            let change = largest_difference(&ramped.areas, &before);
            assert!(
                change > 1e-3,
                "Γa = {gamma}: the shape changed by only {change:.2e}"
            );
        }
        previous = Some(ramped.areas);
    }
}

/// The new tension is in force on the very next step: after step 1 sets Γa = 1.5, the reported
/// energy is that of Γa = 1.5 at the same positions (bitwise, the same kernels on the same
/// numbers), and the volumes were restored.
#[test]
fn forces_and_solver_see_a_scheduled_tension_on_the_next_step() {
    let mut ramped = relax(&shell(&schedule("(0, 1.0), (1, 1.5)"), 1));
    assert_eq!(ramped.summary.steps, 1);
    let mut fixed =
        Simulation::build(Scene::from_ron(&shell(&schedule("(0, 1.5)"), 1), "test").unwrap())
            .unwrap();
    let x = ramped.simulation.positions().to_vec();
    let expected = fixed.system.evaluate(&x).energy;
    assert_eq!(ramped.summary.energy.to_bits(), expected.to_bits());
    let before = ramped.simulation.system.evaluate(&x).energy;
    assert_eq!(
        before.to_bits(),
        expected.to_bits(),
        "the run's system has Γa = 1.5"
    );
    let (index, x) = (
        &ramped.simulation.system.index,
        ramped.simulation.positions(),
    );
    for c in 0..index.cell_count() {
        assert!((cell_volume(index, x, c) - 1.0).abs() < 1e-10);
    }
}

/// A schedule that changes nothing after set-up (a single knot) gives bitwise the run without it
/// when the tension it sets is the generator's own.
#[test]
fn a_run_whose_modifiers_change_nothing_is_bitwise_the_run_without_them() {
    let plain = relax(&shell("", 200));
    let idle = relax(&shell(&schedule("(0, 1.0)"), 200));
    assert_eq!(
        plain.summary.energy.to_bits(),
        idle.summary.energy.to_bits()
    );
    assert_eq!(plain.simulation.positions(), idle.simulation.positions());
    assert_eq!(plain.summary.steps, idle.summary.steps);
    assert!(idle.summary.events.is_empty());
}

/// Marks a topology change every `every` steps without changing the mesh (the version moves),
/// so the run goes through the whole re-index: index rebuilt and checked, positions carried
/// over, re-set-up, restore, solver reset. `report: false` changes it without saying so.
struct Touch {
    every: usize,
    report: bool,
}

impl Modifier for Touch {
    fn name(&self) -> &str {
        "touch"
    }
    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        if context.step % self.every != 0 {
            return Ok(Changes::none());
        }
        context.population_mut().mesh.touch_topology();
        let mut changes = Changes {
            topology: self.report,
            ..Changes::none()
        };
        changes.record("touch");
        Ok(changes)
    }
}

fn relax_touched(every: usize, report: bool) -> Relaxed {
    let text = shell("", 2000);
    let mut simulation = Simulation::build(Scene::from_ron(&text, "test").unwrap()).unwrap();
    simulation
        .add_modifier(Box::new(Touch { every, report }))
        .unwrap();
    let ids: Vec<_> = (simulation.system.index.cell_handles.iter())
        .map(|&c| simulation.population.lineage.record(c).copied())
        .collect();
    let out = tempfile::tempdir().unwrap();
    let outcome = simulation.run(out.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none(), "{:?}", outcome.diagnosis);
    let after: Vec<_> = (simulation.system.index.cell_handles.iter())
        .map(|&c| simulation.population.lineage.record(c).copied())
        .collect();
    assert_eq!(ids, after, "cells keep their ids through re-indexing");
    Relaxed {
        summary: outcome.summary,
        simulation,
        areas: Vec::new(),
    }
}

/// Re-indexing every 7 steps (reported or only detected from the topology version) still relaxes
/// to the minimum of the untouched run, with exact volumes, and every event is counted at its
/// step. Tolerance: both stop at max force 1e-9, so energies agree to O(F²/λ_min) ≪ 1e-12.
#[test]
fn repeated_reindexing_relaxes_to_the_same_minimum_with_exact_volumes_and_counted_events() {
    let plain = relax(&shell("", 2000));
    for report in [true, false] {
        let touched = relax_touched(7, report);
        let s = &touched.summary;
        assert!(s.converged, "report {report}");
        let energy = (s.energy - plain.summary.energy).abs() / plain.summary.energy;
        assert!(energy < 1e-12, "report {report}: {energy:.2e}");
        let volume_error = s.observables["max_volume_error"].as_f64().unwrap();
        assert!(volume_error < 1e-10, "{volume_error}");
        let record = &s.events["touch"];
        let expected: Vec<usize> = (7..=s.steps).step_by(7).collect();
        assert_eq!((record.count, &record.steps), (expected.len(), &expected));
        assert!(
            record.count >= 3,
            "the run re-indexed {} times",
            record.count
        );
    }
}

/// The determinism standard through topology events: the same run on 1 and 2 threads is bitwise
/// identical (the (3,0) shell has 454 faces, above the parallel kernels' threshold).
#[test]
fn reindexing_runs_are_bitwise_identical_on_one_and_two_threads() {
    let runs: Vec<(u64, Vec<Vector3<f64>>)> = [1, 2]
        .iter()
        .map(|&threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let r = relax_touched(5, true);
                (
                    r.summary.energy.to_bits(),
                    r.simulation.positions().to_vec(),
                )
            })
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
}
