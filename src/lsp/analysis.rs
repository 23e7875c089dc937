//! One open document: its text, parse, check, and an index of every name in it (what
//! each occurrence refers to), which hover, go to definition and completion read.

use std::collections::HashMap;

use crate::check;
use crate::diag::Diagnostic;
use crate::syntax::{
    self,
    ast::{self, ExprKind, Item, Span},
};

use super::text::LineIndex;

/// What kind of node a name declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    Start,
    Event,
    End,
    Control,
}

/// A declared node (first declaration of its name).
#[derive(Clone, Debug)]
pub struct NodeDecl {
    pub kind: NodeKind,
    pub name: ast::Ident,
    pub label: Option<String>,
    /// Control nodes: the port written and the primitive.
    pub port: Option<ast::Ident>,
    pub primitive: Option<ast::Ident>,
    /// Events: the condition's span.
    pub condition: Option<Span>,
}

/// A declared port (first declaration of its name).
#[derive(Clone, Debug)]
pub struct PortDecl {
    pub name: ast::Ident,
    pub joint: ast::Ident,
}

/// What an occurrence of text refers to.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A node name, declared or referenced.
    Node(String),
    /// `C11.peak`'s point part: (node, point).
    Point(String, String),
    Port(String),
    /// A dotted name in an expression, as written (`L0.vz`, `pi`, `height`).
    Name(String),
    /// A link named as `contact`'s argument.
    Link(String),
    Function(String),
    /// A control node's primitive (`bell`).
    Primitive(String),
    /// A primitive argument's name (`width_b`).
    Argument(String),
    /// A joint of the file's robot as a port names it (`port u -> hip;`), or a link or
    /// joint where a robot block declares it.
    Joint(String),
    /// A `world` block's setting key as written (`ground`, `hip.q0`, `torso.z0`).
    WorldKey(String),
    /// The `robot NAME ...` statement's name.
    Robot(String),
    /// The word `learn` of a `learn { ... }` block.
    LearnBlock,
    /// `learn INIT in [LO, HI]`: the parameter's name where one may stand, and the
    /// three parts' spans.
    Learn {
        param: Option<String>,
        init: Span,
        lo: Span,
        hi: Span,
    },
}

#[derive(Clone, Debug)]
pub struct Occurrence {
    pub span: Span,
    pub target: Target,
}

/// Everything the server knows about one version of a document.
pub struct Document {
    pub text: String,
    pub version: i32,
    pub lines: LineIndex,
    pub file: ast::File,
    pub diagnostics: Vec<Diagnostic>,
    /// The state names of the robot the document's world runs.
    pub names: crate::sim::names::Names,
    /// What the checker proved of the document's loops.
    pub loops: Vec<check::LoopBound>,
    /// The parser or the checker failed on this text (a bug, reported to the user).
    pub internal_error: bool,
    pub nodes: HashMap<String, NodeDecl>,
    pub ports: HashMap<String, PortDecl>,
    /// Sorted by span start.
    pub occurrences: Vec<Occurrence>,
    /// The files the document imports (a robot's URDF), with their own problems
    /// (EG203 and the like), which are published on those files.
    pub imports: Vec<check::ImportedFile>,
    /// The ground the document's robot meets: `none`, `floor` or `trampoline`.
    pub ground: &'static str,
    /// Where the robot's links and joints are declared: a robot block's entry, or the
    /// `robot NAME from "..."` statement of an imported one.
    pub parts: HashMap<String, Span>,
}

impl Document {
    pub fn new(text: String, version: i32) -> Self {
        Document::open(text, version, None)
    }

    /// The document of the file at `path` (`None`: one that is not saved), whose
    /// imports are read from the file's directory, as `egc check` reads them.
    pub fn open(text: String, version: i32, path: Option<&std::path::Path>) -> Self {
        Document::open_with(text, version, path, std::sync::Arc::new(check::Disk))
    }

