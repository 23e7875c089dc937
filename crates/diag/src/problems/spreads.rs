//! Spreads (`+/-`) of world settings, varied from world to world.

use crate::Span;

crate::problems! {
    /// A spread on a setting that cannot vary; `why` (may be empty) says why.
    struct FixedSetting { key: String, why: String, span: Span }
        = error(BAD_SPREAD)
        message("`{key}` cannot vary from world to world{}", if why.is_empty() { String::new() } else { format!(": {why}") })
        label(span, "a spread on a fixed setting")
        help("spreads go on masses, the ground's numbers, gravity, joint parameters, `q0`, `drop_height` and the root's `x0`/`y0`/`z0`");

    /// A spread that is negative or not finite.
    struct SpreadNotFinite { amount: f64, span: Span }
        = error(BAD_SPREAD)
        message("a spread must be a finite number >= 0, not {amount}")
        label(span, "bad spread")
        help("write how far the value may move either way");

    /// A spread in % of a position; `value` and `amount` are the spread in the
    /// position's unit, as written.
    struct PercentOfPosition { key: String, value: String, amount: String, span: Span }
        = error(BAD_SPREAD)
        message("`{key}` is a position: its spread is in its own unit, not in %")
        label(span, "bad spread")
        help("write how far it may move in its own unit: `{key} = {value} +/- {amount}`");

    /// A share spread of 100% or more (`amount` as written).
    struct ShareTooLarge { key: String, amount: String, span: Span }
        = error(BAD_SPREAD)
        message("a spread of {amount}% can take `{key}` to zero or below")
        label(span, "bad spread")
        help("keep a share spread below 100%");

    /// A spread that takes a setting that must stay `must` (positive, >= 0) below it.
    struct SpreadCrossesZero { key: String, nominal: String, low: String, must: &'static str, span: Span }
        = error(BAD_SPREAD)
        message("`{key}` is {nominal} here, and with this spread it goes down to {low}: it must stay {must}")
        label(span, "bad spread")
        help("keep the spread below {nominal}");

    /// A spread on the start height that can put the robot inside the ground: `depth`
    /// and `clearance` in metres.
    struct SpreadIntoGround { key: String, depth: f64, clearance: f64, span: Span }
        = error(BAD_SPREAD)
        message("with this spread on `{key}` the robot can start {depth:.3} m below the ground's surface")
        label(span, "the lowest world starts inside the ground")
        help("the robot starts {clearance:.3} m above the surface: keep the spread below that, or raise `{key}`");
}
