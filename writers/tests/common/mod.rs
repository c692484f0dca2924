//! What the VTK round-trip tests share: the test frame, running
//! `scripts/check_vtk.py`, and checking its summary of one dataset.

use std::path::Path;
use std::process::Command;

use epivm_writers::{CellArray, PolyhedralFrame};
use serde_json::Value;

/// An array name with characters that both formats must escape.
const ODD_NAME: &str = "tension <a&b> \"q\"";

/// Tolerance for volumes.
pub const TOL: f64 = 1e-9;

/// Values that stress exact double transport (ASCII included).
const TRICKY: [f64; 3] = [0.1, -1e-300, 1e300];

/// A unit cube, a hexagonal prism with a non-planar top and a tetrahedron.
/// Returns the frame and the exact volumes (the prism's top triangulated
/// about its vertex centroid: each of the 6 fan triangles has area √3/4 and
/// mean height 1, so the volume is 3√3/2).
pub fn frame() -> (PolyhedralFrame, [f64; 3]) {
    let mut points = Vec::new();
    // Cube, offset so coordinates are not integers.
    for v in 0..8u32 {
        let bit = |b: u32| ((v >> b) & 1) as f64;
        points.push([0.1 + bit(0), 0.2 + bit(1), 0.3 + bit(2)]);
    }
    let cube = vec![
        vec![0, 2, 3, 1],
        vec![4, 5, 7, 6],
        vec![0, 1, 5, 4],
        vec![2, 6, 7, 3],
        vec![0, 4, 6, 2],
        vec![1, 3, 7, 5],
    ];
    // Hexagonal prism around (3, 0, 0): base 8..14, top 14..20 at
    // alternating heights 1.1 / 0.9, so the top face is not planar.
    for k in 0..12u32 {
        let a = f64::from(k % 6) * std::f64::consts::FRAC_PI_3;
        let z = match (k / 6, k % 2) {
            (0, _) => 0.0,
            (_, 0) => 1.1,
            _ => 0.9,
        };
        points.push([3.0 + a.cos(), a.sin(), z]);
    }
    let (b, t) = (|k: u32| 8 + k % 6, |k: u32| 14 + k % 6);
    let mut prism = vec![
        (0..6).rev().map(b).collect::<Vec<_>>(),
        (0..6).map(t).collect(),
    ];
    prism.extend((0..6).map(|k| vec![b(k), b(k + 1), t(k + 1), t(k)]));
    // Tetrahedron with legs 1, 2, 3: volume 1.
    points.extend([
        [5.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
        [5.0, 2.0, 0.0],
        [5.0, 0.0, 3.0],
    ]);
    let tetra = vec![
        vec![20, 22, 21],
        vec![20, 21, 23],
        vec![20, 23, 22],
        vec![21, 22, 23],
    ];

    let n = points.len();
    let frame = PolyhedralFrame {
        cells: vec![cube, prism, tetra],
        cell_data: vec![
            ("pressure".into(), CellArray::Scalar(TRICKY.to_vec())),
            ("cell id".into(), CellArray::Int(vec![7, -2, i32::MAX])),
            (
                "centroid".into(),
                CellArray::Vector(vec![[0.6, 0.7, 0.8], [3.0, 0.0, 0.5], [5.25, 0.5, 0.75]]),
            ),
            (
                ODD_NAME.into(),
                CellArray::Scalar(vec![1.0 / 3.0, 5e-324, -0.0]),
            ),
            (
                "polarity".into(),
                CellArray::Vector(vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]),
            ),
        ],
        point_data: vec![
            (
                "displacement".into(),
                CellArray::Vector(vec![[0.5, -0.25, 0.125]; n]),
            ),
            ("vertex id".into(), CellArray::Int((0..n as i32).collect())),
        ],
        points,
    };
    (frame, [1.0, 1.5 * 3f64.sqrt(), 1.0])
}

/// The program named by the environment variable `var`. The tests calling this are ignored
/// (with the reason) when `var` was unset at build time (`build.rs`); one run with `--ignored`
/// regardless fails here, saying what is missing.
pub fn program(var: &str, what: &str) -> String {
    std::env::var(var)
        .ok()
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| panic!("{var} is not set: this test needs {what}"))
}

