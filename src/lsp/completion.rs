//! Completion: after `C11.` a control node's points, after `L0.` / `J1.` / `tramp.` the
//! quantities, after `on` the ports, after `at` the events, after an edge's `->` the
//! points it may lead to, after `port u1 ->` the joints, where an argument name of
//! `bell(` stands the arguments not yet given; elsewhere keywords, node and port names,
//! state names, functions and constants.

use lsp_types::{CompletionItem, CompletionItemKind};

use super::analysis::{Document, NodeDecl, NodeKind};
use super::hover::{argument_meaning, function_meaning, point_meaning};
use crate::check::settings::{self, Setting};
use crate::graph::PrimitiveKind;
use crate::sim::names;
use crate::syntax::ast;

/// The statement and expression keywords.
pub(crate) const KEYWORDS: &[&str] = &[
    "world", "port", "start", "event", "end", "control", "when", "on", "by", "predict", "maximize",
    "at", "learn", "in", "off", "true", "false", "bell", "servo", "repeat", "after", "until",
    "stop", "robot", "link", "joint", "from",
];

const FUNCTIONS: &[&str] = &[
    "sqrt", "abs", "sin", "cos", "tan", "exp", "ln", "min", "max", "clamp", "norm", "contact",
    "ever", "always", "max_ever", "min_ever", "if", "integral", "count",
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
    if let Some(block) = enclosing_block(head) {
        return in_block(doc, block, head);
    }
    if let Some(arguments) = arguments_to_give(head) {
        return arguments
            .into_iter()
            .map(|a| {
                item(
                    a,
                    CompletionItemKind::PROPERTY,
                    argument_meaning(a).map(str::to_string),
                )
            })
            .collect();
    }
    if head.trim_end().ends_with("->") {
        let statement = &head[statement_start(head)..];
        let first_word = statement
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .flat_map(|l| l.split(|c: char| !is_word(c)))
            .find(|w| !w.is_empty());
        return if first_word == Some("port") {
            joints(doc)
        } else {
            let from = first_word.unwrap_or("");
            edge_targets(doc, from)
        };
    }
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

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Block {
    World,
    Learn,
}

/// The `world { ... }` or `learn { ... }` block the text before the cursor is open in
/// (read from the text, so a block being typed counts).
fn enclosing_block(head: &str) -> Option<Block> {
    let open = head.rfind('{')?;
    if head.rfind('}').is_some_and(|close| close > open) {
        return None;
    }
    let before = head[..open].trim_end();
    let statement_start = before.rfind([';', '}']).map_or(0, |i| i + 1);
    let words: Vec<&str> = before[statement_start..]
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .flat_map(str::split_whitespace)
        .collect();
    match words.as_slice() {
        [.., "world", _] => Some(Block::World),
        [.., "learn"] => Some(Block::Learn),
        _ => None,
    }
}

fn in_block(doc: &Document, block: Block, head: &str) -> Vec<CompletionItem> {
    let entry = head.rsplit(['{', ';']).next().unwrap_or("");
    // A table's settings of one owner (none: the keys without one), each with its
    // meaning, value and default.
    let keys = |table: &'static [Setting], owner: Option<&str>| -> Vec<CompletionItem> {
        settings::of(table, owner)
            .map(|s| item(s.field(), CompletionItemKind::PROPERTY, Some(s.summary())))
            .collect()
    };
    let hopper = doc.names == *names::Names::hopper();
    if let Some((key, _)) = entry.split_once('=') {
        // A value: the words a setting takes.
        let words: &[&str] = match (block, key.trim()) {
            (Block::World, "trampoline") => &["off"],
            (Block::World, "ground") => &["none", "floor", "trampoline"],
            (Block::World, "base") => &["floating", "fixed"],
            (Block::Learn, "optimizer") => &["mgg-spx", "cmaes", "sep-cmaes", "random"],
            (Block::Learn, "mutation_mode") => &["individual", "gene"],
            (Block::Learn, "missed_objective") => &["end", "fail"],
            (Block::World, _) => &["pi", "g"],
            _ => &[],
        };
        return words
            .iter()
            .map(|w| item(w, CompletionItemKind::VALUE, None))
            .collect();
    }
    let root = doc.names.links.first().map(|l| l.name.as_str());
    let is_joint = |who: &str| doc.names.joint(who).is_some();
    match (block, entry.trim().strip_suffix('.')) {
        (Block::Learn, None) => keys(settings::LEARN, None),
        (Block::World, None) if hopper => {
            // The hopper's world: the thesis' keys (no `ground` or `base`: it is the
            // floating robot on its trampoline).
            let mut items: Vec<CompletionItem> = keys(settings::WORLD, None)
                .into_iter()
                .filter(|i| !matches!(i.label.as_str(), "ground" | "base"))
                .chain(keys(settings::HOPPER, None))
                .collect();
            for (who, role) in names::JOINTS.iter().chain(names::LINKS) {
                items.push(item(
                    who,
                    CompletionItemKind::MODULE,
                    Some((*role).to_string()),
                ));
            }
            items
        }
        (Block::World, None) => {
            // The robot's own keys: its joints, its root link, and the ground it meets.
            let mut items = keys(settings::WORLD, None);
            let grounds: &[&str] = match doc.ground {
                "floor" => &["floor"],
                "trampoline" => &["trampoline"],
                _ => &[],
            };
            for g in grounds {
                items.push(item(
                    g,
                    CompletionItemKind::MODULE,
                    Some(format!("the {g}'s settings")),
                ));
            }
            for p in doc
                .names
                .joints
                .iter()
                .chain(root.and_then(|r| doc.names.links.iter().find(|l| l.name == r)))
            {
                items.push(item(&p.name, CompletionItemKind::MODULE, p.role.clone()));
            }
            items
        }
        (Block::World, Some("trampoline")) => keys(settings::WORLD, Some("trampoline")),
        (Block::World, Some("floor")) if !hopper => keys(settings::WORLD, Some("floor")),
        (Block::World, Some(who)) if hopper && names::JOINTS.iter().any(|(j, _)| *j == who) => {
            // The thesis' joints have no friction.
            keys(settings::WORLD, Some("JOINT"))
                .into_iter()
                .filter(|i| i.label != "friction")
                .collect()
        }
        (Block::World, Some(who)) if hopper && names::LINKS.iter().any(|(l, _)| *l == who) => {
            keys(settings::HOPPER, Some("Lk"))
        }
        (Block::World, Some(who)) if is_joint(who) => keys(settings::WORLD, Some("JOINT")),
        (Block::World, Some(who)) if Some(who) == root => keys(settings::WORLD, Some("ROOT")),
        _ => Vec::new(),
    }
}

