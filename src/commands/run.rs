//! `epivm run SCENE [--out DIR]`: run a scene with a progress bar, then write `summary.json`.

use std::path::PathBuf;
use std::process::ExitCode;

use epivm_core::error::EpivmError;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use indicatif::{ProgressBar, ProgressStyle};

#[derive(clap::Args)]
pub struct RunArgs {
    /// Scene file (RON).
    pub scene: PathBuf,
    /// Output folder (overrides the scene's `output`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Delete the run files of an earlier run in the output folder first (without it, a folder
    /// holding a run is refused).
    #[arg(long)]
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

/// `  events: t1 3, t1_refused 1` (empty without events), for the progress bar.
fn events_text(events: &[(String, usize)]) -> String {
    if events.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = events.iter().map(|(k, n)| format!("{k} {n}")).collect();
    format!("  events: {}", parts.join(", "))
}

pub fn run(args: RunArgs) -> Result<ExitCode, EpivmError> {
    let scene = Scene::from_file(&args.scene)?;
    let output = args.out.clone().unwrap_or_else(|| scene.output.clone());
    let mut simulation = Simulation::build(scene)?;
    super::run_folder::prepare_output(&output, args.force)?;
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
    let outcome = simulation.run(&output, |p| {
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
    let summary_path = output.join("summary.json");
    epivm_writers::summary::write_summary(&summary_path, &outcome.summary)?;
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
