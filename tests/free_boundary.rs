//! Topology at the free boundary of a plate (issue 12): the free-boundary T1 in both its kinds
//! (an interior edge with an end on the boundary; a boundary edge between two shared ends) and
//! the merge of a boundary edge with an end in one cell. Each keeps the mesh valid and the Euler
//! characteristic, changes the vertex, face, contact and side counts exactly as the operation
//! says, and leaves every volume at its target to 1e-10 after `restore`; the two T1 kinds are
//! each other's inverse; refusals change nothing; a soak of random boundary operations on a
//! relaxing plate stays valid and exact and is bitwise identical on 1 and 2 threads; a boundary
//! cell is extruded with the boundary retracting around the gap.

mod t1_support;

use std::collections::BTreeSet;

use epivm_core::geometry::cell_volume;
use epivm_core::mesh::{
    check_after_operation, euler_characteristic, extrude_boundary_cell, free_boundary_t1,
    merge_boundary_edge, validate, BoundaryExtrusionRefusal, BoundaryT1Kind, CellHandle,
    MergeRefusal, Mesh, T1Lengths, T1Refusal, VertexHandle,
};
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use t1_support::*;

/// Cells with a lateral face of their own (on the free boundary).
fn boundary_cells(mesh: &Mesh) -> BTreeSet<CellHandle> {
    mesh.faces()
        .filter(|(_, f)| f.kind == FaceKind::Lateral)
        .filter_map(|(f, _)| match *mesh.face_cells(f) {
            [a] => Some(a),
            _ => None,
        })
        .collect()
}

fn cells_at(mesh: &Mesh, v: VertexHandle) -> usize {
    mesh.vertex_cells(v).len()
}

/// The first apical edge (handle order) joining two cells of at least 5 sides, with one end
/// shared by those two only and the other by three cells, the third of which is not on the
/// boundary.
fn end_on_boundary_edge(mesh: &Mesh) -> (VertexHandle, VertexHandle) {
    let boundary = boundary_cells(mesh);
    apical_edges(mesh)
        .into_iter()
        .find(|&(p, q)| {
            let Some([a, b]) = edge_cells(mesh, p, q) else {
                return false;
            };
            let mut ends = [cells_at(mesh, p), cells_at(mesh, q)];
            ends.sort_unstable();
            let third = [p, q]
                .iter()
                .flat_map(|&v| mesh.vertex_cells(v))
                .find(|&c| c != a && c != b);
            sides(mesh, a).min(sides(mesh, b)) >= 5
                && ends == [2, 3]
                && third.is_some_and(|d| !boundary.contains(&d))
        })
        .expect("a plate has interior edges that reach the boundary")
}

/// The first boundary edge of a cell of at least 5 sides with an end in that cell only.
fn corner_edge(mesh: &Mesh) -> (VertexHandle, VertexHandle) {
    apical_edges(mesh)
        .into_iter()
        .find(|&(p, q)| {
            let a = mesh.vertex_cells(p);
            edge_cells(mesh, p, q).is_none()
                && cells_at(mesh, p).min(cells_at(mesh, q)) == 1
                && sides(mesh, a[0]) >= 5
        })
        .expect("a hexagonal plate has boundary vertices of one cell")
}

fn side_counts(mesh: &Mesh) -> Vec<(CellHandle, usize)> {
    mesh.cells().map(|(c, _)| (c, sides(mesh, c))).collect()
}

/// `before` with the listed cells' side counts changed by the given amounts.
fn changed(before: &[(CellHandle, usize)], by: &[(CellHandle, i64)]) -> Vec<(CellHandle, usize)> {
    (before.iter())
        .map(|&(c, n)| {
            let d: i64 = by.iter().filter(|(x, _)| *x == c).map(|(_, d)| d).sum();
            (c, (n as i64 + d) as usize)
        })
        .collect()
}

