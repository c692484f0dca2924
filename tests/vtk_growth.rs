//! A growth run's `.pvd` (frames whose cell counts grow by division) opens in VTK's own reader
//! (`scripts/check_vtk.py`, `EPIVM_VTK_PYTHON`; reported as ignored when unset), and
//! its frames carry stable `cell_id`s and `parent_id`s: a cell keeps its id and parent from frame
//! to frame, a cell that divided is gone, and each new cell's parent is one of them.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::{read_with_vtk, vtk_python};
use epivm_boundary_conditions as _;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_plugins as _;
use epivm_writers as _;

/// `cell_id → parent_id` of one dataset (−1: an original cell).
fn lineage(dataset: &serde_json::Value) -> BTreeMap<i64, i64> {
    let arrays = dataset["cell_data"].as_array().unwrap();
    let column = |name: &str| -> Vec<i64> {
        let array = arrays.iter().find(|a| a["name"] == name).unwrap();
        let values = array["values"].as_array().unwrap();
        values.iter().map(|v| v.as_f64().unwrap() as i64).collect()
    };
    column("cell_id")
        .into_iter()
        .zip(column("parent_id"))
        .collect()
}

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn growth_frames_open_in_vtk_with_stable_ids_and_parents() {
    let text = r#"Scene(
        name: "vtk_growth",
        seed: 2,
        generator: (name: "hex_plate", params: (nx: 3, ny: 3, noise: 0.02)),
        forces: [(name: "surface_tension")],
        constraints: [(name: "volume_constraint")],
        boundary_conditions: [(name: "orthogonal_boundary")],
        modifiers: [
            (name: "cell_division", params: (volume: 2.0)),
            (name: "growth", params: (law: "exponential", rate: 1.0, rate_noise: 0.3)),
        ],
        solver: (name: "overdamped_euler", params: (dt: 0.05), stop: (max_steps: 100)),
        writers: [(name: "vtk", every: 10)],
    )"#;
    let dir = tempfile::tempdir().unwrap();
    let mut simulation = Simulation::build(Scene::from_ron(text, "test").unwrap()).unwrap();
    let outcome = simulation.run(dir.path(), |_| {}).unwrap();
    assert!(outcome.diagnosis.is_none());
    let pvd = read_with_vtk(&vtk_python(), &dir.path().join("tissue.pvd"));
    let datasets = pvd["datasets"].as_array().unwrap();
    let frames: Vec<BTreeMap<i64, i64>> = datasets
        .iter()
        .map(|d| {
            let messages = d["dataset"]["vtk_messages"].as_array().unwrap();
            assert!(messages.is_empty(), "{messages:?}");
            lineage(&d["dataset"])
        })
        .collect();
    assert!(frames.len() >= 10, "{} frames", frames.len());
    assert_eq!(frames[0].len(), 9);
    assert!(frames.last().unwrap().len() > 9, "cells divided");
    let mut grew = 0;
    for pair in frames.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        let gone: BTreeSet<i64> = (before.keys())
            .filter(|id| !after.contains_key(id))
            .copied()
            .collect();
        let newest = before.keys().max().unwrap();
        for (id, parent) in after {
            match before.get(id) {
                Some(p) => assert_eq!(p, parent, "cell {id} changed parent"),
                // New since the last frame: its mother divided in between, or was herself born
                // after the last frame (ids only grow) and divided in between.
                None => assert!(
                    gone.contains(parent) || parent > newest,
                    "cell {id}'s parent {parent} did not divide"
                ),
            }
        }
        grew += usize::from(after.len() > before.len());
    }
    assert!(grew >= 2, "cell counts changed between frames {grew} times");
}
