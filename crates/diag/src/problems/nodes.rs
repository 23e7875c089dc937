//! Control nodes and their primitives' arguments, the objective, the `stop` rule.

use crate::Span;

crate::problems! {
    /// A second `maximize`.
    struct DuplicateMaximize { span: Span, first: Span }
        = error(DUPLICATE_MAXIMIZE)
        message("more than one `maximize`")
        label(span, "second objective")
        secondary(first, "first objective")
        help("a file has one objective; combine the terms into one expression");

    /// `maximize at` naming a control node.
    struct ObjectiveAtControl { node: String, span: Span }
        = error(BAD_OBJECTIVE_EVENT)
        message("`maximize at` needs an event, and `{node}` is a control node")
        label(span, "a control node")
        help("name the event at whose occurrence the objective is read");

    /// A control node `on` an undeclared port.
    struct UnknownPort { port: String, span: Span, help: String }
        = error(UNKNOWN_PORT)
        message("unknown port `{port}`")
        label(span, "not declared")
        help("{help}");

    /// An argument the primitive does not have.
    struct UnknownArgument { primitive: String, argument: String, span: Span, help: String }
        = error(UNKNOWN_ARGUMENT)
        message("the primitive `{primitive}` has no argument `{argument}`")
        label(span, "unknown argument")
        help("{help}");

    /// An argument given twice.
    struct DuplicateArgument { argument: String, span: Span, first: Span }
        = error(DUPLICATE_ARGUMENT)
        message("the argument `{argument}` is given twice")
        label(span, "given again here")
        secondary(first, "first given here")
        help("remove one of them");

    /// A width that can be zero or negative (`never`: it always is); `low` is its lower
    /// bound as written.
    struct WidthNotPositive { width: String, node: String, never: bool, low: String, span: Span }
        = error(WIDTH_NOT_POSITIVE)
        message("the width `{width}` of `{node}` {}",
            if never { "is never positive" } else { "can be zero or negative" })
        label(span, "can be as low as {low}")
        help("a width is the time between two points of the primitive and must be > 0, e.g. `learn 0.1 in [0.01, 0.4]`");

    /// Arguments missing from a control node: `missing` are their names.
    struct MissingArguments { node: String, primitive: String, missing: Vec<String>, span: Span }
        = error(MISSING_ARGUMENT)
        message("the control node `{node}` is missing the argument{} {}",
            if missing.len() == 1 { "" } else { "s" }, super::ticked_all(&missing))
        label(span, "`{primitive}` needs {}", super::ticked_all(&missing))
        help("add {}", super::ticked_all(&missing.iter().map(|n| format!("{n}: ...")).collect::<Vec<_>>()));

    /// A width or an offset (`what`) longer than the run; `low` and `duration` as
    /// written.
    struct LongerThanRun { what: String, low: String, duration: String, span: Span, help: String }
        = warning(LONGER_THAN_RUN)
        message("{what} is at least {low} s, longer than the run ({duration} s)")
        label(span, "at least {low} s")
        help("{help}");

    /// A second `stop` rule.
    struct DuplicateStop { span: Span, first: Span }
        = error(DUPLICATE_STOP)
        message("more than one `stop` rule")
        label(span, "second rule")
        secondary(first, "first rule")
        help("a run stops at the first instant one condition holds: join the conditions with `||`");
}