    /// [`Document::open`], with the imports read through `files`.
    pub fn open_with(
        text: String,
        version: i32,
        path: Option<&std::path::Path>,
        files: std::sync::Arc<dyn check::Files>,
    ) -> Self {
        // A bug in the parser or the checker must not take the editor's server down:
        // the document is kept (without its problems) and the failure is reported.
        // (`files` is the one thing shared past a panic; the server's store of robot
        // files starts again empty if one interrupted it.)
        let analysed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let file = syntax::parse(&text);
            let report =
                check::check_file_with(&file, path.and_then(std::path::Path::parent), files);
            let ground = match report.program.as_ref().map(|p| &p.world.ground) {
                Some(crate::sim::Ground::Floor(_)) => "floor",
                Some(crate::sim::Ground::Trampoline(_)) => "trampoline",
                Some(crate::sim::Ground::None) => "none",
                None => written_ground(&file, &report.names),
            };
            (
                file,
                report.diagnostics,
                report.names,
                report.loops,
                report.imports,
                ground,
            )
        }));
        let internal_error = analysed.is_err();
        let (file, diagnostics, names, loops, imports, ground) = analysed.unwrap_or_default();
        let lines = LineIndex::new(&text);
        let mut doc = Document {
            text,
            version,
            lines,
            file,
            diagnostics,
            names,
            loops,
            internal_error,
            nodes: HashMap::new(),
            ports: HashMap::new(),
            occurrences: Vec::new(),
            imports,
            ground,
            parts: HashMap::new(),
        };
        doc.index();
        doc
    }

    /// Whether a link or joint of the robot is called `name`.
    pub fn is_part(&self, name: &str) -> bool {
        self.names.link(name).is_some()
            || self.names.joint(name).is_some()
            || self.parts.contains_key(name)
    }

    /// The innermost occurrence at a byte offset (a cursor just after a name still
    /// touches it).
    pub fn at(&self, offset: usize) -> Option<&Occurrence> {
        self.occurrences
            .iter()
            .filter(|o| o.span.start <= offset && offset <= o.span.end)
            .min_by_key(|o| o.span.len())
    }

    /// What the text at a byte offset refers to: the parsed occurrence there, or, in a
    /// statement that did not parse (a half-typed line), the word under the cursor when
    /// it names a node, a point, a port or a state.
    pub fn target_at(&self, offset: usize) -> Option<(Span, Target)> {
        if let Some(o) = self.at(offset) {
            return Some((o.span, o.target.clone()));
        }
        let in_comment = self
            .file
            .comments
            .iter()
            .any(|c| c.span.start <= offset && offset < c.span.end);
        if in_comment || self.in_string(offset) {
            return None;
        }
        let span = self.word_at(offset)?;
        let word = self.slice(span);
        let target = match word.split_once('.') {
            _ if self.nodes.contains_key(word) => Target::Node(word.to_string()),
            _ if self.ports.contains_key(word) => Target::Port(word.to_string()),
            Some((node, point)) if self.nodes.contains_key(node) => {
                // On the node part, the node; on the point part, the point.
                let dot = span.start + node.len();
                if offset <= dot {
                    return Some((Span::new(span.start, dot), Target::Node(node.to_string())));
                }
                Target::Point(node.to_string(), point.to_string())
            }
            _ if self.names.describe(word).is_some() => Target::Name(word.to_string()),
            _ => return None,
        };
        Some((span, target))
    }

    /// The dotted word (`C11.peak`, `L0.vz`) around a byte offset.
    fn word_at(&self, offset: usize) -> Option<Span> {
        let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.';
        let offset = offset.min(self.text.len());
        let before = self.text.get(..offset)?;
        let after = self.text.get(offset..)?;
        let start = before
            .char_indices()
            .rev()
            .take_while(|(_, c)| is_word(*c))
            .last()
            .map_or(offset, |(i, _)| i);
        let mut end = offset + after.find(|c: char| !is_word(c)).unwrap_or(after.len());
        // `C11.` while typing: the word is `C11`.
        while end > start && self.text.as_bytes().get(end - 1) == Some(&b'.') {
            end -= 1;
        }
        let span = Span::new(start, end);
        let word = self.slice(span);
        (!word.is_empty() && !word.starts_with('.')).then_some(span)
    }

    /// Whether an offset is inside a string on its line (an odd number of quotes before
    /// it), for lines the parser could not read.
    fn in_string(&self, offset: usize) -> bool {
        let before = self.text.get(..offset).unwrap_or("");
        let line = before.rsplit('\n').next().unwrap_or("");
        line.matches('"').count() % 2 == 1
    }

    /// The source text of a span ("" if it is not one).
    pub fn slice(&self, span: Span) -> &str {
        self.text.get(span.start..span.end).unwrap_or("")
    }

    fn index(&mut self) {
        let mut occ = Vec::new();
        for item in &self.file.items {
            match item {
                Item::World(w) => {
                    for e in &w.entries {
                        let key = e.key_text();
                        occ.push(Occurrence {
                            span: e.key_span(),
                            target: Target::WorldKey(key),
                        });
                    }
                }
                Item::Robot(r) => {
                    occ.push(Occurrence {
                        span: r.name.span,
                        target: Target::Robot(r.name.name.clone()),
                    });
                    match &r.body {
                        ast::RobotBody::Import(_) => {
                            for part in self.names.links.iter().chain(&self.names.joints) {
                                self.parts.entry(part.name.clone()).or_insert(r.name.span);
                            }
                        }
                        ast::RobotBody::Block(entries) => {
                            for entry in entries {
                                let names: Vec<&ast::Ident> = match entry {
                                    ast::RobotEntry::Link(l) => vec![&l.name],
                                    ast::RobotEntry::Joint(j) => vec![&j.name, &j.parent, &j.child],
                                    ast::RobotEntry::Setting(_) => Vec::new(),
                                };
                                if let Some(declared) = names.first() {
                                    self.parts
                                        .entry(declared.name.clone())
                                        .or_insert(declared.span);
                                }
                                for n in names {
                                    occ.push(Occurrence {
                                        span: n.span,
                                        target: Target::Joint(n.name.clone()),
                                    });
                                }
                            }
                        }
                    }
                }
                Item::Port(p) => {
                    occ.push(Occurrence {
                        span: p.joint.span,
                        target: Target::Joint(p.joint.name.clone()),
                    });
                    self.ports
                        .entry(p.name.name.clone())
                        .or_insert_with(|| PortDecl {
                            name: p.name.clone(),
                            joint: p.joint.clone(),
                        });
                    occ.push(Occurrence {
                        span: p.name.span,
                        target: Target::Port(p.name.name.clone()),
                    });
                }
                Item::Start(s) => {
                    declare(
                        &mut self.nodes,
                        NodeDecl {
                            kind: NodeKind::Start,
                            name: s.name.clone(),
                            label: None,
                            port: None,
                            primitive: None,
                            condition: None,
                        },
                    );
                    occ.push(node_occurrence(&s.name));
                }
                Item::Event(e) | Item::End(e) => {
                    let kind = if matches!(item, Item::End(_)) {
                        NodeKind::End
                    } else {
                        NodeKind::Event
                    };
                    declare(
                        &mut self.nodes,
                        NodeDecl {
                            kind,
                            name: e.name.clone(),
                            label: e.label.as_ref().map(|l| l.value.clone()),
                            port: None,
                            primitive: None,
                            condition: Some(e.condition.span),
                        },
                    );
                    occ.push(node_occurrence(&e.name));
                    expr_occurrences(&e.condition, None, &mut occ);
                }
                Item::Control(c) => {
                    declare(
                        &mut self.nodes,
                        NodeDecl {
                            kind: NodeKind::Control,
                            name: c.name.clone(),
                            label: c.label.as_ref().map(|l| l.value.clone()),
                            port: Some(c.port.clone()),
                            primitive: Some(c.primitive.clone()),
                            condition: None,
                        },
                    );
                    occ.push(node_occurrence(&c.name));
                    occ.push(Occurrence {
                        span: c.port.span,
                        target: Target::Port(c.port.name.clone()),
                    });
                    occ.push(Occurrence {
                        span: c.primitive.span,
                        target: Target::Primitive(c.primitive.name.clone()),
                    });
                    for a in &c.args {
                        occ.push(Occurrence {
                            span: a.name.span,
                            target: Target::Argument(a.name.name.clone()),
                        });
                        // The checker names a primitive argument's parameter `C11.width_b`.
                        let param = format!("{}.{}", c.name.name, a.name.name);
                        expr_occurrences(&a.value, Some(&param), &mut occ);
                    }
                }
                Item::Edge(e) => {
                    for r in [&e.from, &e.to] {
                        occ.push(node_occurrence(&r.node));
                        if let Some(p) = &r.point {
                            occ.push(Occurrence {
                                span: p.span,
                                target: Target::Point(r.node.name.clone(), p.name.clone()),
                            });
                        }
                    }
                    // The checker names an edge's parameter `E1->C11.peak`.
                    let param = format!("{}->{}", ref_text(&e.from), ref_text(&e.to));
                    if let Some(by) = &e.by {
                        expr_occurrences(by, Some(&param), &mut occ);
                    }
                    if let Some(predict) = &e.predict {
                        expr_occurrences(predict, None, &mut occ);
                    }
                }
                Item::Maximize(m) => {
                    if let Some(at) = &m.at {
                        occ.push(node_occurrence(at));
                    }
                    expr_occurrences(&m.expr, None, &mut occ);
                }
                Item::Stop(s) => expr_occurrences(&s.condition, None, &mut occ),
                Item::Learn(l) => occ.push(Occurrence {
                    span: Span::new(l.span.start, l.span.start + "learn".len()),
                    target: Target::LearnBlock,
                }),
            }
        }
        occ.sort_by_key(|o| (o.span.start, o.span.end));
        self.occurrences = occ;
    }

    /// Where a target is declared: a node's or a port's name.
    pub fn definition(&self, target: &Target) -> Option<Span> {
        match target {
            Target::Node(n) | Target::Point(n, _) => self.nodes.get(n).map(|d| d.name.span),
            Target::Port(p) => self.ports.get(p).map(|d| d.name.span),
            Target::Joint(n) | Target::Link(n) => self.parts.get(n).copied(),
            Target::Name(n) => {
                // `hip.q` is the joint `hip`'s, `torso.vz` the link `torso`'s.
                let owner = n.split('.').next()?;
                self.parts.get(owner).copied()
            }
            Target::WorldKey(k) => {
                let owner = k.split('.').next()?;
                self.parts.get(owner).copied()
            }
            _ => None,
        }
    }

    /// A part of a `learn` as written, with its value when it is a plain constant
    /// (`pi / 2` -> `pi / 2 (1.5708)`).
    pub(crate) fn value_text(&self, span: Span) -> String {
        let src = self.slice(span).trim().to_string();
        match syntax::parse_expr(&src).ok().as_ref().and_then(constant) {
            Some(v) if src.parse::<f64>().is_err() => format!("{src} ({v:.4})"),
            _ => src,
        }
    }
}

