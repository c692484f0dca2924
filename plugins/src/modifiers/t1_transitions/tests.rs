//! Tests of `t1_transitions`: swaps and refusals reported once, the free-boundary option, the
//! parameters' errors.

use super::*;
use crate::generators::hex_plate::HexPlate;

/// Moves both ends of apical edge p–q and of its twin to `length` apart about their midpoints.
fn shorten(x: &mut [Vector3<f64>], index: &MeshIndex, p: usize, q: usize, length: f64) {
    for (a, b) in [
        (p, q),
        (index.vertex_twin[p] as usize, index.vertex_twin[q] as usize),
    ] {
        let (mid, half) = (
            0.5 * (x[a] + x[b]),
            0.5 * length * (x[b] - x[a]).normalize(),
        );
        x[a] = mid - half;
        x[b] = mid + half;
    }
}

/// A short interior edge is swapped (one `t1` event, topology and positions changed); a short
/// boundary edge is refused, reported once and not again while it stays refused; nothing
/// short changes nothing.
#[test]
fn short_edges_are_swapped_and_refusals_reported_once() {
    let mut population = HexPlate::new(4, 4, 1.0).generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let mut x = index.gather_positions(&population.mesh);
    let mut t1 = T1Transitions::new(0.05, 0.075, LengthMeasure::Both);
    let run = |t1: &mut T1Transitions, population: &mut Population, x: &[Vector3<f64>]| {
        let mut context = PopulationContext::new(1, 0.0, population, &index, x, false);
        t1.update_population(&mut context).unwrap()
    };
    assert_eq!(run(&mut t1, &mut population, &x), Changes::none());

    let mesh = &population.mesh;
    let edge = |interior: bool| {
        (0..index.face_count())
            .filter(|&f| index.face_kind[f] == FaceKind::Lateral)
            .filter(|&f| (index.face_cell_count(f) == 2) == interior)
            .find_map(|f| {
                let ends: Vec<usize> = index
                    .face_vertices(f)
                    .iter()
                    .map(|&v| v as usize)
                    .filter(|&v| index.vertex_side[v] == Side::Apical)
                    .collect();
                let trivalent = ends
                    .iter()
                    .all(|&v| mesh.vertex_cells(index.vertex_handles[v]).len() == 3);
                (trivalent || !interior).then(|| (ends[0], ends[1]))
            })
            .unwrap()
    };
    let (inner, boundary) = (edge(true), edge(false));
    shorten(&mut x, &index, inner.0, inner.1, 0.01);
    shorten(&mut x, &index, boundary.0, boundary.1, 0.01);
    let changes = run(&mut t1, &mut population, &x);
    assert!(changes.topology && changes.positions);
    let mut events = changes.events.clone();
    events.sort();
    assert_eq!(events, ["t1", "t1_refused"]);
    assert_eq!(t1.performed(), 1);
    let swapped = MeshIndex::build(&population.mesh);
    let (p, q) = (index.vertex_handles[inner.0], index.vertex_handles[inner.1]);
    let new = (population.mesh.vertex(p).unwrap().position
        - population.mesh.vertex(q).unwrap().position)
        .norm();
    assert!((new - 0.075).abs() < 1e-12, "new edge length {new}");
    assert_ne!(swapped.topology_version, index.topology_version);

    // The boundary edge is still short and refused: no new event.
    let mut again = population.clone();
    let y = swapped.gather_positions(&again.mesh);
    let mut context = PopulationContext::new(2, 0.0, &mut again, &swapped, &y, true);
    let changes = t1.update_population(&mut context).unwrap();
    assert!(changes.events.is_empty() && !changes.topology);
    let mut summary = Summary::default();
    let context = StepContext {
        step: 2,
        time: 0.0,
        population: &again,
        index: &swapped,
        positions: &y,
    };
    t1.at_end(&context, &mut summary);
    assert_eq!(summary.observables["t1_performed"], 1);
    assert_eq!(summary.observables["t1_refused_boundary_edge"], 1);
}

