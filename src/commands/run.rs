//! `epivm run SCENE [--out DIR]`: run a scene with a progress bar, then write `summary.json`.
//! `epivm run --resume DIR [SCENE]`: continue a killed run from its checkpoint (see
//! `epivm_core::checkpoint`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use epivm_core::checkpoint;
use epivm_core::error::{ConfigError, EpivmError};
use epivm_core::simulation::Simulation;
use indicatif::{ProgressBar, ProgressStyle};

/// The copy of the scene a checkpointing run keeps in its output folder, for `--resume DIR`.
const SCENE_COPY: &str = "scene.ron";

#[derive(clap::Args)]
pub struct RunArgs {
    /// Scene file (RON); with --resume, optional (default: the run's own copy, DIR/scene.ron).
    #[arg(required_unless_present = "resume")]
    pub scene: Option<PathBuf>,
    /// Output folder (overrides the scene's `output`).
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Continue the killed run in DIR from its last checkpoint (the scene must set
    /// `checkpoint: (every: N)`); it ends as the uninterrupted run would, bitwise.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Testing restarts: stop after step N as a kill would (no summary; exit code 4).
    #[arg(long, value_name = "N", hide = true)]
    pub halt_after: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Delete the run files of an earlier run in the output folder first (without it, a folder
    /// holding a run is refused).
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
}

/// Resolution of the progress bar.
const PROGRESS_UNITS: u64 = 1000;

/// Progress toward the target force on a log scale, in [0, PROGRESS_UNITS]: 0 at the first
/// reported force, full at the target (a run's force falls roughly exponentially, so this is
/// what an ETA can extrapolate; the step count toward `max_steps` is not: most runs converge
/// long before it).
fn force_progress(start: f64, force: f64, target: f64) -> u64 {
    if !(force.is_finite() && force > 0.0) || force <= target {
        return if force <= target { PROGRESS_UNITS } else { 0 };
    }
    if start <= target {
        return PROGRESS_UNITS;
    }
    let fraction = (start / force).ln() / (start / target).ln();
    (fraction.clamp(0.0, 1.0) * PROGRESS_UNITS as f64) as u64
}

/// The scene and output folder of a fresh run; the folder's leftovers of killed writes and an
/// old checkpoint are removed, and a checkpointing run keeps a copy of its scene.
fn fresh(
    scene_path: &Path,
    out: Option<PathBuf>,
    force: bool,
) -> Result<(Simulation, PathBuf), EpivmError> {
    let (text, scene) = super::read_scene(scene_path)?;
    let output = out.unwrap_or_else(|| scene.output.clone());
    let checkpointing = scene.checkpoint.is_some();
    let origin = scene_path.display().to_string();
    let simulation = Simulation::build(scene).map_err(|e| e.located(&origin, &text))?;
    tidy(&output)?;
    super::run_folder::prepare_output(&output, force)?;
    let old = output.join(checkpoint::FILE_NAME);
    if old.exists() {
        std::fs::remove_file(&old).map_err(|e| EpivmError::io(&old, e))?;
    }
    if checkpointing {
        std::fs::create_dir_all(&output).map_err(|e| EpivmError::io(&output, e))?;
        let copy = output.join(SCENE_COPY);
        epivm_writers::atomic::write_atomically(&copy, |w| {
            std::io::Write::write_all(w, text.as_bytes())
        })
        .map_err(|e| EpivmError::io(&copy, e))?;
    }
    Ok((simulation, output))
}

/// The run to continue in `dir`, refused when it finished or never checkpointed, or when the
/// scene differs from the checkpoint's.
fn resumed(dir: &Path, scene_path: Option<&Path>) -> Result<Simulation, EpivmError> {
    let refuse = |why: String| ConfigError::new("--resume", why);
    if dir.join("summary.json").exists() {
        return Err(refuse(format!(
            "the run in {} has finished (it has a summary.json): nothing to resume; start a new              run to run it again",
            dir.display()
        ))
        .into());
    }
    let copy = dir.join(SCENE_COPY);
    let scene_path = scene_path.unwrap_or(&copy);
    if !scene_path.exists() && !dir.join(checkpoint::FILE_NAME).exists() {
        checkpoint::read_checkpoint(dir, "--resume")?; // says why there is none
    }
    let (text, scene) = super::read_scene(scene_path)?;
    tidy(dir)?;
    Simulation::resume(scene, dir, "--resume")
        .map_err(|e| e.located(&scene_path.display().to_string(), &text))
}

/// Removes what killed writes left in `dir` (their processes are gone), saying so.
fn tidy(dir: &Path) -> Result<(), EpivmError> {
    if !dir.is_dir() {
        return Ok(());
    }
    let removed = epivm_writers::leftovers::remove_stale_temporaries(dir)
        .map_err(|e| EpivmError::io(dir, e))?;
    if !removed.is_empty() {
        eprintln!(
            "note: removed {} temporary file(s) of killed writes in {}",
            removed.len(),
            dir.display()
        );
    }
    Ok(())
}

/// `  events: t1 3, t1_refused 1` (empty without events), for the progress bar.
fn events_text(events: &[(String, usize)]) -> String {
    if events.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = events.iter().map(|(k, n)| format!("{k} {n}")).collect();
    format!("  events: {}", parts.join(", "))
}

pub fn run(args: RunArgs) -> Result<ExitCode, EpivmError> {
    let (mut simulation, output) = match &args.resume {
        Some(dir) => {
            let simulation = resumed(dir, args.scene.as_deref())?;
            let step = simulation.state.step;
            eprintln!(
                "resuming {} after step {step} (its checkpoint)",
                dir.display()
            );
            (simulation, dir.clone())
        }
        None => fresh(
            args.scene.as_deref().expect("clap requires it"),
            args.out,
            args.force,
        )?,
    };
    if let Some(step) = args.halt_after {
        simulation.halt_after(step);
    }
    let stop = simulation.scene.solver.stop.clone();
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(PROGRESS_UNITS)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {percent:>3}% of log(force/target), ETA {eta}  {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let mut first_force = None;
    let outcome = simulation.run_until(&output, |p| {
        if p.step % 10 == 0 {
            let start = *first_force.get_or_insert(p.max_force);
            bar.set_position(force_progress(start, p.max_force, stop.max_force));
            bar.set_message(format!(
                "step {}/{}  max force = {:.3e} -> {:.0e}  E = {:.10}  dt = {:.2e}{}",
                p.step,
                stop.max_steps,
                p.max_force,
                stop.max_force,
                p.energy,
                p.dt,
                events_text(&p.events)
            ));
        }
    })?;
    bar.finish_and_clear();
    let Some(outcome) = outcome else {
        eprintln!(
            "halted after step {} (--halt-after)",
            args.halt_after.unwrap_or_default()
        );
        return Ok(ExitCode::from(4));
    };
    let summary_path = output.join("summary.json");
    epivm_writers::summary::write_summary(&summary_path, &outcome.summary)?;
    // Finished: the checkpoint has served (a --resume now says the run finished).
    let spent = output.join(checkpoint::FILE_NAME);
    if spent.exists() {
        std::fs::remove_file(&spent).map_err(|e| EpivmError::io(&spent, e))?;
    }
    let s = &outcome.summary;
    // The volume error is the volume constraint's observable: absent without one.
    let volume_error = s
        .observables
        .get("max_volume_error")
        .and_then(|v| v.as_f64())
        .map(|e| format!(", max volume error {e:.1e}"))
        .unwrap_or_default();
    println!(
        "{}: {} after {} steps, E = {:.12}, max force {:.3e}{volume_error}, {:.2} s -> {}",
        s.scene,
        if s.converged {
            "converged"
        } else {
            "not converged"
        },
        s.steps,
        s.energy,
        s.max_force,
        s.wall_seconds,
        output.display()
    );
    for (kind, record) in &s.events {
        println!("  {kind}: {} event(s)", record.count);
    }
    // A missing font must not fail a finished run: say so and go on.
    match super::tissue_plot::plot_tissue_sides(&output) {
        Ok(Some(path)) => println!("  side distribution plot: {}", path.display()),
        Ok(None) => {}
        Err(e) => eprintln!("warning: no side distribution plot: {e}"),
    }
    if let Some(d) = &outcome.diagnosis {
        eprintln!("error: simulation diverged: {d}");
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_logarithmic_in_the_force() {
        assert_eq!(force_progress(1.0, 1.0, 1e-6), 0);
        assert_eq!(force_progress(1.0, 1e-3, 1e-6), PROGRESS_UNITS / 2);
        assert_eq!(force_progress(1.0, 1e-6, 1e-6), PROGRESS_UNITS);
        assert_eq!(force_progress(1.0, 1e-9, 1e-6), PROGRESS_UNITS);
        assert_eq!(
            force_progress(1.0, 10.0, 1e-6),
            0,
            "a rising force shows no progress"
        );
        assert_eq!(force_progress(1.0, f64::NAN, 1e-6), 0);
    }
}
