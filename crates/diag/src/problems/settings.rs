//! Settings and properties written twice, in any block.

use crate::Span;

crate::problems! {
    /// A setting of a `world`, `learn` or `robot` block set a second time.
    struct SetTwice { key: String, span: Span, first: Span }
        = error(DUPLICATE_KEY)
        message("`{key}` is set twice")
        label(span, "set again here")
        secondary(first, "first set here")
        help("remove one of them");

    /// A link's or joint's property given a second time.
    struct GivenTwice { key: String, span: Span, first: Span }
        = error(DUPLICATE_KEY)
        message("`{key}` is given twice")
        label(span, "given again here")
        secondary(first, "first given here")
        help("remove one of them");
}
