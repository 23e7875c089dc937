//! The graph's shape: its edges (Constraints 1, 2, 5, 6) and what can be reached.

use crate::Span;

crate::problems! {
    /// `predict` on an edge that is not between two events (`edge` as written).
    struct PredictNotEventEdge { edge: String, span: Span }
        = error(PREDICT_NOT_EE)
        message("`predict` on `{edge}`, which is not an edge between two events")
        label(span, "a prediction")
        help("only an event edge predicts its to-event's time; give a control point's offset with `by`");

    /// An edge from a point to itself.
    struct SelfEdge { edge: String, span: Span }
        = error(SELF_EDGE)
        message("the edge `{edge}` goes from a point to itself")
        label(span, "a point cannot be its own reference")
        help("an edge times its to-point from another point");

    /// An edge into the start node; `help` says how to turn it round when it is
    /// written backwards.
    struct EdgeIntoStart { start: String, edge: String, span: Span, help: String }
        = error(EDGE_INTO_START)
        message("the start node `{start}` is the to-point of `{edge}`")
        label(span, "an edge into the start node")
        help("{help}");

    /// Constraint 5: an edge into an event from a control point (`from` as written).
    struct EdgeIntoEvent { event: String, from: String, span: Span, help: String }
        = error(EDGE_INTO_EVENT)
        message("the event `{event}` is the to-point of an edge from the control point `{from}`")
        label(span, "an edge into an event must come from an event")
        help("{help}");

    /// Constraint 6: a point with two incoming edges.
    struct TwoIncomingEdges { point: String, span: Span, first: Span, help: String }
        = error(TWO_INCOMING_EDGES)
        message("`{point}` is the to-point of two edges")
        label(span, "second edge into it")
        secondary(first, "first edge into it")
        help("{help}");

    /// Constraint 2: the end node off the chain of event edges.
    struct EndUnreachable { end: String, start: String, span: Span }
        = error(END_UNREACHABLE)
        message("the end node `{end}` cannot be reached from `{start}` through events")
        label(span, "not reached along event edges")
        help("connect the events in the order they occur, from the start node to the end node (Constraint 2)");

    /// Constraint 1: an event nothing leads to.
    struct EventUnreachable { event: String, start: String, span: Span }
        = error(UNREACHABLE_NODE)
        message("the event `{event}` is not reachable from `{start}`")
        label(span, "never reached")
        help("add an edge into `{event}` from its previous event (Constraint 1)");

    /// Constraint 1: a control node nothing places.
    struct ControlUnreachable { control: String, start: String, span: Span, help: String }
        = error(UNREACHABLE_NODE)
        message("the control node `{control}` is not reachable from `{start}`")
        label(span, "never placed on the time axis")
        help("{help}");
}
