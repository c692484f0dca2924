//! Extrusion (issue 12, criterion 2): a cell removed from the layer by a T2-like collapse, its
//! neighbours closing the gap with valid topology and exact volumes; `scenes/extrusion.ron`
//! extrudes the apically constricted cell.

mod t1_support;

use std::collections::BTreeSet;

use epivm_boundary_conditions as _;
use epivm_core::geometry::cell_volume;
use epivm_core::mesh::{
    check_after_operation, euler_characteristic, extrude_cell, ExtrusionRefusal, Mesh,
};
use epivm_core::prelude::*;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_plugins::prelude::HexPlate;
use epivm_writers as _;
use t1_support::*;

/// Cells whose lateral faces all have two cells (off the free boundary), in mesh order.
fn interior_cells(mesh: &Mesh) -> Vec<CellHandle> {
    mesh.cells()
        .filter(|(_, cell)| {
            (cell.faces.iter()).all(|o| {
                mesh.face(o.face).unwrap().kind != FaceKind::Lateral
                    || mesh.face_cells(o.face).len() == 2
            })
        })
        .map(|(c, _)| c)
        .collect()
}

/// Extrudes `cell` and checks the topology: valid mesh, the Euler characteristic kept, one
/// cell fewer, 2n vertices replaced by one pair, each neighbour one side fewer and all of them
/// at the new apical vertex; then the volume restore brings every other cell back to its
/// target to 1e-10, so the total drops by exactly one target volume.
fn extrude_and_check(population: &mut Population, cell: CellHandle) {
    let mesh = &mut population.mesh;
    let euler = euler_characteristic(mesh);
    let n = sides(mesh, cell);
    let (cells, vertices) = (mesh.cell_count(), mesh.vertex_count());
    let around: Vec<(CellHandle, usize)> = contacts(mesh)
        .into_iter()
        .filter_map(|(a, b)| match (a == cell, b == cell) {
            (true, _) => Some(b),
            (_, true) => Some(a),
            _ => None,
        })
        .map(|c| (c, sides(mesh, c)))
        .collect();
    assert_eq!(around.len(), n);
    let done = extrude_cell(mesh, cell).unwrap();
    check_after_operation(mesh, euler).unwrap();
    assert!(mesh.cell(cell).is_none());
    assert_eq!(mesh.cell_count(), cells - 1);
    assert_eq!(mesh.vertex_count(), vertices - 2 * n + 2);
    for (c, before) in &around {
        assert_eq!(
            sides(mesh, *c),
            before - 1,
            "a neighbour loses the shared side"
        );
    }
    let at_new: BTreeSet<CellHandle> = mesh.vertex_cells(done.apical).into_iter().collect();
    let expected: BTreeSet<CellHandle> = around.iter().map(|&(c, _)| c).collect();
    assert_eq!(at_new, expected);
    assert_eq!(mesh.vertex(done.apical).unwrap().twin, Some(done.basal));
    let error = restore_in_place(population);
    assert!(error < 1e-10, "largest |V - 1| {error}");
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let total: f64 = (0..index.cell_count())
        .map(|c| cell_volume(&index, &x, c))
        .sum();
    assert!(
        (total - (cells - 1) as f64).abs() < 1e-9,
        "total volume {total}"
    );
}

/// A hexagon of a plate, a pentagon and a heptagon of a defect quartet (cells of 3+ sides),
/// and a hexagon of a closed shell and a pentagonal defect cell of it.
#[test]
fn extruding_a_cell_closes_the_gap_with_valid_topology_and_exact_volumes() {
    let mut population = plate(6, 6, 1.0, 0.05, 2);
    let cell = interior_cells(&population.mesh)[5];
    assert_eq!(sides(&population.mesh, cell), 6);
    extrude_and_check(&mut population, cell);

    for wanted in [5, 7] {
        let mut population = HexPlate {
            defects: 1,
            ..HexPlate::new(6, 6, 1.0)
        }
        .generate(3)
        .unwrap();
        let cell = *interior_cells(&population.mesh)
            .iter()
            .find(|&&c| sides(&population.mesh, c) == wanted)
            .expect("the defect has such a cell");
        extrude_and_check(&mut population, cell);
    }

    for wanted in [6, 5] {
        let mut population = shell(3, 0);
        let cell = (population.mesh.cells())
            .map(|(c, _)| c)
            .find(|&c| sides(&population.mesh, c) == wanted)
            .unwrap();
        extrude_and_check(&mut population, cell);
    }
}

