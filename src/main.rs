//! `epivm`: cell-based simulation of epithelia with the three-dimensional vertex model.

fn main() -> std::process::ExitCode {
    epivm::cli::main()
}
