//! Writes real polyhedra and reads them back with VTK itself.
//!
//! Set `EPIVM_VTK_PYTHON` to a Python that has the `vtk` package (e.g.
//! `python3 -m venv venv && venv/bin/pip install vtk`, or run `scripts/test.sh`);
//! without it these tests are reported as ignored, with the reason.
//!
//! This file covers legacy `.vtk` frames; `vtu_roundtrip.rs` covers `.vtu`
//! frames and the collections.

mod common;

use common::{check_dataset, frame, run_check, vtk_python};
use epivm_writers::{Encoding, LegacyOptions};

fn roundtrip(encoding: Encoding) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame.vtk");
    let options = LegacyOptions {
        encoding,
        ..LegacyOptions::default()
    };
    epivm_writers::write_legacy(&path, &frame().0, &options).unwrap();
    assert!(path.metadata().unwrap().len() > 0);
    let d = run_check(&vtk_python(), &path);
    check_dataset(&d);
    assert_eq!(d["file_version"], serde_json::json!([4, 2]));
    println!(
        "VTK {} read the {encoding:?} frame; prism volumes: {}",
        d["vtk_version"], d["cells"][1]
    );
}

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn binary_frame_is_read_exactly_by_vtk() {
    roundtrip(Encoding::Binary);
}

#[test]
#[cfg_attr(
    not(epivm_vtk),
    ignore = "needs EPIVM_VTK_PYTHON, a Python with the vtk package (scripts/test.sh sets it up)"
)]
fn ascii_frame_is_read_exactly_by_vtk() {
    roundtrip(Encoding::Ascii);
}
