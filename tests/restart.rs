//! Kill and resume (`epivm run --resume DIR`, issue 17): a run killed at a random point and
//! resumed from its checkpoint ends bitwise as the uninterrupted run: `summary.json` apart from
//! the wall time, and every other file of the output folder byte for byte (frames, collection,
//! scene copy). Kill points are drawn at random (seed printed; `EPIVM_RESTART_SEED` replays
//! one): some are real `SIGKILL`s of the child process at a random time after its first
//! checkpoint, some the deterministic halt `--halt-after N` (the process stops after step N as
//! a kill would). One scene changes its topology (T1 transitions before and after kill points),
//! one does not (FIRE: velocities in the checkpoint).

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{epivm, write_scene};
use epivm_core::rng::SplitMix64;

/// scenes/plate_t1.ron cut to 360 steps: T1s at steps 159 and 342, refusals from step 10.
fn t1_scene(out: &Path) -> String {
    format!(
        r#"Scene(
    name: "restart_t1",
    seed: 1,
    output: "{}",
    checkpoint: (every: 25),
    generator: (name: "hex_plate", params: (nx: 10, ny: 10, noise: 0.02)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [
        (name: "orthogonal_boundary"),
        (name: "edge_stress", params: (sigma_xx: 2.0, sigma_yy: 0.0)),
    ],
    modifiers: [(name: "t1_transitions", params: (threshold: 0.05, length: "both"))],
    solver: (name: "lbfgs", stop: (max_force: 1e-9, max_steps: 360)),
    writers: [(name: "vtk", every: 40)],
)"#,
        out.display()
    )
}

/// A small plate relaxed by FIRE (velocities, α and Δt are solver state), no topology change,
/// with the modifiers that keep state between steps: a Γ schedule (the value applied), the
/// collapse detector (flags, events, smallest fractions) and self-contact (check counts).
fn fire_scene(out: &Path) -> String {
    format!(
        r#"Scene(
    name: "restart_fire",
    seed: 2,
    output: "{}",
    checkpoint: (every: 7),
    generator: (name: "hex_plate", params: (nx: 4, ny: 4, noise: 0.05)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")],
    modifiers: [
        (name: "gamma_schedule", params: (knots: [(0.0, 1.0), (40.0, 1.3)])),
        (name: "collapse_detector", params: (area_fraction: 0.97, action: "continue")),
        (name: "self_contact", params: (every: 5, action: "continue")),
    ],
    solver: (name: "fire", stop: (max_force: 1e-12, max_steps: 300)),
    writers: [(name: "vtk", every: 20)],
)"#,
        out.display()
    )
}

/// A plate relaxed by L-BFGS with the Laplacian preconditioner: its curvature pairs carry
/// P⁻¹y, which a resumed run must get back bitwise (recomputing it would differ in round-off).
fn preconditioned_lbfgs_scene(out: &Path) -> String {
    format!(
        r#"Scene(
    name: "restart_preconditioned_lbfgs",
    seed: 3,
    output: "{}",
    checkpoint: (every: 20),
    generator: (name: "hex_plate", params: (nx: 12, ny: 12, noise: 0.05)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")],
    solver: (name: "lbfgs", params: (preconditioner: "laplacian"),
        stop: (max_force: 1e-12, max_steps: 200)),
    writers: [(name: "vtk", every: 40)],
)"#,
        out.display()
    )
}

/// Every file of `dir` but the checkpoint, by name; `summary.json` without wall times.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(dir).expect("output folder") {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut bytes = std::fs::read(&path).unwrap();
        if name == "summary.json" {
            let mut summary: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            summary.as_object_mut().unwrap().remove("wall_seconds");
            bytes = serde_json::to_vec_pretty(&summary).unwrap();
        }
        files.insert(name, bytes);
    }
    files
}

