//! Text -> AST: the pest grammar (`grammar/eventgraph.pest`), with spans and
//! per-statement recovery.

pub mod ast;
