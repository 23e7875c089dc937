//! egc: a compiler and interpreter for EventGraph (`.egraph`) files.
//!
//! The modules follow the pipeline from text to torque:
//! [`syntax`] (text -> AST with spans) -> [`check`] (semantic passes, Constraints 1-8,
//! lowering) -> [`graph`] (the compiled EventGraph) -> [`exec`] (the dispatcher) <->
//! [`sim`] (the built-in world); [`learn`] tunes a parameter vector and [`experiment`]
//! a graph's parameters with it, on disk; [`diag`] and the command line sit at the edges.
//!
//! The layers below the application are crates of their own (`crates/`, README
//! "Layout"), so that an import against the pipeline's direction does not compile. This
//! crate is the application on top of them, and re-exports each under its module name:
//! `egc::sim::Simulator` is `egc_sim::Simulator`, and the application's own modules read
//! `crate::sim::…` as they did when the layers were modules.
//!
//! The command line is the binary's own (`src/main.rs`, `src/cli/`), not a module of this
//! crate: it can use only what this crate makes public, so it parses flags, calls the
//! library and prints, and touching a command file rebuilds the binary alone.

pub use egc_check as check;
pub use egc_diag as diag;
pub use egc_exec as exec;
pub use egc_graph as graph;
pub use egc_learn as learn;
pub use egc_sim as sim;
pub use egc_syntax as syntax;
pub use egc_urdf as urdf;
// Private, as the module was: the charts and film strips are the application's own.
use egc_plot as plot;

pub mod evolve;
pub mod experiment;
pub mod files;
pub mod fmt;
pub mod input;
pub mod lsp;
pub mod progress;
pub mod report;
pub mod search;
