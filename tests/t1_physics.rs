//! The shipped T1 scene (`scenes/plate_t1.ron`): T1 transitions heal the plate's topological
//! defects and lower its relaxed energy to that of the defect-free plate (issue 11, criterion
//! 4), and its VTK frames keep cell counts and stable `cell_id`s across the T1s (criterion 6).

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

use common::*;

const SCENE: &str = include_str!("../scenes/plate_t1.ron");

/// `text` with `from` replaced by `to`, which must occur.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the scene has no `{from}`");
    text.replace(from, to)
}

/// Runs a scene text; its summary.
fn run_scene(dir: &Path, name: &str, text: &str) -> serde_json::Value {
    let path = write_scene(dir, &format!("{name}.ron"), text);
    let out = dir.join(name);
    let o = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    summary(&out)
}

fn t1_count(summary: &serde_json::Value) -> u64 {
    summary["events"]["t1"]["count"].as_u64().unwrap_or(0)
}

/// With T1s the 4 defects heal, one T1 each, and the plate relaxes to the energy of the
/// defect-free plate (the honeycomb is the ground state; both runs converge to a force of
/// 1e-6, so their energies agree to O(1e-12) relative, asserted to 1e-9); with T1s off the
/// defects stay and the energy is higher.
#[test]
fn t1s_heal_the_defects_and_lower_the_relaxed_energy_to_the_lattice() {
    let dir = tempfile::tempdir().unwrap();
    let on = run_scene(dir.path(), "on", SCENE);
    let off = run_scene(
        dir.path(),
        "off",
        &edit(
            SCENE,
            r#"modifiers: [(name: "t1_transitions", params: (threshold: 0.05, length: "both"))],"#,
            "modifiers: [],",
        ),
    );
    let lattice = run_scene(
        dir.path(),
        "lattice",
        &edit(SCENE, "defects: 4", "defects: 0"),
    );
    let energy = |s: &serde_json::Value| s["energy"].as_f64().unwrap();
    let (e_on, e_off, e_lattice) = (energy(&on), energy(&off), energy(&lattice));
    eprintln!(
        "plate_t1: E with T1s {e_on:.12} ({} T1s), without {e_off:.12} (converged: {}), \
         defect-free {e_lattice:.12}",
        t1_count(&on),
        off["converged"]
    );
    assert_eq!(on["converged"], true);
    assert_eq!(lattice["converged"], true);
    assert_eq!(t1_count(&on), 4, "one T1 heals each defect");
    assert_eq!(t1_count(&off), 0);
    assert_eq!(t1_count(&lattice), 0, "nothing to heal");
    assert!(e_on < e_off, "E with T1s {e_on} vs without {e_off}");
    assert!(
        (e_on - e_lattice).abs() < 1e-9 * e_lattice,
        "{e_on} vs the defect-free plate's {e_lattice}"
    );
    for s in [&on, &off] {
        assert!(s["max_volume_error"].as_f64().unwrap() < 1e-10);
    }
}

fn vtk_python() -> Option<String> {
    match std::env::var("EPIVM_VTK_PYTHON") {
        Ok(p) => Some(p),
        Err(_) if std::env::var("CI").is_ok() => panic!("CI must set EPIVM_VTK_PYTHON"),
        Err(_) => {
            eprintln!("note: EPIVM_VTK_PYTHON unset, skipping the VTK reader check");
            None
        }
    }
}

/// One frame as VTK reads it: per stable id, the cell centroid and its neighbours' ids.
struct FrameCells {
    step: usize,
    centroids: BTreeMap<i64, [f64; 3]>,
    contacts: BTreeSet<(i64, i64)>,
}

