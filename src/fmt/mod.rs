//! The canonical layout of `.egraph` files (`egc fmt`): a printer over the AST that
//! keeps every comment, in order, next to what it annotates.
//!
//! The printer walks the AST in source order and carries a cursor over the file's
//! comments: before writing a token it writes every comment that starts before the
//! token's position. Comments between statements (or block entries) go on lines of
//! their own; a comment on the same line as the end of a statement stays trailing, and
//! trailing comments of consecutive lines are aligned. The layout depends only on the
//! AST and on where comments and line breaks between objective terms are, so printing
//! the printed text again gives the same text.

pub mod dot;
mod printer;

use crate::syntax::{self, ast};

pub(crate) use printer::expr_to_string;

/// Lines longer than this are broken (control nodes, the objective).
pub const MAX_WIDTH: usize = 100;

/// One indentation level.
pub(crate) const INDENT: usize = 4;

/// Format a source text. A file with syntax errors is not formatted: its errors are
/// returned instead.
pub fn format_source(source: &str) -> Result<String, Vec<ast::SyntaxError>> {
    let file = syntax::parse(source);
    if file.errors.is_empty() {
        Ok(format_file(source, &file))
    } else {
        Err(file.errors)
    }
}

/// Format a parsed file (without syntax errors) whose source is `source`.
pub(crate) fn format_file(source: &str, file: &ast::File) -> String {
    printer::print_file(source, file)
}
