//! The same scene and seed give bitwise the same result whatever the thread count.

mod common;

use common::*;

/// Runs a 16 × 16 plate (256 cells, > 256 faces: above the parallel threshold of every kernel)
/// with `solver` on 1 and on 2 threads; returns each run's summary. serde_json writes the
/// shortest round-trip decimal, so equal text means equal bits.
fn summaries_on_one_and_two_threads(solver: &str) -> Vec<serde_json::Value> {
    let dir = tempfile::tempdir().unwrap();
    let scene = plate_scene("nx: 16, ny: 16, noise: 0.05", solver, "");
    let path = write_scene(dir.path(), "scene.ron", &scene);
    ["1", "2"]
        .iter()
        .map(|threads| {
            let out_dir = dir.path().join(format!("t{threads}"));
            let out = run(&[
                "--threads",
                threads,
                "run",
                path.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
                "--quiet",
            ]);
            assert!(out.status.success(), "{}", stderr(&out));
            let s = summary(&out_dir);
            assert_eq!(s["threads"].as_u64().unwrap().to_string(), *threads);
            s
        })
        .collect()
}

/// The summary fields compared between thread counts.
fn fields(s: &serde_json::Value, keys: &[&str]) -> Vec<String> {
    keys.iter().map(|k| s[*k].to_string()).collect()
}

#[test]
fn one_and_two_threads_give_bitwise_identical_summaries() {
    let runs = summaries_on_one_and_two_threads(
        "(name: \"overdamped_euler\", params: (dt: 0.05), stop: (max_force: 1e-12, max_steps: 60))",
    );
    let keys = ["energy", "max_force", "energy_terms", "max_volume_error"];
    assert_eq!(fields(&runs[0], &keys), fields(&runs[1], &keys));
}

/// `sparse_newton` (assembled Hessian, sparse LDLᵀ of the KKT system): its factorisation runs on
/// one thread and every matrix entry is summed in a fixed order, so the kernels' threads leave
/// the result bitwise unchanged.
#[test]
fn sparse_newton_gives_bitwise_identical_summaries_for_one_and_two_threads() {
    let runs = summaries_on_one_and_two_threads(
        "(name: \"sparse_newton\", stop: (max_force: 1e-12, max_steps: 6))",
    );
    let keys = ["energy", "max_force", "steps", "max_volume_error"];
    assert_eq!(fields(&runs[0], &keys), fields(&runs[1], &keys));
    assert_eq!(
        runs[0]["steps"].to_string(),
        "6",
        "six Newton steps were taken"
    );
}
