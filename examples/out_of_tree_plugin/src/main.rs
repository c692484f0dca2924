use out_of_tree_plugin as _;
fn main() -> std::process::ExitCode {
    epivm::cli::main()
}
