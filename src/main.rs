//! The `egc` command-line entry point.

// mimalloc instead of the system allocator: checking a large file is mostly small
// allocations (AST nodes, names), where it is measurably faster.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    egc::run_cli()
}
