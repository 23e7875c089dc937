//! `egc lsp`: the language server, speaking the protocol on stdin/stdout.

use std::process::ExitCode;

use clap::Args;

use super::EXIT_FAILURE;
use egc::lsp::Ended;

#[derive(Debug, Args)]
pub struct LspArgs {
    /// Accepted for editors that pass it; stdio is the only transport.
    #[arg(long)]
    pub stdio: bool,
}

pub fn run(_args: &LspArgs) -> ExitCode {
    match egc::lsp::serve(std::io::stdin(), std::io::stdout().lock()) {
        Ok(Ended::AfterShutdown) => ExitCode::SUCCESS,
        // The protocol's status for an `exit` without `shutdown`.
        Ok(Ended::WithoutShutdown) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: language server: {e}");
            ExitCode::from(EXIT_FAILURE)
        }
    }
}
