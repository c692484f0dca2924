//! `epivm run SCENE [--out DIR]`: run a scene with a progress bar, then write `summary.json`.
//! `epivm run --resume DIR [SCENE]`: continue a killed run from its checkpoint (see
//! `epivm_core::checkpoint`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use epivm_core::checkpoint;
use epivm_core::error::{ConfigError, EpivmError};
use epivm_core::scene::Scene;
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
}

/// The scene and output folder of a fresh run; the folder's leftovers of killed writes and an
/// old checkpoint are removed, and a checkpointing run keeps a copy of its scene.
fn fresh(scene_path: &Path, out: Option<PathBuf>) -> Result<(Simulation, PathBuf), EpivmError> {
    let text = std::fs::read_to_string(scene_path).map_err(|e| {
        ConfigError::new(
            scene_path.display().to_string(),
            format!("cannot read scene: {e}"),
        )
    })?;
    let scene = Scene::from_ron(&text, &scene_path.display().to_string())?;
    let output = out.unwrap_or_else(|| scene.output.clone());
    let checkpointing = scene.checkpoint.is_some();
    let simulation = Simulation::build(scene)?;
    tidy(&output)?;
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
    let scene = Scene::from_file(scene_path)?;
    tidy(dir)?;
    Simulation::resume(scene, dir, "--resume")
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
        None => fresh(args.scene.as_deref().expect("clap requires it"), args.out)?,
    };
    if let Some(step) = args.halt_after {
        simulation.halt_after(step);
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(simulation.scene.solver.stop.max_steps as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} steps  {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_position(simulation.state.step as u64); // a resumed run starts at its checkpoint
    let outcome = simulation.run_until(&output, |p| {
        if p.step % 10 == 0 {
            bar.set_position(p.step as u64);
            bar.set_message(format!(
                "E = {:.10}  max force = {:.3e}  dt = {:.2e}{}",
                p.energy,
                p.max_force,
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
    if let Some(d) = &outcome.diagnosis {
        eprintln!("error: simulation diverged: {d}");
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}
