//! `epivm plugins`: every registered plugin, its one-line description and parameters.
//!
//! Both the table and `--json` come from each plugin's parameter schema (derived from the serde
//! struct the scene parser fills), so they show exactly what a scene may write.

use std::process::ExitCode;

use epivm_core::error::EpivmError;
use epivm_core::registry::all_plugins;

/// The arguments of `epivm plugins`.
#[derive(clap::Args)]
pub struct PluginsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Prints the plugins linked into this binary.
pub fn plugins(args: PluginsArgs) -> Result<ExitCode, EpivmError> {
    let all = all_plugins();
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&all).expect("plugin infos serialise")
        );
        return Ok(ExitCode::SUCCESS);
    }
    for p in &all {
        println!("{:<18} {:<22} {}", p.kind.as_str(), p.name, p.description);
        for param in &p.params {
            let default = match (&param.default, param.required) {
                (_, true) => " (required)".to_owned(),
                (Some(d), false) => format!(" = {d}"),
                (None, false) => " (optional)".to_owned(),
            };
            println!(
                "{:<41}   {}: {}{} — {}",
                "", param.name, param.kind, default, param.description
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
