//! Text -> AST: the pest grammar (`grammar/eventgraph.pest`), with spans and
//! per-statement recovery.

pub mod ast;
mod build;
mod error;
mod keywords;
mod parser;
mod scan;

pub use parser::{MAX_DEPTH, MAX_OPERATORS, parse, parse_expr};
