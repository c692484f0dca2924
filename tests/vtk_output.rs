//! VTK's own reader (the `vtk` Python package) reads epivm's output completely: the same
//! polyhedra, the same volumes, every cell-data array in 64-bit floats.
//!
//! Needs `EPIVM_VTK_PYTHON` pointing at a Python with `vtk` (`.ci/run` sets it up); outside CI
//! the test is skipped with a note when it is missing.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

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

fn read_with_vtk(python: &str, file: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/check_vtk.py");
    let out = Command::new(python)
        .arg(script)
        .arg(file)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

const ARRAYS: [(&str, &str); 12] = [
    ("cell_id", "int"),
    ("parent_id", "int"),
    ("generation", "int"),
    ("sides", "int"),
    ("volume", "double"),
    ("apical_area", "double"),
    ("basal_area", "double"),
    ("height", "double"),
    ("gamma_apical", "double"),
    ("gamma_basal", "double"),
    ("gamma_lateral", "double"),
    ("target_volume", "double"),
];

fn check_dataset(dataset: &serde_json::Value, cells: usize) {
    assert_eq!(
        dataset["vtk_messages"].as_array().unwrap().len(),
        0,
        "{}",
        dataset["vtk_messages"]
    );
    assert_eq!(dataset["number_of_cells"].as_u64().unwrap() as usize, cells);
    assert_eq!(dataset["points_data_type"], "double");
    let arrays = dataset["cell_data"].as_array().unwrap();
    let array = |name: &str| {
        arrays
            .iter()
            .find(|a| a["name"] == name)
            .unwrap_or_else(|| panic!("array {name} missing"))
    };
    for (name, kind) in ARRAYS {
        assert_eq!(array(name)["data_type"], kind, "{name}");
    }
    let epivm_volumes = array("volume")["values"].as_array().unwrap();
    for (cell, ours) in dataset["cells"]
        .as_array()
        .unwrap()
        .iter()
        .zip(epivm_volumes)
    {
        assert_eq!(cell["type"], 42, "VTK_POLYHEDRON");
        let faces = cell["faces"].as_array().unwrap();
        assert_eq!(
            cell["outward_faces"].as_u64().unwrap() as usize,
            faces.len()
        );
        let vtk_volume = cell["volume_from_faces"].as_f64().unwrap();
        assert!(
            (vtk_volume - ours.as_f64().unwrap()).abs() < 1e-9,
            "{vtk_volume} vs {ours}"
        );
        assert!((vtk_volume - 1.0).abs() < 1e-9);
    }
}

#[test]
fn plate_output_reads_back_in_vtk_with_equal_volumes_and_all_arrays() {
    let dir = tempfile::tempdir().unwrap();
    let scene = plate_scene(
        "nx: 4, ny: 3, noise: 0.05",
        "(name: \"overdamped_euler\", stop: (max_force: 1e-9, max_steps: 40))",
        "(name: \"vtk\", every: 20)",
    );
    let path = write_scene(dir.path(), "scene.ron", &scene);
    let out_dir = dir.path().join("out");
    let out = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for frame in [
        "tissue_0000000.vtu",
        "tissue_0000020.vtu",
        "tissue_0000040.vtu",
    ] {
        assert!(out_dir.join(frame).exists(), "{frame}");
    }
    let Some(python) = vtk_python() else { return };
    let pvd = read_with_vtk(&python, &out_dir.join("tissue.pvd"));
    let datasets = pvd["datasets"].as_array().unwrap();
    assert_eq!(datasets.len(), 3);
    for d in datasets {
        check_dataset(&d["dataset"], 12);
    }
}

#[test]
fn shell_output_is_closed_with_twelve_pentagons_visible_in_cell_data() {
    let dir = tempfile::tempdir().unwrap();
    let scene = r#"Scene(
        name: "shell",
        generator: (name: "caspar_klug", params: (h: 2, k: 1)),
        forces: [(name: "surface_tension")],
        constraints: [(name: "volume_constraint")],
        modifiers: [(name: "shell_observables")],
        solver: (name: "overdamped_euler", stop: (max_force: 1e-9, max_steps: 10)),
        writers: [(name: "vtk")],
    )"#;
    let path = write_scene(dir.path(), "shell.ron", scene);
    let out_dir = dir.path().join("out");
    let out = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(summary(&out_dir)["pentagons"], 12);
    let Some(python) = vtk_python() else { return };
    let data = read_with_vtk(&python, &out_dir.join("tissue_0000010.vtu"));
    check_dataset(&data, 72);
    let arrays = data["cell_data"].as_array().unwrap();
    let sides = arrays.iter().find(|a| a["name"] == "sides").unwrap()["values"]
        .as_array()
        .unwrap();
    assert_eq!(sides.iter().filter(|s| s.as_f64() == Some(5.0)).count(), 12);
    for name in ["cell_centre", "radius", "cell_height"] {
        assert!(arrays.iter().any(|a| a["name"] == name), "{name}");
    }
    // Closed: every face of every polyhedron is shared by exactly two cells or is an apical/basal
    // face (one cell): count face occurrences by their sorted vertex sets.
    let mut seen = std::collections::HashMap::new();
    for cell in data["cells"].as_array().unwrap() {
        for face in cell["faces"].as_array().unwrap() {
            let mut ids: Vec<u64> = face
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect();
            ids.sort();
            *seen.entry(ids).or_insert(0) += 1;
        }
    }
    let shared = seen.values().filter(|&&n| n == 2).count();
    assert_eq!(shared, 30 * 7, "lateral faces of a T = 7 shell");
    assert_eq!(seen.values().filter(|&&n| n == 1).count(), 2 * 72);
}

