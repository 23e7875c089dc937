//! What users see of a run, built from the library's results: the summary
//! ([`summary`]), the trajectory table ([`trajectory`]), the picture ([`picture`]) and
//! the page that plays the motion ([`html`]), and what a long run keeps for them
//! ([`kept`]).
//! The command files print or write these; nothing here touches the terminal.

pub mod html;
pub mod kept;
pub mod picture;
pub mod summary;
pub mod trajectory;

pub use html::motion_html;
pub use picture::motion_svg;
