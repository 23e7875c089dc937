//! Stage 3, lowering, in source order (so that parameters are numbered in source order):
//! event conditions, primitive arguments, edges and the objective become expressions of
//! the compiled graph ([`super::expr`] checks names and types).
//!
//! A primitive takes each of its arguments once (EG106, EG107, EG108), and its widths,
//! the times between its points, must be provably positive over the `learn` bounds
//! (EG133). An edge's ends are resolved and its metrics lowered; whether it may join the
//! graph is [`super::structure`]'s question. There is one objective (EG128), read at an
//! event (EG127).

use egc_diag::codes;
use egc_diag::problems::nodes::{
    DuplicateArgument, DuplicateMaximize, DuplicateStop, LongerThanRun, MissingArguments,
    ObjectiveAtControl, UnknownArgument, UnknownPort, WidthNotPositive,
};
use std::collections::HashSet;

use egc_diag::Diagnostic;
use egc_graph::{Expr, Objective, ParamSite, Point, PointId, PrimitiveKind, Recorded};
use egc_syntax::ast::{self, Item, Span};

use super::cycles::LoopInfo;
use super::declare::Declared;
use super::expr::{LearnParam, LearnRule, Lowerer, Ty};
use super::interval::{self, Interval};
use super::resolve::ref_text;
use super::setting::Setting;
use super::suggest::{self, Otherwise};
use super::{EdgeInfo, NodeRef, fmt_num};

/// The graph as lowered: the expressions of every node and edge, the edges that may
/// join the graph, and what the edges left out excuse. The analyses read it whole;
/// only the program's build consumes it.
pub(crate) struct Lowered {
    /// In source order.
    pub params: Vec<LearnParam>,
    /// The declared points, linked by the edges that joined the graph.
    pub points: Vec<Point>,
    pub edges: Vec<EdgeInfo>,
    /// Per event: its condition (`None` for the start node, or after an error).
    pub conditions: Vec<Option<Expr>>,
    /// Per control node: what its statement lowered to.
    pub controls: Vec<ControlArgs>,
    /// Per port: whether a control node writes it.
    pub port_used: Vec<bool>,
    pub objective: Option<Objective>,
    /// `stop when COND;`, lowered.
    pub stop: Option<Expr>,
    /// The sampled values `X@E` the expressions read: (signal, event), by slot.
    pub samples: Vec<(Recorded, usize)>,
    /// The `repeat` edges, as lowered ([`super::cycles`]).
    pub loops: Vec<LoopInfo>,
    /// To-points of edges left out of the graph because of an error: reachability
    /// counts them as reached, so that one error is not followed by an EG001 for
    /// everything behind it.
    pub excused: Vec<PointId>,
    /// An edge left out for a to-point that names no node, not even nearly: which node
    /// it was meant to reach is unknown, so every node that no edge reaches is excused.
    pub unknown_target: bool,
}

/// A control node's statement, lowered.
#[derive(Default)]
pub(crate) struct ControlArgs {
    pub port: Option<usize>,
    /// Lowered widths and values; `None` where an argument is missing or wrong.
    pub widths: Vec<Option<Expr>>,
    pub values: Vec<Option<Expr>>,
    pub signals: Vec<Option<Expr>>,
}

/// Stage 3: the file's statements in source order (so that parameters are numbered in
/// source order), resolved against `declared`.
pub(super) fn lower(
    file: &ast::File,
    setting: &Setting,
    declared: &Declared,
    sink: &mut Vec<Diagnostic>,
) -> Lowered {
    let out = Lowered {
        params: Vec::new(),
        points: declared.points.clone(),
        edges: Vec::new(),
        conditions: vec![None; declared.events.len()],
        controls: declared
            .controls
            .iter()
            .map(|_| ControlArgs::default())
            .collect(),
        port_used: vec![false; declared.ports.len()],
        objective: None,
        stop: None,
        samples: Vec::new(),
        loops: Vec::new(),
        excused: Vec::new(),
        unknown_target: false,
    };
    // Every node some edge of the file leads into (an event, or a control node
    // through one of its points), as written: an edge out of a node nothing leads
    // into, which breaks a rule, is likely written backwards.
    let edge_targets = file
        .items
        .iter()
        .filter_map(|item| match item {
            Item::Edge(e) if e.repeat.is_none() => Some(e.to.node.name.clone()),
            _ => None,
        })
        .collect();
    let mut lowering = Lowering {
        setting,
        declared,
        sink,
        out,
        param_bounds: Vec::new(),
        edge_targets,
        stop_span: None,
    };
    lowering.lower_items(file);
    lowering.excuse_broken_edges(file);
    lowering.out
}

