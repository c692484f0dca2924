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
    let outcome = simulation.run(&output, |p| {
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
