//! Loops (`repeat` edges): their shape, their exits, their lap time, their hold-offs.

use crate::Span;

crate::problems! {
    /// A `repeat` edge that does not join two events.
    struct RepeatNotEventEdge { edge: String, span: Span }
        = error(NOT_A_LOOP)
        message("the `repeat` edge `{edge}` does not join two events")
        label(span, "a `repeat` edge")
        help("a loop goes from the last event of a lap back to its first event; control points follow the events they hang from");

    /// A `repeat` edge that goes forward (`last` does not come before `first`).
    struct RepeatNotBack { edge: String, last: String, first: String, span: Span }
        = error(NOT_A_LOOP)
        message("`repeat {edge}` does not lead back to an earlier event")
        label(span, "`{last}` does not come before `{first}`")
        help("a `repeat` edge goes from the last event of a lap back to its first: `{last}` must be on the chain of event edges that leads to `{first}`");

    /// Two `repeat` edges into one event.
    struct TwoRepeatEdges { point: String, span: Span, first: Span }
        = error(TWO_INCOMING_EDGES)
        message("`{point}` is the to-point of two `repeat` edges")
        label(span, "second `repeat` edge into it")
        secondary(first, "first `repeat` edge into it")
        help("a lap's first event has one way in and one way back (Constraint 6 per lap); remove one `repeat` edge");

    /// `after` on an edge that is not an event edge.
    struct HoldOffNotEventEdge { edge: String, span: Span }
        = error(BAD_HOLD_OFF)
        message("`after` on `{edge}`, which is not an edge between two events")
        label(span, "a hold-off")
        help("`after` keeps an event from being watched for too early; a control point's offset is its `by`");

    /// A hold-off whose lower bound (`low`, as written) is below 0.
    struct NegativeHoldOff { edge: String, low: String, span: Span }
        = error(BAD_HOLD_OFF)
        message("the hold-off of `{edge}` can be negative")
        label(span, "can be as low as {low}")
        help("a hold-off is how long the to-event is not watched for: a constant or `learn` value of at least 0");

    /// A loop without `until`.
    struct LoopWithoutUntil { edge: String, span: Span }
        = error(LOOP_WITHOUT_EXIT)
        message("the loop `repeat {edge}` does not say when it ends")
        label(span, "no `until`")
        help("end it with `until EVENT` (no lap begins once the event has occurred), `until N laps`, or `until duration` (laps to the end of the run); several may be joined with `or`");

    /// `until N laps` with N not a whole number of at least 1.
    struct BadLapCount { count: String, span: Span }
        = error(LOOP_WITHOUT_EXIT)
        message("a loop's lap count must be a whole number of at least 1, not {count}")
        label(span, "not a lap count")
        help("the first lap counts: `until 1 lap` runs the lap once");

    /// `until` naming a control node.
    struct UntilControlNode { node: String, span: Span }
        = error(LOOP_WITHOUT_EXIT)
        message("`until` needs an event, and `{node}` is a control node")
        label(span, "a control node")
        help("a loop ends at an event: name one that marks when no lap should begin");

    /// A loop inside another one's lap.
    struct NestedLoop { inner: String, outer: String, span: Span, outer_span: Span }
        = error(NESTED_LOOP)
        message("the loop `repeat {inner}` lies inside the lap of `repeat {outer}`")
        label(span, "an inner loop")
        secondary(outer_span, "the outer loop")
        help("loops inside loops are not supported: write the inner lap's events out in the outer lap, or make the loops follow each other");

    /// A lap that can take no time: `events` is the lap's events joined by ` -> `, `edges`
    /// (at most four) its edges without a positive hold-off.
    struct ZenoLoop { edge: String, events: String, span: Span, edges: Vec<Span> }
        = error(ZENO_LOOP)
        message("the loop `repeat {edge}` can run a lap in no time")
        label(span, "no minimum lap time")
        more(edges.iter().map(|&s| crate::Label::new(s, "part of the lap, without a positive hold-off")))
        help("give an event edge of the lap ({events}) a hold-off with a positive lower bound, such as `after 0.05`: its to-event is watched for only that long after its reference, so laps cannot follow each other without end");

    /// Two pulses on one port, after one event of a lap, whose activity may overlap
    /// (`*_active` as written: `[lo, hi]`).
    struct LapOverlap {
        first: String,
        second: String,
        port: String,
        event: String,
        span: Span,
        active: String,
        first_span: Span,
        first_active: String,
    }
        = warning(LAP_OVERLAP)
        message("`{first}` and `{second}` may overlap on `{port}` within a lap")
        label(span, "active {active} s after `{event}`")
        secondary(first_span, "active {first_active} s after `{event}`")
        help("their torques add on `{port}`; chain one to the other's end (`{first}.end -> {second}.start`), or bound their offsets and widths apart");
}
