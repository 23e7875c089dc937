//! Link and joint names become state names (`LINK.x`, `JOINT.q`), so they must be names
//! of the EventGraph language: `[A-Za-z_][A-Za-z0-9_]*` and not a keyword (the parser
//! decides, so that this stays the language's one definition of a name), and not one of
//! the names that own whole-body state names (`egc_sim::names::RESERVED`).

use egc_syntax::ast::ExprKind;
use egc_syntax::parse_expr;

/// Whether `word` is a name in the EventGraph language.
pub(super) fn is_name(word: &str) -> bool {
    let mut chars = word.chars();
    let well_spelled = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    // A keyword does not parse as a lone name (`true` is a literal, `end` an error).
    well_spelled
        && parse_expr(word).is_ok_and(
            |e| matches!(&e.kind, ExprKind::Name(parts) if parts.len() == 1 && parts[0].name == word),
        )
}

/// Whether `word` owns whole-body state names (`com.x`), so that no link or joint may
/// take it: the table in `egc_sim::names`.
pub(super) fn is_reserved(word: &str) -> bool {
    egc_sim::names::RESERVED.contains(&word)
}

/// A name close to `word`: other characters become `_`, a leading digit gets a `_`
/// before it, a keyword gets one after it.
pub(super) fn suggest(word: &str) -> String {
    let mut name: String = word
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        name.insert(0, '_');
    }
    if !is_name(&name) {
        name.push('_');
    }
    name
}
