//! Byte offsets <-> LSP positions (line, UTF-16 code unit), and applying edits.
//!
//! The parser and the checker speak byte offsets; the protocol speaks UTF-16 code units
//! per line. A label `"着地"` or a comment `// ジャンプ` makes the two differ, so every
//! range the server sends or receives goes through [`LineIndex`].

use lsp_types::{Position, Range, TextDocumentContentChangeEvent};

use crate::syntax::ast::Span;

/// Where every line starts, for one version of a text.
#[derive(Clone, Debug)]
pub struct LineIndex {
    /// Byte offset of the start of every line (the first is 0).
    starts: Vec<usize>,
    len: usize,
}

impl LineIndex {
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex {
            starts,
            len: text.len(),
        }
    }

    /// The position of a byte offset; an offset past the end or inside a character is
    /// moved back to the nearest character boundary.
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(self.len).min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        // Between `\r` and `\n` is no position: the line ends before the `\r`.
        if offset > 0 && text[offset..].starts_with('\n') && text[..offset].ends_with('\r') {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let character = text[start..offset].encode_utf16().count();
        Position::new(to_u32(line), to_u32(character))
    }

    /// The byte offset of a position. A line past the end gives the end of the text; a
    /// character past the end of its line gives the end of the line (the protocol asks
    /// for this); one inside a surrogate pair gives the start of that character.
    pub fn offset(&self, text: &str, position: Position) -> usize {
        let line = position.line as usize;
        let Some(&start) = self.starts.get(line) else {
            return text.len();
        };
        let end = self
            .starts
            .get(line + 1)
            .map_or(text.len(), |&next| next - 1)
            .min(text.len());
        let Some(line_text) = text.get(start..end) else {
            return text.len();
        };
        let line_text = line_text.strip_suffix('\r').unwrap_or(line_text);
        let want = position.character as usize;
        let mut units = 0;
        for (i, c) in line_text.char_indices() {
            let next = units + c.len_utf16();
            if next > want {
                return start + i;
            }
            units = next;
        }
        start + line_text.len()
    }

    pub fn range(&self, text: &str, span: Span) -> Range {
        Range::new(
            self.position(text, span.start),
            self.position(text, span.end),
        )
    }

    pub fn span(&self, text: &str, range: Range) -> Span {
        let a = self.offset(text, range.start);
        let b = self.offset(text, range.end);
        Span::new(a.min(b), a.max(b))
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Apply one `didChange` content change: a whole new text, or a range replaced.
pub(crate) fn apply_change(text: &mut String, change: TextDocumentContentChangeEvent) {
    match change.range {
        None => *text = change.text,
        Some(range) => {
            let index = LineIndex::new(text);
            let span = index.span(text, range);
            text.replace_range(span.start..span.end, &change.text);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_on_every_boundary() {
        let text = "// ジャンプ 🦘\nevent E1 \"着地\" when x;\r\nend\n";
        let index = LineIndex::new(text);
        for (offset, c) in text.char_indices() {
            let p = index.position(text, offset);
            if c == '\n' && text[..offset].ends_with('\r') {
                // The `\n` of a `\r\n` has the `\r`'s position.
                assert_eq!(p, index.position(text, offset - 1));
                continue;
            }
            assert_eq!(index.offset(text, p), offset, "{p:?}");
        }
        // The kangaroo is two UTF-16 units: the line's length is 3 + 4 + 1 + 2.
        assert_eq!(
            index.position(text, text.find('\n').unwrap_or(0)),
            Position::new(0, 10)
        );
        // Inside the surrogate pair: back to the kangaroo's start.
        assert_eq!(
            index.offset(text, Position::new(0, 9)),
            text.find('🦘').unwrap_or(0)
        );
        // Past the end of a line: its end, before the `\r`.
        assert_eq!(
            index.offset(text, Position::new(1, 99)),
            text.find('\r').unwrap_or(0)
        );
        assert_eq!(index.offset(text, Position::new(99, 0)), text.len());
    }
}
