//! Growth runs: target volumes follow the growth law and the volumes follow the targets exactly;
//! division in a run halves the mother's volume between her daughters and records the lineage;
//! quasi-static dynamics run the processes only at relaxed stages; 1 and 2 threads agree
//! bitwise, divisions and T1s included.

mod t1_support;

use std::sync::{Arc, Mutex};

use epivm_core::geometry::cell_volume;
use epivm_core::mesh::{cell_volume_of, check_after_operation, MeshIndex};
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_plugins::modifiers::cell_division::{CellDivision, Orientation};
use epivm_plugins::prelude::TARGET_VOLUME;
use t1_support::{plate, shell, system};
// Link the registered plugins the scenes name.
use epivm_boundary_conditions as _;
use epivm_writers as _;

/// A growing plate: exponential or linear growth, division at volume 2, T1s.
fn scene(law: &str, rate: f64, extra: &str, solver: &str, steps: usize) -> Scene {
    let text = format!(
        r#"Scene(
            name: "growth_test",
            seed: 4,
            generator: (name: "hex_plate", params: (nx: 4, ny: 4, noise: 0.02)),
            forces: [(name: "surface_tension")],
            constraints: [(name: "volume_constraint")],
            boundary_conditions: [(name: "orthogonal_boundary")],
            modifiers: [
                (name: "cell_division", params: (volume: 2.0)),
                (name: "growth", params: (law: "{law}", rate: {rate}, rate_noise: 0.3)),
                (name: "t1_transitions", params: (threshold: 0.05)),
            ],
            {extra}
            solver: {solver},
        )"#
    );
    let mut scene = Scene::from_ron(&text, "test").unwrap();
    scene.solver.stop.max_steps = steps;
    scene
}

const EULER: &str = r#"(name: "overdamped_euler", params: (dt: 0.05))"#;

/// After every step: each cell's volume against its target (the largest error so far), and the
/// processes' clock of every population hook.
#[derive(Default)]
struct Watch {
    worst: f64,
    clocks: Vec<f64>,
}

struct Watcher(Arc<Mutex<Watch>>);

impl Named for Watcher {
    fn name(&self) -> &'static str {
        "watcher"
    }
}

impl Modifier for Watcher {
    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        let index = context.index;
        let targets = context
            .population
            .property_column(TARGET_VOLUME, index, 1.0);
        let mut watch = self.0.lock().unwrap();
        for (c, target) in targets.iter().enumerate() {
            let error = (cell_volume(index, context.positions, c) - target).abs();
            watch.worst = watch.worst.max(error);
        }
        Ok(())
    }

    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        self.0.lock().unwrap().clocks.push(context.time);
        Ok(Changes::none())
    }
}

fn run(scene: Scene) -> (Simulation, Outcome, Watch) {
    let watch = Arc::new(Mutex::new(Watch::default()));
    let mut simulation = Simulation::build(scene).unwrap();
    simulation
        .add_modifier(Box::new(Watcher(watch.clone())))
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = simulation.run(dir.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none(), "{:?}", outcome.diagnosis);
    let watch = std::mem::take(&mut *watch.lock().unwrap());
    (simulation, outcome, watch)
}

use epivm_core::simulation::Outcome;

/// Linear growth without division: every target is 1 + r·t on the solver's clock, and every
/// volume is at its (moving) target to 1e-10 after every step.
#[test]
fn volumes_follow_linearly_growing_targets_exactly() {
    let mut scene = scene("linear", 0.02, "", EULER, 200);
    scene.modifiers.retain(|m| m.name == "growth");
    scene.modifiers[0].params = ron::from_str(r#"(law: "linear", rate: 0.02)"#).unwrap();
    let (simulation, _, watch) = run(scene);
    assert!(watch.worst < 1e-10, "worst |V − V0| = {:e}", watch.worst);
    // The last hook ran at the final time: V0 = 1 + r t there.
    let population = &simulation.population;
    let t = simulation.state.time;
    for (c, _) in population.mesh.cells() {
        let target = population.properties.get(TARGET_VOLUME, c).unwrap();
        assert!(
            (target - (1.0 + 0.02 * t)).abs() < 1e-12,
            "{target} at t = {t}"
        );
        let volume = cell_volume_of(&population.mesh, c).unwrap();
        assert!((volume - target).abs() < 1e-10);
    }
}

/// Exponential growth with division and T1s: volumes at their targets to 1e-10 after every step
/// through every division; cells are born with half their mother's target and get ids whose
/// parents are earlier ids; the mesh is valid at the end.
#[test]
fn divisions_in_a_growing_run_keep_volumes_exact_and_record_the_lineage() {
    let (simulation, outcome, watch) = run(scene("exponential", 0.5, "", EULER, 400));
    let divisions = outcome
        .summary
        .events
        .get("division")
        .map_or(0, |e| e.count);
    let population = &simulation.population;
    assert!(divisions >= 16, "{divisions} divisions");
    assert_eq!(population.cell_count(), 16 + divisions);
    assert!(watch.worst < 1e-10, "worst |V − V0| = {:e}", watch.worst);
    let mut ids = Vec::new();
    for (c, _) in population.mesh.cells() {
        let record = population.lineage.record(c).unwrap();
        ids.push(record.id);
        if let Some(parent) = record.parent {
            assert!(parent < record.id && record.generation >= 1);
        } else {
            assert!(record.id < 16 && record.generation == 0);
        }
    }
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), population.cell_count(), "ids are unique");
    check_after_operation(&population.mesh, 1).unwrap();
}

