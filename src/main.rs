//! The `egc` command-line entry point.

fn main() -> std::process::ExitCode {
    egc::run_cli()
}
