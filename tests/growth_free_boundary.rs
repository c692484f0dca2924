//! The proliferating plate of `scenes/growing_plate.ron` (growth, division, T1s inside the
//! tissue and at its free boundary, boundary edge merges, extrusion), stopped at 150 cells: the
//! run does not diverge, the free-boundary operations happen, every cell volume is at its target
//! to 1e-10 after every step, the mesh is valid at the end, and the run is bitwise identical on
//! 1 and 2 threads, topology events included (issue 12, criteria 1 and 4 in CI; the full run to
//! 1000 cells is the README's command).

use std::path::Path;
use std::sync::{Arc, Mutex};

use epivm_core::geometry::cell_volume;
use epivm_core::mesh::{euler_characteristic, validate};
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_plugins::prelude::TARGET_VOLUME;
// Link the registered plugins the scene names.
use epivm_boundary_conditions as _;
use epivm_writers as _;

const CELLS: usize = 150;

/// The largest |V − V0| over cells after any step.
struct VolumeWatch(Arc<Mutex<f64>>);

impl Named for VolumeWatch {
    fn name(&self) -> &'static str {
        "volume_watch"
    }
}

impl Modifier for VolumeWatch {
    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        let index = context.index;
        let targets = (context.population).property_column(TARGET_VOLUME, index, 1.0);
        let mut worst = self.0.lock().unwrap();
        for (c, target) in targets.iter().enumerate() {
            let error = (cell_volume(index, context.positions, c) - target).abs();
            *worst = worst.max(error);
        }
        Ok(())
    }
}

struct Grown {
    events: Vec<(String, usize)>,
    cells: usize,
    worst_volume_error: f64,
    bits: Vec<[u64; 3]>,
    lineage: Vec<(u32, Option<u32>)>,
}

fn grow(threads: usize) -> Grown {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/growing_plate.ron");
    let mut scene = Scene::from_file(&path).unwrap();
    scene.solver.stop.max_cells = Some(CELLS);
    scene.writers.clear();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let worst = Arc::new(Mutex::new(0.0f64));
        let mut simulation = Simulation::build(scene).unwrap();
        (simulation.add_modifier(Box::new(VolumeWatch(worst.clone())))).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let outcome = simulation.run(dir.path(), |_| {}).unwrap();
        assert!(outcome.diagnosis.is_none(), "{:?}", outcome.diagnosis);
        let population = &simulation.population;
        validate(&simulation.system.index, simulation.positions()).unwrap();
        assert_eq!(euler_characteristic(&population.mesh), 1, "still a disk");
        let lineage = (population.mesh.cells())
            .map(|(c, _)| {
                let record = population.lineage.record(c).unwrap();
                (record.id, record.parent)
            })
            .collect();
        let worst_volume_error = *worst.lock().unwrap();
        Grown {
            events: (outcome.summary.events.iter())
                .map(|(kind, record)| (kind.clone(), record.count))
                .collect(),
            cells: population.cell_count(),
            worst_volume_error,
            bits: (simulation.positions().iter())
                .map(|p| [p.x, p.y, p.z].map(f64::to_bits))
                .collect(),
            lineage,
        }
    })
}

#[test]
fn a_growing_plate_rearranges_its_free_boundary_exactly_and_thread_independently() {
    let one = grow(1);
    let count = |kind: &str| {
        (one.events.iter())
            .find(|(k, _)| k == kind)
            .map_or(0, |(_, n)| *n)
    };
    eprintln!(
        "growing plate to {} cells: {:?}, worst |V - V0| {:.2e}",
        one.cells, one.events, one.worst_volume_error
    );
    assert!(one.cells >= CELLS);
    assert!(count("division") > 0 && count("t1") > 0);
    assert!(count("t1_boundary") > 0, "free-boundary T1s happen");
    assert!(one.worst_volume_error < 1e-10);
    let two = grow(2);
    assert_eq!(one.events, two.events);
    assert_eq!(one.lineage, two.lineage);
    assert!(one.bits == two.bits, "1 and 2 threads differ");
}
