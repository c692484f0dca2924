//! The T1 transition on plates and Caspar–Klug shells: involution (a T1 on the new edge restores
//! the cell-contact graph exactly), volumes exact across the event, energy continuity as the
//! edge length goes to zero, and refusals that leave the mesh untouched.

mod t1_support;

use epivm_core::mesh::{
    check_after_operation, euler_characteristic, t1_transition, CellHandle, Mesh, MeshKind,
    T1Lengths, T1Refusal, VertexHandle,
};
use epivm_core::prelude::*;
use t1_support::*;

/// An interior apical edge whose two cells and two end cells have the given side counts
/// (`None`: any), the first in handle order.
fn find_edge(
    mesh: &Mesh,
    pair_sides: [usize; 2],
    all_hexagons_around: bool,
) -> (VertexHandle, VertexHandle) {
    apical_edges(mesh)
        .into_iter()
        .find(|&(a, b)| {
            let Some([x, y]) = edge_cells(mesh, a, b) else {
                return false;
            };
            let mut s = [sides(mesh, x), sides(mesh, y)];
            s.sort_unstable();
            let around: Vec<CellHandle> =
                [a, b].iter().flat_map(|&v| mesh.vertex_cells(v)).collect();
            s == pair_sides
                && [a, b].iter().all(|&v| mesh.vertex_cells(v).len() == 3)
                && (!all_hexagons_around || around.iter().all(|&c| sides(mesh, c) == 6))
        })
        .expect("such an edge exists")
}

/// T1 on p–q, then on the new edge: the first swaps exactly one contact, the second restores
/// the original contact graph and side counts.
fn assert_involution(population: &mut Population, p: VertexHandle, q: VertexHandle) {
    let mesh = &mut population.mesh;
    let euler = euler_characteristic(mesh);
    let before = contacts(mesh);
    let cells: Vec<CellHandle> = mesh.cells().map(|(c, _)| c).collect();
    let sides_before: Vec<usize> = cells.iter().map(|&c| sides(mesh, c)).collect();
    let lengths = T1Lengths::both(0.5 * length(mesh, p, q));

    let first = t1_transition(mesh, p, q, lengths).unwrap();
    check_after_operation(mesh, euler).unwrap();
    let [a, b] = first.lost;
    let [c, d] = first.gained;
    let mut expected = before.clone();
    assert!(
        expected.remove(&(a.min(b), a.max(b))),
        "A and B were neighbours"
    );
    assert!(expected.insert((c.min(d), c.max(d))), "C and D were not");
    assert_eq!(contacts(mesh), expected);
    for (cell, change) in [(a, -1), (b, -1), (c, 1), (d, 1)] {
        let i = cells.iter().position(|&x| x == cell).unwrap();
        assert_eq!(sides(mesh, cell) as i64, sides_before[i] as i64 + change);
    }

    let (p2, q2) = first.edge;
    let second = t1_transition(mesh, p2, q2, lengths).unwrap();
    check_after_operation(mesh, euler).unwrap();
    let set = |[x, y]: [CellHandle; 2]| (x.min(y), x.max(y));
    assert_eq!(set(second.lost), set(first.gained));
    assert_eq!(set(second.gained), set(first.lost));
    assert_eq!(
        contacts(mesh),
        before,
        "the contact graph is restored exactly"
    );
    let sides_after: Vec<usize> = cells.iter().map(|&c| sides(mesh, c)).collect();
    assert_eq!(sides_after, sides_before);
}

#[test]
fn t1_twice_restores_the_contact_graph_on_a_plate() {
    let mut population = plate(6, 6, 1.0, 0.05, 1);
    let (p, q) = find_edge(&population.mesh, [6, 6], true);
    assert_involution(&mut population, p, q);
}

#[test]
fn t1_twice_restores_the_contact_graph_on_a_5_0_shell_at_a_hexagon_pair_and_a_pentagon() {
    let mut population = shell(5, 0);
    assert_eq!(euler_characteristic(&population.mesh), 2);
    let (p, q) = find_edge(&population.mesh, [6, 6], true);
    assert_involution(&mut population, p, q);
    let (p, q) = find_edge(&population.mesh, [5, 6], false);
    assert_involution(&mut population, p, q);
}

/// Volumes at target to 1e-10 after `restore`, before and after a T1 of new length `new`·s.
fn assert_volumes_exact_across_t1(mut population: Population, new: f64) -> (f64, f64) {
    let before = restore_in_place(&mut population);
    let (p, q) = find_edge(&population.mesh, [6, 6], true);
    let s = length(&population.mesh, p, q);
    t1_transition(&mut population.mesh, p, q, T1Lengths::both(new * s)).unwrap();
    let after = restore_in_place(&mut population);
    assert!(before < 1e-10 && after < 1e-10, "{before:.2e} {after:.2e}");
    (before, after)
}

#[test]
fn volumes_are_exact_after_restore_across_a_t1() {
    let plate = assert_volumes_exact_across_t1(plate(8, 8, 1.0, 0.1, 2), 0.5);
    let shell = assert_volumes_exact_across_t1(shell(5, 0), 0.5);
    eprintln!(
        "max |V - 1| before/after a T1: plate {:.2e} / {:.2e}, (5,0) shell {:.2e} / {:.2e}",
        plate.0, plate.1, shell.0, shell.1
    );
}

