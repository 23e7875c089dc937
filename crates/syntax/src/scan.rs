//! A small lexical scanner beside the pest grammar: comments, unterminated comments and
//! strings, and where a statement ends (for per-statement recovery).
//!
//! It works on bytes: every delimiter it looks at is ASCII, and UTF-8 never puts an
//! ASCII byte inside a multi-byte character, so every position it returns lies on a
//! char boundary.

use super::ast::{Comment, Span};
use super::keywords::{self, Role};

/// The whole-file scan.
#[derive(Debug, Default)]
pub(crate) struct Scan {
    pub comments: Vec<Comment>,
    /// Start of the first `/*` without its `*/` (everything after it is comment).
    pub unterminated_comment: Option<usize>,
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// End of the string literal whose opening quote is at `open`, and whether it was
/// closed (a string may not run past the end of its line).
fn string_end(bytes: &[u8], open: usize) -> (usize, bool) {
    let mut i = open + 1;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => return (i + 1, true),
            b'\n' | b'\r' => return (i, false),
            // An escape: the next byte can never close the string; a line break still
            // ends it (handled on the next round).
            b'\\' if i + 1 < bytes.len() && !matches!(bytes[i + 1], b'\n' | b'\r') => i += 2,
            _ => i += 1,
        }
    }
    (bytes.len(), false)
}

/// Length of the comment starting at `i` (a `/` followed by `/` or `*`), and whether a
/// block comment was closed. `None` if no comment starts at `i`.
fn comment_at(bytes: &[u8], i: usize) -> Option<(usize, bool)> {
    if bytes.get(i) != Some(&b'/') {
        return None;
    }
    match bytes.get(i + 1) {
        Some(b'/') => {
            // A line comment ends at any line break, a lone `\r` included.
            let end = bytes[i..]
                .iter()
                .position(|&b| matches!(b, b'\n' | b'\r'))
                .map_or(bytes.len(), |n| i + n);
            Some((end, true))
        }
        Some(b'*') => {
            let body = i + 2;
            match bytes[body..].windows(2).position(|w| w == b"*/") {
                Some(n) => Some((body + n + 2, true)),
                None => Some((bytes.len(), false)),
            }
        }
        _ => None,
    }
}

/// Every comment in the file, in order, and the first unterminated block comment.
pub(crate) fn scan(source: &str) -> Scan {
    let bytes = source.as_bytes();
    let mut out = Scan::default();
    let mut i = 0;
    while i < bytes.len() {
        if let Some((end, closed)) = comment_at(bytes, i) {
            out.comments.push(Comment {
                text: source[i..end].to_string(),
                span: Span::new(i, end),
            });
            if !closed {
                out.unterminated_comment = Some(i);
                break;
            }
            i = end;
        } else if bytes[i] == b'"' {
            i = string_end(bytes, i).0;
        } else {
            i += 1;
        }
    }
    out
}

/// The first position at or after `i` that is neither whitespace nor inside a comment.
pub(crate) fn skip_trivia(source: &str, mut i: usize) -> usize {
    let bytes = source.as_bytes();
    while i < bytes.len() {
        if bytes[i].is_ascii_whitespace() {
            i += 1;
        } else if let Some((end, _)) = comment_at(bytes, i) {
            i = end;
        } else {
            break;
        }
    }
    i
}

/// The last position at or before `i` that follows a token, stepping back over
/// whitespace and comments (`comments` is the file's comment list), and whether a line
/// break was crossed on the way.
pub(crate) fn back_over_trivia(source: &str, comments: &[Comment], mut i: usize) -> (usize, bool) {
    let bytes = source.as_bytes();
    let mut crossed_line = false;
    loop {
        if i > 0 && bytes[i - 1].is_ascii_whitespace() {
            crossed_line |= matches!(bytes[i - 1], b'\n' | b'\r');
            i -= 1;
        } else if let Ok(k) = comments.binary_search_by_key(&i, |c| c.span.end) {
            // INVARIANT: comments are in order and disjoint, so their ends increase.
            // A line comment ends at the newline, which the next round crosses.
            if comments[k].span.start >= i {
                return (i, crossed_line);
            }
            i = comments[k].span.start;
        } else {
            return (i, crossed_line);
        }
    }
}

