//! Helpers shared by the T1 tests: building the vertex-model system on a population, re-indexing
//! after a topology change, the cell-contact graph, apical edges and cell sides by handle.

#![allow(dead_code)]

use std::collections::BTreeSet;

use epivm_core::geometry::cell_volume;
use epivm_core::mesh::{CellHandle, FaceKind, Mesh, MeshIndex, VertexHandle};
use epivm_core::prelude::*;
use epivm_plugins::prelude::{CasparKlug, HexPlate, SurfaceTension};
use epivm_plugins::vertex_model::volume_constraint::VolumeConstraint;

/// A (nx, ny) plate at Γa = Γb = `gamma` with every vertex displaced by up to `noise`·s.
pub fn plate(nx: i64, ny: i64, gamma: f64, noise: f64, seed: u64) -> Population {
    HexPlate {
        noise,
        ..HexPlate::new(nx, ny, gamma)
    }
    .generate(seed)
    .unwrap()
}

/// The (h, k) Caspar–Klug shell at Γ = 1.
pub fn shell(h: i64, k: i64) -> Population {
    CasparKlug {
        h,
        k,
        gamma_apical: 1.0,
        gamma_basal: 1.0,
        gamma_lateral: 1.0,
        start_radius: Default::default(),
    }
    .generate(0)
    .unwrap()
}

/// Surface tension and exact volumes on the population's current topology, with the mesh's
/// positions in index order (what the run does after a topology event).
pub fn system(population: &Population) -> (System, Vec<Vector3<f64>>) {
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut system = System::new(
        index,
        vec![Box::new(SurfaceTension::default())],
        vec![Box::new(VolumeConstraint::with_default_tolerance())],
    );
    system.setup(population, &x).unwrap();
    (system, x)
}

/// Largest |V − 1| over cells (every generated cell has target volume 1).
pub fn max_volume_error(system: &System, x: &[Vector3<f64>]) -> f64 {
    (0..system.index.cell_count())
        .map(|c| (cell_volume(&system.index, x, c) - 1.0).abs())
        .fold(0.0, f64::max)
}

/// The cell-contact graph: unordered pairs of cells sharing a lateral face, by handle.
pub fn contacts(mesh: &Mesh) -> BTreeSet<(CellHandle, CellHandle)> {
    mesh.faces()
        .filter(|(_, f)| f.kind == FaceKind::Lateral)
        .filter_map(|(f, _)| match *mesh.face_cells(f) {
            [a, b] => Some((a.min(b), a.max(b))),
            _ => None,
        })
        .collect()
}

/// Every apical edge (smaller handle first), sorted: a deterministic list.
pub fn apical_edges(mesh: &Mesh) -> Vec<(VertexHandle, VertexHandle)> {
    let mut edges: BTreeSet<(VertexHandle, VertexHandle)> = BTreeSet::new();
    for (_, face) in mesh.faces().filter(|(_, f)| f.kind == FaceKind::Apical) {
        let n = face.vertices.len();
        for i in 0..n {
            let (a, b) = (face.vertices[i], face.vertices[(i + 1) % n]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    edges.into_iter().collect()
}

/// Number of sides (apical vertices) of a cell.
pub fn sides(mesh: &Mesh, cell: CellHandle) -> usize {
    mesh.cell(cell)
        .unwrap()
        .faces
        .iter()
        .filter(|o| mesh.face(o.face).unwrap().kind == FaceKind::Lateral)
        .count()
}

/// The two cells sharing apical edge a–b (through its lateral face), if it is interior.
pub fn edge_cells(mesh: &Mesh, a: VertexHandle, b: VertexHandle) -> Option<[CellHandle; 2]> {
    let lateral = mesh
        .edge_faces(a, b)
        .into_iter()
        .find(|&f| mesh.face(f).unwrap().kind == FaceKind::Lateral)?;
    match *mesh.face_cells(lateral) {
        [x, y] => Some([x, y]),
        _ => None,
    }
}

/// Length of edge a–b.
pub fn length(mesh: &Mesh, a: VertexHandle, b: VertexHandle) -> f64 {
    (mesh.vertex(a).unwrap().position - mesh.vertex(b).unwrap().position).norm()
}

/// The basal twin of an apical vertex.
pub fn twin(mesh: &Mesh, v: VertexHandle) -> VertexHandle {
    mesh.vertex(v).unwrap().twin.unwrap()
}

/// Restores the volumes of the population's current geometry and writes the positions back.
pub fn restore_in_place(population: &mut Population) -> f64 {
    let (mut system, mut x) = system(population);
    system.restore(&mut x, 0).unwrap();
    system.index.scatter_positions(&mut population.mesh, &x);
    max_volume_error(&system, &x)
}
