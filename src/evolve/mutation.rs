//! Structural mutations (issue 13's list): add a control node on a port, tied to an
//! event or a point by a delay or a lead; remove a control node; re-anchor an edge to
//! another reference. A mutation is chosen from the graph's facts so that it keeps the
//! graph valid where that is known in advance (a lead hangs only on a predicted event,
//! EG003; its metric is a constant `learn` that reads no state, EG004; a delay's range
//! is `[0, ..]` and a lead's lies below zero, so each sign is fixed, EG008); what only
//! the checker can tell (a cycle, a point before the previous event, EG007) the checker
//! tells, and a rejected candidate is counted and never evaluated.
//!
//! A mutation is a text edit of the parent's source, at the places the AST's spans
//! give, and the result is printed in the `egc fmt` layout: the new graph is a real,
//! clean file, comments kept, each change with a comment saying which mutation made it.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::facts::{Facts, Node, Range};
use crate::syntax::ast::Span;

/// How a new node is tied to its reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tie {
    /// `REF -> NODE.start by learn d in [0, ..]`: the pulse starts d after REF.
    Delay,
    /// `EVENT -> NODE.peak by learn -d in [.., <0]`: the peak comes d before EVENT.
    Lead,
}

impl Tie {
    fn point(self) -> &'static str {
        match self {
            Tie::Delay => "start",
            Tie::Lead => "peak",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Mutation {
    /// A `bell` node `name` on `port`, tied to `anchor`.
    AddNode {
        name: String,
        port: String,
        anchor: String,
        tie: Tie,
    },
    /// Node `name` and the edges into it.
    RemoveNode { name: String },
    /// The edge into `to` now starts at `anchor` instead of `from`.
    Reanchor {
        to: String,
        from: String,
        anchor: String,
    },
}

impl Mutation {
    /// The mutation's kind, as the lineage file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Mutation::AddNode { .. } => "add-node",
            Mutation::RemoveNode { .. } => "remove-node",
            Mutation::Reanchor { .. } => "re-anchor",
        }
    }

    /// What it does, in words.
    pub fn describe(&self) -> String {
        match self {
            Mutation::AddNode {
                name,
                port,
                anchor,
                tie: Tie::Delay,
            } => format!("{name} on {port}, its start a delay after {anchor}"),
            Mutation::AddNode {
                name,
                port,
                anchor,
                tie: Tie::Lead,
            } => format!("{name} on {port}, its peak a lead before {anchor}"),
            Mutation::RemoveNode { name } => format!("{name} and the edges into it removed"),
            Mutation::Reanchor { to, from, anchor } => {
                format!("the edge into {to} re-anchored from {from} to {anchor}")
            }
        }
    }

    /// The innovation key of what it adds, for [`super::niche::Innovations`]: the same
    /// change made twice in a run is one innovation with one name (NEAT's rule).
    pub(crate) fn added_node_key(port: &str, anchor: &str, tie: Tie) -> String {
        format!("add {port} {anchor}->{} {tie:?}", tie.point())
    }
}

/// Chances of the kinds, out of 10: growth first (NEAT grows from the given graph).
const ADD: u32 = 5;
const REMOVE: u32 = 2;

