//! Text -> AST: the pest grammar (`grammar/eventgraph.pest`), with spans and
//! per-statement recovery.

extern crate alloc; // pest's parser, derived without `std`, names it

pub mod ast;
mod build;
mod error;
mod keywords;
mod parser;
mod scan;
#[cfg(any(test, feature = "testing"))] // test support, not the parser's
pub mod testgen;

pub use parser::{MAX_DEPTH, MAX_OPERATORS, parse, parse_expr};
