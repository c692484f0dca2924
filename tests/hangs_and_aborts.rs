//! Inputs that used to hang, abort or panic (found by fuzzing and by hand): each is refused at
//! once with exit 2 and one line naming the field or flag.

mod common;

use std::time::{Duration, Instant};

use common::*;

/// `check` on `generator` refuses it with exit 2 naming `field`, quickly.
fn refused_at_once(generator: &str, field: &str, words: &str) {
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        r#"Scene(name: "big", generator: {generator}, forces: [(name: "surface_tension")],
                solver: (name: "lbfgs"))"#
    );
    let path = write_scene(dir.path(), "scene.ron", &scene);
    let start = Instant::now();
    let out = run(&["check", path.to_str().unwrap()]);
    let elapsed = start.elapsed();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(field) && err.contains(words), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // The limit is checked before anything is allocated; 1 s on an idle machine, with room
    // for a loaded CI machine (the bug was a hang or an abort after minutes).
    assert!(elapsed < Duration::from_secs(5), "took {elapsed:?}");
}

#[test]
fn caspar_klug_indices_whose_t_overflows_i64_are_refused() {
    // T = h² + hk + k² wrapped past the limit in i64 and `check` spun forever.
    refused_at_once(
        r#"(name: "caspar_klug", params: (h: 4294967295, k: 2))"#,
        "generator.params.h",
        "18446744073709551619 exceeds the supported 40000",
    );
    refused_at_once(
        r#"(name: "caspar_klug", params: (h: 4294967296, k: 0))"#,
        "generator.params.h",
        "far beyond",
    );
    refused_at_once(
        r#"(name: "caspar_klug", params: (h: 3037000500, k: 3037000500))"#,
        "generator.params.h",
        "exceeds the supported 40000",
    );
}

#[test]
fn a_triangulated_shell_too_large_to_allocate_is_refused() {
    // h = 3037000500 squared wrapped negative and the generator asked for 12 GB.
    refused_at_once(
        r#"(name: "triangulated_shell", params: (h: 3037000500))"#,
        "generator.params.h",
        "exceeds the supported 10000",
    );
    refused_at_once(
        r#"(name: "triangulated_shell", params: (h: 200))"#,
        "generator.params.h",
        "exceeds the supported 10000",
    );
}

#[test]
fn a_plate_within_the_per_axis_limit_but_too_many_cells_is_refused() {
    // (2000, 2000) passed the per-axis limit and `check` aborted at 7 GB.
    refused_at_once(
        r#"(name: "hex_plate", params: (nx: 2000, ny: 2000))"#,
        "generator.params.nx",
        "exceeds the supported 400000",
    );
}

#[test]
fn a_caspar_klug_shell_beyond_what_the_hull_builds_is_refused() {
    // (316, 0) was inside the documented T <= 100000 and failed in the hull with "numerical
    // inconsistency"; the limit is now what was verified to build.
    refused_at_once(
        r#"(name: "caspar_klug", params: (h: 316, k: 0))"#,
        "generator.params.h",
        "exceeds the supported 40000",
    );
}

fn timed(args: &[&str]) -> (std::process::Output, Duration) {
    let start = Instant::now();
    let out = run(args);
    (out, start.elapsed())
}

#[test]
fn theory_with_overflowing_tensions_returns_at_once() {
    // `theory --gamma-apical 1e308 --gamma-basal 1e308` never returned.
    let (out, elapsed) = timed(&[
        "theory",
        "--gamma-apical",
        "1e308",
        "--gamma-basal",
        "1e308",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("--gamma-apical/--gamma-basal"),
        "{}",
        stderr(&out)
    );
    assert!(elapsed < Duration::from_secs(5), "took {elapsed:?}");
}

#[test]
fn theory_refuses_a_negative_tension_as_a_value_not_as_an_unknown_flag() {
    // `--gamma-apical -1` was rejected as "unexpected argument '-1'".
    let (out, _) = timed(&["theory", "--gamma-apical", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--gamma-apical: must be a positive number, got -1"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_closed_stdout_pipe_ends_the_process_quietly_not_with_a_panic() {
    // `epivm sweep … | head -0` panicked with "failed printing to stdout: Broken pipe".
    use std::process::Stdio;
    let mut child = epivm()
        .args(["plugins"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before epivm writes
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    assert_ne!(out.status.code(), Some(101), "{err}");
}

#[test]
fn an_absurd_thread_count_is_refused_at_once() {
    // `--threads 100000` spent over a minute spawning threads in `check`.
    let (out, elapsed) = timed(&["--threads", "100000", "plugins"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--threads: must be between 1 and 1024"),
        "{}",
        stderr(&out)
    );
    assert!(elapsed < Duration::from_secs(5), "took {elapsed:?}");
}