/// What the recovery scan found in a statement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Extent {
    /// One past the statement's last byte (after its `;` or closing `}`, or where the
    /// next statement begins).
    pub end: usize,
    /// The opening quote of a string that runs to the end of its line.
    pub unterminated_string: Option<usize>,
    /// The `/*` of a comment that runs to the end of the file.
    pub unterminated_comment: Option<usize>,
    /// Deepest bracket nesting seen.
    pub max_depth: usize,
    /// Deepest nesting of `learn` expressions seen (`learn learn 1 in [0, 1] in
    /// [0, 2]`): the grammar recurses into each, as into a bracket.
    pub max_learn_depth: usize,
    /// Operator characters seen (a bound on the expression tree's depth).
    pub operators: usize,
}

/// Whether a statement keyword starts at `i` (the caller knows it begins a line); a
/// line starting with one ends a broken statement before it. `learn` begins one only
/// when a `{` follows, since it also opens a learnable parameter inside expressions.
fn statement_keyword_at(bytes: &[u8], i: usize) -> bool {
    let word_end = bytes[i..]
        .iter()
        .position(|&b| !is_ident_byte(b))
        .map_or(bytes.len(), |n| i + n);
    match keywords::role(&bytes[i..word_end]) {
        Some(Role::Statement) => true,
        Some(Role::BlockOrExpression) => {
            let mut j = word_end;
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            bytes.get(j) == Some(&b'{')
        }
        Some(Role::Inner) | None => false,
    }
}

/// Whether an edge (`NAME ->` or `NAME.MEMBER ->`) starts at `i` (the caller knows it
/// begins a line). No expression has `->` in it, so such a line is always a statement
/// of its own.
fn edge_at(bytes: &[u8], i: usize) -> bool {
    let word_end = |from: usize| {
        bytes[from..]
            .iter()
            .position(|&b| !is_ident_byte(b))
            .map_or(bytes.len(), |n| from + n)
    };
    let mut j = word_end(i);
    if bytes.get(j) == Some(&b'.') && bytes.get(j + 1).copied().is_some_and(is_ident_byte) {
        j = word_end(j + 1);
    }
    while j < bytes.len() && matches!(bytes[j], b' ' | b'\t') {
        j += 1;
    }
    bytes[j..].starts_with(b"->")
}

/// Whether a block entry starts at `i` (the caller knows it begins a line): `KEY =`,
/// `link NAME` or `joint NAME`. No expression has a lone `=` or two names in a row, so
/// such a line never goes on an entry.
fn entry_at(bytes: &[u8], i: usize) -> bool {
    let word_end = |from: usize| {
        bytes[from..]
            .iter()
            .position(|&b| !is_ident_byte(b))
            .map_or(bytes.len(), |n| from + n)
    };
    let blanks_from = |mut j: usize| {
        while j < bytes.len() && matches!(bytes[j], b' ' | b'\t') {
            j += 1;
        }
        j
    };
    let first = word_end(i);
    if matches!(&bytes[i..first], b"link" | b"joint") {
        let j = blanks_from(first);
        if j > first && bytes.get(j).copied().is_some_and(is_ident_byte) {
            return true;
        }
    }
    let mut j = first;
    while bytes.get(j) == Some(&b'.') && bytes.get(j + 1).copied().is_some_and(is_ident_byte) {
        j = word_end(j + 1);
    }
    let j = blanks_from(j);
    bytes.get(j) == Some(&b'=') && bytes.get(j + 1) != Some(&b'=')
}

/// Where the statement starting at `start` ends: after the first `;` outside brackets,
/// after the `}` that closes its block, or before a line that starts another statement.
/// A line that starts a statement ends it even inside an unclosed `(` or `[`, so that
/// a stray bracket loses only its own statement.
pub(crate) fn statement_extent(source: &str, start: usize) -> Extent {
    extent(source, start, false)
}

/// Where the block entry starting at `start` ends: as a statement, but before the `}`
/// that closes the enclosing block or a line that starts another entry.
pub(crate) fn entry_extent(source: &str, start: usize) -> Extent {
    extent(source, start, true)
}

/// Whether a statement keyword or an edge begins at `i`: where a broken block entry
/// gives up, and where an unclosed block ends.
pub(crate) fn starts_statement(source: &str, i: usize) -> bool {
    let bytes = source.as_bytes();
    i < bytes.len()
        && (i == 0 || !is_ident_byte(bytes[i - 1]))
        && (statement_keyword_at(bytes, i) || is_ident_byte(bytes[i]) && edge_at(bytes, i))
}

