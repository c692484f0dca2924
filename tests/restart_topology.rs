//! Kill and resume across topology events (issue 17 with issues 11 and 12): the shipped scenes
//! whose cells rearrange or leave the layer, halted (`--halt-after N`, the process stops after
//! step N as a kill would) at points before, at and after the event, resumed from the last
//! checkpoint and compared with the uninterrupted run: `summary.json` apart from the wall time,
//! and every frame and other file of the output folder byte for byte. What is carried across
//! the event: the extrusion modifier's refusals and extruded ids and volume, the T1 modifier's
//! refused edges, the exact mesh handles the plate's tracked edges (`edge_stress`) follow, and
//! the cells the solver and writers see after the change.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{epivm, write_scene};

/// A shipped scene writing to `out` with a checkpoint every `every` steps.
fn shipped(name: &str, out: &Path, every: usize) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.ron"));
    let text = std::fs::read_to_string(path).unwrap();
    let output = format!("output: \"output/{name}\",");
    assert!(text.contains(&output), "{name}: {output}");
    text.replace(
        &output,
        &format!(
            "output: \"{}\",\n    checkpoint: (every: {every}),",
            out.display()
        ),
    )
}

/// Every file of `dir` but the checkpoint; `summary.json` without its wall time, the scene copy
/// with `dir` written as `reference` (the copies differ in their output folder only).
fn contents(dir: &Path, reference: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut bytes = std::fs::read(&path).unwrap();
        if name == "summary.json" {
            let mut summary: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            summary.as_object_mut().unwrap().remove("wall_seconds");
            bytes = serde_json::to_vec_pretty(&summary).unwrap();
        } else if name == "scene.ron" {
            let text = String::from_utf8(bytes).unwrap();
            let (from, to) = (dir.display().to_string(), reference.display().to_string());
            bytes = text.replace(&from, &to).into_bytes();
        }
        files.insert(name, bytes);
    }
    files
}

/// Runs `scene` uninterrupted, then halted after each of `halts` and resumed; each resumed
/// run must match the uninterrupted one. `event` names the summary event whose first step
/// must lie after the first halt and at or before the second (the halts bracket it).
fn halt_and_resume(
    name: &str,
    text: &dyn Fn(&Path) -> String,
    every: u64,
    halts: &[u64],
    event: &str,
) {
    let tmp = tempfile::tempdir().unwrap();
    let reference_dir = tmp.path().join("reference");
    let scene = write_scene(tmp.path(), "reference.ron", &text(&reference_dir));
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
    let reference = contents(&reference_dir, &reference_dir);
    let summary: serde_json::Value = serde_json::from_slice(&reference["summary.json"]).unwrap();
    let first = summary["events"][event]["steps"][0].as_u64();
    let first = first.unwrap_or_else(|| panic!("{name}: no `{event}`: {}", summary["events"]));
    assert!(
        halts[0] < first && first <= halts[1],
        "{name}: `{event}` at step {first}, halts {halts:?} do not bracket it"
    );
    assert!(reference.keys().filter(|k| k.ends_with(".vtu")).count() >= 2);
    for &halt in halts {
        let dir = tmp.path().join(format!("halted_{halt}"));
        let scene = write_scene(tmp.path(), &format!("halted_{halt}.ron"), &text(&dir));
        let out = (epivm().args(["run", "--quiet", "--halt-after", &halt.to_string()]))
            .arg(&scene)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(4),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = (epivm().args(["run", "--quiet", "--resume"]))
            .arg(&dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{name} halt {halt}: {stderr}");
        // It continued from the last checkpoint before the halt, not from the start.
        let after = format!("after step {} ", halt / every * every);
        assert!(stderr.contains(&after), "{name} halt {halt}: {stderr}");
        let resumed = contents(&dir, &reference_dir);
        assert_eq!(
            resumed.keys().collect::<Vec<_>>(),
            reference.keys().collect::<Vec<_>>(),
            "{name} halt {halt}: files"
        );
        for (file, bytes) in &reference {
            assert!(
                resumed[file] == *bytes,
                "{name} halt {halt}: {file} differs from the uninterrupted run's"
            );
        }
    }
}

/// scenes/extrusion.ron: the constricted cell leaves the layer at step 10; halts before it
/// (resumed from step 5), at it (the checkpoint of step 10 holds the extruded mesh), after it
/// and long after.
#[test]
fn the_extrusion_scene_halted_around_its_extrusion_resumes_bitwise() {
    let text = |out: &Path| shipped("extrusion", out, 5);
    halt_and_resume("extrusion", &text, 5, &[7, 10, 12, 150], "extrusion");
}

/// scenes/plate_t1.ron: its 4 defects heal by T1s at step 2; halts before them, at them, after
/// them and long after (a checkpoint every step).
#[test]
fn the_plate_t1_scene_halted_around_its_t1s_resumes_bitwise() {
    let text = |out: &Path| shipped("plate_t1", out, 1);
    halt_and_resume("plate_t1", &text, 1, &[1, 2, 3, 200], "t1");
}

/// A (6, 6) plate with 3 defects under `edge_stress`, whose loads follow the plate's edges by
/// vertex handle (`TrackedPlateEdges`, set up on the generated plate and again on the restored
/// mesh at resume): its T1s at step 2 are bracketed as above.
#[test]
fn a_loaded_plate_halted_around_its_t1s_resumes_bitwise() {
    let text = |out: &Path| {
        format!(
            r#"Scene(
    name: "restart_loaded_t1",
    seed: 1,
    output: "{}",
    checkpoint: (every: 1),
    generator: (name: "hex_plate", params: (nx: 6, ny: 6, noise: 0.02, defects: 3)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [
        (name: "orthogonal_boundary"),
        (name: "edge_stress", params: (sigma_xx: 0.2, sigma_yy: 0.0)),
    ],
    modifiers: [(name: "t1_transitions", params: (threshold: 0.05, length: "both"))],
    solver: (name: "lbfgs", stop: (max_force: 1e-6, max_steps: 400)),
    writers: [(name: "vtk", every: 50)],
)"#,
            out.display()
        )
    };
    halt_and_resume("loaded", &text, 1, &[1, 2, 4, 120], "t1");
}