fn run_to_end(scene: &Path, extra: &[&str]) -> std::process::Output {
    let out = epivm()
        .arg("run")
        .arg("--quiet")
        .args(extra)
        .arg(scene)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Resumes the run in `dir`; returns the step it resumed after (from its message).
fn resume(dir: &Path) -> u64 {
    let out = epivm()
        .args(["run", "--quiet", "--resume"])
        .arg(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let after = stderr
        .split("after step ")
        .nth(1)
        .expect("says where it resumes");
    after.split_whitespace().next().unwrap().parse().unwrap()
}

/// Starts the run, waits for its first checkpoint, kills it `delay` later (SIGKILL). Returns
/// whether the kill came before the run ended.
fn kill_after_first_checkpoint(scene: &Path, dir: &Path, delay: Duration) -> bool {
    let mut child = epivm()
        .args(["run", "--quiet"])
        .arg(scene)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = dir.join("checkpoint.json");
    while !checkpoint.exists() {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(delay);
    let killed = child.try_wait().unwrap().is_none();
    Command::new("kill")
        .args(["-KILL", &child.id().to_string()])
        .status()
        .unwrap();
    child.wait().unwrap();
    killed && !dir.join("summary.json").exists()
}

/// Five kill points of `scene`, each resumed and compared with the uninterrupted run.
fn kill_and_resume(
    name: &str,
    scene_text: fn(&Path) -> String,
    (every, max_steps): (u64, u64),
) -> serde_json::Value {
    let seed = std::env::var("EPIVM_RESTART_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
            now.unwrap().as_nanos() as u64
        });
    eprintln!("{name}: EPIVM_RESTART_SEED={seed}");
    let mut rng = SplitMix64::new(seed);
    let tmp = tempfile::tempdir().unwrap();
    let reference_dir = tmp.path().join("reference");
    let reference_scene = write_scene(tmp.path(), "reference.ron", &scene_text(&reference_dir));
    let started = Instant::now();
    run_to_end(&reference_scene, &[]);
    let duration = started.elapsed();
    let reference = contents(&reference_dir);
    let summary: serde_json::Value = serde_json::from_slice(&reference["summary.json"]).unwrap();
    eprintln!(
        "{name}: uninterrupted run {duration:?}, events {}",
        summary["events"]
    );
    assert!(
        reference.keys().any(|k| k.ends_with(".vtu")),
        "{:?}",
        reference.keys()
    );
    for point in 0..5 {
        let dir = tmp.path().join(format!("killed_{point}"));
        let scene = write_scene(
            tmp.path(),
            &format!("killed_{point}.ron"),
            &scene_text(&dir),
        );
        // Points 0, 2, 4: real kills at a random time; 1, 3: halts at a random step.
        let how = if point % 2 == 0 {
            let delay = duration.mul_f64(0.7 * rng.uniform());
            let killed = kill_after_first_checkpoint(&scene, &dir, delay);
            format!("SIGKILL {delay:?} after the first checkpoint (killed: {killed})")
        } else {
            // After the first checkpoint (before it there is nothing to resume).
            let step = every + (rng.uniform() * (max_steps - every) as f64) as u64;
            let out = epivm()
                .args(["run", "--quiet", "--halt-after", &step.to_string()])
                .arg(&scene)
                .output()
                .unwrap();
            assert_eq!(
                out.status.code(),
                Some(4),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            format!("halt after step {step}")
        };
        eprintln!("{name} point {point}: {how}");
        if !dir.join("summary.json").exists() {
            // It continues from a checkpoint, not from the start.
            let step = resume(&dir);
            assert!(
                step > 0 && step < max_steps,
                "{name} point {point}: resumed after {step}"
            );
        }
        // The scene copies differ in their output folder only.
        let mut resumed = contents(&dir);
        let copy = resumed.get_mut("scene.ron").unwrap();
        *copy = String::from_utf8(copy.clone())
            .unwrap()
            .replace(
                &dir.display().to_string(),
                &reference_dir.display().to_string(),
            )
            .into_bytes();
        assert_eq!(
            resumed.keys().collect::<Vec<_>>(),
            reference.keys().collect::<Vec<_>>(),
            "{name} point {point} ({how}): other files"
        );
        for (file, bytes) in &reference {
            assert!(
                resumed[file] == *bytes,
                "{name} point {point} ({how}): {file} differs from the uninterrupted run's"
            );
        }
    }
    summary["events"].clone()
}

#[test]
fn a_run_with_t1_transitions_killed_at_five_random_points_resumes_bitwise() {
    let events = kill_and_resume("t1", t1_scene, (25, 360));
    assert!(events["t1"]["count"].as_u64() >= Some(2), "{events}");
}

#[test]
fn a_preconditioned_lbfgs_run_killed_at_five_random_points_resumes_bitwise() {
    kill_and_resume(
        "preconditioned_lbfgs",
        preconditioned_lbfgs_scene,
        (20, 200),
    );
}

#[test]
fn a_fire_run_killed_at_five_random_points_resumes_bitwise() {
    let events = kill_and_resume("fire", fire_scene, (7, 300));
    assert!(
        events["membrane_collapse"]["count"].as_u64() >= Some(1),
        "{events}"
    );
}

fn refused(args: &[&std::ffi::OsStr]) -> String {
    let out = epivm().args(args).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn resume_of_a_finished_run_of_a_folder_without_checkpoint_and_of_a_changed_scene_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let scene = write_scene(tmp.path(), "scene.ron", &fire_scene(&dir));
    let resume = std::ffi::OsStr::new("--resume");
    let run = std::ffi::OsStr::new("run");

    // A folder that never had a run, and one without checkpoint.
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let err = refused(&[run, resume, empty.as_os_str()]);
    assert!(
        err.contains("--resume") && err.contains("has no checkpoint"),
        "{err}"
    );
    let missing = tmp.path().join("missing");
    let err = refused(&[run, resume, missing.as_os_str()]);
    assert!(
        err.contains("--resume") && err.contains("not a folder"),
        "{err}"
    );

    // Halted after step 50: a checkpoint at step 49; a changed scene is refused, naming the field.
    let out = epivm()
        .args(["run", "--quiet", "--halt-after", "50"])
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(4));
    let changed = fire_scene(&dir).replace("max_steps: 300", "max_steps: 301");
    let changed = write_scene(tmp.path(), "changed.ron", &changed);
    let err = refused(&[run, resume, dir.as_os_str(), changed.as_os_str()]);
    assert!(
        err.contains("another scene") && err.contains("solver"),
        "{err}"
    );
    let seeded = fire_scene(&dir).replace("seed: 2", "seed: 5");
    let seeded = write_scene(tmp.path(), "seeded.ron", &seeded);
    let err = refused(&[run, resume, dir.as_os_str(), seeded.as_os_str()]);
    assert!(err.contains("differ in: seed"), "{err}");

    // The scene it started with resumes; the finished run is not resumed again.
    let out = epivm()
        .args([run, resume, dir.as_os_str(), scene.as_os_str()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !dir.join("checkpoint.json").exists(),
        "a finished run keeps no checkpoint"
    );
    let err = refused(&[run, resume, dir.as_os_str()]);
    assert!(err.contains("has finished"), "{err}");
}

#[test]
fn checkpoint_every_zero_is_refused_naming_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let text = fire_scene(&tmp.path().join("x")).replace("every: 7", "every: 0");
    let scene = write_scene(tmp.path(), "s.ron", &text);
    let err = refused(&[std::ffi::OsStr::new("check"), scene.as_os_str()]);
    assert!(err.contains("checkpoint.every"), "{err}");
}