/// A collection whose frames have different cell counts (a cell removed between them) opens in
/// VTK frame by frame, and `cell_id` is the stable id: the cells left keep theirs, the removed
/// one's is gone (the dense index would renumber them 0..8).
#[test]
fn frames_with_different_cell_counts_open_in_vtk_with_stable_cell_ids() {
    use epivm_core::prelude::*;
    use epivm_core::registry;
    use epivm_plugins as _;
    use epivm_writers as _;

    let dir = tempfile::tempdir().unwrap();
    let generator = registry::build::<dyn Generator>(
        "hex_plate",
        &Params::new(ron::from_str("(nx: 3, ny: 3)").unwrap(), "generator.params"),
        "generator.name",
    )
    .unwrap();
    let mut population = generator.generate(0).unwrap();
    let mut writer = registry::build::<dyn Writer>(
        "vtk",
        &Params::empty("writers[0].params"),
        "writers[0].name",
    )
    .unwrap();
    writer.setup(dir.path()).unwrap();
    let mut write = |population: &Population, step: usize| {
        let index = MeshIndex::build(&population.mesh);
        let positions = index.gather_positions(&population.mesh);
        let frame = Frame {
            step,
            time: step as f64,
            population,
            index: &index,
            positions: &positions,
            extra_cell_data: &[],
        };
        writer.write_frame(&frame).unwrap();
    };
    write(&population, 0);
    let middle = MeshIndex::build(&population.mesh).cell_handles[4];
    population.mesh.remove_cell(middle);
    write(&population, 1);
    writer.finish().unwrap();
    let Some(python) = vtk_python() else { return };
    let pvd = read_with_vtk(&python, &dir.path().join("tissue.pvd"));
    let datasets = pvd["datasets"].as_array().unwrap();
    let ids: Vec<Vec<i64>> = datasets
        .iter()
        .zip([9, 8])
        .map(|(d, cells)| {
            check_dataset(&d["dataset"], cells);
            let arrays = d["dataset"]["cell_data"].as_array().unwrap();
            let ids = arrays.iter().find(|a| a["name"] == "cell_id").unwrap();
            let values = ids["values"].as_array().unwrap();
            values.iter().map(|v| v.as_f64().unwrap() as i64).collect()
        })
        .collect();
    assert_eq!(ids[0], (0..9).collect::<Vec<i64>>());
    assert_eq!(ids[1], [0, 1, 2, 3, 5, 6, 7, 8]);
}
