//! The metrics' signs (Constraints 3, 4, 8) and the points' times (cycles, nodes that
//! never run).

use crate::Span;

crate::problems! {
    /// Constraint 3: an event edge whose metric can be <= 0 (`never`: it always is);
    /// `low` is its lower bound as written.
    struct EventEdgeNotPositive { edge: String, never: bool, low: String, span: Span, edge_span: Span }
        = error(EE_METRIC_NOT_POSITIVE)
        message("the metric of the event edge `{edge}` {}",
            if never { "is never positive" } else { "can be zero or negative" })
        label(span, "can be as low as {low}")
        secondary(edge_span, "an edge between two events")
        help("events cannot be controlled, so between two events there is only delay (Constraint 3): make the metric positive");

    /// Constraint 3: a lead hanging on an event that is not predicted; `incoming` is the
    /// event's edge without `by` or `predict` (its name, its span), if it has one.
    struct LeadOnUnpredicted { point: String, event: String, span: Span, incoming: Option<(String, Span)> }
        = error(EE_METRIC_NOT_POSITIVE)
        message("`{point}` leads the event `{event}`, which is not predicted")
        label(span, "a lead from this event")
        more(incoming.iter().map(|(_, s)| crate::Label::new(*s, "this edge has neither `by` nor `predict`")))
        help("{}", match &incoming {
            Some((name, _)) => format!("give `{name}` a prediction so the lead can be scheduled before it happens"),
            None => "nothing can happen before the start node; make the metric a delay".to_string(),
        });

    /// Constraint 4: a lead whose metric reads the state.
    struct LeadReadsState { edge: String, span: Span }
        = error(LEAD_READS_STATE)
        message("the negative metric of `{edge}` reads the state")
        label(span, "a lead that depends on the state")
        help("a lead's to-point comes before its reference, so its metric is fixed when execution starts (Constraint 4): use constants and `learn` only");

    /// Constraint 8: a metric whose sign is not fixed (`state_free`: it reads no state,
    /// so only its `learn` range is at fault); `lo`, `hi` are its bounds as written.
    struct SignNotFixed { edge: String, state_free: bool, lo: String, hi: String, span: Span }
        = error(SIGN_NOT_FIXED)
        message("{}", if state_free {
            format!("the metric of `{edge}` can be negative or positive")
        } else {
            format!("the sign of the metric of `{edge}` cannot be proved")
        })
        label(span, "ranges over [{lo}, {hi}]")
        help("whether an edge leads or delays is fixed when execution starts (Constraint 8): {}",
            if state_free {
                "keep its `learn` range on one side of zero"
            } else {
                "make the metric provably >= 0, e.g. with `abs(..)` or `max(0, ..)`"
            });

    /// Constraint 7, certain at the initial values: `point` of `node` comes `early` (in
    /// words) before `event`, and so before `prev`, the event before it; `after` says
    /// how far `event` comes after `prev`, on its incoming edge `edge_span`.
    struct BeforePrevious { point: String, prev: String, event: String, node: String, early: String, after: String, span: Span, edge_span: Span }
        = error(BEFORE_PREVIOUS_EVENT)
        message("`{point}` comes before `{prev}`, the event before `{event}`")
        label(span, "`{point}` is at least {early} before `{event}`")
        secondary(edge_span, "{after}")
        help("points hanging from `{event}` must not come before `{prev}` (Constraint 7): shorten the lead or the widths of `{node}`");

    /// Constraint 7, possible within the `learn` bounds: as [`BeforePrevious`], a
    /// warning.
    struct MayBePrevious { point: String, prev: String, event: String, node: String, early: String, after: String, span: Span, edge_span: Span }
        = warning(BEFORE_PREVIOUS_EVENT)
        message("`{point}` can come before `{prev}`, the event before `{event}`")
        label(span, "`{point}` can be {early} before `{event}`")
        secondary(edge_span, "{after}")
        help("some learnable values within their bounds break Constraint 7; tighten the bounds of `{node}` or of its edge so it stays after `{prev}`");

    /// A point of a node hanging on an event that is not predicted can be placed before
    /// it (`by` is how long, in words); `edge_span` is the event's incoming edge.
    struct BeforeUnpredicted { point: String, event: String, node: String, by: String, span: Span, edge_span: Span }
        = warning(BEFORE_UNPREDICTED_EVENT)
        message("`{point}` can be placed before `{event}`, which is not predicted")
        label(span, "`{point}` can be {by} before `{event}`")
        secondary(edge_span, "this edge has neither `by` nor `predict`")
        help("`{event}` has no estimate until it occurs, so `{node}` waits for it and then starts late; predict `{event}` or anchor `{node}` at its first point");

    /// A cycle of the points' times: `points` (listed) depend on each other, the edges
    /// (`span` the first, `others` up to four more, with their names) close it.
    struct TimingCycle { points: String, span: Span, others: Vec<(Span, String)> }
        = error(CYCLE)
        message("the times of {points} depend on each other in a cycle")
        label(span, "this edge closes a cycle")
        more(others.iter().map(|(s, name)| crate::Label::new(*s, format!("part of the cycle: `{name}`"))))
        help("every point's time must follow from the start node; break the cycle by removing an edge");

    /// A control node that starts after the time limit; `help` says what may be wrong.
    struct NeverActive { node: String, earliest: String, span: Span, help: String }
        = warning(NEVER_ACTIVE)
        message("the control node `{node}` cannot become active before the time limit")
        label(span, "starts at {earliest} s at the earliest")
        help("{help}");
}
