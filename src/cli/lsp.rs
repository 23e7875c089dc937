//! `egc lsp`: the language server, speaking the protocol on stdin/stdout.

use std::process::ExitCode;

use clap::Args;
use lsp_server::Connection;

use super::EXIT_FAILURE;

#[derive(Debug, Args)]
pub struct LspArgs {
    /// Accepted for editors that pass it; stdio is the only transport.
    #[arg(long)]
    pub stdio: bool,
}

pub fn run(_args: &LspArgs) -> ExitCode {
    let (connection, io_threads) = Connection::stdio();
    let served = crate::lsp::run(&connection);
    // The writer thread ends once every sender is gone.
    drop(connection);
    let joined = io_threads.join();
    match (served, joined) {
        (Ok(()), Ok(())) => ExitCode::SUCCESS,
        (Err(e), _) => {
            eprintln!("error: language server: {e}");
            ExitCode::from(EXIT_FAILURE)
        }
        (_, Err(e)) => {
            eprintln!("error: language server i/o: {e}");
            ExitCode::from(EXIT_FAILURE)
        }
    }
}
