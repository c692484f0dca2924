//! `epivm theory --gamma-apical A --gamma-basal B`: the continuum theory's numbers.

use std::process::ExitCode;

use epivm_core::error::{ConfigError, EpivmError};
use epivm_plugins::theory::report::{format_report, report_with};
use epivm_plugins::theory::{DEFAULT_K_C, DEFAULT_K_ICO, DEFAULT_K_Y};

/// Options of `epivm theory` (numbers may be negative on the command line, so that a negative
/// tension is refused as a value, not as an unknown flag).
#[derive(clap::Args)]
pub struct TheoryArgs {
    /// Apical tension Γa.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub gamma_apical: f64,
    /// Basal tension Γb.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub gamma_basal: f64,
    /// Non-affinity correction of κ.
    #[arg(long, default_value_t = DEFAULT_K_C, allow_negative_numbers = true)]
    pub k_c: f64,
    /// Nonlinearity correction of the icosahedral threshold.
    #[arg(long, default_value_t = DEFAULT_K_ICO, allow_negative_numbers = true)]
    pub k_ico: f64,
    /// Post-buckling stiffness correction.
    #[arg(long, default_value_t = DEFAULT_K_Y, allow_negative_numbers = true)]
    pub k_y: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `epivm theory`.
pub fn theory(args: TheoryArgs) -> Result<ExitCode, EpivmError> {
    for (name, v) in [
        ("--gamma-apical", args.gamma_apical),
        ("--gamma-basal", args.gamma_basal),
        ("--k-c", args.k_c),
        ("--k-ico", args.k_ico),
        ("--k-y", args.k_y),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(
                ConfigError::new(name, format!("must be a positive number, got {v}")).into(),
            );
        }
    }
    let lines = report_with(
        args.gamma_apical,
        args.gamma_basal,
        args.k_c,
        args.k_ico,
        args.k_y,
    );
    // Tensions so large that the closed forms overflow (1e308) give no numbers worth printing.
    if let Some(line) = lines.iter().find(|l| !l.value.is_finite()) {
        return Err(ConfigError::new(
            "--gamma-apical/--gamma-basal",
            format!(
                "the theory's {} is {} for these tensions: outside the range where its closed forms are finite",
                line.key, line.value
            ),
        )
        .into());
    }
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = lines
            .iter()
            .map(|l| (l.key.to_owned(), serde_json::json!(l.value)))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&map).expect("numbers serialise")
        );
    } else {
        print!("{}", format_report(&lines));
    }
    Ok(ExitCode::SUCCESS)
}
