//! Expressions: names, functions, types, constants, `learn`, sampled values.

use crate::Span;

crate::problems! {
    /// `count(...)` of something that is not an event (`what`: `` `X` `` or "its
    /// argument").
    struct CountNotEvent { what: String, span: Span }
        = error(BAD_SAMPLE)
        message("`count` takes one event, and {what} is not one")
        label(span, "not an event")
        help("`count(E)` is how many times the event E has occurred so far, such as `count(To)` for the take-offs");

    /// `X@E` of a constant.
    struct SampledConstant { name: String, span: Span }
        = error(BAD_SAMPLE)
        message("`{name}` is a constant, not a state name to sample")
        label(span, "not a state name")
        help("`X@E` is the value the state name X had when the event E last occurred, such as `com.vx@E2`");

    /// `X@E` in a setting, which is read before the run.
    struct SampleInSetting { span: Span }
        = error(BAD_SAMPLE)
        message("a sampled value cannot stand in a setting")
        label(span, "a value of the run")
        help("`X@E` is known only while the graph runs: use it in a condition, a metric, a primitive's argument or the objective");

    /// `X@C` of a control node.
    struct SampleAtControl { node: String, span: Span }
        = error(BAD_SAMPLE)
        message("`@` needs an event, and `{node}` is a control node")
        label(span, "a control node")
        help("a value is sampled when an event occurs: name the event, such as `com.vx@E2`");

    /// `X@E` of an undeclared event.
    struct SampleAtUnknown { event: String, span: Span, suggestion: String }
        = error(BAD_SAMPLE)
        message("`@{event}` names no event")
        label(span, "not declared")
        help("{suggestion}");

    /// A value that must be constant and reads the state (`what` names the place).
    struct NotConstant { what: String, span: Span }
        = error(NOT_CONSTANT)
        message("{what} must be a constant")
        label(span, "this reads the state")
        help("use numbers, `pi`, `g` and arithmetic on them");

    /// An expression of type `got` where `want` is needed (as `Ty::describe` says them);
    /// `condition` is an example condition when a condition is wanted.
    struct TypeMismatch { what: String, want: &'static str, got: &'static str, condition: Option<String>, span: Span }
        = error(TYPE_MISMATCH)
        message("{what} must be {want}, found {got}")
        label(span, "this is {got}")
        help("{}", match condition {
            Some(c) => format!("compare the value, e.g. `{c}`"),
            None => "a condition has no numeric value here; use a number".to_string(),
        });

    /// A name that is no state name or constant.
    struct UnknownName { name: String, span: Span, help: String }
        = error(UNKNOWN_NAME)
        message("unknown name `{name}`")
        label(span, "not a state name or a constant")
        help("{help}");

    /// `contact(...)` of something that is not a link.
    struct ContactNotLink { span: Span, help: String }
        = error(BAD_CONTACT_ARGUMENT)
        message("`contact` takes a link name")
        label(span, "not a link")
        help("{help}");

    /// A call of an unknown function.
    struct UnknownFunction { name: String, span: Span, suggestion: String }
        = error(UNKNOWN_FUNCTION)
        message("unknown function `{name}`")
        label(span, "not a function")
        help("{suggestion}");

    /// A call with `got` arguments of a function that takes `want` (`1`, `1 or 2`).
    struct Arity { function: String, want: String, got: usize, span: Span, function_span: Span }
        = error(ARITY)
        message("`{function}` takes {want} argument{}, not {got}", if want == "1" { "" } else { "s" })
        label(span, "called with {got}")
        secondary(function_span, "this function")
        help("call `{function}` with {want} argument{}", if want == "1" { "" } else { "s" });

    /// `learn` where no parameter may stand (`what` names the place).
    struct LearnNotAllowed { what: String, span: Span }
        = error(LEARN_NOT_ALLOWED)
        message("`learn` is not allowed in {what}")
        label(span, "no parameter may stand here")
        help("`learn` may stand in an edge's `by` metric and in a primitive's arguments only");

    /// A `learn` range with an infinite bound (`lo`, `hi` as written).
    struct InfiniteLearnRange { lo: String, hi: String, span: Span }
        = error(INFINITE_LEARN_RANGE)
        message("the `learn` range [{lo}, {hi}] is not finite")
        label(span, "an infinite bound")
        help("the optimiser samples within the bounds: give both as finite numbers");

    /// A `learn` range whose lower bound is above its upper one.
    struct EmptyLearnRange { lo: f64, hi: f64, span: Span }
        = error(EMPTY_LEARN_RANGE)
        message("the `learn` range [{lo}, {hi}] is empty")
        label(span, "the lower bound is above the upper bound")
        help("write the bounds in order: `[{hi}, {lo}]`");

    /// A `learn` initial value outside its range.
    struct LearnInitOutside { init: f64, lo: f64, hi: f64, span: Span, range: Span }
        = error(LEARN_INIT_OUTSIDE)
        message("the initial value {init} is outside the range [{lo}, {hi}]")
        label(span, "outside the range")
        secondary(range, "the range")
        help("the optimiser starts at the initial value, so it must lie within the bounds");

    /// An operator whose operands have the wrong type: `message`, `label` and `help`
    /// depend on the operator and on what it wants, so the checker's one function that
    /// tells the cases apart gives them.
    struct OperatorMismatch { message: String, label: &'static str, help: String, span: Span }
        = error(TYPE_MISMATCH)
        message("{message}")
        label(span, "{label}")
        help("{help}");
}
