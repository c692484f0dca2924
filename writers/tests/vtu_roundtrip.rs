//! Writes real polyhedra as `.vtu` frames and as collections, and reads them
//! back with VTK and, for the collections, with ParaView.
//!
//! Set `EPIVM_VTK_PYTHON` to a Python that has the `vtk` package (e.g.
//! `python3 -m venv venv && venv/bin/pip install vtk`) and `EPIVM_PVPYTHON`
//! to ParaView's `pvpython` (e.g. Debian's `paraview` package), or run
//! `scripts/test.sh`; without them these tests are reported as ignored, with the reason.

mod common;

use std::path::Path;

use common::{check_dataset, f, frame, program, run_check, run_script, vtk_python, TOL};
use epivm_writers::{CellArray, LegacyOptions, PolyhedralFrame, TimeSeries};
use serde_json::Value;

/// The XML attributes check_vtk.py found on the DataArray named `name`
/// inside the element `parent`.
fn xml_array<'a>(d: &'a Value, parent: &str, name: &str) -> &'a Value {
    let arrays = d["xml"]["data_arrays"].as_array().unwrap();
    arrays
        .iter()
        .find(|a| a["parent"] == parent && a["Name"] == name)
        .unwrap_or_else(|| panic!("no {parent} DataArray {name:?}: {arrays:?}"))
}

/// Checks the XML layout of a `.vtu` summary: header, binary arrays, types.
fn check_vtu_layout(d: &Value) {
    let (frame, _) = frame();
    assert_eq!(d["reader"], "vtkXMLUnstructuredGridReader");
    assert_eq!(
        d["xml"]["VTKFile"],
        serde_json::json!({"type": "UnstructuredGrid", "version": "2.2",
            "byte_order": "LittleEndian", "header_type": "UInt64"})
    );
    for a in d["xml"]["data_arrays"].as_array().unwrap() {
        assert_eq!(a["format"], "binary", "{a}");
    }
    let points = xml_array(d, "Points", "Points");
    assert_eq!(
        (&points["type"], &points["NumberOfComponents"]),
        (&"Float64".into(), &"3".into())
    );
    for name in ["connectivity", "offsets", "faces", "faceoffsets"] {
        assert_eq!(xml_array(d, "Cells", name)["type"], "Int64", "{name}");
    }
    assert_eq!(xml_array(d, "Cells", "types")["type"], "UInt8");
    for (parent, arrays) in [
        ("CellData", &frame.cell_data),
        ("PointData", &frame.point_data),
    ] {
        for (name, array) in arrays {
            let a = xml_array(d, parent, name);
            let ty = if matches!(array, CellArray::Int(_)) {
                "Int32"
            } else {
                "Float64"
            };
            assert_eq!(a["type"], ty, "{name}");
            assert_eq!(
                a["NumberOfComponents"],
                array.components().to_string(),
                "{name}"
            );
        }
    }
}

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn vtu_frame_is_read_exactly_by_vtk() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame.vtu");
    epivm_writers::write_vtu(&path, &frame().0).unwrap();
    let empty = dir.path().join("empty.vtu");
    epivm_writers::write_vtu(&empty, &PolyhedralFrame::default()).unwrap();
    let python = vtk_python();
    let d = run_check(&python, &path);
    check_dataset(&d);
    check_vtu_layout(&d);
    println!(
        "VTK {} read the .vtu frame; prism volumes: {}",
        d["vtk_version"], d["cells"][1]
    );
    let e = run_check(&python, &empty);
    assert_eq!(e["vtk_messages"], Value::Array(vec![]), "VTK complained");
    assert_eq!(
        (&e["number_of_cells"], &e["number_of_points"]),
        (&0.into(), &0.into())
    );
}

/// The orientation checks can fail: with its faces reversed (clockwise seen
/// from outside) VTK sees the cube's normals inward and a negative volume.
#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn reversed_faces_are_seen_inward_by_vtk() {
    let (mut frame, _) = frame();
    frame.cells = vec![frame.cells[0].clone()];
    frame.cells[0].iter_mut().for_each(|face| face.reverse());
    frame.cell_data.clear();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("inside_out.vtu");
    epivm_writers::write_vtu(&path, &frame).unwrap();
    let python = vtk_python();
    let cell = &run_check(&python, &path)["cells"][0];
    assert_eq!(cell["outward_faces"], 0, "{cell}");
    assert!(
        (f(&cell["vtk_polyhedron_volume"]) + 1.0).abs() < TOL,
        "{cell}"
    );
    // vtkCellSizeFilter reports the absolute value: no orientation check.
    assert!(
        (f(&cell["vtk_cell_size_volume"]) - 1.0).abs() < TOL,
        "{cell}"
    );
}

