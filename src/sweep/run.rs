//! Running a sweep's points: each in its own folder `points/ID/`, resumable, optionally one shard
//! of many.
//!
//! A point's folder holds `scene.ron` (the exact scene it ran, written before the run),
//! `summary.json` once it finished, or `error.txt` if it failed. A point is finished when its
//! `summary.json` exists *and* its `scene.ron` is the point's scene: a template edited since
//! is reported, never silently kept. Every row of `sweep.csv` is built from the `summary.json`
//! on disk, whether the point ran now or earlier, so a killed-and-resumed sweep, a re-run of a
//! finished one, a merge of shards and an uninterrupted run give the same rows, bit for bit.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use epivm_core::error::EpivmError;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::csv::write_csv;
use super::SweepPoint;

/// The scene a point ran, beside its results.
const SCENE_FILE: &str = "scene.ron";
/// Why a point failed (it is retried on the next run).
const ERROR_FILE: &str = "error.txt";

/// The outcome of one point (`summary` is the parsed `summary.json`).
#[derive(Debug, Clone)]
pub struct PointResult {
    /// The point.
    pub point: SweepPoint,
    /// Its summary, when it finished.
    pub summary: Option<serde_json::Value>,
    /// Why it did not, when it failed.
    pub error: Option<String>,
}

/// One of `count` shards of a sweep: the points whose position in the grid is `index` mod `count`
/// (round robin, so heavy and light corners of the grid spread over the shards).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based, as Slurm's `SLURM_ARRAY_TASK_ID` for `--array=0-(N-1)`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("expected I/N (e.g. 0/4), got `{text}`"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("shard index `{i}` is not a non-negative integer"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("shard count `{n}` is not a positive integer"))?;
        if count == 0 || index >= count {
            return Err(format!("need 0 <= I < N, got {index}/{count}"));
        }
        Ok(Self { index, count })
    }

    /// Whether the point at position `position` of the grid belongs to this shard.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index
    }

    /// `shards/shard_I_of_N.csv`, the rows of this shard's points.
    pub fn csv_name(&self) -> String {
        format!("shard_{}_of_{}.csv", self.index, self.count)
    }
}

/// The folder of a point.
pub fn point_folder(output: &Path, point: &SweepPoint) -> PathBuf {
    output.join("points").join(point.id())
}

/// The summary of a point that finished with this very scene; an error if its folder holds the
/// results of another scene.
fn finished(point: &SweepPoint, folder: &Path) -> Result<Option<serde_json::Value>, String> {
    let Ok(text) = std::fs::read_to_string(folder.join("summary.json")) else {
        return Ok(None);
    };
    // Folders written before fingerprints existed have no scene.ron: taken as they are.
    if let Ok(ran) = std::fs::read_to_string(folder.join(SCENE_FILE)) {
        if ran != point.scene {
            return Err(format!(
                "{} holds the results of a different scene (the template or grid changed since \
                 it ran): delete that folder or run into another --out",
                folder.display()
            ));
        }
    }
    match serde_json::from_str(&text) {
        Ok(value) => Ok(Some(value)),
        Err(_) => Ok(None), // unreadable: run again
    }
}