fn frame_cells(dataset: &serde_json::Value, step: usize) -> FrameCells {
    let arrays = dataset["cell_data"].as_array().unwrap();
    let ids: Vec<i64> = (arrays.iter().find(|a| a["name"] == "cell_id").unwrap()["values"])
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as i64)
        .collect();
    let points: Vec<[f64; 3]> = dataset["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = p.as_array().unwrap();
            [0, 1, 2].map(|k| p[k].as_f64().unwrap())
        })
        .collect();
    let mut centroids = BTreeMap::new();
    let mut owners: BTreeMap<Vec<u64>, Vec<i64>> = BTreeMap::new();
    for (cell, &id) in dataset["cells"].as_array().unwrap().iter().zip(&ids) {
        let mut vertices = BTreeSet::new();
        for face in cell["faces"].as_array().unwrap() {
            let mut face: Vec<u64> = (face.as_array().unwrap().iter())
                .map(|v| v.as_u64().unwrap())
                .collect();
            vertices.extend(face.iter().copied());
            face.sort_unstable();
            owners.entry(face).or_default().push(id);
        }
        let n = vertices.len() as f64;
        let c = vertices.iter().fold([0.0; 3], |c, &v| {
            [0, 1, 2].map(|k| c[k] + points[v as usize][k] / n)
        });
        assert!(centroids.insert(id, c).is_none(), "cell_id {id} twice");
    }
    let contacts = owners
        .values()
        .filter(|cells| cells.len() == 2)
        .map(|c| (c[0].min(c[1]), c[0].max(c[1])))
        .collect();
    FrameCells {
        step,
        centroids,
        contacts,
    }
}

/// Frames written every step across the T1s open in VTK with the summary's cell count; every
/// frame has the same set of `cell_id`s; each id's cell in one frame is the nearest cell to
/// where that id was in the frame before (ids follow cells, not dense slots); and the contacts
/// between ids change between two frames exactly by the T1s performed between them (one contact
/// lost and one gained each).
#[test]
fn frames_across_t1s_keep_cell_counts_and_stable_cell_ids_in_vtk() {
    let dir = tempfile::tempdir().unwrap();
    let scene = edit(
        &edit(SCENE, "max_steps: 3000", "max_steps: 5"),
        "(name: \"vtk\", every: 100)",
        "(name: \"vtk\", every: 1)",
    );
    let summary = run_scene(dir.path(), "frames", &scene);
    let t1_steps: Vec<usize> = (summary["events"]["t1"]["steps"].as_array())
        .expect("T1s in the first steps")
        .iter()
        .map(|s| s.as_u64().unwrap() as usize)
        .collect();
    assert!(!t1_steps.is_empty() && t1_steps.iter().all(|&s| s < 5));
    let Some(python) = vtk_python() else { return };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/check_vtk.py");
    let out = Command::new(python)
        .arg(script)
        .arg(dir.path().join("frames/tissue.pvd"))
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pvd: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cells = summary["cells"].as_u64().unwrap() as usize;
    let frames: Vec<FrameCells> = pvd["datasets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            let dataset = &d["dataset"];
            assert_eq!(dataset["vtk_messages"].as_array().unwrap().len(), 0);
            assert_eq!(dataset["number_of_cells"].as_u64().unwrap() as usize, cells);
            let file = d["file"].as_str().unwrap();
            let step = file
                .trim_start_matches("tissue_")
                .trim_end_matches(".vtu")
                .parse()
                .unwrap();
            frame_cells(dataset, step)
        })
        .collect();
    assert_eq!(frames.len(), 6, "steps 0..=5");
    let ids: BTreeSet<i64> = frames[0].centroids.keys().copied().collect();
    assert_eq!(ids, (0..cells as i64).collect());
    let mut changed = 0;
    for pair in frames.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        assert_eq!(
            after.centroids.keys().copied().collect::<BTreeSet<_>>(),
            ids
        );
        for (id, c) in &before.centroids {
            let distance = |p: &[f64; 3]| (0..3).map(|k| (p[k] - c[k]).powi(2)).sum::<f64>();
            let nearest = (after.centroids.iter())
                .min_by(|a, b| distance(a.1).total_cmp(&distance(b.1)))
                .unwrap()
                .0;
            assert_eq!(nearest, id, "step {}: cell_id {id} jumped", after.step);
        }
        let t1s = (t1_steps.iter())
            .filter(|&&s| before.step < s && s <= after.step)
            .count();
        let lost = before.contacts.difference(&after.contacts).count();
        let gained = after.contacts.difference(&before.contacts).count();
        assert_eq!((lost, gained), (t1s, t1s), "step {}", after.step);
        changed += lost;
    }
    assert_eq!(changed, t1_steps.len(), "every T1 shows in the frames");
}
