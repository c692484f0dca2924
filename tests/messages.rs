//! Messages a new user meets (issue 16), each with its exit code and what it names.

mod common;

use common::*;

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `check` (and `run`) on a sweep file says it is one and points to `epivm sweep`, instead of
/// "Expected struct `Scene` but found `Sweep`".
#[test]
fn check_on_a_sweep_file_points_to_epivm_sweep() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/sweeps/shell_sizes.ron");
    for command in ["check", "run"] {
        let out = run(&[command, path]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("shell_sizes.ron"), "{err}");
        assert!(
            err.contains("sweep file") && err.contains("epivm sweep"),
            "{err}"
        );
        assert!(!err.contains("Expected struct"), "{err}");
    }
}

/// `theory` prints plain numbers (`1`, `0.4807498568`), not `1.000000000e0`.
#[test]
fn theory_prints_readable_numbers() {
    let out = run(&["theory", "--gamma-apical", "1", "--gamma-basal", "1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let value = |key: &str| -> String {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(key))
            .unwrap_or_else(|| panic!("{key} missing: {text}"));
        line.split_whitespace().nth(1).unwrap().to_owned()
    };
    assert_eq!(value("gamma_a"), "1");
    assert_eq!(value("G"), "2");
    // Y = 3G/2 and ν = 1/2 exactly at Γa = Γb = 1 (main Eq. (3)).
    assert_eq!(value("Y"), "3");
    assert_eq!(value("nu"), "0.5");
    for line in text.lines() {
        let number = line.split_whitespace().nth(1).unwrap();
        assert!(
            number.parse::<f64>().is_ok() && !number.ends_with("e0"),
            "{line}"
        );
    }
}

/// A negative tension is read as a value (not "unexpected argument") and refused naming the flag.
#[test]
fn negative_gamma_is_rejected_naming_the_flag() {
    let out = run(&["theory", "--gamma-apical", "-1", "--gamma-basal", "1"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--gamma-apical") && err.contains("positive"),
        "{err}"
    );
    assert!(!err.contains("unexpected argument"), "{err}");
}

/// `epivm help --help` (and `help run --help`) print help instead of an error.
#[test]
fn help_help_prints_help() {
    let out = run(&["help", "--help"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("Usage: epivm"), "{}", stdout(&out));
    let out = run(&["help", "run", "--help"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("Usage: epivm run"),
        "{}",
        stdout(&out)
    );
}

/// `check` on a generated shell says the generated state is off its volume constraint and that
/// `run` projects it away, in that order, not "initial volume error" first.
#[test]
fn check_on_a_shell_says_the_initial_residual_is_projected_away() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/shell_5_0.ron");
    let out = run(&["check", path]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let off = text
        .find("the generated state is")
        .expect("residual reported");
    let constraint = text
        .find("off `volume_constraint`")
        .expect("constraint named");
    let projected = text
        .find("projects away before the first step")
        .expect("what run does");
    assert!(off < constraint && constraint < projected, "{text}");
}

/// `plate_uniaxial.ron` promises Y = σxx/εxx: it reports the strains.
#[test]
fn plate_uniaxial_reports_its_strains() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/plate_uniaxial.ron");
    let text = std::fs::read_to_string(path).unwrap();
    let scene = text
        .replace("max_steps: 50000", "max_steps: 20")
        .replace("output/plate_uniaxial", "out");
    let dir = tempfile::tempdir().unwrap();
    let scene_path = write_scene(dir.path(), "uniaxial.ron", &scene);
    let out_dir = dir.path().join("out");
    let out = run(&[
        "run",
        scene_path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "{}",
        stderr(&out)
    );
    let summary = summary(&out_dir);
    for key in ["strain_xx", "strain_yy", "length_x", "initial_length_x"] {
        assert!(
            summary[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {summary}"
        );
    }
}

/// A second `run` into a folder holding a run is refused naming `--force` (exit 2), and leaves
/// the folder as it was; with `--force` it replaces the old run's files, keeping other files.
#[test]
fn rerun_into_a_folder_holding_a_run_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let scene = plate_scene(
        "nx: 2, ny: 2",
        "(name: \"lbfgs\", stop: (max_force: 1e-6, max_steps: 30))",
        "(name: \"vtk\", every: 10)",
    );
    let path = write_scene(dir.path(), "scene.ron", &scene);
    let out_dir = dir.path().join("out");
    let args = |force: bool| {
        let mut a = vec![
            "run",
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ];
        a.push("--quiet");
        if force {
            a.push("--force");
        }
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run_with = |force| {
        let a = args(force);
        run(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    assert!(run_with(false).status.success());
    let stale = out_dir.join("tissue_9999999.vtu");
    std::fs::write(&stale, "stale frame").unwrap();
    std::fs::write(out_dir.join("notes.txt"), "mine").unwrap();
    let out = run_with(false);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("already holds a run") && err.contains("--force"),
        "{err}"
    );
    assert!(stale.exists(), "a refused run deleted files");
    let out = run_with(true);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stale.exists(), "--force kept a stale frame");
    assert!(
        out_dir.join("notes.txt").exists(),
        "--force deleted a file no run writes"
    );
    assert!(out_dir.join("summary.json").exists());
}
