//! Leftovers of killed writes and writers that would overwrite each other (issue 17).

mod common;

use common::{epivm, plate_scene, write_scene};

fn scene_into(dir: &std::path::Path, writers: &str) -> String {
    let solver = r#"(name: "lbfgs", stop: (max_force: 1e-4, max_steps: 5))"#;
    plate_scene("nx: 3, ny: 3", solver, writers).replace(
        "seed: 3,",
        &format!("seed: 3, output: \"{}\",", dir.display()),
    )
}

#[test]
fn temporary_files_of_killed_writes_are_removed_by_the_next_run_but_not_a_live_writers() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).unwrap();
    // Pids that cannot be running (above the kernel's pid_max of 2^22), and this test's own
    // process, which is alive: its file may be a concurrent writer's and must stay.
    let dead = [
        ".tissue_0000160.vtu.tmp-4194305-32",
        ".tissue.pvd.tmp-4194306-0",
    ];
    let live = format!(".tissue_0000001.vtu.tmp-{}-1", std::process::id());
    for name in dead.iter().copied().chain([live.as_str(), "notes.tmp-1-2"]) {
        std::fs::write(dir.join(name), b"partial").unwrap();
    }
    let scene = write_scene(
        tmp.path(),
        "s.ron",
        &scene_into(&dir, r#"(name: "vtk", every: 0)"#),
    );
    let out = epivm()
        .args(["run", "--quiet"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in dead {
        assert!(!dir.join(name).exists(), "{name} was left");
    }
    assert!(
        dir.join(&live).exists(),
        "a live process's temporary file was removed"
    );
    assert!(
        dir.join("notes.tmp-1-2").exists(),
        "a file not named as a temporary was removed"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("removed 2 temporary file(s)"));
}

#[test]
fn two_vtk_writers_with_the_same_prefix_are_refused_at_check_naming_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let writers = r#"(name: "vtk", every: 1), (name: "vtk", every: 2, params: (prefix: "tissue"))"#;
    let scene = write_scene(
        tmp.path(),
        "s.ron",
        &scene_into(&tmp.path().join("o"), writers),
    );
    let out = epivm().arg("check").arg(&scene).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("writers[1].params.prefix") && err.contains("tissue.pvd"),
        "{err}"
    );
    // Different prefixes, or the same prefix in the other format's files, are fine.
    for second in [
        r#"(name: "vtk", every: 2, params: (prefix: "other"))"#,
        r#"(name: "vtk", every: 2, params: (format: "legacy"))"#,
    ] {
        let writers = format!(r#"(name: "vtk", every: 1), {second}"#);
        let scene = write_scene(
            tmp.path(),
            "s.ron",
            &scene_into(&tmp.path().join("o"), &writers),
        );
        let out = epivm().arg("check").arg(&scene).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
