//! `epivm reproduce fig2|fig3|fig4|table-s1|fig5 [--quick] [--out DIR] [--jobs N]` (fig5 also
//! `--protocol relaxed|paper|all --t1 off|on|both --gammas G,.. --max-h H`): run a figure's
//! sweep, then write `<out>/NAME.csv`, the PNG panels and a table of measured against theory values.

use std::path::PathBuf;
use std::process::ExitCode;

use epivm_core::error::{ConfigError, EpivmError};

use crate::reproduce::fig5::Fig5Options;
use crate::reproduce::fig5_protocol::Protocol;
use crate::reproduce::{fig2, fig3, fig4, fig5, table_s1, Options};

/// The figures `reproduce` knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Figure {
    /// Stretching: B, Y and ν against the strain (paper, Fig. 2).
    Fig2,
    /// Bending: κ (cylinder) and κ_G (sphere) against the curvature (paper, Fig. 3).
    Fig3,
    /// Plate buckling: deflection amplitude against the compressive stress (paper, Fig. 4).
    Fig4,
    /// Pre- and post-buckling slopes of the compressed plate and k_Y (paper, Table S1).
    TableS1,
    /// Icosahedral faceting of shells and defect patterning (paper, Fig. 5).
    Fig5,
}

#[derive(clap::Args)]
pub struct ReproduceArgs {
    /// Which figure.
    #[arg(value_enum)]
    pub figure: Figure,
    /// A reduced sweep (one small plate, two strains or curvatures) for tests.
    #[arg(long)]
    pub quick: bool,
    /// Output folder (default: output/reproduce/fig2, or fig2_quick with --quick).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Points run at a time (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// fig5: how the faceting and stability shells are relaxed: `relaxed` (L-BFGS to 1e-7),
    /// `paper` (the paper's staged Euler with its area-change stopping rule) or `all` (both).
    #[arg(long, value_enum, default_value = "relaxed")]
    pub protocol: ProtocolChoice,
    /// fig5: T1 transitions `off`, `on` or `both`.
    #[arg(long, value_enum, default_value = "off")]
    pub t1: T1Choice,
    /// fig5: only these Γ, comma-separated (default 0.7,1.0,1.3).
    #[arg(long, value_delimiter = ',')]
    pub gammas: Option<Vec<f64>>,
    /// fig5: only shells (h, 0) with h ≤ this (chiral ones with T ≤ h², references with h ≤ 2·this).
    #[arg(long)]
    pub max_h: Option<u32>,
}

/// `--protocol`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProtocolChoice {
    /// Full relaxation by L-BFGS.
    Relaxed,
    /// The paper's protocol.
    Paper,
    /// Both.
    All,
}

/// `--t1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum T1Choice {
    /// Without T1 transitions.
    Off,
    /// With `t1_transitions`.
    On,
    /// Both.
    Both,
}

fn fig5_options(args: &ReproduceArgs) -> Result<Fig5Options, ConfigError> {
    let protocols = match args.protocol {
        ProtocolChoice::Relaxed => vec![Protocol::Relaxed],
        ProtocolChoice::Paper => vec![Protocol::Paper],
        ProtocolChoice::All => vec![Protocol::Relaxed, Protocol::Paper],
    };
    let t1 = match args.t1 {
        T1Choice::Off => vec![false],
        T1Choice::On => vec![true],
        T1Choice::Both => vec![false, true],
    };
    if let Some(g) = args
        .gammas
        .iter()
        .flatten()
        .find(|g| !(g.is_finite() && **g > 0.0))
    {
        return Err(ConfigError::new(
            "--gammas",
            format!("must be positive, got {g}"),
        ));
    }
    if args.max_h == Some(0) {
        return Err(ConfigError::new("--max-h", "must be at least 1"));
    }
    let fig5_only = args.protocol != ProtocolChoice::Relaxed
        || args.t1 != T1Choice::Off
        || args.gammas.is_some()
        || args.max_h.is_some();
    if fig5_only && args.figure != Figure::Fig5 {
        return Err(ConfigError::new(
            "--protocol",
            "--protocol, --t1, --gammas and --max-h apply to fig5 only",
        ));
    }
    Ok(Fig5Options {
        protocols,
        t1,
        gammas: args.gammas.clone(),
        max_h: args.max_h,
    })
}

pub fn reproduce(args: ReproduceArgs) -> Result<ExitCode, EpivmError> {
    let name = match args.figure {
        Figure::Fig2 => "fig2",
        Figure::Fig3 => "fig3",
        Figure::Fig4 => "fig4",
        Figure::TableS1 => "table_s1",
        Figure::Fig5 => "fig5",
    };
    if args.jobs == Some(0) {
        return Err(ConfigError::new("--jobs", "must be at least 1").into());
    }
    // Fig. 4 and Table S1 share one sweep, so one folder.
    let folder = match args.figure {
        Figure::Fig4 | Figure::TableS1 => "buckling",
        _ => name,
    };
    let default = format!(
        "output/reproduce/{folder}{}",
        if args.quick { "_quick" } else { "" }
    );
    let fig5 = fig5_options(&args)?;
    let options = Options {
        fig5,
        quick: args.quick,
        out: args.out.unwrap_or_else(|| PathBuf::from(default)),
        jobs: args.jobs.unwrap_or_else(rayon::current_num_threads),
        progress: !args.quiet,
    };
    let start = std::time::Instant::now();
    match args.figure {
        Figure::Fig2 => fig2::reproduce(&options)?,
        Figure::Fig3 => fig3::reproduce(&options)?,
        Figure::Fig4 => fig4::reproduce(&options)?,
        Figure::TableS1 => table_s1::reproduce(&options)?,
        Figure::Fig5 => fig5::reproduce(&options)?,
    }
    println!(
        "{name}: {:.1} s -> {}",
        start.elapsed().as_secs_f64(),
        options.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
