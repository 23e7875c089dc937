//! Syntax errors: what could not be read, of which kind, and the one diagnostic each
//! becomes in every tool (`egc check`, `egc fmt`, the language server).

use egc_diag::{Diagnostic, Span, codes};

use super::ast::{Ident, PointRef};

/// A statement (or block entry) that did not parse.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxError {
    /// What went wrong, for tools that act on it (recovery stops at an unclosed
    /// comment, say); the message is for people.
    pub kind: SyntaxErrorKind,
    /// What the parser expected, in human words ("expected `;` or an operator").
    pub message: String,
    /// Where the parse failed (often a single position: length 0 or 1).
    pub span: Span,
    /// The whole skipped statement.
    pub statement: Span,
    /// What the checker can still use of the skipped statement, read from its start
    /// (boxed: most errors have none, and every parse result carries the error type).
    pub salvaged: Option<Box<Salvaged>>,
}

/// What is read from the start of a statement that did not parse, so that its error
/// is not followed by others that only repeat it.
#[derive(Clone, Debug, PartialEq)]
pub enum Salvaged {
    /// `event E1 ...`: the name it declares.
    Declares(Declared),
    /// `E1 -> C11.peak ...`: the point the edge would time, which is then not reported
    /// as unreachable.
    EdgeTo(PointRef),
}

/// What a statement that did not parse still declares, read from its leading keyword
/// and name (`event E1 ...`, `port u1 ...`): the checker knows the name, not what it
/// stands for, so a later use of it is no error, and nothing is reported about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    pub kind: DeclKind,
    pub name: Ident,
}

/// Which declaration a broken statement began.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeclKind {
    Port,
    Start,
    Event,
    End,
    Control,
}

/// The kinds of syntax error the parser tells apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SyntaxErrorKind {
    /// The grammar wanted something else here; the message says what.
    Expected,
    /// A comment or string without its closing delimiter.
    Unterminated(Unclosed),
    /// Nesting or length past a limit that keeps every later pass, all of them
    /// recursive, far from the end of the stack.
    TooDeep(Limit),
    /// A number literal too large for an `f64`.
    NumberTooLarge,
    /// A non-zero number literal so small that it would read as zero.
    NumberTooSmall,
    /// The grammar and the tree builder disagree: a bug, reported rather than panicked
    /// on.
    Internal,
}

/// What was left open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unclosed {
    /// `/*` without `*/` (everything after it is comment).
    BlockComment,
    /// `"` without a closing `"` on its line.
    String,
}

/// Which limit a statement broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// More than [`MAX_DEPTH`](super::MAX_DEPTH) nested brackets.
    Brackets,
    /// More than [`MAX_DEPTH`](super::MAX_DEPTH) `learn` expressions inside one another.
    Learn,
    /// More than [`MAX_OPERATORS`](super::MAX_OPERATORS) operators.
    Operators,
    /// The grammar engine's own resource limits.
    Engine,
}

impl SyntaxError {
    pub fn new(
        kind: SyntaxErrorKind,
        message: impl Into<String>,
        span: Span,
        statement: Span,
    ) -> Self {
        SyntaxError {
            kind,
            message: message.into(),
            span,
            statement,
            salvaged: None,
        }
    }

    /// The diagnostic (EG100) every tool reports for this error.
    pub fn to_diagnostic(&self) -> Diagnostic {
        Diagnostic::error(codes::SYNTAX, self.message.clone(), self.span, "here")
            .with_help("this statement is skipped; the rest of the file is still checked")
    }
}
