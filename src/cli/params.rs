//! The parameters file (`best.params.json`), which `simulate --params` reads.

pub use crate::experiment::ParamsFile;
