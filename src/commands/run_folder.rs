//! The output folder of a fresh `epivm run`: one that already holds a run is refused (its
//! frames would sit beside the new ones, listed by no collection), or, with `--force`, cleared
//! of the files runs write first. (`run --resume DIR` continues in its folder and does not come
//! here.)

use std::path::{Path, PathBuf};

use epivm_core::error::{ConfigError, EpivmError};

/// Whether `name` is a file an epivm run writes: `summary.json`, `checkpoint.json`, VTK frames
/// (`.vtu`, `.vtk`) and their collections (`.pvd`, `.series`). Temporary files of atomic writes
/// (`.NAME.tmp-PID-N`) are not: those of killed writes were removed just before (`run`'s
/// leftover clean-up), and a live writer's belong to its process.
fn written_by_a_run(name: &str) -> bool {
    if name.contains(".tmp-") {
        return false;
    }
    name == "summary.json"
        || name == "checkpoint.json"
        || [".vtu", ".vtk", ".pvd", ".series"]
            .iter()
            .any(|ext| name.ends_with(ext))
}

/// The files of an earlier run in `folder` (none if it does not exist), sorted.
fn run_files(folder: &Path) -> Result<Vec<PathBuf>, EpivmError> {
    let entries = match std::fs::read_dir(folder) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(EpivmError::io(folder, e)),
    };
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| EpivmError::io(folder, e))?;
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && written_by_a_run(&entry.file_name().to_string_lossy()) {
            files.push(entry.path());
        }
    }
    files.sort();
    Ok(files)
}

/// Refuses a folder holding an earlier run's files, or removes them when `force`; other files
/// are left alone.
pub fn prepare_output(folder: &Path, force: bool) -> Result<(), EpivmError> {
    let files = run_files(folder)?;
    if files.is_empty() {
        return Ok(());
    }
    if !force {
        let name = |p: &PathBuf| {
            p.file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned()
        };
        let shown: Vec<String> = files.iter().take(3).map(name).collect();
        let more = files.len().saturating_sub(shown.len());
        let more = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        return Err(ConfigError::new(
            "--out",
            format!(
                "{} already holds a run ({}{more}): pass --force to delete its run files \
                 (summary.json, checkpoint.json, .vtu/.vtk/.pvd/.series) first, choose another \
                 --out, or continue a killed run with --resume",
                folder.display(),
                shown.join(", ")
            ),
        )
        .into());
    }
    for file in files {
        std::fs::remove_file(&file).map_err(|e| EpivmError::io(&file, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_files_are_recognised() {
        for name in [
            "summary.json",
            "tissue.pvd",
            "tissue_0000100.vtu",
            "tissue.vtk.series",
            "tissue_0000001.vtk",
            "checkpoint.json",
        ] {
            assert!(written_by_a_run(name), "{name}");
        }
        // Temporary files: removed beforehand when stale, a live writer's otherwise.
        for name in [
            "notes.txt",
            "scene.ron",
            "plot.png",
            "vtu",
            ".tissue.pvd.tmp-123-0",
        ] {
            assert!(!written_by_a_run(name), "{name}");
        }
    }
}
