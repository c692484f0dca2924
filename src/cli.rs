//! The `epivm` command line, reusable by a binary that links plugins of its own:
//!
//! ```ignore
//! use my_plugins as _; // links the crate, so its registrations are kept
//! fn main() -> std::process::ExitCode {
//!     epivm::cli::main()
//! }
//! ```
//!
//! Every subcommand, flag, exit code (0 ok, 1 not converged or failed checks where a command
//! says so, 2 bad input, 3 diverged) and the progress bar are those of `epivm`; `epivm plugins`
//! lists the plugins of every crate linked into the binary.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands;

#[derive(Parser)]
#[command(
    name = "epivm",
    version,
    about = "Three-dimensional vertex model of epithelia"
)]
struct Cli {
    /// Worker threads (default: all cores; results do not depend on it).
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write its output (VTK frames, summary.json).
    Run(commands::run::RunArgs),
    /// Validate a scene (parse, build every component, check the mesh) without running it.
    Check(commands::check::CheckArgs),
    /// List the registered plugins with their parameters.
    Plugins(commands::plugins::PluginsArgs),
    /// Print the continuum theory (moduli, bending constants, thresholds) for given tensions.
    Theory(commands::theory::TheoryArgs),
    /// Benchmarks: kernel throughput (1 and 2 threads) and solver speed against accuracy.
    Bench(commands::bench::BenchArgs),
    /// Reproduce a figure of the paper (sweep, CSV, PNG plots, table against the theory).
    Reproduce(commands::reproduce::ReproduceArgs),
    /// Run a parameter sweep (resumable, parallel) and write sweep.csv.
    Sweep(commands::sweep::SweepArgs),
}

/// Runs the command line of the process (`std::env::args`) and returns its exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(threads) = cli.threads {
        if threads == 0 {
            eprintln!("error: --threads: must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
        {
            eprintln!("error: --threads: {e}");
            return ExitCode::from(2);
        }
    }
    let result = match cli.command {
        Command::Run(args) => commands::run::run(args),
        Command::Check(args) => commands::check::check(args),
        Command::Plugins(args) => commands::plugins::plugins(args),
        Command::Theory(args) => commands::theory::theory(args),
        Command::Bench(args) => commands::bench::bench(args),
        Command::Reproduce(args) => commands::reproduce::reproduce(args),
        Command::Sweep(args) => commands::sweep::sweep(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