/// Cells of a noisy plate and of a shell, no two neighbours (so each mother is untouched until
/// her own split), divide once: the daughters' targets add up to the mother's volume at the
/// split exactly, and after the volume constraint's restore the daughters' volumes add up to it
/// to 1e-12.
#[test]
fn daughters_share_the_mothers_volume_at_the_split_on_curved_and_noisy_meshes() {
    for mut population in [plate(5, 5, 1.0, 0.1, 2), shell(3, 0)] {
        let mut chosen: Vec<CellHandle> = Vec::new();
        let cells: Vec<CellHandle> = population.mesh.cells().map(|(c, _)| c).collect();
        for c in cells {
            let faces = &population.mesh.cell(c).unwrap().faces;
            let touches = faces.iter().any(|o| {
                let sharing = population.mesh.face_cells(o.face);
                sharing.iter().any(|d| chosen.contains(d))
            });
            if !touches {
                chosen.push(c);
                population.properties.set(TARGET_VOLUME, c, 2.5);
            }
        }
        let mothers: Vec<(u32, f64)> = (chosen.iter())
            .map(|&c| {
                let id = population.lineage.record(c).unwrap().id;
                (id, cell_volume_of(&population.mesh, c).unwrap())
            })
            .collect();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let mut division = CellDivision::by_volume(2.0, Orientation::LongAxis);
        let mut context = PopulationContext::new(1, 0.0, &mut population, &index, &x, false);
        let changes = division.update_population(&mut context).unwrap();
        // A plane that would cut off a triangle or fold a face is refused; the rest divide.
        let divided = changes.events.iter().filter(|e| *e == "division").count();
        assert_eq!(changes.events.len(), mothers.len(), "{:?}", changes.events);
        assert!(
            divided * 2 >= mothers.len(),
            "{divided} of {} divided",
            mothers.len()
        );
        assert!(mothers.len() >= 5, "{} mothers", mothers.len());
        let (mut system, mut y) = system(&population);
        system.restore(&mut y, 0).unwrap();
        system.index.scatter_positions(&mut population.mesh, &y);
        for (id, volume) in mothers {
            let daughters: Vec<_> = (population.mesh.cells())
                .filter(|(c, _)| population.lineage.record(*c).unwrap().parent == Some(id))
                .map(|(c, _)| c)
                .collect();
            if daughters.is_empty() {
                continue; // refused
            }
            assert_eq!(daughters.len(), 2);
            let target = |c| population.properties.get(TARGET_VOLUME, c).unwrap();
            assert_eq!(target(daughters[0]), target(daughters[1]));
            assert!((target(daughters[0]) + target(daughters[1]) - volume).abs() <= 1e-15);
            let sum: f64 = daughters
                .iter()
                .map(|&c| cell_volume_of(&population.mesh, c).unwrap())
                .sum();
            assert!(
                (sum - volume).abs() < 1e-12,
                "V1 + V2 − V = {:e}",
                sum - volume
            );
        }
    }
}

/// Quasi-static dynamics: the processes run only at relaxed stages, on the clock k·increment.
#[test]
fn quasi_static_processes_run_at_relaxed_stages_on_their_own_clock() {
    let lbfgs = r#"(name: "lbfgs", stop: (max_force: 1e-5))"#;
    let dynamics = "dynamics: QuasiStatic(increment: 2.0),";
    let (simulation, outcome, watch) = run(scene("exponential", 0.1, dynamics, lbfgs, 600));
    let stages = outcome.summary.observables["quasi_static_stages"]
        .as_u64()
        .unwrap() as usize;
    assert!(stages >= 3, "{stages} stages");
    assert_eq!(watch.clocks.len(), stages);
    for (k, clock) in watch.clocks.iter().enumerate() {
        assert_eq!(*clock, (k + 1) as f64 * 2.0);
    }
    assert!(watch.worst < 1e-10, "worst |V − V0| = {:e}", watch.worst);
    // The solver's steps far outnumber the stages: each stage relaxed first.
    assert!(simulation.state.step > 5 * stages);
}