/// Moves p, q and their twins along the edge to `length` apart about the same midpoints.
fn shorten(mesh: &mut Mesh, p: VertexHandle, q: VertexHandle, length: f64) {
    let (pb, qb) = (twin(mesh, p), twin(mesh, q));
    for (u, v) in [(p, q), (pb, qb)] {
        let (xu, xv) = (
            mesh.vertex(u).unwrap().position,
            mesh.vertex(v).unwrap().position,
        );
        let (mid, half) = (0.5 * (xu + xv), 0.5 * length * (xv - xu).normalize());
        mesh.set_position(u, mid - half);
        mesh.set_position(v, mid + half);
    }
}

/// E is continuous across a T1 whose edge (old and new) has length ε → 0.
///
/// Faces are triangulated around their passive centroid, the plain mean of their vertices, and
/// a T1 removes a vertex from A and B and adds one to C and D: their centroids jump by O(s/n)
/// even as ε → 0. For a planar face the fan area and the volume term do not depend on the fan
/// point, so E is continuous; for a non-planar face they do, and E jumps by O(non-planarity ·
/// s/n) whatever ε. The test therefore uses the unperturbed flat plate, whose apical, basal and
/// lateral faces stay planar when an edge and its twin are shortened in place (the jump on a
/// plate with 5 % noise is printed for the record). Volumes are not restored before the event
/// (restoring moves vertices out of plane); they are restored exactly after it.
#[test]
fn a_t1_on_a_vanishing_edge_leaves_the_energy_continuous() {
    let epsilon = 1e-10;
    let mut relative = Vec::new();
    for noise in [0.0, 0.05] {
        let mut population = plate(6, 6, 1.0, noise, 4);
        let (p, q) = find_edge(&population.mesh, [6, 6], true);
        shorten(&mut population.mesh, p, q, epsilon);
        let (system_before, x) = system(&population);
        let before = system_before.energy(&x);
        t1_transition(&mut population.mesh, p, q, T1Lengths::both(epsilon)).unwrap();
        let (mut system_after, mut x) = system(&population);
        let after = system_after.energy(&x);
        relative.push((after - before).abs() / before.abs());
        system_after.restore(&mut x, 0).unwrap();
        assert!(max_volume_error(&system_after, &x) < 1e-10);
    }
    eprintln!(
        "T1 on an edge of length {epsilon:e}: relative energy change {:.2e} on the flat plate, \
         {:.2e} with 5 % noise (non-planar faces)",
        relative[0], relative[1]
    );
    assert!(
        relative[0] < 1e-9,
        "relative energy change {:.2e}",
        relative[0]
    );
}

#[test]
fn refused_t1s_name_the_reason_and_change_nothing() {
    let mut population = plate(4, 4, 1.0, 0.0, 0);
    let mesh = &mut population.mesh;
    let lengths = T1Lengths::both(0.1);
    let edges = apical_edges(mesh);
    let boundary = edges
        .iter()
        .find(|&&(a, b)| edge_cells(mesh, a, b).is_none())
        .unwrap();
    let touching = edges
        .iter()
        .find(|&&(a, b)| {
            edge_cells(mesh, a, b).is_some()
                && (mesh.vertex_cells(a).len() < 3 || mesh.vertex_cells(b).len() < 3)
        })
        .unwrap();
    let version = mesh.topology_version();
    let graph = contacts(mesh);
    let refuse = |mesh: &mut Mesh, (a, b): (VertexHandle, VertexHandle), l| {
        t1_transition(mesh, a, b, l).unwrap_err()
    };
    assert_eq!(refuse(mesh, *boundary, lengths), T1Refusal::BoundaryEdge);
    assert_eq!(
        refuse(mesh, *touching, lengths),
        T1Refusal::BoundaryVertex { cells: 2 }
    );
    let interior = find_edge(mesh, [6, 6], false);
    assert_eq!(
        refuse(mesh, interior, T1Lengths::both(0.0)),
        T1Refusal::BadLength(0.0)
    );
    let basal = (twin(mesh, interior.0), twin(mesh, interior.1));
    assert_eq!(refuse(mesh, basal, lengths), T1Refusal::NotAnApicalEdge);
    assert_eq!(mesh.topology_version(), version);
    assert_eq!(contacts(mesh), graph);

    // A cell loses a side per T1 on one of its edges; at 3 sides the next one is refused.
    let mut population = plate(8, 8, 1.0, 0.0, 0);
    let mesh = &mut population.mesh;
    let cell = mesh.cells().nth(8 * 4 + 4).unwrap().0;
    let mut too_few = None;
    'shrink: loop {
        let edges: Vec<_> = apical_edges(mesh)
            .into_iter()
            .filter(|&(a, b)| edge_cells(mesh, a, b).is_some_and(|cells| cells.contains(&cell)))
            .collect();
        for (a, b) in edges {
            match t1_transition(mesh, a, b, lengths) {
                Ok(_) => continue 'shrink,
                Err(refusal @ T1Refusal::TooFewSides { .. }) => too_few = Some(refusal),
                Err(_) => {}
            }
        }
        break;
    }
    assert_eq!(sides(mesh, cell), 3);
    let refusal = too_few.expect("a T1 on the triangle's edge is refused");
    assert_eq!(refusal, T1Refusal::TooFewSides { cell, sides: 3 });
    assert!(refusal.to_string().contains("would be left with 2"));

    let mut surface = Mesh::with_kind(MeshKind::Surface);
    let a = surface.add_vertex(Vector3::zeros(), Side::Apical);
    let b = surface.add_vertex(Vector3::x(), Side::Apical);
    assert_eq!(
        t1_transition(&mut surface, a, b, lengths),
        Err(T1Refusal::NotMonolayer)
    );
}
