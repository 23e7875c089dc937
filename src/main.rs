//! The `egc` command line: one file per subcommand in `cli/`, each parsing its flags,
//! calling the library (`egc`) and printing.

mod cli;

// mimalloc instead of the system allocator: checking a large file is mostly small
// allocations (AST nodes, names), where it is measurably faster.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    cli::main()
}