/// The ground a file's world meets, as written (for a file that does not check): its
/// `ground = ...`, else the default of its robot (the hopper's trampoline, a floating
/// robot's floor).
fn written_ground(file: &ast::File, names: &crate::sim::names::Names) -> &'static str {
    for item in &file.items {
        if let Item::World(w) = item {
            for e in &w.entries {
                if e.key_text() == "ground"
                    && let ast::WorldValue::Expr(x) = &e.value
                    && let ExprKind::Name(parts) = &x.kind
                {
                    match parts[0].name.as_str() {
                        "none" => return "none",
                        "floor" => return "floor",
                        "trampoline" => return "trampoline",
                        _ => {}
                    }
                }
            }
        }
    }
    if names == crate::sim::names::Names::hopper() {
        "trampoline"
    } else {
        "floor"
    }
}

/// The value of a constant built from numbers, `pi` and arithmetic (`g` depends on the
/// world, so it is left alone).
fn constant(e: &ast::Expr) -> Option<f64> {
    use ast::{BinaryOp as B, UnaryOp};
    let v = match &e.kind {
        ExprKind::Number(n) => *n,
        ExprKind::Name(parts) if parts.len() == 1 && parts[0].name == "pi" => std::f64::consts::PI,
        ExprKind::Paren(x) => constant(x)?,
        ExprKind::Unary(UnaryOp::Neg, x) => -constant(x)?,
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (constant(a)?, constant(b)?);
            match op {
                B::Add => a + b,
                B::Sub => a - b,
                B::Mul => a * b,
                B::Div => a / b,
                B::Pow => a.powf(b),
                _ => return None,
            }
        }
        _ => return None,
    };
    v.is_finite().then_some(v)
}

