//! The `egc` command-line entry point.

fn main() -> std::process::ExitCode {
    egc::cli::main()
}
