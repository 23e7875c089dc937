//! The document outline: the world, ports, events, control nodes, the objective and the
//! learning settings, each with its name's range.

use lsp_types::{DocumentSymbol, SymbolKind};

use crate::syntax::ast::{Item, Span};

use super::analysis::Document;

/// One symbol per statement that declares something, in source order.
pub fn outline(doc: &Document) -> Vec<DocumentSymbol> {
    let mut out = Vec::new();
    for item in &doc.file.items {
        let (name, detail, kind, selection) = match item {
            Item::World(w) => (
                w.name.name.clone(),
                "world",
                SymbolKind::NAMESPACE,
                w.name.span,
            ),
            Item::Robot(r) => (
                r.name.name.clone(),
                "robot",
                SymbolKind::STRUCT,
                r.name.span,
            ),
            Item::Port(p) => (
                p.name.name.clone(),
                "port",
                SymbolKind::INTERFACE,
                p.name.span,
            ),
            Item::Start(s) => (s.name.name.clone(), "start", SymbolKind::EVENT, s.name.span),
            Item::Event(e) => (e.name.name.clone(), "event", SymbolKind::EVENT, e.name.span),
            Item::End(e) => (e.name.name.clone(), "end", SymbolKind::EVENT, e.name.span),
            Item::Control(c) => (
                c.name.name.clone(),
                "control",
                SymbolKind::FUNCTION,
                c.name.span,
            ),
            Item::Maximize(m) => (
                "maximize".to_string(),
                "objective",
                SymbolKind::PROPERTY,
                m.at.as_ref()
                    .map_or(Span::new(m.span.start, m.span.start), |a| a.span),
            ),
            Item::Learn(l) => (
                "learn".to_string(),
                "learning settings",
                SymbolKind::NAMESPACE,
                Span::new(l.span.start, l.span.start),
            ),
            Item::Stop(s) => (
                "stop".to_string(),
                "when the run ends",
                SymbolKind::PROPERTY,
                Span::new(s.span.start, s.span.start),
            ),
            Item::Edge(_) => continue,
        };
        let label = match item {
            Item::Event(e) | Item::End(e) => e.label.as_ref().map(|l| l.value.clone()),
            Item::Control(c) => c.label.as_ref().map(|l| l.value.clone()),
            _ => None,
        };
        out.push(symbol(
            doc,
            name,
            detail,
            label,
            kind,
            item.span(),
            selection,
        ));
    }
    out
}

#[expect(
    deprecated,
    reason = "`DocumentSymbol::deprecated` must be written, though the protocol replaced it by tags"
)]
fn symbol(
    doc: &Document,
    name: String,
    detail: &str,
    label: Option<String>,
    kind: SymbolKind,
    span: Span,
    selection: Span,
) -> DocumentSymbol {
    let detail = match label {
        Some(l) => format!("{detail} \"{l}\""),
        None => detail.to_string(),
    };
    DocumentSymbol {
        name,
        detail: Some(detail),
        kind,
        tags: None,
        deprecated: None,
        range: doc.lines.range(&doc.text, span),
        selection_range: doc.lines.range(&doc.text, selection),
        children: None,
    }
}
