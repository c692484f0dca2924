//! Tests of `collapse_detector`.

use super::*;
use crate::generators::hex_plate::HexPlate;

/// The detector's parameters as a scene file gives them.
fn parse(params: &str) -> Result<CollapseParams, ConfigError> {
    let text = format!(
        r#"Scene(name: "t", generator: (name: "g"), solver: (name: "s"),
           modifiers: [(name: "collapse_detector", params: {params})])"#
    );
    let scene = epivm_core::scene::Scene::from_ron(&text, "t").unwrap();
    scene.modifiers[0].params("modifiers[0]").parse()
}

#[test]
fn regression_the_scene_can_choose_the_action_by_name() {
    assert_eq!(
        parse(r#"(action: "stop")"#).unwrap().action,
        CollapseAction::Stop
    );
    assert_eq!(parse("()").unwrap().action, CollapseAction::Continue);
    let unknown = parse(r#"(action: "halt")"#).unwrap_err();
    assert_eq!(unknown.field, "modifiers[0].params.action");
    assert!(
        unknown.message.contains("expected continue | stop"),
        "{unknown}"
    );
    // A bare identifier loses its name in RON's untyped values: the error says what to write.
    let bare = parse("(action: stop)").unwrap_err();
    assert!(bare.message.contains(r#"action: "stop""#), "{bare}");
}

fn context<'a>(
    population: &'a Population,
    index: &'a MeshIndex,
    x: &'a [Vector3<f64>],
    step: usize,
) -> StepContext<'a> {
    StepContext {
        step,
        time: 0.0,
        population,
        index,
        positions: x,
    }
}

/// `x` with cell `c`'s apical face shrunk towards its vertex mean by `factor` (area × factor²).
fn squeeze_apical_face(
    index: &MeshIndex,
    x: &[Vector3<f64>],
    c: usize,
    factor: f64,
) -> Vec<Vector3<f64>> {
    let (f, _) = index.cell_face_of_kind(c, FaceKind::Apical).unwrap();
    let ids = index.face_vertices(f);
    let centre: Vector3<f64> =
        ids.iter().map(|&v| x[v as usize]).sum::<Vector3<f64>>() / ids.len() as f64;
    let mut y = x.to_vec();
    for &v in ids {
        y[v as usize] = centre + (x[v as usize] - centre) * factor;
    }
    y
}

#[test]
fn regression_a_cell_with_a_short_edge_still_records_its_membrane_collapse() {
    // Before: one flag per cell, so the first event hid the others, and the edge scale
    // included the (long) lateral edges.
    let population = HexPlate::new(3, 3, 1.0).generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut detector = CollapseDetector::new(CollapseParams::default());
    detector
        .after_step(&context(&population, &index, &x, 1))
        .unwrap();
    // The regular plate's in-sheet edges all have length s_min = (2/(9G))^(1/3), G = 2.
    let s_min = (2.0f64 / 18.0).cbrt();
    assert!(
        (detector.min_edge.unwrap() - 0.05 * s_min).abs() < 1e-12,
        "{:?}",
        detector.min_edge
    );
    let y = squeeze_apical_face(&index, &x, 4, 0.02);
    detector
        .after_step(&context(&population, &index, &y, 2))
        .unwrap();
    for name in ["membrane_collapse", "short_edge"] {
        let event = detector.events.iter().find(|e| e.name == name);
        assert!(
            event.is_some_and(|e| e.cells.contains(&4)),
            "{name}: {:?}",
            detector.events
        );
    }
}

#[test]
fn squeezing_one_apical_face_raises_a_collapse_event_and_can_stop() {
    let population = HexPlate::new(3, 3, 1.0).generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut detector = CollapseDetector::new(CollapseParams {
        action: CollapseAction::Stop,
        ..Default::default()
    });
    assert!(detector
        .after_step(&context(&population, &index, &x, 1))
        .is_ok());
    // Shrink cell 4's apical face towards its centroid: area × 0.01.
    let y = squeeze_apical_face(&index, &x, 4, 0.1);
    let stopped = detector.after_step(&context(&population, &index, &y, 2));
    assert!(
        matches!(stopped, Err(Diagnosis::Stopped { .. })),
        "{stopped:?}"
    );
    let membrane = detector
        .events
        .iter()
        .find(|e| e.name == "membrane_collapse")
        .unwrap();
    assert!(membrane.cells.contains(&4) && membrane.step == 2);
    // The smallest apical fraction is cell 4's: its face scaled by 0.1 about the centroid,
    // area × 0.01 (exact for the planar regular hexagon).
    assert!(
        (detector.min_fractions[0] - 0.01).abs() < 1e-12,
        "{:?}",
        detector.min_fractions
    );
    assert!((detector.min_fractions[1] - 1.0).abs() < 1e-12);
    let CellValues::Scalar(flags) = &detector.cell_data(&context(&population, &index, &y, 2))[0].1
    else {
        panic!()
    };
    assert_eq!(flags[4], 1.0);
}

/// Regression: the detector kept dense-index data and restarted when the cell count changed,
/// so after a topology change it compared cells with other cells' areas and reported dense
/// indices. Now a cell keeps its reference areas and is reported by its stable id.
#[test]
fn regression_cells_keep_their_data_and_ids_through_a_topology_change() {
    let mut population = HexPlate {
        noise: 0.1,
        ..HexPlate::new(3, 3, 1.0)
    }
    .generate(4)
    .unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut detector = CollapseDetector::new(CollapseParams::default());
    detector
        .after_step(&context(&population, &index, &x, 1))
        .unwrap();
    // Removing cell 0 renumbers the dense index: stable id 4 is now dense cell 3.
    population.mesh.remove_cell(index.cell_handles[0]);
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let id = population.lineage.record(index.cell_handles[3]).unwrap().id;
    assert_eq!(id, 4);
    detector
        .after_step(&context(&population, &index, &x, 2))
        .unwrap();
    assert_eq!(
        detector.min_fractions,
        [1.0, 1.0],
        "each cell against its own areas"
    );
    let y = squeeze_apical_face(&index, &x, 3, 0.1);
    detector
        .after_step(&context(&population, &index, &y, 3))
        .unwrap();
    let membrane = &detector.events[0];
    assert_eq!(
        (membrane.name, membrane.cells.clone()),
        ("membrane_collapse", vec![4])
    );
    let CellValues::Scalar(flags) = &detector.cell_data(&context(&population, &index, &y, 3))[0].1
    else {
        panic!()
    };
    assert_eq!(flags[3], 1.0);
    assert_eq!(flags.iter().sum::<f64>(), 1.0);
}