fn run_point(point: &SweepPoint, folder: &Path) -> Result<serde_json::Value, String> {
    if let Some(summary) = finished(point, folder)? {
        return Ok(summary);
    }
    std::fs::create_dir_all(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let write = |name: &str, text: &str| {
        epivm_writers::atomic::write_atomically(folder.join(name), |w| {
            std::io::Write::write_all(w, text.as_bytes())
        })
        .map_err(|e| e.to_string())
    };
    write(SCENE_FILE, &point.scene)?;
    let outcome = (|| {
        let scene = Scene::from_ron(&point.scene, &point.id()).map_err(|e| e.to_string())?;
        let mut simulation = Simulation::build(scene).map_err(|e| e.to_string())?;
        let outcome = simulation.run(folder, |_| {}).map_err(|e| e.to_string())?;
        epivm_writers::summary::write_summary(&folder.join("summary.json"), &outcome.summary)
            .map_err(|e| e.to_string())
    })();
    match outcome {
        Ok(()) => {
            let _ = std::fs::remove_file(folder.join(ERROR_FILE));
            // The row comes from the file, as for a point resumed later.
            finished(point, folder)?.ok_or_else(|| "summary.json unreadable after writing".into())
        }
        Err(e) => {
            write(ERROR_FILE, &e)?;
            Err(e)
        }
    }
}

/// Runs every point under `output/points/ID/` with `jobs` points at a time; writes `sweep.csv`.
pub fn run_sweep(
    points: Vec<SweepPoint>,
    output: &Path,
    jobs: usize,
    show_progress: bool,
) -> Result<Vec<PointResult>, EpivmError> {
    run_shard(points, output, jobs, show_progress, None)
}

/// Runs the points of `shard` (all points when `None`). The CSV (`sweep.csv`, or
/// `shards/shard_I_of_N.csv` for a shard) is rewritten atomically after every finished point,
/// rows in grid order, so a killed sweep leaves the rows of what it finished.
pub fn run_shard(
    points: Vec<SweepPoint>,
    output: &Path,
    jobs: usize,
    show_progress: bool,
    shard: Option<Shard>,
) -> Result<Vec<PointResult>, EpivmError> {
    let csv = match shard {
        None => output.join("sweep.csv"),
        Some(s) => output.join("shards").join(s.csv_name()),
    };
    let mine: Vec<SweepPoint> = points
        .into_iter()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|s| s.owns(*k)))
        .map(|(_, p)| p)
        .collect();
    for dir in [
        output.join("points"),
        csv.parent().unwrap_or(output).to_path_buf(),
    ] {
        std::fs::create_dir_all(&dir).map_err(|e| EpivmError::io(&dir, e))?;
    }
    let bar = if show_progress {
        ProgressBar::new(mine.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} points  {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| EpivmError::io(output, e))?;
    let done: Mutex<Vec<Option<PointResult>>> = Mutex::new(vec![None; mine.len()]);
    let csv_error: Mutex<Option<EpivmError>> = Mutex::new(None);
    pool.install(|| {
        mine.par_iter().enumerate().for_each(|(k, point)| {
            let outcome = run_point(point, &point_folder(output, point));
            bar.inc(1);
            bar.set_message(point.id());
            let result = PointResult {
                point: point.clone(),
                error: outcome.as_ref().err().cloned(),
                summary: outcome.ok(),
            };
            let mut done = done.lock().expect("no panic while holding the lock");
            done[k] = Some(result);
            let finished: Vec<PointResult> = done.iter().flatten().cloned().collect();
            if let Err(e) = write_csv(&csv, &finished) {
                *csv_error.lock().expect("no panic while holding the lock") = Some(e);
            }
        })
    });
    bar.finish_and_clear();
    if let Some(e) = csv_error
        .into_inner()
        .expect("no panic while holding the lock")
    {
        return Err(e);
    }
    let results: Vec<PointResult> = done
        .into_inner()
        .expect("no panic while holding the lock")
        .into_iter()
        .flatten()
        .collect();
    write_csv(&csv, &results)?; // also when there were no points
    Ok(results)
}

/// Collects the finished points of every shard into `sweep.csv`, the file a local run of the
/// whole sweep writes. Points not finished (never run, failed, or run with another scene) get
/// their error in the CSV's `error` column and are returned as errors.
pub fn merge(points: Vec<SweepPoint>, output: &Path) -> Result<Vec<PointResult>, EpivmError> {
    let results: Vec<PointResult> = points
        .into_iter()
        .map(|point| {
            let folder = point_folder(output, &point);
            let outcome = finished(&point, &folder).and_then(|summary| {
                summary.ok_or_else(|| {
                    std::fs::read_to_string(folder.join(ERROR_FILE))
                        .unwrap_or_else(|_| format!("not run: no summary in {}", folder.display()))
                })
            });
            PointResult {
                point,
                error: outcome.as_ref().err().cloned(),
                summary: outcome.ok(),
            }
        })
        .collect();
    write_csv(&output.join("sweep.csv"), &results)?;
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_from_a_summary_keep_every_bit() {
        // serde_json's default float parser is not correctly rounded; without its
        // `float_roundtrip` feature resumed sweeps differed from uninterrupted ones in the last
        // digit. Values of every magnitude, from a fixed bit pattern generator.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state);
            if !x.is_finite() {
                continue;
            }
            let text = serde_json::to_string(&x).unwrap();
            let back: f64 = serde_json::from_str(&text).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{text}");
        }
    }

    #[test]
    fn shards_parse_and_partition_the_grid_round_robin() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1/0", "x/2", "3", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let shards: Vec<Shard> = (0..3).map(|i| Shard { index: i, count: 3 }).collect();
        for position in 0..10 {
            let owners = shards.iter().filter(|s| s.owns(position)).count();
            assert_eq!(owners, 1, "point {position} belongs to exactly one shard");
        }
    }
}
