//! Declarations: names given twice, unknown primitives and joints, the start and end
//! nodes, ports.

use crate::Span;

crate::problems! {
    /// A port that drives a fixed joint (`moving` lists the joints that move).
    struct FixedJointDriven { port: String, joint: String, robot: String, moving: String, span: Span }
        = error(UNKNOWN_JOINT)
        message("port `{port}` drives `{joint}`, a fixed joint of {robot}")
        label(span, "a fixed joint does not move")
        help("drive a joint that moves ({moving}), or give `{joint}` a `type` that moves");

    /// A port that drives no joint of the robot.
    struct UnknownJoint { port: String, joint: String, robot: String, span: Span, suggestion: String }
        = error(UNKNOWN_JOINT)
        message("port `{port}` drives an unknown joint `{joint}`")
        label(span, "not a joint of {robot}")
        help("{suggestion}");

    /// A control node of an unknown primitive.
    struct UnknownPrimitive { name: String, span: Span, suggestion: String }
        = error(UNKNOWN_PRIMITIVE)
        message("unknown primitive `{name}`")
        label(span, "not a primitive")
        help("{suggestion}");

    /// A name declared twice; `what` is what it names (`event`, `port`, ...).
    struct DeclaredTwice { what: String, name: String, span: Span, first: Span }
        = error(DUPLICATE_NAME)
        message("the {what} `{name}` is declared twice")
        label(span, "declared again here")
        secondary(first, "first declared here")
        help("give each {what} its own name");

    /// A second start or end node (`word` is `start` or `end`).
    struct SecondStartEnd { word: &'static str, span: Span, first: Span }
        = error(DUPLICATE_START_END)
        message("more than one {word} node")
        label(span, "second {word} node")
        secondary(first, "first {word} node")
        help("a graph has exactly one {word} node; make this one an `event`");

    /// A graph without a start node.
    struct NoStart { span: Span }
        = error(MISSING_START_END)
        message("the graph has no start node")
        label(span, "expected `start NAME;` in this file")
        help("add `start Es;` and connect the first event from it: `Es -> E1;`");

    /// A graph without an end node, whose last event nothing follows may be meant as it.
    struct NoEndBut { event: String, span: Span }
        = error(MISSING_START_END)
        message("the graph has no end node")
        label(span, "no edge leaves `{event}`: is it the end node?")
        help("declare it with `end` instead of `event`: `end {event} ...`");

    /// A graph without an end node; `condition` is a condition for the example.
    struct NoEnd { span: Span, condition: String }
        = error(MISSING_START_END)
        message("the graph has no end node")
        label(span, "expected `end NAME when ...;` in this file")
        help("add an end node, e.g. `end Ee \"apex\" when {condition};`, and connect it from the last event");

    /// Two ports on one joint.
    struct JointTwoPorts { first_port: String, port: String, joint: String, span: Span, first: Span }
        = error(JOINT_TWO_PORTS)
        message("the ports `{first_port}` and `{port}` both drive `{joint}`")
        label(span, "second port on this joint")
        secondary(first, "first port on this joint")
        help("a port already sums its inputs: write every control node for this joint `on` one port");

    /// A port no control node writes.
    struct UnusedPort { port: String, span: Span }
        = warning(UNUSED_PORT)
        message("the port `{port}` is not written by any control node")
        label(span, "unused")
        help("remove it, or write a control node `on` it");

    /// A reference to an undeclared node.
    struct UnknownNode { name: String, span: Span, help: String }
        = error(UNKNOWN_NODE)
        message("unknown node `{name}`")
        label(span, "not declared")
        help("{help}");

    /// `E.point` of an event.
    struct EventHasNoPoints { event: String, point: String, span: Span }
        = error(POINT_FORM)
        message("the event `{event}` has no point `{point}`")
        label(span, "an event is a single point")
        help("write just `{event}`");

    /// A control node named without a point; `points` lists its points.
    struct ControlNotPoint { node: String, points: String, span: Span }
        = error(POINT_FORM)
        message("the control node `{node}` is not a point")
        label(span, "name one of its points")
        help("write one of {points}");

    /// A point a control node does not have.
    struct UnknownPoint { node: String, point: String, span: Span, help: String }
        = error(UNKNOWN_POINT)
        message("the control node `{node}` has no point `{point}`")
        label(span, "no such point")
        help("{help}");
}
