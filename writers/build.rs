//! Tells the tests which external readers are configured, so that a test needing one is
//! reported as ignored, with the reason, instead of passing without checking anything:
//! `epivm_vtk` when `EPIVM_VTK_PYTHON` names a Python with the `vtk` package, `epivm_paraview`
//! when `EPIVM_PVPYTHON` names ParaView's `pvpython`. `scripts/test.sh` installs both and sets
//! them. The `epivm` package uses this file too (`build = "writers/build.rs"`).

fn main() {
    for (variable, cfg) in [
        ("EPIVM_VTK_PYTHON", "epivm_vtk"),
        ("EPIVM_PVPYTHON", "epivm_paraview"),
    ] {
        println!("cargo::rerun-if-env-changed={variable}");
        println!("cargo::rustc-check-cfg=cfg({cfg})");
        if std::env::var_os(variable).is_some_and(|v| !v.is_empty()) {
            println!("cargo::rustc-cfg={cfg}");
        }
    }
}
