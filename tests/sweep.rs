//! `epivm sweep`: a grid expands into points, finished points are skipped on a rerun (a killed
//! sweep resumes), and sweep.csv has one row per point.

mod common;

use common::*;

#[test]
fn a_rerun_skips_finished_points_and_redoes_only_missing_ones() {
    let dir = tempfile::tempdir().unwrap();
    let template = plate_scene(
        "nx: {{n}}, ny: 3, noise: 0.05",
        "(name: \"lbfgs\", stop: (max_force: 1e-7, max_steps: 2000))",
        "",
    );
    write_scene(dir.path(), "template.ron", &template);
    let sweep =
        r#"Sweep(name: "t", scene: "template.ron", output: "out", grid: [("n", ["2", "3", "4"])])"#;
    let path = write_scene(dir.path(), "sweep.ron", sweep);
    let out = dir.path().join("out");
    let run_sweep = || {
        let o = run(&[
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--jobs",
            "2",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run_sweep();
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .starts_with("n,converged,energy"));
    let summary = |n: &str| {
        out.join("points")
            .join(format!("n_{n}"))
            .join("summary.json")
    };
    let kept = std::fs::metadata(summary("2")).unwrap().modified().unwrap();
    let kept_text = std::fs::read_to_string(summary("3")).unwrap();
    std::fs::remove_file(summary("4")).unwrap(); // as if killed before point 4 finished
    run_sweep();
    assert_eq!(
        std::fs::metadata(summary("2")).unwrap().modified().unwrap(),
        kept
    );
    assert_eq!(std::fs::read_to_string(summary("3")).unwrap(), kept_text);
    assert!(summary("4").exists());
    // Same rows after resuming; only the re-run point's wall time may differ.
    let without_wall_time = |text: &str| -> Vec<String> {
        text.lines()
            .map(|l| {
                l.split(',')
                    .enumerate()
                    .filter(|(i, _)| *i != 7)
                    .map(|(_, c)| c)
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .collect()
    };
    assert!(csv.lines().next().unwrap().split(',').nth(7) == Some("wall_seconds"));
    assert_eq!(
        without_wall_time(&std::fs::read_to_string(out.join("sweep.csv")).unwrap()),
        without_wall_time(&csv)
    );
}

/// A three-point plate sweep in `dir` (points n = 2, 3, 4); returns the sweep file.
fn small_sweep(dir: &std::path::Path, noise: &str) -> std::path::PathBuf {
    let template = plate_scene(
        &format!("nx: {{{{n}}}}, ny: 3, noise: {noise}"),
        "(name: \"lbfgs\", stop: (max_force: 1e-7, max_steps: 2000))",
        "",
    );
    write_scene(dir, "template.ron", &template);
    let sweep =
        r#"Sweep(name: "t", scene: "template.ron", output: "out", grid: [("n", ["2", "3", "4"])])"#;
    write_scene(dir, "sweep.ron", sweep)
}

fn sweep_into(
    sweep: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Output {
    let mut args = vec![
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--jobs",
        "2",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

fn csv_without_wall_time(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let wall = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "wall_seconds")
        .unwrap();
    text.lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            [&cells[..wall], &cells[wall + 1..]].concat().join(",")
        })
        .collect()
}

#[test]
fn rerunning_a_finished_sweep_reproduces_sweep_csv_bit_for_bit() {
    // Re-running a finished sweep used to change rows in their last digit: resumed rows were
    // re-parsed from summary.json with serde_json's default (not round-trip) float parser.
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "0.05");
    let out = dir.path().join("out");
    let o = sweep_into(&sweep, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = std::fs::read(out.join("sweep.csv")).unwrap();
    let o = sweep_into(&sweep, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("sweep.csv")).unwrap(), first);
    // Every energy in the CSV is the one in the point's summary.json, exactly.
    let rows = read_csv(&out.join("sweep.csv"));
    for row in rows {
        let s = summary(&out.join("points").join(format!("n_{}", row["n"])));
        assert_eq!(num(&row, "energy"), s["energy"].as_f64().unwrap());
    }
}

#[test]
fn an_edited_template_is_reported_not_silently_kept() {
    // Editing the template and re-running into the same folder used to keep the old results.
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "0.05");
    let out = dir.path().join("out");
    assert!(sweep_into(&sweep, &out, &[]).status.success());
    small_sweep(dir.path(), "0.06");
    let o = sweep_into(&sweep, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds the results of a different scene"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn shards_merged_give_the_sweep_csv_of_a_local_run() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "0.05");
    let (local, sharded) = (dir.path().join("local"), dir.path().join("sharded"));
    assert!(sweep_into(&sweep, &local, &[]).status.success());
    // Merging before every shard ran reports the missing points.
    assert!(sweep_into(&sweep, &sharded, &["--shard", "1/2"])
        .status
        .success());
    let o = sweep_into(&sweep, &sharded, &["--merge"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not run"), "{}", stderr(&o));
    assert!(sweep_into(&sweep, &sharded, &["--shard", "0/2"])
        .status
        .success());
    let shard0 = std::fs::read_to_string(sharded.join("shards/shard_0_of_2.csv")).unwrap();
    assert_eq!(shard0.lines().count(), 3, "points n=2 and n=4: {shard0}");
    let o = sweep_into(&sweep, &sharded, &["--merge"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        csv_without_wall_time(&sharded.join("sweep.csv")),
        csv_without_wall_time(&local.join("sweep.csv"))
    );
    // Bad shard specifications name the flag.
    let o = sweep_into(&sweep, &sharded, &["--shard", "2/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--shard"), "{}", stderr(&o));
}

#[test]
fn slurm_writes_an_array_job_with_one_task_per_shard_and_a_merge() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(dir.path(), "0.05");
    let out = dir.path().join("out");
    let o = sweep_into(
        &sweep,
        &out,
        &["--slurm", "--shards", "2", "--time", "00:10:00"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let array = std::fs::read_to_string(out.join("slurm/sweep.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=0-1"), "{array}");
    assert!(array.contains("#SBATCH --time=00:10:00"), "{array}");
    assert!(
        array.contains("--shard \"$SLURM_ARRAY_TASK_ID/2\""),
        "{array}"
    );
    let merge = std::fs::read_to_string(out.join("slurm/merge.sbatch")).unwrap();
    assert!(merge.contains("--merge"), "{merge}");
    let submit = std::fs::read_to_string(out.join("slurm/submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterany:"), "{submit}");
    assert!(!out.join("points").exists(), "--slurm runs nothing");
}

#[test]
fn a_duplicated_grid_key_is_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    small_sweep(dir.path(), "0.05");
    let sweep = write_scene(
        dir.path(),
        "dup.ron",
        r#"Sweep(name: "t", scene: "template.ron", output: "out", grid: [("n", ["2"]), ("n", ["3"])])"#,
    );
    let o = run(&["sweep", sweep.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("grid.n"), "{}", stderr(&o));
}