fn pair(a: CellHandle, b: CellHandle) -> (CellHandle, CellHandle) {
    (a.min(b), a.max(b))
}

/// An interior edge with an end on the boundary: A and B part and D reaches the boundary (its
/// new lateral face is D's alone); the new edge is then a boundary edge between two shared ends,
/// whose T1 makes D leave the boundary and A and B meet again: the contact graph and every side
/// count are restored. Counts of vertices, faces and cells never change; volumes are exact after
/// each restore.
#[test]
fn a_boundary_vertex_moves_to_the_other_pair_and_back() {
    let mut population = plate(5, 5, 1.0, 0.02, 3);
    assert!(restore_in_place(&mut population) < 1e-10);
    let mesh = &mut population.mesh;
    let euler = euler_characteristic(mesh);
    let counts = |m: &Mesh| (m.vertex_count(), m.face_count(), m.cell_count());
    let (contacts_before, counts_before) = (contacts(mesh), counts(mesh));
    let (sides_before, boundary_before) = (side_counts(mesh), boundary_cells(mesh));
    let (p, q) = end_on_boundary_edge(mesh);
    let lengths = T1Lengths::both(0.5 * length(mesh, p, q));

    let first = free_boundary_t1(mesh, p, q, lengths).unwrap();
    check_after_operation(mesh, euler).unwrap();
    let BoundaryT1Kind::EndOnBoundary {
        lost: [a, b],
        reached: d,
    } = first.kind
    else {
        panic!(
            "an interior edge's boundary T1 is EndOnBoundary: {:?}",
            first.kind
        );
    };
    let mut expected = contacts_before.clone();
    assert!(expected.remove(&pair(a, b)), "A and B were neighbours");
    assert_eq!(
        contacts(mesh),
        expected,
        "A|B is the only contact lost, none gained"
    );
    assert_eq!(counts(mesh), counts_before);
    assert_eq!(mesh.face_cells(first.new_face), &[d]);
    assert!(!boundary_before.contains(&d) && boundary_cells(mesh).contains(&d));
    assert_eq!(
        side_counts(mesh),
        changed(&sides_before, &[(a, -1), (b, -1), (d, 1)])
    );
    let (p2, q2) = first.edge;
    assert_eq!((cells_at(mesh, p2), cells_at(mesh, q2)), (2, 2));
    let after_first = restore_in_place(&mut population);

    let mesh = &mut population.mesh;
    let second = free_boundary_t1(mesh, p2, q2, lengths).unwrap();
    check_after_operation(mesh, euler).unwrap();
    let BoundaryT1Kind::EdgeOnBoundary { left, gained } = second.kind else {
        panic!("a boundary edge's T1 is EdgeOnBoundary: {:?}", second.kind);
    };
    assert_eq!((left, pair(gained[0], gained[1])), (d, pair(a, b)));
    assert_eq!(mesh.face_cells(second.new_face).len(), 2);
    assert_eq!(
        contacts(mesh),
        contacts_before,
        "the contact graph is restored"
    );
    assert_eq!(side_counts(mesh), sides_before);
    assert_eq!(boundary_cells(mesh), boundary_before);
    assert_eq!(counts(mesh), counts_before);
    let after_second = restore_in_place(&mut population);
    assert!(
        after_first < 1e-10 && after_second < 1e-10,
        "max |V - 1| after restore: {after_first:.2e}, {after_second:.2e}"
    );
}

