//! The volumes a VTK or ParaView user computes from a run's `.pvd` are epivm's: the default
//! output writes every face as the model's centroid fan, so `vtkPolyhedron::ComputeVolume`
//! (VTK) and the README's Programmable Filter recipe (ParaView, `scripts/paraview_cell_volume.py`)
//! give every cell's `volume` array value to 1e-12. The scene is a relaxed (6, 0) shell, whose
//! cells are far enough from convex that ParaView's Cell Size filter misses by up to 8 %
//! (printed, not asserted: it is ParaView's behaviour, documented in the README).
//!
//! Needs `EPIVM_VTK_PYTHON` and `EPIVM_PVPYTHON` (`scripts/test.sh` sets both up); without them
//! these tests are reported as ignored, with the reason.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use serde_json::Value;

/// Round-off of a divergence-theorem sum over ~40 triangles of area ~0.1 is ~1e-15; 1e-12 leaves
/// room for the summation order and is 1e7 below the 1e-5..8e-2 errors of other triangulations.
const TOL: f64 = 1e-12;

/// Runs a (6, 0) shell (362 cells) by L-BFGS (at most 300 steps, frames every 100), into `dir/out`
/// with the given `vtk` writer parameters; returns its `.pvd`.
fn shell_run(dir: &Path, writer_params: &str) -> PathBuf {
    let params = if writer_params.is_empty() {
        String::new()
    } else {
        format!(", params: ({writer_params})")
    };
    let scene = format!(
        r#"Scene(
        name: "shell_6_0",
        generator: (name: "caspar_klug", params: (h: 6, k: 0)),
        forces: [(name: "surface_tension")],
        constraints: [(name: "volume_constraint")],
        solver: (name: "lbfgs", stop: (max_force: 1e-8, max_steps: 300)),
        writers: [(name: "vtk", every: 100{params})],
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
    out_dir.join("tissue.pvd")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Largest |a − b| and how many entries differ by more than 1e-6.
fn deviation(a: &[f64], b: &[f64]) -> (f64, usize) {
    assert_eq!(a.len(), b.len());
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y).abs()).collect();
    (
        d.iter().copied().fold(0.0, f64::max),
        d.iter().filter(|&&x| x > 1e-6).count(),
    )
}

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn vtk_compute_volume_of_every_cell_equals_epivm_volume() {
    let dir = tempfile::tempdir().unwrap();
    let pvd = read_with_vtk(&vtk_python(), &shell_run(dir.path(), ""));
    let datasets = pvd["datasets"].as_array().unwrap();
    assert!(datasets.len() >= 2, "the first and the last frame at least");
    for d in datasets {
        let data = &d["dataset"];
        let arrays = data["cell_data"].as_array().unwrap();
        let ours = numbers(&arrays.iter().find(|a| a["name"] == "volume").unwrap()["values"]);
        let cells = data["cells"].as_array().unwrap();
        assert_eq!(cells.len(), 362);
        let vtk: Vec<f64> = cells
            .iter()
            .map(|c| c["vtk_polyhedron_volume"].as_f64().unwrap())
            .collect();
        let (max, _) = deviation(&vtk, &ours);
        assert!(
            max < TOL,
            "t = {}: ComputeVolume off by {max:e}",
            d["timestep"]
        );
        let size: Vec<f64> = cells
            .iter()
            .map(|c| c["vtk_cell_size_volume"].as_f64().unwrap())
            .collect();
        let (size_max, size_wrong) = deviation(&size, &ours);
        println!(
            "t = {}: ComputeVolume within {max:.1e}; vtkCellSizeFilter off by up to {size_max:.1e} \
             in {size_wrong} of 362 cells",
            d["timestep"]
        );
    }
}

/// ParaView opens the run's `.pvd` and the README's recipe gives every volume, for the default
/// fan faces and for `faces: "polygon"` (it triangulates each face about its vertex mean, as the
/// model does).
#[test]
#[cfg_attr(
    not(epivm_paraview),
    ignore = "needs EPIVM_PVPYTHON, ParaView's pvpython (scripts/test.sh installs Debian's paraview)"
)]
fn paraview_recipe_volume_of_every_cell_equals_epivm_volume() {
    for params in ["", "faces: \"polygon\""] {
        let dir = tempfile::tempdir().unwrap();
        let pvd = shell_run(dir.path(), params);
        let args = ["--force-offscreen-rendering"];
        let c = run_script(&pvpython(), &args, "check_paraview_volumes.py", &pvd);
        assert_eq!(c["messages"], Value::Array(vec![]), "ParaView complained");
        assert_eq!(c["reader"], "PVDReader");
        let steps = c["steps"].as_array().unwrap();
        assert!(steps.len() >= 2, "the first and the last frame at least");
        for step in steps {
            let ours = numbers(&step["volume"]);
            assert_eq!(ours.len(), 362);
            let (max, _) = deviation(&numbers(&step["exact_volume"]), &ours);
            assert!(
                max < TOL,
                "{params}: recipe off by {max:e} at {}",
                step["time"]
            );
            let (size_max, size_wrong) = deviation(&numbers(&step["cell_size_volume"]), &ours);
            let (calc_max, _) = deviation(&numbers(&step["calculator_volume"]), &ours);
            let total: f64 = ours.iter().sum();
            println!(
                "{} [{params}] t = {}: recipe within {max:.1e}; Cell Size off by up to \
                 {size_max:.1e} in {size_wrong} of 362 cells; Python Calculator volume() up to \
                 {calc_max:.1e}; Integrate Variables {} for {total}",
                c["paraview_version"], step["time"], step["integrated_volume"]
            );
        }
    }
}

/// The README shows the recipe the test above runs, line for line.
#[test]
fn readme_shows_the_paraview_recipe_verbatim() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let recipe = std::fs::read_to_string(root.join("scripts/paraview_cell_volume.py")).unwrap();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let code = recipe
        .lines()
        .skip_while(|l| l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        readme.contains(&code),
        "README.md must show scripts/paraview_cell_volume.py (from its import on) verbatim"
    );
}