/// A mutation of the graph with `facts`, drawn with `rng`; `name_of` names a new
/// node from its innovation key. `None` when the graph offers none of the kind drawn.
pub(crate) fn propose(
    facts: &Facts,
    rng: &mut impl Rng,
    name_of: &mut dyn FnMut(&str) -> String,
) -> Option<Mutation> {
    let pick = |rng: &mut dyn rand::RngCore, n: usize| rng.random_range(0..n);
    match rng.random_range(0..10u32) {
        k if k < ADD => {
            if facts.ports.is_empty() {
                return None;
            }
            let port = facts.ports[pick(rng, facts.ports.len())].clone();
            let leads = facts.lead_references();
            let tie = if !leads.is_empty() && rng.random_bool(0.5) {
                Tie::Lead
            } else {
                Tie::Delay
            };
            let refs = match tie {
                Tie::Lead => leads,
                Tie::Delay => facts.references(),
            };
            if refs.is_empty() {
                return None;
            }
            let anchor = refs[pick(rng, refs.len())].clone();
            let name = name_of(&Mutation::added_node_key(&port, &anchor, tie));
            Some(Mutation::AddNode {
                name,
                port,
                anchor,
                tie,
            })
        }
        k if k < ADD + REMOVE => {
            // Only a node no edge starts from: removing it leaves no edge dangling.
            let leaves: Vec<&str> = facts
                .nodes
                .iter()
                .filter(|n| !facts.is_referenced(&n.name))
                .map(|n| n.name.as_str())
                .collect();
            if leaves.is_empty() {
                return None;
            }
            Some(Mutation::RemoveNode {
                name: leaves[pick(rng, leaves.len())].to_string(),
            })
        }
        _ => {
            let edges: Vec<_> = facts.edges.iter().filter(|e| e.to_node.is_some()).collect();
            if edges.is_empty() {
                return None;
            }
            let edge = edges[pick(rng, edges.len())];
            let node = edge.to_node.as_deref().unwrap_or_default();
            let own = format!("{node}.");
            let refs: Vec<String> = match edge.is_lead() {
                true => facts.lead_references(),
                false => facts.references(),
            }
            .into_iter()
            .filter(|r| *r != edge.from && !r.starts_with(&own))
            .collect();
            if refs.is_empty() {
                return None;
            }
            Some(Mutation::Reanchor {
                to: edge.to.clone(),
                from: edge.from.clone(),
                anchor: refs[pick(rng, refs.len())].clone(),
            })
        }
    }
}

/// The `learn` ranges of a new node on `port` tied by `tie`: its widths those of the
/// nodes tied the same way joined (on the port, else anywhere, else the port's nodes),
/// so that a lead's pulse fits where the file's leads do (EG007: the file's own leads
/// keep their start after the previous event); its peak's range that of the port's
/// nodes (of all nodes when the port has none), starting at 0 so that the new node adds
/// no torque until it is tuned; its tie's range from the edges of the same kind.
fn new_node_ranges(facts: &Facts, port: &str, tie: Tie) -> [Range; 4] {
    fn first(sets: [Vec<&Node>; 2]) -> Option<Vec<&Node>> {
        sets.into_iter().find(|s| !s.is_empty())
    }
    let lead = tie == Tie::Lead;
    let tied_so = |n: &Node| {
        facts
            .edges
            .iter()
            .any(|e| e.to_node.as_deref() == Some(n.name.as_str()) && e.is_lead() == lead)
    };
    let all: Vec<&Node> = facts.nodes.iter().collect();
    let on_port: Vec<&Node> = all.iter().copied().filter(|n| n.port == port).collect();
    let port_tied: Vec<&Node> = on_port.iter().copied().filter(|n| tied_so(n)).collect();
    let all_tied: Vec<&Node> = all.iter().copied().filter(|n| tied_so(n)).collect();
    let shaped = first([port_tied, all_tied])
        .or_else(|| first([on_port.clone(), all.clone()]))
        .unwrap_or_default();
    let sized = first([on_port, all]).unwrap_or_default();
    let join = |nodes: &[&Node], get: &dyn Fn(&Node) -> Option<Range>, default: Range| {
        let rs: Vec<Range> = nodes.iter().filter_map(|n| get(n)).collect();
        Range::union(&rs).unwrap_or(default)
    };
    let width = Range {
        lo: 0.01,
        hi: 0.3,
        init: 0.1,
    };
    let width_b = join(&shaped, &|n| n.width_b, width);
    let width_f = join(&shaped, &|n| n.width_f, width);
    let mut peak = join(
        &sized,
        &|n| n.peak,
        Range {
            lo: -10.0,
            hi: 10.0,
            init: 0.0,
        },
    );
    peak.init = 0.0_f64.clamp(peak.lo, peak.hi);
    let ties: Vec<Range> = facts
        .edges
        .iter()
        .filter(|e| e.to_node.is_some() && e.is_lead() == (tie == Tie::Lead))
        .filter_map(|e| e.by)
        .collect();
    let by = Range::union(&ties).unwrap_or(match tie {
        Tie::Delay => Range {
            lo: 0.0,
            hi: 0.3,
            init: 0.05,
        },
        Tie::Lead => Range {
            lo: -0.2,
            hi: -0.001,
            init: -0.1,
        },
    });
    [width_b, width_f, peak, by]
}

