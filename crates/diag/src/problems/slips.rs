//! Likely slips, reported as warnings: degrees for radians, a start outside its range,
//! the trampoline read where there is none, a learning without an objective.

use crate::Span;

crate::problems! {
    /// A joint range of more than a turn (`range`, as written, in `radians`).
    struct RangeInDegrees { joint: String, range: String, lo: String, hi: String, span: Span }
        = warning(LOOKS_LIKE_DEGREES)
        message("the range of `{joint}`, {range} rad, is more than a turn")
        label(span, "degrees?")
        help("angles are in radians: {range}° is `[{lo}, {hi}]`");

    /// A start position of more than a turn (`radians`: the value read as degrees).
    struct StartInDegrees { joint: String, start: String, radians: String, span: Span }
        = warning(LOOKS_LIKE_DEGREES)
        message("`{joint}` starts at {start} rad, more than a turn")
        label(span, "degrees?")
        help("angles are in radians: {start}° is `{radians}`");

    /// A joint that starts outside its range; `help` says what to write instead.
    struct StartOutsideRange { joint: String, start: String, unit: &'static str, range: String, span: Span, help: String }
        = warning(START_OUTSIDE_RANGE)
        message("`{joint}` starts at {start} {unit}, outside its range {range}")
        label(span, "outside the range")
        help("{help}; otherwise the limit spring throws it back at the first step");

    /// A `tramp.*` name read where the robot (`robot`) meets `ground`.
    struct NoTrampolineToRead { name: String, robot: String, ground: &'static str, span: Span }
        = warning(NO_TRAMPOLINE_TO_READ)
        message("`{name}` reads the trampoline, and {robot} meets {ground}")
        label(span, "0 at every instant")
        help("{}", if name == "tramp.z" {
            "the height of the ground is 0 here: use `height` (the lowest point of the links) or a link's `z`"
        } else {
            "the ground does not move here: remove it, or run on `ground = trampoline;`"
        });

    /// Parameters to learn and no objective; `end` names the end node for the example.
    struct NothingToMaximize { end: String, span: Span }
        = warning(NOTHING_TO_MAXIMIZE)
        message("the file learns, but has nothing to maximise")
        label(span, "learned for what?")
        help("add an objective, e.g. `maximize at {end}: com.z;`: `egc learn` refuses a file without one");
}