/// Where the statement the cursor is in starts (after the last `;`, `{` or `}`).
fn statement_start(head: &str) -> usize {
    head.rfind([';', '{', '}']).map_or(0, |i| i + 1)
}

/// The primitive a call's name stands for.
fn primitive(name: &str) -> Option<PrimitiveKind> {
    PrimitiveKind::from_name(name)
}

/// The primitive of a declared control node (a bell where it is not known).
fn node_primitive(d: &super::analysis::NodeDecl) -> PrimitiveKind {
    d.primitive
        .as_ref()
        .and_then(|p| PrimitiveKind::from_name(&p.name))
        .unwrap_or(PrimitiveKind::Bell)
}

/// Inside a primitive's `(...)`, where an argument's name stands (after the `(` or a
/// `,`, not after a `:`): the primitive's arguments not given yet, in the order the
/// language reference lists them.
fn arguments_to_give(head: &str) -> Option<Vec<&'static str>> {
    // The innermost bracket still open in this statement.
    let mut depth = 0usize;
    let mut open = None;
    for (i, c) in head.char_indices().rev() {
        match c {
            ')' | ']' => depth += 1,
            '(' | '[' if depth == 0 => {
                open = Some(i);
                break;
            }
            '(' | '[' => depth -= 1,
            ';' | '{' | '}' => return None,
            _ => {}
        }
    }
    let open = open?;
    if !head[open..].starts_with('(') {
        return None;
    }
    let callee = head[..open]
        .trim_end()
        .rsplit(|c: char| !is_word(c))
        .next()?;
    let kind = primitive(callee)?;
    // The arguments written so far, split at the commas of this call.
    let mut given: Vec<&str> = Vec::new();
    let inside = &head[open + 1..];
    let (mut depth, mut start) = (0usize, 0);
    for (i, c) in inside.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                given.push(&inside[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    if inside[start..].contains(':') {
        // After `name:`: a value is being written.
        return None;
    }
    let named: Vec<&str> = given
        .iter()
        .filter_map(|a| a.split_once(':').map(|(n, _)| n.trim()))
        .collect();
    Some(kind.arg_names().filter(|a| !named.contains(a)).collect())
}

/// What an edge may lead to: the events and the end node, and every control node with
/// its points (`C11`, `C11.start`, `C11.peak`, `C11.end`), in the order declared. The
/// start node, which nothing leads to, is left out.
fn edge_targets(doc: &Document, from: &str) -> Vec<CompletionItem> {
    // What an edge already leads into (an event or a point has one reference), and the
    // node the edge comes from, are no targets.
    let taken: Vec<String> = doc
        .file
        .items
        .iter()
        .filter_map(|i| match i {
            ast::Item::Edge(e) if e.repeat.is_none() => Some(match &e.to.point {
                Some(p) => format!("{}.{}", e.to.node.name, p.name),
                None => e.to.node.name.clone(),
            }),
            _ => None,
        })
        .collect();
    let free = |t: &str| !taken.iter().any(|x| x == t);
    let mut items = Vec::new();
    for d in declared(doc, |k| k != NodeKind::Start) {
        if d.name.name == from {
            continue;
        }
        if d.kind == NodeKind::Control {
            // A control node is placed through one of its points.
            let points = node_primitive(d).point_names();
            let placed = points
                .iter()
                .any(|p| !free(&format!("{}.{p}", d.name.name)))
                || !free(&d.name.name);
            if placed {
                continue;
            }
            items.push(node_item(d));
            for p in points {
                items.push(item(
                    &format!("{}.{p}", d.name.name),
                    CompletionItemKind::FIELD,
                    point_meaning(p).map(str::to_string),
                ));
            }
        } else if free(&d.name.name) {
            items.push(node_item(d));
        }
    }
    items
}

fn joints(doc: &Document) -> Vec<CompletionItem> {
    doc.names
        .joints
        .iter()
        .map(|j| item(&j.name, CompletionItemKind::MODULE, j.role.clone()))
        .collect()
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
        // The points of the node's own primitive.
        return node_primitive(node)
            .point_names()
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
    doc.names
        .quantities_of(owner)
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

/// The declared nodes of the kinds kept, in the order declared.
fn declared(doc: &Document, keep: impl Fn(NodeKind) -> bool) -> Vec<&NodeDecl> {
    let mut decls: Vec<_> = doc.nodes.values().filter(|d| keep(d.kind)).collect();
    decls.sort_by_key(|d| d.name.span.start);
    decls
}

fn nodes(doc: &Document, keep: impl Fn(NodeKind) -> bool) -> Vec<CompletionItem> {
    declared(doc, keep).into_iter().map(node_item).collect()
}

fn node_item(d: &NodeDecl) -> CompletionItem {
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
}

/// Everything a name may be here, ranked for the editor's list (`sort_text`): the
/// file's nodes, then its ports, the robot's state names, functions, constants and
/// keywords, so that the file's own names come before the language's.
fn everything(doc: &Document) -> Vec<CompletionItem> {
    let rank = |items: Vec<CompletionItem>, r: usize| {
        items.into_iter().map(move |mut i| {
            i.sort_text = Some(format!("{r}{}", i.label));
            i
        })
    };
    let mut items: Vec<CompletionItem> = rank(nodes(doc, |_| true), 0).collect();
    items.extend(rank(ports(doc), 1));
    // The trampoline's state names only where there is one.
    let trampoline = doc.ground == "trampoline";
    let state: Vec<CompletionItem> = doc
        .names
        .all_names()
        .into_iter()
        .filter(|n| trampoline || !n.starts_with("tramp."))
        .map(|name| {
            let detail = doc.names.describe(&name).map(|(m, u)| format!("{m} [{u}]"));
            item(&name, CompletionItemKind::VARIABLE, detail)
        })
        .collect();
    items.extend(rank(state, 2));
    let functions = FUNCTIONS
        .iter()
        .map(|f| {
            item(
                f,
                CompletionItemKind::FUNCTION,
                function_meaning(f).map(str::to_string),
            )
        })
        .collect();
    items.extend(rank(functions, 3));
    let constants = vec![
        item("pi", CompletionItemKind::CONSTANT, Some("π".into())),
        item(
            "g",
            CompletionItemKind::CONSTANT,
            Some("gravitational acceleration [m/s^2]".into()),
        ),
    ];
    items.extend(rank(constants, 4));
    let keywords = KEYWORDS
        .iter()
        .map(|k| item(k, CompletionItemKind::KEYWORD, None))
        .collect();
    items.extend(rank(keywords, 5));
    items
}