/// The same growing run (divisions, T1s, noise) on 1 and 2 threads: bitwise equal positions,
/// ids and parents.
#[test]
fn growth_runs_are_bitwise_identical_on_one_and_two_threads() {
    let result = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (simulation, outcome, _) = run(scene("exponential", 0.5, "", EULER, 300));
            let population = &simulation.population;
            let lineage: Vec<_> = (population.mesh.cells())
                .map(|(c, _)| *population.lineage.record(c).unwrap())
                .collect();
            let bits: Vec<[u64; 3]> = (simulation.positions().iter())
                .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect();
            (
                bits,
                lineage,
                outcome.summary.events.get("division").map(|e| e.count),
            )
        })
    };
    let (one, two) = (result(1), result(2));
    assert!(one.2.unwrap_or(0) > 16, "divisions happened");
    assert!(one == two, "1 and 2 threads differ");
}

/// `max_sides`: every cell with more lateral sides than the limit (counted on the generated
/// plate before any division) divides in the first pass once its target (1 here, no growth)
/// reaches `min_volume`, and none does below it; the volume criterion (2) is never met.
#[test]
fn many_sided_cells_divide_early_only_above_min_volume() {
    let many_sided = |min_volume: f64| {
        let text = format!(
            r#"Scene(
                name: "many_sided_test",
                seed: 4,
                generator: (name: "hex_plate", params: (nx: 4, ny: 4, noise: 0.02)),
                forces: [(name: "surface_tension")],
                constraints: [(name: "volume_constraint")],
                boundary_conditions: [(name: "orthogonal_boundary")],
                modifiers: [(name: "cell_division",
                    params: (volume: 2.0, max_sides: 5, min_volume: {min_volume}))],
                solver: {EULER},
            )"#
        );
        let mut scene = Scene::from_ron(&text, "test").unwrap();
        scene.solver.stop.max_steps = 1;
        let built = Simulation::build(scene.clone()).unwrap();
        let sides = epivm_core::mesh::cell_sides(&MeshIndex::build(&built.population.mesh));
        let expected = sides.iter().filter(|&&n| n > 5).count();
        let (simulation, outcome, watch) = run(scene);
        let count = |name: &str| outcome.summary.events.get(name).map_or(0, |e| e.count);
        assert_eq!(count("division"), 0, "the volume criterion is never met");
        assert!(watch.worst < 1e-10, "worst |V − V0| = {:e}", watch.worst);
        let divided = count("division_many_sided");
        assert_eq!(simulation.population.cell_count(), 16 + divided);
        (divided + count("division_refused"), expected)
    };
    let (attempted, expected) = many_sided(1.0);
    assert!(expected > 0, "the plate has cells with more than 5 sides");
    assert_eq!(attempted, expected);
    assert_eq!(many_sided(1.5).0, 0);
}

/// `tissue_observables` with `every_time: Some(1.0)` samples once per unit of the processes'
/// clock in both dynamics: after a run whose last clock is T, floor(T) + 1 samples (ticks 0, 1,
/// …, floor(T)), whether the clock advances by the Euler's 0.05 or by quasi-static stages of
/// 0.25. (Sampling by steps would give the quasi-static run one sample per 20 solver
/// iterations instead, however many stages they span.)
#[test]
fn clock_sampling_takes_one_sample_per_unit_of_the_processes_clock_in_both_dynamics() {
    let observables = r#"(name: "tissue_observables", params: (every_time: Some(1.0))),"#;
    let lbfgs = r#"(name: "lbfgs", stop: (max_force: 1e-5))"#;
    for (dynamics, solver, steps) in [
        ("", EULER, 200),
        ("dynamics: QuasiStatic(increment: 0.25),", lbfgs, 600),
    ] {
        let mut scene = scene("exponential", 0.1, dynamics, solver, steps);
        // The observables' entry, read as a scene reads it.
        let holder = format!(
            r#"Scene(name: "m", generator: (name: "hex_plate", params: (nx: 2, ny: 2)),
            modifiers: [{observables}], solver: (name: "lbfgs"))"#
        );
        let entry = Scene::from_ron(&holder, "m").unwrap().modifiers.remove(0);
        scene.modifiers.push(entry);
        let (_, outcome, watch) = run(scene);
        let last = *watch.clocks.last().unwrap();
        assert!(last > 2.0, "{dynamics}: the clock reached only {last}");
        let samples = outcome.summary.observables["side_samples"]
            .as_u64()
            .unwrap();
        assert_eq!(
            samples,
            last.floor() as u64 + 1,
            "{dynamics}: last clock {last}"
        );
    }
}
