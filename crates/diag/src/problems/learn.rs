//! A `learn` block's problems: its keys and values, and the budget they make together.

use crate::Span;

crate::problems! {
    /// A second `learn` block.
    struct DuplicateLearnBlock { span: Span, first: Span }
        = error(DUPLICATE_LEARN_BLOCK)
        message("more than one `learn` block")
        label(span, "second block")
        secondary(first, "first block")
        help("merge the settings into one block");

    /// A key no learning setting has.
    struct UnknownLearnSetting { key: String, span: Span, suggestion: String }
        = error(UNKNOWN_LEARN_KEY)
        message("unknown learning setting `{key}`")
        label(span, "unknown setting")
        help("{suggestion}");

    /// A name that is none of a setting's choices.
    struct BadChoice { key: String, value: String, span: Span, suggestion: String }
        = error(BAD_LEARN_VALUE)
        message("`{key}` cannot be `{value}`")
        label(span, "bad value")
        help("{suggestion}");

    /// Something other than a name where a setting takes one of `choices` (listed).
    struct ChoiceNotName { key: String, choices: String, span: Span }
        = error(BAD_LEARN_VALUE)
        message("`{key}` takes a name")
        label(span, "bad value")
        help("choose one of {choices}");

    /// A `sigma0` outside (0, 1].
    struct BadSigma0 { value: String, span: Span }
        = error(BAD_LEARN_VALUE)
        message("`sigma0` must be in (0, 1], not {value}")
        label(span, "bad value")
        help("`sigma0` is CMA-ES' initial step size as a fraction of each range");

    /// A fraction (`mutation`, `init_spread`) outside its `range`.
    struct BadFraction { key: String, range: &'static str, value: String, span: Span }
        = error(BAD_LEARN_VALUE)
        message("`{key}` must be {range}, not {value}")
        label(span, "bad value")
        help("`{key}` is a fraction");

    /// A count or a seed that is not `what` it must be (a whole number, ...).
    struct BadCount { key: String, what: &'static str, value: String, span: Span }
        = error(BAD_LEARN_VALUE)
        message("`{key}` must be {what}, not {value}")
        label(span, "bad value")
        help("counts and seeds are whole numbers");

    /// A count above its cap.
    struct CountTooLarge { key: String, max: String, value: String, span: Span }
        = error(BAD_LEARN_VALUE)
        message("`{key}` must be at most {max}, not {value}")
        label(span, "bad value")
        help("`{key}` is capped so that a typo cannot start a learning that never ends");

    /// Both `generations` and `evaluations`.
    struct TwoBudgets { span: Span, first: Span }
        = error(BAD_LEARN_VALUE)
        message("`generations` and `evaluations` both set the budget of a run")
        label(span, "a second budget")
        secondary(first, "the first budget")
        help("keep one of them");

    /// An evaluation budget smaller than one population (`key` is `population` or
    /// `lambda`, set at `set`).
    struct BudgetBelowPopulation { evaluations: usize, key: String, size: usize, span: Span, set: Span }
        = error(BAD_LEARN_VALUE)
        message("a budget of {evaluations} evaluations is less than one `{key}` of {size}")
        label(span, "below one population")
        secondary(set, "`{key}` is set here")
        help("give `evaluations` at least {size}, or a smaller `{key}`");

    /// More parents than the population they are drawn from.
    struct TooManyParents { parents: usize, population: usize, span: Span }
        = error(BAD_LEARN_VALUE)
        message("{parents} parents cannot be drawn from a population of {population}")
        label(span, "too many parents")
        help("parents are drawn without replacement, so `parents` must not exceed `population`");
}
