//! `epivm check SCENE`: parse and build everything, check the mesh, write nothing.

use std::path::PathBuf;
use std::process::ExitCode;

use epivm_core::error::EpivmError;
use epivm_core::simulation::Simulation;

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Scene file (RON).
    pub scene: PathBuf,
}

pub fn check(args: CheckArgs) -> Result<ExitCode, EpivmError> {
    let (text, scene) = super::read_scene(&args.scene)?;
    let name = scene.name.clone();
    let simulation = Simulation::build(scene)
        .map_err(|e| e.located(&args.scene.display().to_string(), &text))?;
    // The worst constraint residual of the generated state (any constraint, not only volumes).
    let residual = simulation
        .system
        .worst_residual(simulation.positions())
        .map(|r| {
            format!(
                "; the generated state is {:.1e} off `{}` (its largest residual), which `run` \
                 projects away before the first step",
                r.residual, r.constraint
            )
        })
        .unwrap_or_default();
    println!(
        "{}: ok ({} cells, {} vertices, forces: {}, constraints: {}{residual})",
        name,
        simulation.system.index.cell_count(),
        simulation.system.index.vertex_count(),
        simulation.system.force_names().join(", "),
        simulation.system.constraint_names().join(", "),
    );
    Ok(ExitCode::SUCCESS)
}