/// The byte range of the whole lines `span` covers when nothing else is on them (with
/// the `// evolve:` comment line just above, which belongs to it); else `span` itself.
fn whole_lines(source: &str, span: Span) -> (usize, usize) {
    let line_start = source[..span.start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = source[span.end..]
        .find('\n')
        .map_or(source.len(), |i| span.end + i + 1);
    let rest = source[span.end..line_end].trim();
    if !source[line_start..span.start].trim().is_empty()
        || !(rest.is_empty() || rest.starts_with("//"))
    {
        return (span.start, span.end);
    }
    let mut start = line_start;
    while start > 0 {
        let above = source[..start - 1].rfind('\n').map_or(0, |i| i + 1);
        if source[above..start]
            .trim_start()
            .starts_with(super::COMMENT)
        {
            start = above;
        } else {
            break;
        }
    }
    (start, line_end)
}

/// The source with `mutation` made by structure `id`, in the `egc fmt` layout; `None`
/// when the edit leaves something that does not parse.
pub fn apply(source: &str, facts: &Facts, mutation: &Mutation, id: usize) -> Option<String> {
    let note = format!(
        "{} structure {id}, {}: {}",
        super::COMMENT,
        mutation.kind(),
        mutation.describe()
    );
    // (start, end, replacement), applied from the back.
    let mut edits: Vec<(usize, usize, String)> = Vec::new();
    match mutation {
        Mutation::AddNode {
            name,
            port,
            anchor,
            tie,
        } => {
            let [wb, wf, peak, by] = new_node_ranges(facts, port, *tie);
            let at = source[facts.graph_end..]
                .find('\n')
                .map_or(source.len(), |i| facts.graph_end + i + 1);
            let text = format!(
                "\n{note}\ncontrol {name} on {port} = bell(width_b: {}, width_f: {}, peak: {});\n{anchor} -> {name}.{} by {};\n",
                wb.learn_text(),
                wf.learn_text(),
                peak.learn_text(),
                tie.point(),
                by.learn_text()
            );
            let text = if at == source.len() && !source.ends_with('\n') {
                format!("\n{text}")
            } else {
                text
            };
            edits.push((at, at, text));
        }
        Mutation::RemoveNode { name } => {
            let node = facts.nodes.iter().find(|n| n.name == *name)?;
            let (a, b) = whole_lines(source, node.span);
            edits.push((a, b, String::new()));
            for e in facts
                .edges
                .iter()
                .filter(|e| e.to_node.as_ref() == Some(name))
            {
                let (a, b) = whole_lines(source, e.span);
                edits.push((a, b, String::new()));
            }
        }
        Mutation::Reanchor { to, anchor, .. } => {
            let edge = facts.edges.iter().find(|e| e.to == *to)?;
            edits.push((edge.from_span.start, edge.from_span.end, anchor.clone()));
            let line = source[..edge.span.start].rfind('\n').map_or(0, |i| i + 1);
            edits.push((line, line, format!("{note}\n")));
        }
    }
    edits.sort_by_key(|e| std::cmp::Reverse((e.0, e.1)));
    let mut out = source.to_string();
    for (a, b, text) in edits {
        out.replace_range(a..b, &text);
    }
    crate::fmt::format_source(&out).ok()
}
