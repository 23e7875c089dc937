//! The kinds of problems, by what they are about: each is declared once ([`problems!`]),
//! and its callers build it by name.

pub mod expr;
pub mod graph;
pub mod learn;
pub mod loops;
pub mod metrics;
pub mod names;
pub mod nodes;
pub mod robot;
pub mod settings;
pub mod slips;
pub mod spreads;
pub mod urdf;
pub mod world;

use crate::problem::Kind;

/// Every kind declared, in declaration order.
pub fn all() -> Vec<Kind> {
    [
        expr::KINDS,
        graph::KINDS,
        learn::KINDS,
        loops::KINDS,
        metrics::KINDS,
        names::KINDS,
        nodes::KINDS,
        robot::KINDS,
        settings::KINDS,
        slips::KINDS,
        spreads::KINDS,
        urdf::KINDS,
        world::KINDS,
    ]
    .concat()
}

/// `` `a`, `b`, `c` ``: names quoted and listed, as the helps list the choices.
pub fn ticked(names: &[&str]) -> String {
    ticked_all(names)
}

/// [`ticked`] of any names.
pub fn ticked_all<T: std::fmt::Display>(names: &[T]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Severity;
    use crate::codes;

    /// A code's kinds agree on its severity: warnings are the EG2xx codes and the
    /// run-time codes that are not [`codes::RUN_ERRORS`].
    #[test]
    fn every_kind_has_its_codes_severity() {
        for kind in all() {
            let code = codes::ALL.iter().find(|c| c.code == kind.code);
            let Some(code) = code else {
                panic!("{}: {} is not in the codes table", kind.name, kind.code);
            };
            let warning = match code.stage {
                // Constraint 7 is an error where it certainly breaks (at the initial
                // values) and a warning where it may (within the `learn` bounds).
                codes::Stage::Check if kind.name == "MayBePrevious" => true,
                codes::Stage::Check => code.code.starts_with("EG2"),
                codes::Stage::Run => !codes::RUN_ERRORS.contains(&code.code),
            };
            let expected = if warning {
                Severity::Warning
            } else {
                Severity::Error
            };
            assert_eq!(kind.severity, expected, "{}", kind.name);
        }
    }

    /// The codes whose diagnostics are made elsewhere than from a kind declared here: a
    /// syntax error is the parser's own sentence. The run-time codes' kinds are declared
    /// where runs are made (`egc_exec::problems`, which holds them to the table).
    const UNTYPED: &[&str] = &[codes::SYNTAX];

    /// Every code of the table has a kind, or is one of [`UNTYPED`] (and then has
    /// none): a code cannot be in the table and said nowhere, and a code that gets its
    /// kinds leaves the list.
    #[test]
    fn every_code_has_a_kind() {
        let kinds = all();
        for code in codes::ALL {
            let typed = kinds.iter().any(|k| k.code == code.code);
            let untyped = UNTYPED.contains(&code.code) || code.stage == codes::Stage::Run;
            assert!(
                typed != untyped,
                "{}: typed {typed}, listed as untyped {untyped}",
                code.code
            );
        }
    }

    #[test]
    fn kind_names_are_unique() {
        let mut names: Vec<_> = all().iter().map(|k| k.name).collect();
        names.sort_unstable();
        for w in names.windows(2) {
            assert_ne!(w[0], w[1]);
        }
    }
}