/// A boundary edge with an end in one cell merges into one vertex pair: two vertices (the end
/// and its twin) and one lateral face fewer, the cell one side fewer, the contact graph and the
/// Euler characteristic unchanged, the kept end at the old midpoint; volumes exact after restore.
#[test]
fn a_boundary_edge_with_an_end_in_one_cell_merges_into_one_vertex() {
    let mut population = plate(5, 5, 1.0, 0.02, 3);
    assert!(restore_in_place(&mut population) < 1e-10);
    let mesh = &mut population.mesh;
    let euler = euler_characteristic(mesh);
    let (p, q) = corner_edge(mesh);
    let (xp, xq) = (position(mesh, p), position(mesh, q));
    let (vertices, faces) = (mesh.vertex_count(), mesh.face_count());
    let (contacts_before, sides_before) = (contacts(mesh), side_counts(mesh));
    let (tp, tq) = (twin(mesh, p), twin(mesh, q));

    let merge = merge_boundary_edge(mesh, p, q).unwrap();
    check_after_operation(mesh, euler).unwrap();
    assert_eq!(
        (mesh.vertex_count(), mesh.face_count()),
        (vertices - 2, faces - 1)
    );
    assert_eq!(contacts(mesh), contacts_before);
    assert_eq!(
        side_counts(mesh),
        changed(&sides_before, &[(merge.cell, -1)])
    );
    assert!(mesh.vertex(merge.removed).is_none());
    let removed_twin = if merge.removed == p { tp } else { tq };
    assert!(mesh.vertex(removed_twin).is_none());
    assert_eq!(position(mesh, merge.kept), 0.5 * (xp + xq));
    assert!(mesh.face(merge.removed_face).is_none());
    let after = restore_in_place(&mut population);
    assert!(after < 1e-10, "max |V - 1| after restore: {after:.2e}");
}

fn position(mesh: &Mesh, v: VertexHandle) -> Vector3<f64> {
    mesh.vertex(v).unwrap().position
}

#[test]
fn refused_boundary_operations_name_the_reason_and_change_nothing() {
    let mut population = plate(4, 4, 1.0, 0.0, 0);
    let mesh = &mut population.mesh;
    let lengths = T1Lengths::both(0.1);
    let interior = (apical_edges(mesh).into_iter())
        .find(|&(p, q)| cells_at(mesh, p) == 3 && cells_at(mesh, q) == 3)
        .unwrap();
    let touching = end_on_boundary_edge(mesh);
    let corner = corner_edge(mesh);
    let (version, graph) = (mesh.topology_version(), contacts(mesh));
    let t1 = |mesh: &mut Mesh, (p, q): (VertexHandle, VertexHandle), l| {
        free_boundary_t1(mesh, p, q, l).unwrap_err()
    };
    let merge = |mesh: &mut Mesh, (p, q): (VertexHandle, VertexHandle)| {
        merge_boundary_edge(mesh, p, q).unwrap_err()
    };
    assert_eq!(t1(mesh, interior, lengths), T1Refusal::InteriorEdge);
    assert_eq!(
        t1(mesh, corner, lengths),
        T1Refusal::BoundaryVertex { cells: 1 }
    );
    assert_eq!(
        t1(mesh, touching, T1Lengths::both(0.0)),
        T1Refusal::BadLength(0.0)
    );
    let basal = (twin(mesh, touching.0), twin(mesh, touching.1));
    assert_eq!(t1(mesh, basal, lengths), T1Refusal::NotAnApicalEdge);
    assert_eq!(merge(mesh, interior), MergeRefusal::NotOnBoundary);
    assert_eq!(merge(mesh, touching), MergeRefusal::NotOnBoundary);
    assert_eq!(merge(mesh, basal), MergeRefusal::NotAnApicalEdge);
    assert_eq!(mesh.topology_version(), version);
    assert_eq!(contacts(mesh), graph);

    // Two cells side by side: their common edge has both ends on the boundary.
    let mut two = plate(2, 1, 1.0, 0.0, 0);
    let mesh = &mut two.mesh;
    let (p, q) = (apical_edges(mesh).into_iter())
        .find(|&(p, q)| edge_cells(mesh, p, q).is_some())
        .unwrap();
    assert_eq!(t1(mesh, (p, q), lengths), T1Refusal::WouldSplit);
    assert!(T1Refusal::WouldSplit.to_string().contains("cut the tissue"));
}

