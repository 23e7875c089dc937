//! Constraint 7 (EG007): no point comes before the previous event of its event.
//!
//! A control point hangs from an event E: the event its control-only subgraph is
//! reached from. E's own time is not known before E occurs, but the previous event (the
//! from-point of E's incoming event edge) has occurred by then, and a point mapped before
//! it could not be placed in time. So every point hanging from E must come no earlier
//! than E minus the shortest delay of E's incoming event edge: its `by` lower bound, or
//! for a `predict`-only edge its value at the initial state of the world.
//!
//! With the bounds of [`super::timing`]: an error when the violation is certain at the
//! initial `learn` values, a warning when only some values within the bounds allow it.
//! When E is not predicted at all (neither `by` nor `predict`), a point that can come
//! before E waits for it and then starts late: EG202, a warning.

use egc_diag::Diagnostic;
use egc_diag::problems::metrics::{BeforePrevious as Certain, BeforeUnpredicted, MayBePrevious};
use egc_graph::PointId;
use egc_syntax::ast::Span;

use super::fmt_num;
use super::timing::{Delay, Model, TOLERANCE, Times};

/// The point of one node that comes earliest relative to one event it hangs from, and
/// how early: over the `learn` bounds and at the initial values.
struct Earliest {
    root: usize,
    over_bounds: (PointId, f64),
    at_init: (PointId, f64),
}

/// EG007 and EG202 for every control node.
pub(super) fn check(m: &Model, t: &Times) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (node, pts) in m.control_points.iter().enumerate() {
        let (cname, cspan) = m.control_spans[node];
        let mut worst: Vec<Earliest> = Vec::new();
        for &p in pts.iter() {
            for r in &t.rel[p] {
                match worst.iter_mut().find(|w| w.root == r.root) {
                    Some(w) => {
                        if r.bounds.lo < w.over_bounds.1 {
                            w.over_bounds = (p, r.bounds.lo);
                        }
                        if r.init.hi < w.at_init.1 {
                            w.at_init = (p, r.init.hi);
                        }
                    }
                    None => worst.push(Earliest {
                        root: r.root,
                        over_bounds: (p, r.bounds.lo),
                        at_init: (p, r.init.hi),
                    }),
                }
            }
        }
        // Against the previous event of the first lap, and in a loop's head also against
        // the `repeat` edge's from-event, the previous event of every later lap.
        let per_lap = worst.iter().flat_map(|w| {
            [t.delays[w.root], t.back_delays[w.root]]
                .into_iter()
                .flatten()
                .map(move |d| (w, d))
        });
        for (w, delay) in per_lap {
            let ev_name = m.event_names[w.root];
            let (p_lo, lo) = w.over_bounds;
            match delay {
                Delay::Known {
                    lo: d_lo,
                    init: d_init,
                    edge,
                    predicted,
                } => {
                    let before = |certain: bool| BeforePrevious {
                        m,
                        edge,
                        predicted,
                        ev_name,
                        cname,
                        certain,
                    };
                    let (p_init, init_hi) = w.at_init;
                    // The edge that places the node is the one to fix (its lead, or
                    // the chain it hangs from); the node itself is context.
                    let anchor = pts.iter().find_map(|&q| m.points[q].incoming);
                    let at = anchor.map_or(cspan, |e| m.edges[e].span);
                    let d = if init_hi < -d_init - TOLERANCE {
                        Some(before(true).diagnostic(at, p_init, -init_hi, d_init))
                    } else if lo < -d_lo - TOLERANCE {
                        Some(before(false).diagnostic(at, p_lo, -lo, d_lo))
                    } else {
                        None
                    };
                    if let Some(d) = d {
                        let widths = format!("the widths of `{cname}`");
                        out.push(if anchor.is_some() {
                            d.with_secondary(cspan, widths)
                        } else {
                            d
                        });
                    }
                }
                Delay::Unpredicted { edge } => {
                    // A direct lead from an unpredicted event is EG003 already.
                    let direct_lead = pts.iter().any(|&q| {
                        m.points[q].incoming.is_some_and(|e| {
                            m.signs.lead[e] && m.edges[e].from == m.event_points[w.root]
                        })
                    });
                    if lo < -TOLERANCE && !direct_lead {
                        out.push(
                            BeforeUnpredicted {
                                point: m.points[p_lo].name.clone(),
                                event: ev_name.to_string(),
                                node: cname.to_string(),
                                by: seconds(-lo),
                                span: cspan,
                                edge_span: m.edges[edge].span,
                            }
                            .into(),
                        );
                    }
                }
            }
        }
    }
    out
}

/// EG007 for one node and the event it hangs from: certain (an error, at the initial
/// values) or possible (a warning, within the `learn` bounds).
struct BeforePrevious<'a> {
    m: &'a Model<'a>,
    /// The EE edge into the event.
    edge: usize,
    predicted: bool,
    ev_name: &'a str,
    cname: &'a str,
    certain: bool,
}

impl BeforePrevious<'_> {
    /// `point` comes `early` before the event, whose incoming edge delays it by `delay`.
    fn diagnostic(&self, at: Span, point: PointId, early: f64, delay: f64) -> Diagnostic {
        let (m, ev_name, cname) = (self.m, self.ev_name, self.cname);
        let prev_name = &m.points[m.edges[self.edge].from].name;
        let point = &m.points[point].name;
        let after = if self.predicted {
            format!(
                "`{ev_name}` is predicted {} after `{prev_name}` at the start",
                seconds(delay)
            )
        } else {
            let may = if self.certain {
                "comes at least"
            } else {
                "can come"
            };
            format!("`{ev_name}` {may} {} after `{prev_name}`", seconds(delay))
        };
        let edge_span = m.edges[self.edge].span;
        // The two kinds differ only in what they say: the fields are the same.
        macro_rules! kind {
            ($kind:ident) => {
                $kind {
                    point: point.clone(),
                    prev: prev_name.clone(),
                    event: ev_name.to_string(),
                    node: cname.to_string(),
                    early: seconds(early),
                    after,
                    span: at,
                    edge_span,
                }
                .into()
            };
        }
        if self.certain {
            kind!(Certain)
        } else {
            kind!(MayBePrevious)
        }
    }
}

/// A duration for messages; an unbounded one is "arbitrarily long".
fn seconds(x: f64) -> String {
    if x.is_infinite() {
        "arbitrarily long".to_string()
    } else {
        format!("{} s", fmt_num(x))
    }
}
