//! Helpers shared by the integration tests: run the `epivm` binary on a scene written to a
//! temporary folder and read its summary.

#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn epivm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_epivm"))
}

/// A small plate scene; `generator` and `extra` are spliced into the RON text.
pub fn plate_scene(generator_params: &str, solver: &str, writers: &str) -> String {
    format!(
        r#"Scene(
    name: "test_plate",
    seed: 3,
    generator: (name: "hex_plate", params: ({generator_params})),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")],
    solver: {solver},
    writers: [{writers}],
)"#
    )
}

pub fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write scene");
    path
}

pub fn run(args: &[&str]) -> Output {
    epivm().args(args).output().expect("run epivm")
}

pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary is JSON")
}

/// Runs `scene` (a file in `dir`) with `--threads 1` and `--threads 2`, each into its own
/// folder of `dir`, and returns the two summaries (for bitwise thread-independence checks).
pub fn summaries_on_one_and_two_threads(dir: &Path, scene: &Path) -> [serde_json::Value; 2] {
    ["1", "2"].map(|threads| {
        let out_dir = dir.join(format!("t{threads}"));
        let args = [
            "--threads",
            threads,
            "run",
            scene.to_str().unwrap(),
            "--out",
        ];
        let out = run(&[&args[..], &[out_dir.to_str().unwrap(), "--quiet"]].concat());
        assert!(out.status.success(), "{}", stderr(&out));
        summary(&out_dir)
    })
}

/// What [`relax_12_0_shell_by_lbfgs`] measured.
pub struct ShellRelaxation {
    /// The final energy.
    pub energy: f64,
    /// The largest volume residual after any step.
    pub worst_volume: f64,
    /// Steps to max force 1e-8.
    pub steps: usize,
    /// The system's operation counts and times.
    pub profile: epivm_core::profile::Profile,
}

/// Relaxes the (12,0) Caspar–Klug shell (1442 cells) by `lbfgs` with `params` (RON fields) to
/// max force 1e-8, after `configure` has adjusted the system, checking the volumes after every
/// step.
pub fn relax_12_0_shell_by_lbfgs(
    params: &str,
    configure: impl FnOnce(&mut epivm_core::system::System),
) -> ShellRelaxation {
    use epivm_core::{params::Params, registry, scene::Scene, simulation::Simulation};
    let text = format!(
        r#"Scene(name: "shell", generator: (name: "caspar_klug", params: (h: 12, k: 0)),
        forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
        solver: (name: "lbfgs", params: ({params}), stop: (max_force: 1e-8, max_steps: 1000)))"#
    );
    let simulation = Simulation::build(Scene::from_ron(&text, "test").unwrap()).unwrap();
    let (mut system, mut state) = (simulation.system, simulation.state);
    configure(&mut system);
    system.restore(&mut state.positions, 0).unwrap();
    let params = Params::new(simulation.scene.solver.params.clone(), "solver.params");
    let mut solver =
        registry::build::<dyn epivm_core::solver::Solver>("lbfgs", &params, "solver.name").unwrap();
    let mut report = solver.initialize(&mut system, &mut state).unwrap();
    let mut worst_volume: f64 = 0.0;
    while report.max_force > 1e-8 {
        assert!(state.step < 1000, "not converged: {}", report.max_force);
        report = solver.step(&mut system, &mut state).unwrap();
        state.step += 1;
        let residual = system.worst_residual(&state.positions).unwrap();
        worst_volume = worst_volume.max(residual.residual.abs());
    }
    ShellRelaxation {
        energy: report.energy,
        worst_volume,
        steps: state.step,
        profile: system.profile(),
    }
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// One CSV row: column → cell.
pub type CsvRow = HashMap<String, String>;

/// A CSV written by `epivm reproduce` as rows of column → cell.
pub fn read_csv(path: &Path) -> Vec<CsvRow> {
    let text = std::fs::read_to_string(path).expect("the CSV exists");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    lines
        .map(|l| {
            let cells = l.split(',').map(str::to_owned);
            header.iter().map(|h| h.to_string()).zip(cells).collect()
        })
        .collect()
}

/// A numeric cell (NaN when empty).
pub fn num(row: &CsvRow, key: &str) -> f64 {
    row[key].parse().unwrap_or(f64::NAN)
}

/// `epivm reproduce FIGURE --quick --out OUT --quiet --jobs 2`, which must succeed; its stdout.
pub fn reproduce_quick(figure: &str, out: &Path) -> String {
    let o = run(&[
        "reproduce",
        figure,
        "--quick",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    String::from_utf8(o.stdout).unwrap()
}

/// The program named by the environment variable `var`. Tests calling this carry
/// `#[cfg_attr(not(CFG), ignore = ...)]` with the cfg `writers/build.rs` sets when `var` was set
/// at build time, so they are reported as ignored when it is missing; run with `--ignored`
/// regardless, they fail here saying what is missing.
pub fn external_program(var: &str, what: &str) -> String {
    std::env::var(var)
        .ok()
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| panic!("{var} is not set: this test needs {what}"))
}

/// A Python with the `vtk` package (`EPIVM_VTK_PYTHON`).
pub fn vtk_python() -> String {
    external_program("EPIVM_VTK_PYTHON", "a Python with the vtk package")
}

/// ParaView's `pvpython` (`EPIVM_PVPYTHON`).
pub fn pvpython() -> String {
    external_program("EPIVM_PVPYTHON", "ParaView's pvpython")
}

/// Runs `program [args] scripts/SCRIPT FILE` and parses the JSON it prints.
pub fn run_script(program: &str, args: &[&str], script: &str, file: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts")
        .join(script);
    let out = Command::new(program)
        .args(args)
        .arg(&script)
        .arg(file)
        .output()
        .unwrap_or_else(|e| panic!("run {program} {}: {e}", script.display()));
    assert!(
        out.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the script prints JSON")
}

/// `scripts/check_vtk.py`'s summary of `file` (a frame or a collection) as VTK reads it.
pub fn read_with_vtk(python: &str, file: &Path) -> serde_json::Value {
    run_script(python, &[], "check_vtk.py", file)
}