/// The cells an operation on the boundary-touching edge p–q takes a side from and gives one to:
/// an interior edge's two cells lose one and the third cell gains one; a boundary edge's cell
/// loses one and, where both ends are shared, the cells at its ends gain one (a merge: none).
fn losers_and_gainers(
    mesh: &Mesh,
    p: VertexHandle,
    q: VertexHandle,
) -> (Vec<CellHandle>, Vec<CellHandle>) {
    let at: Vec<CellHandle> = [p, q].iter().flat_map(|&v| mesh.vertex_cells(v)).collect();
    // The cells of the edge: those at both ends.
    let at_q = mesh.vertex_cells(q);
    let losers: Vec<CellHandle> = (mesh.vertex_cells(p).into_iter())
        .filter(|c| at_q.contains(c))
        .collect();
    let merge = edge_cells(mesh, p, q).is_none() && cells_at(mesh, p).min(cells_at(mesh, q)) == 1;
    let gainers = if merge {
        Vec::new()
    } else {
        at.iter().copied().filter(|c| !losers.contains(c)).collect()
    };
    (losers, gainers)
}

/// Boundary operations on random edges at the boundary that keep every cell between 4 and 8
/// sides (cells losing a side have at least 5, those gaining one at most 7), in rounds on
/// disjoint cells, each round followed by a restore and two relaxation steps.
fn soak(mut population: Population, operations: usize, seed: u64) -> Soak {
    let mut rng = SplitMix64::new(seed);
    let mut soak = Soak::default();
    let mut round = 0;
    while soak.t1s + soak.merges < operations {
        round += 1;
        assert!(
            round < 20 * operations,
            "too few operations performed: {} T1s, {} merges, {} refused",
            soak.t1s,
            soak.merges,
            soak.refused
        );
        let mesh = &population.mesh;
        let candidates: Vec<(VertexHandle, VertexHandle)> = (apical_edges(mesh).into_iter())
            .filter(|&(p, q)| {
                let (losers, gainers) = losers_and_gainers(mesh, p, q);
                (cells_at(mesh, p) < 3 || cells_at(mesh, q) < 3)
                    && losers.iter().all(|&c| sides(mesh, c) >= 5)
                    && gainers.iter().all(|&c| sides(mesh, c) <= 7)
            })
            .collect();
        assert!(!candidates.is_empty(), "round {round}: no candidate left");
        let mut touched: Vec<CellHandle> = Vec::new();
        for _ in 0..8 {
            let (p, q) = candidates[(rng.next_u64() % candidates.len() as u64) as usize];
            let mesh = &mut population.mesh;
            let cells: Vec<CellHandle> =
                [p, q].iter().flat_map(|&v| mesh.vertex_cells(v)).collect();
            if cells.iter().any(|c| touched.contains(c)) {
                continue;
            }
            touched.extend(&cells);
            let lengths = T1Lengths::both(0.5 * length(mesh, p, q));
            match free_boundary_t1(mesh, p, q, lengths) {
                Ok(_) => soak.t1s += 1,
                Err(T1Refusal::BoundaryVertex { cells: 1 }) => {
                    match merge_boundary_edge(mesh, p, q) {
                        Ok(_) => soak.merges += 1,
                        Err(_) => soak.refused += 1,
                    }
                }
                Err(_) => soak.refused += 1,
            }
        }
        let (mut system, mut x) = system(&population);
        system
            .restore(&mut x, round)
            .expect("restore after the operations");
        for _ in 0..2 {
            let evaluation = system.evaluate(&x);
            let force = system.projected_force(&x, &evaluation.gradient).unwrap();
            for (xi, fi) in x.iter_mut().zip(&force) {
                *xi += 0.05 * fi;
            }
            system.restore(&mut x, round).expect("restore after a step");
        }
        validate(&system.index, &x).unwrap_or_else(|e| panic!("after round {round}: {e}"));
        system.index.scatter_positions(&mut population.mesh, &x);
        soak.max_volume_error = soak.max_volume_error.max(max_volume_error(&system, &x));
        soak.bits = x
            .iter()
            .map(|p| [p.x, p.y, p.z].map(f64::to_bits))
            .collect();
    }
    soak
}

