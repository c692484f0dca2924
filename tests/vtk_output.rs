//! VTK's own reader (the `vtk` Python package) reads epivm's output completely: the same
//! polyhedra, the same volumes (`vtkPolyhedron::ComputeVolume` on the default centroid fans),
//! every cell-data array in 64-bit floats.
//!
//! Needs `EPIVM_VTK_PYTHON` pointing at a Python with `vtk` (`scripts/test.sh` sets it up);
//! without it the tests are reported as ignored, with the reason.

mod common;

use common::*;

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

/// Checks a dataset VTK read: `cells` polyhedra with outward faces and every array; the volumes
/// from the faces' centroid fans equal epivm's, and for `fan` output (the default) so do VTK's
/// own `vtkPolyhedron::ComputeVolume`s.
fn check_dataset(dataset: &serde_json::Value, cells: usize, fan: bool) {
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
        // VTK's own divergence theorem on the written fan triangles: epivm's volume up to the
        // round-off of summing ~40 triangle terms of size ~0.1 (1e-15), not 1e-12 off.
        let computed = cell["vtk_polyhedron_volume"].as_f64().unwrap();
        assert!(
            !fan || (computed - ours.as_f64().unwrap()).abs() < 1e-12,
            "ComputeVolume {computed} vs {ours}"
        );
    }
}

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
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
    let python = vtk_python();
    let pvd = read_with_vtk(&python, &out_dir.join("tissue.pvd"));
    let datasets = pvd["datasets"].as_array().unwrap();
    assert_eq!(datasets.len(), 3);
    for d in datasets {
        check_dataset(&d["dataset"], 12, true);
    }
}

/// Runs a (2, 1) shell (T = 7: 72 cells, 12 pentagons) for 10 steps with the given `vtk`
/// writer; returns VTK's summary of the last frame and the mesh's vertex count.
fn shell_frame(dir: &std::path::Path, writer: &str) -> (serde_json::Value, u64) {
    let scene = format!(
        r#"Scene(
        name: "shell",
        generator: (name: "caspar_klug", params: (h: 2, k: 1)),
        forces: [(name: "surface_tension")],
        constraints: [(name: "volume_constraint")],
        modifiers: [(name: "shell_observables")],
        solver: (name: "overdamped_euler", stop: (max_force: 1e-9, max_steps: 10)),
        writers: [{writer}],
    )"#
    );
    let path = write_scene(dir, "shell.ron", &scene);
    let out_dir = dir.join("out");
    let out = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = summary(&out_dir);
    assert_eq!(summary["pentagons"], 12);
    let data = read_with_vtk(&vtk_python(), &out_dir.join("tissue_0000010.vtu"));
    check_dataset(&data, 72, !writer.contains("polygon"));
    let arrays = data["cell_data"].as_array().unwrap();
    let sides = arrays.iter().find(|a| a["name"] == "sides").unwrap()["values"]
        .as_array()
        .unwrap();
    assert_eq!(sides.iter().filter(|s| s.as_f64() == Some(5.0)).count(), 12);
    for name in ["cell_centre", "radius", "cell_height"] {
        assert!(arrays.iter().any(|a| a["name"] == name), "{name}");
    }
    (data, summary["vertices"].as_u64().unwrap())
}

/// Closedness: how many distinct faces (by their sorted point sets) occur in two cells, and how
/// many in one.
fn shared_and_single_faces(data: &serde_json::Value) -> (usize, usize) {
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
    assert!(seen.values().all(|&n| n <= 2), "a face in three cells");
    let shared = seen.values().filter(|&&n| n == 2).count();
    (shared, seen.len() - shared)
}

/// The default output is the model's centroid fan: every face a triangle (face centroid, r_i,
/// r_{i+1}) with the centroid a point after the mesh's vertices; every lateral quad's 4
/// triangles are shared by its two cells, the apical and basal n-gons' n triangles by one.
#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn shell_output_is_closed_fan_triangles_with_twelve_pentagons_in_cell_data() {
    let dir = tempfile::tempdir().unwrap();
    let (data, vertices) = shell_frame(dir.path(), "(name: \"vtk\")");
    for cell in data["cells"].as_array().unwrap() {
        for face in cell["faces"].as_array().unwrap() {
            let ids: Vec<u64> = serde_json::from_value(face.clone()).unwrap();
            assert_eq!(ids.len(), 3, "{ids:?}");
            assert!(ids[0] >= vertices && ids[1] < vertices && ids[2] < vertices);
        }
    }
    // 12 pentagons and 60 hexagons: 30·7 = 210 apical edges, so 210 lateral quads.
    let sheet_triangles = 12 * 5 + 60 * 6;
    assert_eq!(
        shared_and_single_faces(&data),
        (4 * 210, 2 * sheet_triangles)
    );
    // One centroid per face: 210 lateral + 2·72 apical/basal.
    assert_eq!(
        data["number_of_points"].as_u64().unwrap(),
        vertices + 210 + 2 * 72
    );
}

/// `faces: "polygon"` writes the mesh's polygons and no extra points.
#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn shell_output_with_polygon_faces_is_closed_with_the_mesh_polygons() {
    let dir = tempfile::tempdir().unwrap();
    let writer = "(name: \"vtk\", params: (faces: \"polygon\"))";
    let (data, vertices) = shell_frame(dir.path(), writer);
    assert_eq!(data["number_of_points"].as_u64().unwrap(), vertices);
    assert_eq!(shared_and_single_faces(&data), (30 * 7, 2 * 72));
}

/// A collection whose frames have different cell counts (a cell removed between them) opens in
/// VTK frame by frame, and `cell_id` is the stable id: the cells left keep theirs, the removed
/// one's is gone (the dense index would renumber them 0..8).
#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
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
    let python = vtk_python();
    let pvd = read_with_vtk(&python, &dir.path().join("tissue.pvd"));
    let datasets = pvd["datasets"].as_array().unwrap();
    let ids: Vec<Vec<i64>> = datasets
        .iter()
        .zip([9, 8])
        .map(|(d, cells)| {
            check_dataset(&d["dataset"], cells, true);
            let arrays = d["dataset"]["cell_data"].as_array().unwrap();
            let ids = arrays.iter().find(|a| a["name"] == "cell_id").unwrap();
            let values = ids["values"].as_array().unwrap();
            values.iter().map(|v| v.as_f64().unwrap() as i64).collect()
        })
        .collect();
    assert_eq!(ids[0], (0..9).collect::<Vec<i64>>());
    assert_eq!(ids[1], [0, 1, 2, 3, 5, 6, 7, 8]);
}