/// Writes two frames at times 0 and 0.25 to `run/tissue.vtk.series` (legacy
/// `.vtk`) and `run/tissue.pvd` (`.vtu`) under `dir`.
fn write_collections(dir: &Path) -> (TimeSeries, TimeSeries) {
    let out = dir.join("run");
    let mut series = TimeSeries::new(out.join("tissue.vtk.series")).unwrap();
    let mut pvd = TimeSeries::new(out.join("tissue.pvd")).unwrap();
    std::fs::create_dir_all(out.join("frames")).unwrap();
    let options = LegacyOptions::default();
    for (step, time) in TIMES.into_iter().enumerate() {
        for (s, ext) in [(&mut series, "vtk"), (&mut pvd, "vtu")] {
            let name = format!("frames/tissue_{step:06}.{ext}");
            s.write_frame(time, &name, &frame().0, &options).unwrap();
        }
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    (series, pvd)
}

const TIMES: [f64; 2] = [0.0, 0.25];

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn collections_list_frames_that_vtk_reads() {
    let dir = tempfile::tempdir().unwrap();
    let (series, pvd) = write_collections(dir.path());
    let python = vtk_python();
    for (file, ext) in [(series.path(), "vtk"), (pvd.path(), "vtu")] {
        let c = run_check(&python, file);
        let sets = c["datasets"].as_array().unwrap();
        assert_eq!(sets.len(), 2, "{}", file.display());
        for (i, (time, s)) in TIMES.iter().zip(sets).enumerate() {
            assert_eq!(f(&s["timestep"]), *time);
            assert_eq!(s["file"], format!("frames/tissue_{i:06}.{ext}"));
            check_dataset(&s["dataset"]);
            if ext == "vtu" {
                check_vtu_layout(&s["dataset"]);
            }
        }
        if ext == "vtu" {
            assert_eq!(c["root"]["type"], "Collection");
        } else {
            assert_eq!(c["file_series_version"], "1.0");
        }
    }
}

/// ParaView itself (its `pvpython`, from `EPIVM_PVPYTHON`) opens both
/// collections with the reader its GUI would pick and sees every step.
#[test]
#[cfg_attr(
    not(epivm_paraview),
    ignore = "needs EPIVM_PVPYTHON, ParaView's pvpython (scripts/test.sh installs Debian's paraview)"
)]
fn paraview_opens_the_collections() {
    let dir = tempfile::tempdir().unwrap();
    let (series, pvd) = write_collections(dir.path());
    let pvpython = program("EPIVM_PVPYTHON", "ParaView's pvpython");
    let (frame, _) = frame();
    let args = ["--force-offscreen-rendering"];
    for (file, reader) in [
        (pvd.path(), "PVDReader"),
        (series.path(), "LegacyVTKFileReader"),
    ] {
        let c = run_script(&pvpython, &args, "check_paraview.py", file);
        assert_eq!(c["messages"], Value::Array(vec![]), "ParaView complained");
        assert_eq!(c["reader"], reader);
        assert_eq!(c["timesteps"], serde_json::json!(TIMES));
        for step in c["steps"].as_array().unwrap() {
            assert_eq!(step["class"], "vtkUnstructuredGrid");
            assert_eq!(step["cell_types"], serde_json::json!([42, 42, 42]));
            let faces: Vec<Vec<Vec<u32>>> = serde_json::from_value(step["faces"].clone()).unwrap();
            assert_eq!(faces, frame.cells);
            let arrays = step["cell_data"].as_array().unwrap();
            assert_eq!(arrays.len(), frame.cell_data.len());
            for (name, array) in &frame.cell_data {
                let a = arrays.iter().find(|a| a["name"] == name.as_str()).unwrap();
                let ty = if matches!(array, CellArray::Int(_)) {
                    "int"
                } else {
                    "double"
                };
                assert_eq!(
                    (&a["data_type"], &a["components"]),
                    (&ty.into(), &array.components().into())
                );
                let got: Vec<u64> = a["values"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .flat_map(|t| t.as_array().unwrap().iter().map(|v| f(v).to_bits()))
                    .collect();
                assert_eq!(got, flat_bits(array), "{name}");
            }
        }
        println!(
            "{} opened {} with {reader}",
            c["paraview_version"],
            file.display()
        );
    }
}

/// An array's values as f64 bit patterns, tuple after tuple.
fn flat_bits(array: &CellArray) -> Vec<u64> {
    match array {
        CellArray::Scalar(v) => v.iter().map(|x| x.to_bits()).collect(),
        CellArray::Int(v) => v.iter().map(|&x| f64::from(x).to_bits()).collect(),
        CellArray::Vector(v) => v.iter().flatten().map(|x| x.to_bits()).collect(),
    }
}
