//! The subcommands of the `epivm` binary.

/// `epivm bench`: kernel throughput and the solvers' speed–accuracy benchmark.
pub mod bench;
/// `epivm bench kernels`: energy + gradient + volume rows per shell size, 1 and 2 threads.
pub mod bench_kernels;
/// `epivm bench reindex`: the re-index after a topology event against one solver iteration.
pub mod bench_reindex;
/// `epivm bench relax`: every solver to several force tolerances against a reference.
pub mod bench_relax;
/// relax.png drawn from relax.csv.
pub mod bench_relax_plot;
/// The per-iteration breakdown of `bench relax` (kernel / projection / restore / line search).
pub mod bench_relax_profile;
/// `bench relax --large / --scaling / --huge`: the large shells and the growth exponent.
pub mod bench_relax_sizes;
/// `bench relax --second-order`: the assembled-Hessian solver against L-BFGS and newton.
pub mod bench_second_order;
/// `epivm check`: validate a scene without running it.
pub mod check;
/// `epivm plugins`: the registered plugins and their parameters.
pub mod plugins;
/// `epivm reproduce fig2|fig3`: the paper's stretching and bending figures.
pub mod reproduce;
pub mod run;
/// The output folder of a fresh run: refused when it holds a run, cleared with `--force`.
pub mod run_folder;
/// `epivm scene-help`: every scene field, from the scene types' schema.
pub mod scene_help;
pub mod sweep;
pub mod theory;
/// `tissue_sides.png` from a growth run's `tissue.csv`.
pub mod tissue_plot;

use std::path::Path;

use epivm_core::error::{ConfigError, EpivmError};
use epivm_core::scene::Scene;

/// A scene file's text and its scene; an error in a field gives where the field is written
/// (`file:line:column`). Errors that come later from the same text (a plugin's parameters,
/// read when the simulation is built) are located with [`EpivmError::located`] and the text.
pub fn read_scene(path: &Path) -> Result<(String, Scene), EpivmError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new(&origin, format!("cannot read scene: {e}")))?;
    let scene = Scene::from_ron(&text, &origin).map_err(|e| e.located(&origin, &text))?;
    Ok((text, scene))
}
