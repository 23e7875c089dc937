//! What users see of a run, built from the library's results: the run itself as
//! `egc simulate` records it ([`record`]), the summary ([`summary`]), the trajectory
//! table ([`trajectory`]), the picture ([`picture`]) and the page that plays the motion
//! ([`html`]), what a long run keeps for them ([`kept`]), and what held-out worlds gave
//! ([`held_out`]).
//! The command files print or write these; nothing here touches the terminal.

pub mod held_out;
pub mod html;
pub mod kept;
pub mod picture;
pub mod record;
pub mod summary;
pub mod trajectory;

pub use html::motion_html;
pub use picture::motion_svg;
