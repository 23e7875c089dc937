//! egc: a compiler and interpreter for EventGraph (`.egraph`) files.
//!
//! The modules follow the pipeline from text to torque:
//! [`syntax`] (text -> AST with spans) -> [`check`] (semantic passes, Constraints 1-8,
//! lowering) -> [`graph`] (the compiled EventGraph) -> [`exec`] (the dispatcher) <->
//! [`sim`] (the built-in world); [`learn`] tunes a parameter vector and [`experiment`]
//! a graph's parameters with it, on disk; [`diag`] and [`cli`] sit at the edges.

// The parser pest derives without its `std` feature (see Cargo.toml) names `alloc`.
extern crate alloc;

pub mod check;
pub mod cli;
pub mod diag;
pub mod exec;
pub mod experiment;
pub mod files;
pub mod fmt;
pub mod graph;
pub mod learn;
pub mod lsp;
pub mod plot;
pub mod report;
pub mod sim;
pub mod syntax;