/// With `free_boundary: "rearrange"`, a short boundary edge with an end in one cell is
/// merged and a short interior edge with an end on the boundary gets a free-boundary T1 (one
/// event each, counted in the summary), where the default refuses both.
#[test]
fn short_edges_at_the_free_boundary_are_rearranged_when_asked() {
    let population = HexPlate::new(4, 4, 1.0).generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let mesh = &population.mesh;
    let cells = |v: usize| mesh.vertex_cells(index.vertex_handles[v]);
    let apical_ends = |f: usize| -> (usize, usize) {
        let ends: Vec<usize> = (index.face_vertices(f).iter())
            .map(|&v| v as usize)
            .filter(|&v| index.vertex_side[v] == Side::Apical)
            .collect();
        (ends[0], ends[1])
    };
    let laterals = (0..index.face_count()).filter(|&f| index.face_kind[f] == FaceKind::Lateral);
    let corner = (laterals.clone())
        .filter(|&f| index.face_cell_count(f) == 1)
        .map(apical_ends)
        .find(|&(p, q)| cells(p).len().min(cells(q).len()) == 1)
        .unwrap();
    let near: Vec<CellHandle> = [corner.0, corner.1]
        .iter()
        .flat_map(|&v| cells(v))
        .collect();
    let touching = laterals
        .filter(|&f| index.face_cell_count(f) == 2)
        .map(apical_ends)
        .find(|&(p, q)| {
            let mut n = [cells(p).len(), cells(q).len()];
            n.sort_unstable();
            let around: Vec<CellHandle> = [p, q].iter().flat_map(|&v| cells(v)).collect();
            n == [2, 3] && around.iter().all(|c| !near.contains(c))
        })
        .unwrap();
    let mut x = index.gather_positions(mesh);
    for (p, q) in [corner, touching] {
        shorten(&mut x, &index, p, q, 0.01);
    }
    let run = |free_boundary: FreeBoundary| {
        let mut population = population.clone();
        let mut t1 =
            T1Transitions::new(0.05, 0.075, LengthMeasure::Both).with_free_boundary(free_boundary);
        let mut context = PopulationContext::new(1, 0.0, &mut population, &index, &x, false);
        let mut events = t1.update_population(&mut context).unwrap().events;
        events.sort();
        let y = MeshIndex::build(&population.mesh).gather_positions(&population.mesh);
        let swapped = MeshIndex::build(&population.mesh);
        let context = StepContext {
            step: 1,
            time: 0.0,
            population: &population,
            index: &swapped,
            positions: &y,
        };
        let mut summary = Summary::default();
        t1.at_end(&context, &mut summary);
        (events, summary.observables, population.mesh.vertex_count())
    };
    let (events, observables, vertices) = run(FreeBoundary::Rearrange);
    assert_eq!(events, ["boundary_merge", "t1_boundary"]);
    assert_eq!(observables["t1_boundary_performed"], 1);
    assert_eq!(observables["boundary_merges"], 1);
    assert_eq!(observables["t1_performed"], 0);
    assert_eq!(
        vertices,
        population.mesh.vertex_count() - 2,
        "the merge removed a pair"
    );
    let (events, observables, _) = run(FreeBoundary::Refuse);
    assert_eq!(events, ["t1_refused", "t1_refused"]);
    assert!(!observables.contains_key("t1_boundary_performed"));
}

#[test]
fn a_new_edge_not_longer_than_the_threshold_is_refused_naming_the_field() {
    let params = |text: &str| Params::new(ron::from_str(text).unwrap(), "modifiers[0].params");
    let build = |p: &Params| {
        epivm_core::registry::build::<dyn Modifier>("t1_transitions", p, "modifiers[0].name")
    };
    let error = build(&params("(threshold: 0.1, rearrangement_ratio: 0.9)"))
        .err()
        .unwrap();
    assert!(error.to_string().contains("rearrangement_ratio"), "{error}");
    let error = build(&params("(threshold: 0.1, new_length: 0.05)"))
        .err()
        .unwrap();
    assert!(error.to_string().contains("new_length"), "{error}");
    let error = build(&params("(length: \"sideways\")")).err().unwrap();
    assert!(error.to_string().contains("length"), "{error}");
    assert!(build(&params("(threshold: 0.1)")).is_ok());
}
