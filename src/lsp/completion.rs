//! Completion: after `C11.` a control node's points, after `L0.` / `J1.` / `tramp.` the
//! quantities, after `on` the ports, after `at` the events; elsewhere keywords, node and
//! port names, state names, functions and constants.

use lsp_types::{CompletionItem, CompletionItemKind};

use super::analysis::{Document, NodeKind};
use super::hover::{function_meaning, point_meaning};
use super::states;

/// The statement and expression keywords.
pub const KEYWORDS: &[&str] = &[
    "world", "port", "start", "event", "end", "control", "when", "on", "by", "predict", "maximize",
    "at", "learn", "in", "off", "true", "false", "bell",
];

const FUNCTIONS: &[&str] = &[
    "sqrt", "abs", "sin", "cos", "tan", "exp", "ln", "min", "max", "clamp", "norm", "contact",
];

fn is_word(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The completions at a byte offset.
pub fn complete(doc: &Document, offset: usize) -> Vec<CompletionItem> {
    let mut offset = offset.min(doc.text.len());
    while !doc.text.is_char_boundary(offset) {
        offset -= 1;
    }
    let in_comment = doc.file.comments.iter().any(|c| {
        // A `//` comment runs to the end of its line: a cursor there is still in it.
        let line_comment = c.text.starts_with("//");
        c.span.start < offset && (offset < c.span.end || (line_comment && offset == c.span.end))
    });
    if in_comment {
        return Vec::new();
    }
    let before = &doc.text[..offset];
    // The word being typed, and what stands before it.
    let word_start = before
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_word(*c))
        .last()
        .map_or(offset, |(i, _)| i);
    let head = &before[..word_start];
    if let Some(owner_text) = head.strip_suffix('.') {
        let owner_start = owner_text
            .char_indices()
            .rev()
            .take_while(|(_, c)| is_word(*c))
            .last()
            .map_or(owner_text.len(), |(i, _)| i);
        return after_dot(doc, &owner_text[owner_start..]);
    }
    let previous = head
        .trim_end()
        .rsplit(|c: char| !is_word(c))
        .next()
        .unwrap_or("");
    match previous {
        "on" => ports(doc),
        "at" => nodes(doc, |k| k != NodeKind::Control),
        _ => everything(doc),
    }
}

fn item(label: &str, kind: CompletionItemKind, detail: Option<String>) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail,
        ..CompletionItem::default()
    }
}

fn after_dot(doc: &Document, owner: &str) -> Vec<CompletionItem> {
    if let Some(node) = doc.nodes.get(owner) {
        if node.kind != NodeKind::Control {
            return Vec::new();
        }
        // `bell` is the one primitive; its points are the ones offered.
        return ["start", "peak", "end"]
            .iter()
            .map(|p| {
                item(
                    p,
                    CompletionItemKind::FIELD,
                    point_meaning(p).map(str::to_string),
                )
            })
            .collect();
    }
    states::quantities_of(owner)
        .into_iter()
        .map(|q| {
            let meaning = q.meaning.replace("{}", owner);
            item(
                q.name,
                CompletionItemKind::FIELD,
                Some(format!("{meaning} [{}]", q.unit)),
            )
        })
        .collect()
}

fn ports(doc: &Document) -> Vec<CompletionItem> {
    let mut names: Vec<_> = doc.ports.values().collect();
    names.sort_by_key(|p| p.name.span.start);
    names
        .into_iter()
        .map(|p| {
            item(
                &p.name.name,
                CompletionItemKind::INTERFACE,
                Some(format!("port -> {}", p.joint.name)),
            )
        })
        .collect()
}

fn nodes(doc: &Document, keep: impl Fn(NodeKind) -> bool) -> Vec<CompletionItem> {
    let mut decls: Vec<_> = doc.nodes.values().filter(|d| keep(d.kind)).collect();
    decls.sort_by_key(|d| d.name.span.start);
    decls
        .into_iter()
        .map(|d| {
            let kind = match d.kind {
                NodeKind::Start => "start node",
                NodeKind::Event => "event",
                NodeKind::End => "end node",
                NodeKind::Control => "control node",
            };
            let detail = match &d.label {
                Some(l) => format!("{kind} \"{l}\""),
                None => kind.to_string(),
            };
            item(&d.name.name, CompletionItemKind::EVENT, Some(detail))
        })
        .collect()
}

fn everything(doc: &Document) -> Vec<CompletionItem> {
    let mut items = nodes(doc, |_| true);
    items.extend(ports(doc));
    for name in states::all_names() {
        let detail = states::describe(&name).map(|(m, u)| format!("{m} [{u}]"));
        items.push(item(&name, CompletionItemKind::VARIABLE, detail));
    }
    for f in FUNCTIONS {
        items.push(item(
            f,
            CompletionItemKind::FUNCTION,
            function_meaning(f).map(str::to_string),
        ));
    }
    items.push(item("pi", CompletionItemKind::CONSTANT, Some("π".into())));
    items.push(item(
        "g",
        CompletionItemKind::CONSTANT,
        Some("gravitational acceleration [m/s^2]".into()),
    ));
    items.extend(
        KEYWORDS
            .iter()
            .map(|k| item(k, CompletionItemKind::KEYWORD, None)),
    );
    items
}
