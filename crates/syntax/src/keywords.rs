//! The language's keywords, in one table: the grammar's `keyword` rule lists the same
//! words and its `statement` rule begins with the same ones (the tests below read the
//! grammar and compare), the recovery scan finds where statements begin by them, and
//! messages name them ("found keyword `end`").

/// Where a keyword stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// It begins a statement (`port`, `event`, ...).
    Statement,
    /// It begins a block statement when a `{` follows, and an expression otherwise
    /// (`learn { ... }`, `learn 1 in [0, 2]`).
    BlockOrExpression,
    /// It stands only inside a statement (`when`, `in`, `true`, ...).
    Inner,
}

/// Every word that is not a name.
pub(crate) const KEYWORDS: [(&str, Role); 19] = [
    ("world", Role::Statement),
    ("robot", Role::Statement),
    ("from", Role::Inner),
    ("port", Role::Statement),
    ("start", Role::Statement),
    ("event", Role::Statement),
    ("end", Role::Statement),
    ("control", Role::Statement),
    ("on", Role::Inner),
    ("maximize", Role::Statement),
    ("at", Role::Inner),
    ("learn", Role::BlockOrExpression),
    ("in", Role::Inner),
    ("by", Role::Inner),
    ("predict", Role::Inner),
    ("when", Role::Inner),
    ("true", Role::Inner),
    ("false", Role::Inner),
    ("off", Role::Inner),
];

/// The role of `word`, if it is a keyword.
pub(crate) fn role(word: &[u8]) -> Option<Role> {
    KEYWORDS
        .iter()
        .find(|(k, _)| k.as_bytes() == word)
        .map(|&(_, role)| role)
}

pub(crate) fn is_keyword(word: &str) -> bool {
    role(word.as_bytes()).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    const GRAMMAR: &str = include_str!("../../../grammar/eventgraph.pest");

    /// The body of the grammar rule `name` (between its braces).
    fn rule(name: &str) -> &'static str {
        let head = GRAMMAR
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name) && l.contains('{'))
            .unwrap_or_else(|| panic!("no rule `{name}` in the grammar"));
        let start = GRAMMAR
            .find(head)
            .map_or(0, |i| i + head.find('{').map_or(0, |j| j + 1));
        let end = start + GRAMMAR[start..].find('}').unwrap_or(0);
        &GRAMMAR[start..end]
    }

    /// The quoted words of a rule body.
    fn quoted(body: &str) -> BTreeSet<&str> {
        body.split('"').skip(1).step_by(2).collect()
    }

    /// The names of the alternatives of a rule `a | b | c`.
    fn alternatives(body: &str) -> Vec<&str> {
        body.split('|').map(str::trim).collect()
    }

    /// The keyword a rule's body begins with (`kw_port ~ name ...`), if any.
    fn first_keyword(name: &str) -> Option<&'static str> {
        let first = rule(name).split_whitespace().next()?;
        let kw = first.strip_prefix("kw_")?;
        Some(kw).filter(|kw| quoted(rule(first)).contains(kw))
    }

    fn words(pick: impl Fn(Role) -> bool) -> BTreeSet<&'static str> {
        KEYWORDS
            .iter()
            .filter(|&&(_, r)| pick(r))
            .map(|&(k, _)| k)
            .collect()
    }

    #[test]
    fn the_table_lists_the_grammars_keywords() {
        assert_eq!(quoted(rule("keyword")), words(|_| true));
        // Every `kw_` rule matches its own word, and that word is a keyword.
        for line in GRAMMAR.lines().filter(|l| l.starts_with("kw_")) {
            let name = line.split_whitespace().next().unwrap_or_default();
            let word = name.trim_start_matches("kw_");
            assert_eq!(quoted(rule(name)), BTreeSet::from([word]), "{name}");
            assert!(is_keyword(word), "{name}");
        }
    }

    #[test]
    fn statement_keywords_are_those_the_grammars_statements_begin_with() {
        let statements: BTreeSet<&str> = alternatives(rule("statement"))
            .into_iter()
            .filter_map(first_keyword)
            .collect();
        assert_eq!(
            statements,
            words(|r| matches!(r, Role::Statement | Role::BlockOrExpression))
        );
        // Of those, the ones that also begin an expression need the `{` to tell.
        let expressions: BTreeSet<&str> = alternatives(rule("primary"))
            .into_iter()
            .filter_map(first_keyword)
            .collect();
        assert_eq!(
            statements
                .intersection(&expressions)
                .copied()
                .collect::<BTreeSet<_>>(),
            words(|r| r == Role::BlockOrExpression)
        );
    }
}