/// Lowering's work in progress, private to this stage: the graph so far, and what
/// lowering one statement needs of the ones before it.
pub(super) struct Lowering<'a> {
    pub setting: &'a Setting,
    pub declared: &'a Declared,
    pub sink: &'a mut Vec<Diagnostic>,
    pub out: Lowered,
    /// `out.params`' ranges, as far as computed.
    param_bounds: Vec<Interval>,
    /// The nodes the file's edges lead into, as written (`E1`, and `C1` for `C1.start`).
    pub edge_targets: HashSet<String>,
    /// Where the first `stop` rule is written.
    stop_span: Option<Span>,
}

impl Lowering<'_> {
    /// The lowerer for a graph's expressions: `learn` makes parameters, and `X@E` and
    /// `count(E)` name the file's events.
    fn graph_lowerer(&mut self) -> Lowerer<'_> {
        Lowerer::new(
            self.sink,
            &mut self.out.params,
            self.setting.world.gravity,
            &self.setting.names,
        )
        .sampling(&self.declared.nodes, &mut self.out.samples)
    }

    /// Conditions, primitive arguments, edges, the objective, in source order.
    fn lower_items(&mut self, file: &ast::File) {
        let mut maximize: Option<Span> = None;
        for item in &file.items {
            match item {
                Item::Event(e) | Item::End(e) => {
                    let Some(&(NodeRef::Event(id), _)) = self.declared.nodes.get(&e.name.name)
                    else {
                        continue;
                    };
                    if self.declared.events[id].decl_span != e.span {
                        continue; // a duplicate, reported
                    }
                    let mut lw = self.graph_lowerer();
                    let c = lw.expect(
                        &e.condition,
                        Ty::Bool,
                        &LearnRule::Forbidden("an event condition"),
                        "an event condition",
                    );
                    self.out.conditions[id] = c;
                }
                Item::Control(c) => self.lower_control(c),
                Item::Edge(e) => self.lower_edge(e),
                Item::Stop(s) => self.lower_stop(s),
                Item::Maximize(m) => {
                    if let Some(first) = maximize {
                        self.sink.push(
                            DuplicateMaximize {
                                span: m.span,
                                first,
                            }
                            .into(),
                        );
                        continue;
                    }
                    maximize = Some(m.span);
                    let at = match &m.at {
                        None => None,
                        Some(name) => match self.declared.node(name, self.sink) {
                            Some(NodeRef::Event(e)) => Some(e),
                            Some(NodeRef::Unknown) => None,
                            Some(NodeRef::Control(_)) => {
                                self.sink.push(
                                    ObjectiveAtControl {
                                        node: name.name.clone(),
                                        span: name.span,
                                    }
                                    .into(),
                                );
                                None
                            }
                            None => {
                                // `node` reported EG101; say what `at` needs as well.
                                if let Some(d) = self.sink.last_mut()
                                    && d.code == codes::UNKNOWN_NODE
                                {
                                    d.code = codes::BAD_OBJECTIVE_EVENT;
                                    d.message = format!(
                                        "`maximize at` names an unknown event `{}`",
                                        name.name
                                    );
                                }
                                None
                            }
                        },
                    };
                    let mut lw = self.graph_lowerer();
                    if let Some(x) = lw.expect(
                        &m.expr,
                        Ty::Real,
                        &LearnRule::Forbidden("the objective"),
                        "the objective",
                    ) {
                        self.out.objective = Some(Objective {
                            expr: x,
                            at,
                            at_stop: m.at_stop.is_some(),
                        });
                    }
                }
                _ => {}
            }
        }
    }

    fn lower_control(&mut self, c: &ast::ControlDecl) {
        let declared = self.declared;
        let Some(&(NodeRef::Control(id), _)) = declared.nodes.get(&c.name.name) else {
            return;
        };
        if declared.controls[id].decl_span != c.span {
            return; // a duplicate, reported
        }
        match declared.port_names.get(&c.port.name) {
            Some(&p) => {
                self.out.controls[id].port = Some(p);
                self.out.port_used[p] = true;
            }
            // Declared by a statement that did not parse.
            None if declared.unknown_ports.contains(&c.port.name) => {}
            None => {
                let help = suggest::help(
                    &c.port.name,
                    declared.port_names.keys().map(String::as_str),
                    Otherwise::Say(format!("declare it: `port {} -> J1;`", c.port.name)),
                );
                self.sink.push(
                    UnknownPort {
                        port: c.port.name.clone(),
                        span: c.port.span,
                        help,
                    }
                    .into(),
                );
            }
        }
        let Some(kind) = declared.controls[id].kind else {
            // Unknown primitive: still check the argument expressions.
            for a in &c.args {
                let mut lw = Lowerer::new(
                    self.sink,
                    &mut self.out.params,
                    self.setting.world.gravity,
                    &self.setting.names,
                );
                let rule = LearnRule::Allowed {
                    name: format!("{}.{}", c.name.name, a.name.name),
                    site: ParamSite::PrimitiveArg { node: id, arg: 0 },
                };
                lw.lower(&a.value, &rule);
            }
            return;
        };
        let arg_names: Vec<&str> = kind.arg_names().collect();
        let mut lowered: Vec<Option<Expr>> = vec![None; arg_names.len()];
        let mut given: Vec<Option<Span>> = vec![None; arg_names.len()];
        let n_widths = kind.width_names().len();
        for a in &c.args {
            let Some(i) = arg_names.iter().position(|n| *n == a.name.name) else {
                let help = suggest::help(
                    &a.name.name,
                    arg_names.iter().copied(),
                    Otherwise::List(match kind {
                        PrimitiveKind::Bell => "a `bell` takes",
                        PrimitiveKind::Servo => "a `servo` takes",
                    }),
                );
                self.sink.push(
                    UnknownArgument {
                        primitive: c.primitive.name.clone(),
                        argument: a.name.name.clone(),
                        span: a.name.span,
                        help,
                    }
                    .into(),
                );
                continue;
            };
            if let Some(first) = given[i] {
                self.sink.push(
                    DuplicateArgument {
                        argument: a.name.name.clone(),
                        span: a.name.span,
                        first,
                    }
                    .into(),
                );
                continue;
            }
            given[i] = Some(a.name.span);
            let rule = LearnRule::Allowed {
                name: format!("{}.{}", c.name.name, a.name.name),
                site: ParamSite::PrimitiveArg { node: id, arg: i },
            };
            let mut lw = self.graph_lowerer();
            let what = if i < n_widths {
                "a primitive width"
            } else {
                "a primitive argument"
            };
            let x = lw.expect(&a.value, Ty::Real, &rule, what);
            if i < n_widths
                && let Some(x) = &x
            {
                // Extend the cached bounds by the parameters made since (no rescans).
                let known = self.param_bounds.len();
                self.param_bounds.extend(
                    self.out.params[known..]
                        .iter()
                        .map(|p| Interval::new(p.lo, p.hi)),
                );
                let r = interval::range(x, &self.param_bounds);
                // A servo's window longer than the run is the way to say "for the rest
                // of the run"; a bell that long is a slip of units.
                if kind == PrimitiveKind::Bell {
                    self.longer_than_run(
                        r,
                        a.value.span,
                        format!("the width `{}` of `{}`", a.name.name, c.name.name),
                    );
                }
                if r.lo <= 0.0 {
                    self.sink.push(
                        WidthNotPositive {
                            width: a.name.name.clone(),
                            node: c.name.name.clone(),
                            never: r.hi <= 0.0,
                            low: fmt_num(r.lo),
                            span: a.value.span,
                        }
                        .into(),
                    );
                }
            }
            lowered[i] = x;
        }
        let missing: Vec<&str> = arg_names
            .iter()
            .zip(&given)
            .filter(|(_, g)| g.is_none())
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            self.sink.push(
                MissingArguments {
                    node: c.name.name.clone(),
                    primitive: c.primitive.name.clone(),
                    missing: missing.iter().map(|n| n.to_string()).collect(),
                    span: c.primitive.span,
                }
                .into(),
            );
        }
        let n_values = kind.value_names().len();
        let args = &mut self.out.controls[id];
        args.signals = lowered.split_off(n_widths + n_values);
        args.values = lowered.split_off(n_widths);
        args.widths = lowered;
    }

    /// The to-point of every edge statement that did not parse is excused from
    /// reachability, as is that of an edge left out for an error (a misspelt to-point
    /// included: the one it was meant to name).
    fn excuse_broken_edges(&mut self, file: &ast::File) {
        for e in &file.errors {
            if let Some(ast::Salvaged::EdgeTo(to)) = e.salvaged.as_deref() {
                match self.declared.meant_point(to) {
                    Some(p) => self.out.excused.push(p),
                    None => self.out.unknown_target = true,
                }
            }
        }
    }

    /// A width that is longer than the run however it is learned: a slip of units
    /// (milliseconds for seconds), warned (EG206). A delay that long makes its node
    /// never active (EG201, [`super::timing`]).
    fn longer_than_run(&mut self, r: Interval, span: Span, what: String) {
        // A world that could not be read has the default duration, not the file's.
        if self.setting.names.unknown {
            return;
        }
        let duration = self.setting.world.duration;
        if !(r.lo > duration && r.lo.is_finite() && duration.is_finite()) {
            return;
        }
        let help = if r.lo >= 5.0 && r.lo > 2.0 * duration && r.lo / 1000.0 < duration {
            format!(
                "times are in seconds: if this is in milliseconds, divide it by 1000 ({} ms is `{}`)",
                fmt_num(r.lo),
                fmt_num(r.lo / 1000.0)
            )
        } else {
            "make it shorter than the run, or the run longer (`duration` in the world block)"
                .to_string()
        };
        self.sink.push(
            LongerThanRun {
                what: what.to_string(),
                low: fmt_num(r.lo),
                duration: fmt_num(duration),
                span,
                help,
            }
            .into(),
        );
    }

    /// `stop when COND;`: one per file, a condition on the state (EG156).
    fn lower_stop(&mut self, s: &ast::StopDecl) {
        if let Some(first) = self.stop_span {
            self.sink.push(
                DuplicateStop {
                    span: s.span,
                    first,
                }
                .into(),
            );
            return;
        }
        self.stop_span = Some(s.span);
        let mut lw = self.graph_lowerer();
        self.out.stop = lw.expect(
            &s.condition,
            Ty::Bool,
            &LearnRule::Forbidden("a `stop` rule"),
            "a `stop` rule",
        );
    }

    fn lower_edge(&mut self, e: &ast::EdgeDecl) {
        let declared = self.declared;
        let from = declared.point(&e.from, self.sink);
        let to = declared.point(&e.to, self.sink);
        let name = format!("{}->{}", ref_text(&e.from), ref_text(&e.to));
        let id = self.out.edges.len();
        let is_ee = match (from, to) {
            (Some(f), Some(t)) => declared.event_of(f).is_some() && declared.event_of(t).is_some(),
            _ => false,
        };
        let rule = LearnRule::Allowed {
            name: name.clone(),
            site: ParamSite::EdgeMetric(id),
        };
        let mut lw = self.graph_lowerer();
        let m0 =
            e.by.as_ref()
                .and_then(|b| lw.expect(b, Ty::Real, &rule, "a metric"));
        let m = e.predict.as_ref().and_then(|p| {
            lw.expect(
                p,
                Ty::Real,
                &LearnRule::Forbidden("a prediction"),
                "a prediction",
            )
        });
        let hold_rule = LearnRule::Allowed {
            name: format!("{name}.after"),
            site: ParamSite::EdgeHoldOff(id),
        };
        let hold_off = e
            .after
            .as_ref()
            .and_then(|a| lw.expect(a, Ty::Real, &hold_rule, "a hold-off"));
        let (Some(from), Some(to)) = (from, to) else {
            match to.or_else(|| declared.meant_point(&e.to)) {
                Some(p) => self.out.excused.push(p),
                None => self.out.unknown_target = true,
            }
            return;
        };
        if !self.edge_fits(e, &name, from, to, is_ee) {
            self.out.excused.push(to);
            return;
        }
        let broken = (e.by.is_some() && m0.is_none()) || (e.predict.is_some() && m.is_none());
        let is_back = e.repeat.is_some();
        if let Some(after) = &e.after
            && !self.hold_off_fits(after.span, &name, is_ee, hold_off.as_ref())
        {
            self.out.excused.push(to);
            return;
        }
        if let Some(repeat) = &e.repeat {
            if !self.repeat_fits(e, repeat, &name, is_ee, to) {
                return;
            }
        } else {
            self.out.points[to].incoming = Some(id);
        }
        self.out.points[from].outgoing.push(id);
        self.out.edges.push(EdgeInfo {
            span: e.span,
            from,
            to,
            m0,
            m,
            by_span: e.by.as_ref().map(|b| b.span),
            predict_written: e.predict.is_some(),
            is_ee,
            broken,
            name,
            hold_off,
            after_span: e.after.as_ref().map(|a| a.span),
            is_back,
        });
    }
}
