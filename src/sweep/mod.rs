//! The sweep runner every reproduction uses: a scene template and a parameter grid expand into
//! points; points run in parallel across cores with a progress bar; a point whose folder already
//! holds a `summary.json` of the same scene is finished and skipped (so a killed sweep resumes);
//! `sweep.csv` gets one row per finished point with its parameters and its summary, rewritten
//! atomically after every point.
//!
//! Sweep files (RON) name a template whose `{{name}}` placeholders the grid fills:
//! ```ron
//! Sweep(
//!     name: "gamma_scan",
//!     scene: "shell_template.ron",            // relative to the sweep file
//!     output: "output/gamma_scan",
//!     grid: [("gamma", ["0.7", "1.0", "1.3"]), ("h", ["2", "5"])],   // Cartesian product
//! )
//! ```
//!
//! A sweep too large for one machine is cut into shards ([`Shard`], `--shard I/N`), each run by
//! one task of a Slurm array job ([`slurm`]); the shards write into the same point folders and
//! [`merge`] collects them into the `sweep.csv` a local run writes.

use std::path::{Path, PathBuf};

use epivm_core::error::ConfigError;
use serde::Deserialize;

/// `sweep.csv`: one row per point.
pub mod csv;
/// Running points: resume, fingerprints, shards, merge.
pub mod run;
/// Slurm array-job scripts for sharded sweeps.
pub mod slurm;

pub use run::{merge, run_shard, run_sweep, PointResult, Shard};

/// A sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, rename = "Sweep")]
pub struct SweepFile {
    /// Name printed in reports.
    pub name: String,
    /// Scene template, relative to the sweep file.
    pub scene: PathBuf,
    /// Output folder (points, `sweep.csv`).
    pub output: PathBuf,
    /// Parameter names and their values; the points are the Cartesian product.
    pub grid: Vec<(String, Vec<String>)>,
}

/// One point: its parameters and the scene text they produce.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// (name, value) in grid order.
    pub params: Vec<(String, String)>,
    /// The template with every placeholder filled.
    pub scene: String,
}

impl SweepPoint {
    /// Folder name, e.g. `gamma=0.7,h=2` → `gamma_0.7__h_2`.
    pub fn id(&self) -> String {
        let id: Vec<String> = self
            .params
            .iter()
            .map(|(k, v)| format!("{k}_{v}"))
            .collect();
        id.join("__").replace(['/', '\\', ' ', ':'], "-")
    }
}

/// Fills `{{name}}` placeholders of `template` with every combination of the grid.
pub fn expand(
    template: &str,
    grid: &[(String, Vec<String>)],
) -> Result<Vec<SweepPoint>, ConfigError> {
    for (i, (name, values)) in grid.iter().enumerate() {
        if grid[..i].iter().any(|(earlier, _)| earlier == name) {
            return Err(ConfigError::new(
                format!("grid.{name}"),
                "appears twice in the grid (each parameter once, with all its values)",
            ));
        }
        if !template.contains(&format!("{{{{{name}}}}}")) {
            return Err(ConfigError::new(
                format!("grid.{name}"),
                "the scene template has no {{".to_owned() + name + "}} placeholder",
            ));
        }
        if values.is_empty() {
            return Err(ConfigError::new(
                format!("grid.{name}"),
                "needs at least one value",
            ));
        }
        if let Some(v) = values
            .iter()
            .enumerate()
            .find_map(|(k, v)| values[..k].contains(v).then_some(v))
        {
            return Err(ConfigError::new(
                format!("grid.{name}"),
                format!("value \"{v}\" appears twice"),
            ));
        }
    }
    let mut points = vec![SweepPoint {
        params: Vec::new(),
        scene: template.to_owned(),
    }];
    for (name, values) in grid {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut params = p.params.clone();
                    params.push((name.clone(), v.clone()));
                    SweepPoint {
                        params,
                        scene: p.scene.replace(&format!("{{{{{name}}}}}"), v),
                    }
                })
            })
            .collect();
    }
    Ok(points)
}

/// Reads a sweep file and its template.
pub fn load(path: &Path) -> Result<(SweepFile, Vec<SweepPoint>), ConfigError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new(&origin, format!("cannot read sweep: {e}")))?;
    let sweep: SweepFile = ron::Options::default()
        .from_str(&text)
        .map_err(|e| ConfigError::new(&origin, format!("malformed sweep: {e}")))?;
    let template_path = path.parent().unwrap_or(Path::new(".")).join(&sweep.scene);
    let template = std::fs::read_to_string(&template_path).map_err(|e| {
        ConfigError::new(
            "scene",
            format!("cannot read {}: {e}", template_path.display()),
        )
    })?;
    let points = expand(&template, &sweep.grid)?;
    Ok((sweep, points))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(entries: &[(&str, &[&str])]) -> Vec<(String, Vec<String>)> {
        entries
            .iter()
            .map(|(k, vs)| (k.to_string(), vs.iter().map(|v| v.to_string()).collect()))
            .collect()
    }

    #[test]
    fn the_grid_expands_to_its_cartesian_product() {
        let grid = grid(&[("a", &["1", "2"]), ("b", &["x", "y", "z"])]);
        let points = expand("A={{a}} B={{b}}", &grid).unwrap();
        assert_eq!(points.len(), 6);
        assert_eq!(points[4].scene, "A=2 B=y");
        assert_eq!(points[4].id(), "a_2__b_y");
        assert!(expand("no placeholder", &grid).is_err());
    }

    #[test]
    fn a_duplicated_grid_key_is_refused_naming_it() {
        // It used to label rows with both values while every point ran the first.
        let e = expand("A={{a}}", &grid(&[("a", &["1"]), ("a", &["2"])])).unwrap_err();
        assert_eq!(e.field, "grid.a");
        assert!(e.message.contains("twice"), "{e}");
        let e = expand("A={{a}}", &grid(&[("a", &["1", "1"])])).unwrap_err();
        assert!(e.message.contains("\"1\" appears twice"), "{e}");
    }
}
