//! Find references and rename, for node and port names: every occurrence the index
//! knows, declarations included. A rename is refused, with the reason, when the new name
//! is not a name, or when the renamed file would have more errors than the file has now
//! (a clash with another node or port, a keyword).

use crate::check;
use crate::syntax::ast::Span;

use super::analysis::{Document, Target};

/// What a rename or a reference search at `offset` is about: a node or a port (a
/// point's `C11.` part is the node; the point part itself has no name of its own).
pub(crate) fn renameable(doc: &Document, offset: usize) -> Option<(Span, Target)> {
    let (span, target) = doc.target_at(offset)?;
    match target {
        Target::Node(_) | Target::Port(_) => Some((span, target)),
        _ => None,
    }
}

/// Every span that names `target`, in text order; `include_declaration = false` leaves
/// out the declaration's name.
pub fn references(doc: &Document, target: &Target, include_declaration: bool) -> Vec<Span> {
    let declaration = doc.definition(target);
    let mut spans: Vec<Span> = doc
        .occurrences
        .iter()
        .filter(|o| &o.target == target)
        .map(|o| o.span)
        .filter(|s| include_declaration || Some(*s) != declaration)
        .collect();
    spans.dedup();
    spans
}

/// The edits that rename `target` to `new_name`, or why not.
pub fn rename(doc: &Document, target: &Target, new_name: &str) -> Result<Vec<Span>, String> {
    let old = match target {
        Target::Node(n) | Target::Port(n) => n.as_str(),
        _ => return Err("only node and port names can be renamed".into()),
    };
    let mut chars = new_name.chars();
    let is_name = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !is_name {
        return Err(format!(
            "`{new_name}` is not a name: use letters, digits and `_`, not starting with a digit"
        ));
    }
    let spans = references(doc, target, true);
    if new_name == old {
        return Ok(spans);
    }
    let taken = match target {
        Target::Node(_) => doc.nodes.contains_key(new_name).then_some("node"),
        _ => doc.ports.contains_key(new_name).then_some("port"),
    };
    if let Some(kind) = taken {
        return Err(format!("`{new_name}` is already the name of a {kind}"));
    }
    // The renamed text must check no worse than the text does now (the document's own
    // diagnostics).
    let is_error = |d: &crate::diag::Diagnostic| d.severity == crate::diag::Severity::Error;
    let before = doc.diagnostics.iter().filter(|d| is_error(d)).count();
    let renamed = apply(&doc.text, &spans, new_name);
    let after: Vec<_> = check::check_source(&renamed)
        .diagnostics
        .into_iter()
        .filter(is_error)
        .collect();
    if after.len() > before {
        let first = &after[0];
        return Err(format!(
            "renaming `{old}` to `{new_name}` would break the file: {}",
            first.message
        ));
    }
    Ok(spans)
}

/// `text` with every span (in order, not overlapping) replaced by `with`.
fn apply(text: &str, spans: &[Span], with: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for s in spans {
        out.push_str(&text[at..s.start]);
        out.push_str(with);
        at = s.end;
    }
    out.push_str(&text[at..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "port u1 -> J1;
start Es;
event E1 when contact(L3);
end Ee when L0.vz <= 0;
Es -> E1;
E1 -> Ee;
control C1 on u1 = bell(width_b: 0.1, width_f: 0.1, peak: 5);
E1 -> C1.start by 0.01;
maximize at Ee: height;
";

    fn doc() -> Document {
        Document::new(SRC.to_string(), 1)
    }

    fn texts(d: &Document, spans: &[Span]) -> Vec<String> {
        spans.iter().map(|s| d.slice(*s).to_string()).collect()
    }

    #[test]
    fn references_are_every_naming_of_a_node() {
        let d = doc();
        let e1 = Target::Node("E1".into());
        let all = references(&d, &e1, true);
        assert_eq!(texts(&d, &all), ["E1"; 4]);
        // Declaration, two edges from E1 and one into it.
        let lines: Vec<_> = all
            .iter()
            .map(|s| 1 + SRC[..s.start].matches('\n').count())
            .collect();
        assert_eq!(lines, [3, 5, 6, 8]);
        assert_eq!(references(&d, &e1, false).len(), 3);
        let ee = references(&d, &Target::Node("Ee".into()), true);
        assert_eq!(ee.len(), 3, "declaration, edge and `maximize at`");
        let port = references(&d, &Target::Port("u1".into()), true);
        assert_eq!(port.len(), 2);
    }

    #[test]
    fn rename_replaces_them_and_keeps_the_file_clean() {
        let d = doc();
        let target = Target::Node("E1".into());
        let spans = rename(&d, &target, "landing").unwrap();
        let renamed = apply(SRC, &spans, "landing");
        assert!(!renamed.contains("E1"));
        assert!(!check::check_source(&renamed).has_errors());
    }

    #[test]
    fn rename_refuses_what_would_break_the_file() {
        let d = doc();
        let target = Target::Node("E1".into());
        let clash = rename(&d, &target, "Ee").unwrap_err();
        assert!(clash.contains("already the name of a node"), "{clash}");
        let keyword = rename(&d, &target, "event").unwrap_err();
        assert!(keyword.contains("would break the file"), "{keyword}");
        let not_a_name = rename(&d, &target, "a b").unwrap_err();
        assert!(not_a_name.contains("is not a name"), "{not_a_name}");
        assert!(rename(&d, &Target::Name("L0.vz".into()), "x").is_err());
    }
}