/// A Python with the `vtk` package, from `EPIVM_VTK_PYTHON`.
pub fn vtk_python() -> String {
    program("EPIVM_VTK_PYTHON", "a Python with the vtk package")
}

/// Runs `program [args] scripts/SCRIPT FILE` (the workspace's `scripts/`) and parses its JSON.
pub fn run_script(program: &str, args: &[&str], script: &str, file: &Path) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scripts")
        .join(script);
    let out = Command::new(program)
        .args(args)
        .arg(path)
        .arg(file)
        .output()
        .unwrap_or_else(|e| panic!("run {program} {script}: {e}"));
    assert!(
        out.status.success(),
        "{script} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{script} printed no JSON ({e}): {:?}", out.stdout))
}

/// check_vtk.py's summary of `file`.
pub fn run_check(python: &str, file: &Path) -> Value {
    run_script(python, &[], "check_vtk.py", file)
}

pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Checks one dataset summary from check_vtk.py against `frame()`.
pub fn check_dataset(d: &Value) {
    let (frame, volumes) = frame();
    assert_eq!(d["vtk_messages"], Value::Array(vec![]), "VTK complained");
    assert_eq!(d["is_unstructured_grid"], true);
    assert_eq!(d["number_of_cells"], 3);
    assert_eq!(d["cell_types"], serde_json::json!([42, 42, 42]));
    assert_eq!(d["points_data_type"], "double");
    assert_eq!(d["number_of_points"], frame.points.len());
    for (p, q) in frame.points.iter().zip(d["points"].as_array().unwrap()) {
        for k in 0..3 {
            assert_eq!(
                p[k].to_bits(),
                f(&q[k]).to_bits(),
                "point {p:?} changed to {q}"
            );
        }
    }
    for (i, cell) in d["cells"].as_array().unwrap().iter().enumerate() {
        assert_eq!(cell["class"], "vtkPolyhedron");
        assert_eq!(cell["number_of_faces"], frame.cells[i].len(), "cell {i}");
        // VTK's own face normals point outward, and its volume is positive.
        assert_eq!(cell["outward_faces"], frame.cells[i].len(), "cell {i}");
        assert!(f(&cell["vtk_polyhedron_volume"]) > 0.0, "cell {i}: {cell}");
        let faces: Vec<Vec<u32>> = serde_json::from_value(cell["faces"].clone()).unwrap();
        assert_eq!(faces, frame.cells[i], "cell {i} faces");
        let v = f(&cell["volume_from_faces"]);
        assert!(
            (v - volumes[i]).abs() < TOL,
            "cell {i}: volume {v}, expected {}",
            volumes[i]
        );
        if i != 1 {
            // Planar faces: VTK's own volume computations must agree too.
            for key in ["vtk_polyhedron_volume", "vtk_cell_size_volume"] {
                let w = f(&cell[key]);
                assert!((w - volumes[i]).abs() < TOL, "cell {i}: {key} {w}");
            }
        }
    }
    check_arrays(&d["cell_data"], &frame.cell_data);
    check_arrays(&d["point_data"], &frame.point_data);
}

fn check_arrays(got: &Value, want: &[(String, CellArray)]) {
    let got = got.as_array().unwrap();
    assert_eq!(got.len(), want.len(), "arrays: {got:?}");
    for (name, array) in want {
        let a = got
            .iter()
            .find(|a| a["name"] == name.as_str())
            .unwrap_or_else(|| panic!("array {name:?} missing"));
        assert_eq!(a["components"], array.components(), "{name}");
        assert_eq!(a["tuples"], array.len(), "{name}");
        let values = a["values"].as_array().unwrap();
        let flat = |v: &Value| -> Vec<f64> {
            match v {
                Value::Array(c) => c.iter().map(f).collect(),
                x => vec![f(x)],
            }
        };
        let got_values: Vec<f64> = values.iter().flat_map(flat).collect();
        let (data_type, want_values): (&str, Vec<f64>) = match array {
            CellArray::Scalar(v) => ("double", v.clone()),
            CellArray::Int(v) => ("int", v.iter().map(|&x| f64::from(x)).collect()),
            CellArray::Vector(v) => ("double", v.iter().flatten().copied().collect()),
        };
        assert_eq!(a["data_type"], data_type, "{name}");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&got_values),
            bits(&want_values),
            "{name}: {got_values:?}"
        );
    }
}