/// A cell on the free boundary is refused, the mesh untouched.
#[test]
fn a_boundary_cell_is_refused_and_the_mesh_left_as_it_was() {
    let mut population = plate(4, 4, 1.0, 0.0, 0);
    let mesh = &mut population.mesh;
    let interior = interior_cells(mesh);
    let boundary = mesh.cells().map(|(c, _)| c).find(|c| !interior.contains(c));
    let version = mesh.topology_version();
    let refused = extrude_cell(mesh, boundary.unwrap());
    assert_eq!(refused, Err(ExtrusionRefusal::BoundaryCell));
    assert_eq!(mesh.topology_version(), version);
}

/// Records the largest |V − target| over every cell after every step of a run.
struct VolumeWatch {
    worst: std::sync::Arc<std::sync::Mutex<f64>>,
}

impl Named for VolumeWatch {
    fn name(&self) -> &'static str {
        "volume_watch"
    }
}

impl Modifier for VolumeWatch {
    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        let (index, x) = (context.index, context.positions);
        let worst = (0..index.cell_count())
            .map(|c| (cell_volume(index, x, c) - 1.0).abs())
            .fold(0.0, f64::max);
        let mut w = self.worst.lock().unwrap();
        *w = w.max(worst);
        Ok(())
    }
}

/// `scenes/extrusion.ron`: the cell whose apical tension rises (cell 14) is the one extruded,
/// once; the remaining cells keep their stable ids, close the gap with a valid mesh, and no
/// cell's volume is ever off its target (1) by more than 1e-10 after a step; the layer's total
/// volume drops by exactly the extruded cell's (36 → 35).
#[test]
fn the_constricted_cell_of_the_extrusion_scene_leaves_the_layer() {
    let text = include_str!("../scenes/extrusion.ron");
    let mut simulation = Simulation::build(Scene::from_ron(text, "extrusion").unwrap()).unwrap();
    let worst = std::sync::Arc::new(std::sync::Mutex::new(0.0));
    simulation
        .add_modifier(Box::new(VolumeWatch {
            worst: worst.clone(),
        }))
        .unwrap();
    let ids_before: Vec<(CellHandle, u32)> = (simulation.population.mesh.cells())
        .map(|(c, _)| (c, simulation.population.lineage.record(c).unwrap().id))
        .collect();
    let constricted = simulation.system.index.cell_handles[14];
    let out = tempfile::tempdir().unwrap();
    let outcome = simulation.run(out.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none(), "{:?}", outcome.diagnosis);
    let summary = serde_json::to_value(&outcome.summary).unwrap();
    assert_eq!(summary["events"]["extrusion"]["count"], 1, "{summary}");
    let population = &simulation.population;
    assert!(population.mesh.cell(constricted).is_none(), "cell 14 left");
    assert_eq!(summary["extruded_cells"], serde_json::json!([14]));
    let ids_after: Vec<(CellHandle, u32)> = (population.mesh.cells())
        .map(|(c, _)| (c, population.lineage.record(c).unwrap().id))
        .collect();
    let expected: Vec<(CellHandle, u32)> = ids_before
        .into_iter()
        .filter(|&(c, _)| c != constricted)
        .collect();
    assert_eq!(ids_after, expected, "the remaining cells keep their ids");
    check_after_operation(&population.mesh, 1).unwrap();
    let (index, x) = (&simulation.system.index, simulation.positions());
    let volumes: Vec<f64> = (0..index.cell_count())
        .map(|c| cell_volume(index, x, c))
        .collect();
    let worst = *worst.lock().unwrap();
    eprintln!(
        "extrusion.ron: extruded at step {}, {} cells left, total volume {:.15}, \
         largest |V - 1| over all steps {worst:.2e}",
        summary["events"]["extrusion"]["steps"][0],
        volumes.len(),
        volumes.iter().sum::<f64>()
    );
    assert!(worst < 1e-10, "largest |V - 1| over the run {worst}");
    assert_eq!(volumes.len(), 35);
    assert!((volumes.iter().sum::<f64>() - 35.0).abs() < 35.0 * 1e-10);
    assert_eq!(summary["extruded_volume"], 1.0);
}