/// The first declaration of a name wins (the checker reports the others).
fn declare(nodes: &mut HashMap<String, NodeDecl>, decl: NodeDecl) {
    nodes.entry(decl.name.name.clone()).or_insert(decl);
}

fn node_occurrence(name: &ast::Ident) -> Occurrence {
    Occurrence {
        span: name.span,
        target: Target::Node(name.name.clone()),
    }
}

fn ref_text(r: &ast::PointRef) -> String {
    match &r.point {
        Some(p) => format!("{}.{}", r.node.name, p.name),
        None => r.node.name.clone(),
    }
}

/// A dotted name (`hip.q`, `E1.t`) as one occurrence over all its parts.
fn dotted_name(parts: &[ast::Ident]) -> Option<Occurrence> {
    let (first, last) = (parts.first()?, parts.last()?);
    let text = parts
        .iter()
        .map(|p| p.name.as_str())
        .collect::<Vec<_>>()
        .join(".");
    Some(Occurrence {
        span: first.span.to(last.span),
        target: Target::Name(text),
    })
}

/// Every name, call and `learn` in an expression; `param` is the parameter name a
/// `learn` here gets (`None` where the checker forbids one).
fn expr_occurrences(e: &ast::Expr, param: Option<&str>, out: &mut Vec<Occurrence>) {
    match &e.kind {
        ExprKind::Number(_) | ExprKind::Bool(_) => {}
        ExprKind::Name(parts) => out.extend(dotted_name(parts)),
        ExprKind::Sampled { state, event } => {
            out.extend(dotted_name(state));
            out.push(Occurrence {
                span: event.span,
                target: Target::Node(event.name.clone()),
            });
        }
        ExprKind::Unary(_, x) | ExprKind::Paren(x) => expr_occurrences(x, param, out),
        ExprKind::Binary(_, a, b) => {
            expr_occurrences(a, param, out);
            expr_occurrences(b, param, out);
        }
        ExprKind::Call(f, args) => {
            out.push(Occurrence {
                span: f.span,
                target: Target::Function(f.name.clone()),
            });
            for a in args {
                match &a.kind {
                    ExprKind::Name(parts) if f.name == "contact" && parts.len() == 1 => {
                        out.push(Occurrence {
                            span: a.span,
                            target: Target::Link(parts[0].name.clone()),
                        });
                    }
                    _ => expr_occurrences(a, param, out),
                }
            }
        }
        ExprKind::Learn { init, lo, hi } => {
            out.push(Occurrence {
                span: e.span,
                target: Target::Learn {
                    param: param.map(str::to_string),
                    init: init.span,
                    lo: lo.span,
                    hi: hi.span,
                },
            });
            for x in [init, lo, hi] {
                expr_occurrences(x, param, out);
            }
        }
    }
}
