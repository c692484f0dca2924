//! The same scene and seed give bitwise the same result whatever the thread count.

mod common;

use common::*;

#[test]
fn one_and_two_threads_give_bitwise_identical_summaries() {
    let dir = tempfile::tempdir().unwrap();
    // 256 cells, > 256 faces: above the parallel threshold of every kernel.
    let scene = plate_scene(
        "nx: 16, ny: 16, noise: 0.05",
        "(name: \"overdamped_euler\", params: (dt: 0.05), stop: (max_force: 1e-12, max_steps: 60))",
        "",
    );
    let path = write_scene(dir.path(), "scene.ron", &scene);
    let mut texts = Vec::new();
    for threads in ["1", "2"] {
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
        assert_eq!(s["threads"].as_u64().unwrap().to_string(), threads);
        // serde_json writes the shortest round-trip decimal: equal text means equal bits.
        texts.push((
            s["energy"].to_string(),
            s["max_force"].to_string(),
            s["energy_terms"].to_string(),
            s["max_volume_error"].to_string(),
        ));
    }
    assert_eq!(texts[0], texts[1]);
}

/// `sparse_newton` (assembled Hessian, sparse LDLᵀ of the KKT system): its factorisation runs on
/// one thread and every matrix entry is summed in a fixed order, so the kernels' threads leave
/// the result bitwise unchanged.
#[test]
fn sparse_newton_gives_bitwise_identical_summaries_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let scene = plate_scene(
        "nx: 16, ny: 16, noise: 0.05",
        "(name: \"sparse_newton\", stop: (max_force: 1e-12, max_steps: 6))",
        "",
    );
    let path = write_scene(dir.path(), "scene.ron", &scene);
    let mut texts = Vec::new();
    for threads in ["1", "2"] {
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
        texts.push((
            s["energy"].to_string(),
            s["max_force"].to_string(),
            s["steps"].to_string(),
            s["max_volume_error"].to_string(),
        ));
    }
    assert_eq!(texts[0], texts[1]);
    assert_eq!(texts[0].2, "6", "six Newton steps were taken");
}