fn extent(source: &str, start: usize, in_block: bool) -> Extent {
    let bytes = source.as_bytes();
    let mut stack: Vec<u8> = Vec::new();
    let mut out = Extent {
        end: bytes.len(),
        unterminated_string: None,
        unterminated_comment: None,
        max_depth: 0,
        max_learn_depth: 0,
        operators: 0,
    };
    // `learn`s whose `in` has not come yet. A member (`x.in`) is no keyword, and no
    // `learn` expression spans a `;`.
    let mut open_learns = 0usize;
    // A port has an arrow of its own, which may start a line (`port u1` then
    // `u1 -> J1;` is no edge).
    let is_port = bytes[start..].starts_with(b"port")
        && !bytes.get(start + 4).copied().is_some_and(is_ident_byte);
    let mut i = start;
    // Only blanks since the last line break (the statement's own first line never
    // counts: it starts with the statement).
    let mut line_blank = false;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'\n' || b == b'\r' {
            line_blank = true;
            i += 1;
            continue;
        }
        if line_blank && !matches!(b, b' ' | b'\t') {
            line_blank = false;
            // Inside a block a line may go on an entry (`joint J1:` then `L0 -> L1
            // (...)`): no edge starts there, but another entry may.
            let starts = if in_block {
                entry_at(bytes, i)
            } else {
                !is_port && !stack.contains(&b'{') && edge_at(bytes, i)
            };
            if is_ident_byte(b) && (statement_keyword_at(bytes, i) || starts) {
                out.end = i;
                return out;
            }
        }
        if let Some((end, closed)) = comment_at(bytes, i) {
            if !closed {
                out.unterminated_comment = Some(i);
                out.end = bytes.len();
                return out;
            }
            i = end;
            continue;
        }
        match b {
            b'"' => {
                let (end, closed) = string_end(bytes, i);
                if !closed && out.unterminated_string.is_none() {
                    out.unterminated_string = Some(i);
                }
                i = end;
                continue;
            }
            // No expression spans a `;`: one inside an open `(` or `[` (outside any
            // block) ends the statement all the same, so that a stray bracket costs
            // no more than its own statement, on its line as on the lines after it.
            b';' if !stack.contains(&b'{') => {
                out.end = i + 1;
                return out;
            }
            b';' => open_learns = 0,
            _ if is_ident_byte(b) => {
                let word_end = bytes[i..]
                    .iter()
                    .position(|&b| !is_ident_byte(b))
                    .map_or(bytes.len(), |n| i + n);
                if i == 0 || bytes[i - 1] != b'.' {
                    match &bytes[i..word_end] {
                        b"learn" => {
                            open_learns += 1;
                            out.max_learn_depth = out.max_learn_depth.max(open_learns);
                        }
                        b"in" => open_learns = open_learns.saturating_sub(1),
                        _ => {}
                    }
                }
                i = word_end;
                continue;
            }
            b'(' | b'[' | b'{' => {
                stack.push(b);
                out.max_depth = out.max_depth.max(stack.len());
            }
            b'}' if in_block && !stack.contains(&b'{') => {
                out.end = i;
                return out;
            }
            b')' | b']' | b'}' => {
                let open = match b {
                    b')' => b'(',
                    b']' => b'[',
                    _ => b'{',
                };
                // Pop down to the matching opener, if there is one; a stray closer
                // is left for the parser to report.
                if let Some(k) = stack.iter().rposition(|&o| o == open) {
                    stack.truncate(k);
                }
                if b == b'}' && stack.is_empty() {
                    out.end = i + 1;
                    return out;
                }
            }
            b'+' | b'-' | b'*' | b'/' | b'^' | b'!' | b'<' | b'>' | b'=' | b'&' | b'|' => {
                out.operators += 1;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_are_found_outside_strings() {
        let src = "a // one\n\"no // comment\" /* two */ b";
        let s = scan(src);
        let texts: Vec<_> = s.comments.iter().map(|c| c.text.as_str()).collect();
        assert_eq!(texts, ["// one", "/* two */"]);
        for c in &s.comments {
            assert_eq!(&src[c.span.start..c.span.end], c.text);
        }
        assert_eq!(s.unterminated_comment, None);
    }

    #[test]
    fn unterminated_block_comment_is_reported_at_its_start() {
        let s = scan("x; /* open\n y;");
        assert_eq!(s.unterminated_comment, Some(3));
        assert_eq!(s.comments.len(), 1);
    }

    #[test]
    fn extent_stops_after_semicolon_outside_blocks() {
        let src = "a = f(x); b;";
        assert_eq!(statement_extent(src, 0).end, 9);
        // Inside brackets too: no expression spans a `;`.
        let src = "a = f(x; y); b;";
        assert_eq!(statement_extent(src, 0).end, 8);
    }

    #[test]
    fn extent_stops_after_closing_brace() {
        let src = "world w { a = 1; b = 2 } port p -> J1;";
        assert_eq!(statement_extent(src, 0).end, 24);
    }

    #[test]
    fn extent_stops_before_a_line_starting_a_statement() {
        let src = "port u1 -> J1\nport u2 -> J2;";
        assert_eq!(statement_extent(src, 0).end, 14);
        // `learn` inside an expression does not end the statement ...
        let src = "control C on u = bell(\n  learn 1 in [0, 2]);";
        assert_eq!(statement_extent(src, 0).end, src.len());
        // ... but `learn {` does.
        let src = "E1 -> E2 by 1\nlearn { runs = 1; }";
        assert_eq!(statement_extent(src, 0).end, 14);
    }

    #[test]
    fn entry_extent_stops_before_the_closing_brace() {
        let src = "dt = 1 } port p -> J1;";
        assert_eq!(entry_extent(src, 0).end, 7);
        let src = "r = [0, 1; } x";
        assert_eq!(entry_extent(src, 0).end, 10);
        assert!(starts_statement("a port", 2));
        assert!(!starts_statement("a export", 4));
        assert!(starts_statement("learn {", 0));
        assert!(!starts_statement("learn 1", 0));
    }

    #[test]
    fn a_semicolon_ends_a_statement_with_a_bracket_open() {
        let src = "E1 -> E2 [; E2 -> Ea;";
        assert_eq!(statement_extent(src, 0).end, "E1 -> E2 [;".len());
        let src = "C1.peak -> E2 by (1 + 2; E2 -> Ea;";
        assert_eq!(
            statement_extent(src, 0).end,
            "C1.peak -> E2 by (1 + 2;".len()
        );
        // Inside a block a `;` separates entries.
        let src = "world hopper { dt = (0.001; duration = 2; }";
        assert_eq!(statement_extent(src, 0).end, src.len());
    }

    /// An unclosed bracket does not carry a statement past the line that starts the
    /// next one, an edge included; an entry ends before the next entry's line.
    #[test]
    fn a_stray_bracket_ends_at_the_next_statement() {
        let src = "E1 -> E2 [\nE2 -> Ea;";
        assert_eq!(statement_extent(src, 0).end, 11);
        let src = "E1 -> C1.peak by (1\n  C1.end -> C2.start;";
        assert_eq!(statement_extent(src, 0).end, 22);
        let src = "r = [0, 1\n  dt = 1;\n}";
        assert_eq!(entry_extent(src, 0).end, 12);
        let src = "link L0 (mass: [1\n  link L1 (mass: 1);";
        assert_eq!(entry_extent(src, 0).end, 20);
        // A line going on the statement or entry does not end it: an arrow inside a
        // block, a comparison, a name alone.
        let src = "robot r {\n  joint J1:\n    L0 -> L1 (axis: [0, 1, 0]);\n}";
        assert_eq!(statement_extent(src, 0).end, src.len());
        let src = "joint J1:\n  L0 -> L1 (axis: [0, 1, 0]);";
        assert_eq!(entry_extent(src, 0).end, src.len());
        let src = "r = f(1,\n  b == 1);";
        assert_eq!(entry_extent(src, 0).end, src.len());
        let src = "maximize: (1 +\n  height);";
        assert_eq!(statement_extent(src, 0).end, src.len());
        let src = "port\nu1 -> J1;";
        assert_eq!(statement_extent(src, 0).end, src.len());
    }

    #[test]
    fn extent_notes_unterminated_strings() {
        let src = "event E1 \"landing when x;\nport p -> J1;";
        let e = statement_extent(src, 0);
        assert_eq!(e.unterminated_string, Some(9));
        assert_eq!(e.end, 26);
    }

    #[test]
    fn extent_measures_learn_nesting() {
        let depth = |src: &str| statement_extent(src, 0).max_learn_depth;
        assert_eq!(depth("maximize: 1;"), 0);
        assert_eq!(depth("maximize: learn 1 in [0, 2] + learn 1 in [0, 2];"), 1);
        assert_eq!(depth("maximize: learn learn 1 in [0, 1] in [0, 2];"), 2);
        // A member is no keyword: `x.in` closes nothing, `x.learn` opens nothing.
        assert_eq!(depth("maximize: learn x.in + learn x.learn;"), 2);
        // No `learn` spans a `;` (here inside a block).
        assert_eq!(depth("learn { a = learn 1; b = learn 2; }"), 2);
    }

    #[test]
    fn back_over_trivia_crosses_comments_and_lines() {
        let src = "a = 1 // c\n  /* d */ b";
        let s = scan(src);
        let b = src.find('b').unwrap_or(0);
        assert_eq!(back_over_trivia(src, &s.comments, b), (5, true));
    }
}