#[derive(Debug, Default, PartialEq)]
struct Soak {
    t1s: usize,
    merges: usize,
    refused: usize,
    max_volume_error: f64,
    bits: Vec<[u64; 3]>,
}

#[test]
fn random_boundary_operations_on_a_relaxing_plate_stay_valid_exact_and_thread_independent() {
    let population = plate(8, 8, 1.0, 0.05, 5);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| soak(population.clone(), 150, 17))
    };
    let (one, two) = (run(1), run(2));
    eprintln!(
        "boundary soak: {} T1s, {} merges, {} refused, max |V - 1| {:.2e}",
        one.t1s, one.merges, one.refused, one.max_volume_error
    );
    assert!(
        one.t1s >= 50 && one.merges >= 10,
        "both kinds exercised: {} T1s, {} merges",
        one.t1s,
        one.merges
    );
    assert!(one.max_volume_error < 1e-10);
    assert!(one == two, "1 and 2 threads differ");
}

/// A boundary cell leaves the layer and the boundary retracts: no remaining vertex moves (every
/// other cell's volume bitwise unchanged, so the total drops by exactly the cell's), the mesh is
/// valid with its Euler characteristic, the cell's neighbours keep their side counts, and the
/// cell's own vertices go; a cell away from the boundary is refused.
#[test]
fn a_boundary_cell_is_extruded_and_the_boundary_retracts_around_the_gap() {
    let mut population = plate(5, 5, 1.0, 0.02, 3);
    assert!(restore_in_place(&mut population) < 1e-10);
    let mesh = &mut population.mesh;
    let euler = euler_characteristic(mesh);
    let boundary = boundary_cells(mesh);
    let cell = *boundary.iter().find(|&&c| sides(mesh, c) == 6).unwrap();
    let inner = mesh
        .cells()
        .map(|(c, _)| c)
        .find(|c| !boundary.contains(c))
        .unwrap();
    assert_eq!(
        extrude_boundary_cell(mesh, inner),
        Err(BoundaryExtrusionRefusal::NotOnBoundary)
    );
    let volumes = |m: &Mesh| -> Vec<(CellHandle, u64)> {
        let index = MeshIndex::build(m);
        let x = index.gather_positions(m);
        (0..index.cell_count())
            .map(|c| (index.cell_handles[c], cell_volume(&index, &x, c).to_bits()))
            .collect()
    };
    let (before, sides_before) = (volumes(mesh), side_counts(mesh));
    let vertices = mesh.vertex_count();

    let extrusion = extrude_boundary_cell(mesh, cell).unwrap();
    check_after_operation(mesh, euler).unwrap();
    assert!(mesh.cell(cell).is_none());
    let expected: Vec<(CellHandle, u64)> =
        before.iter().copied().filter(|&(c, _)| c != cell).collect();
    assert_eq!(
        volumes(mesh),
        expected,
        "every other volume bitwise unchanged"
    );
    let sides_expected: Vec<(CellHandle, usize)> = sides_before
        .iter()
        .copied()
        .filter(|&(c, _)| c != cell)
        .collect();
    assert_eq!(side_counts(mesh), sides_expected);
    let own = extrusion.removed_vertices.len();
    assert!(
        own >= 1 && extrusion.neighbours.len() + own + 1 == 6,
        "a hexagon on one boundary arc"
    );
    assert_eq!(mesh.vertex_count(), vertices - 2 * own);
    assert!(extrusion
        .neighbours
        .iter()
        .all(|n| boundary_cells(mesh).contains(n)));
}
