//! What users see of a run, built from the library's results: the summary
//! ([`summary`]), the trajectory table ([`trajectory`]) and the picture ([`picture`]).
//! The command files print or write these; nothing here touches the terminal.

pub mod picture;
pub mod summary;
pub mod trajectory;

pub use picture::motion_svg;
