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
mod cli;
pub mod diag;
pub mod evolve;
pub mod exec;
pub mod experiment;
mod files;
pub mod fmt;
pub mod graph;
pub mod learn;
pub mod lsp;
mod ops;
mod plot;
pub mod report;
pub mod sim;
pub mod syntax;
mod testgen;
pub mod urdf;

/// The `egc` command line (the binary is this one call).
pub use cli::main as run_cli;

/// What tests, benchmarks and fuzz targets reach beyond the public API: the
/// simulator's internals, the scripted plant the dispatcher tests run on, generated
/// inputs, the language server's parts. Not a stable interface.
#[doc(hidden)]
pub mod internals {
    pub mod dynamics {
        pub use crate::sim::dynamics::*;
    }
    pub mod model {
        pub use crate::sim::model::*;
    }
    pub mod planar {
        pub use crate::sim::planar::*;
    }
    pub mod spatial {
        pub use crate::sim::spatial::*;
    }
    pub mod trampoline {
        pub use crate::sim::trampoline::*;
    }
    pub use crate::sim::simulator::limit_torque;
    pub mod testing {
        pub use crate::exec::testing::*;
    }
    pub mod testgen {
        pub use crate::testgen::*;
    }
    pub mod functions {
        pub use crate::learn::functions::*;
    }
    pub mod spx {
        pub use crate::learn::spx::*;
    }
    pub mod film {
        pub use crate::plot::film::*;
    }
    pub mod lsp {
        pub use crate::lsp::analysis::Document;
        pub use crate::lsp::completion::complete;
        pub use crate::lsp::hover::hover;
        pub use crate::lsp::transport::MAX_CONTENT_LENGTH;
    }
}
