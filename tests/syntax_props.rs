//! Property tests: the parser never panics, and every span lies inside the file on
//! char boundaries, for random text and for random mutations of the examples.

use egc::syntax::ast::{Expr, ExprKind, File, Item, Span, WorldValue};
use egc::syntax::parse;
use proptest::prelude::*;

const EXAMPLES: [&str; 3] = [
    include_str!("../examples/thesis/hop.egraph"),
    include_str!("../examples/thesis/hop_loose_hip.egraph"),
    include_str!("../examples/thesis/hop_loose_hip_balance.egraph"),
];

fn check_span(src: &str, s: Span, what: &str) {
    assert!(s.start <= s.end, "{what}: {s:?} reversed");
    assert!(
        s.end <= src.len(),
        "{what}: {s:?} past the end ({})",
        src.len()
    );
    assert!(
        src.is_char_boundary(s.start) && src.is_char_boundary(s.end),
        "{what}: {s:?}"
    );
}

fn check_expr(src: &str, e: &Expr) {
    check_span(src, e.span, "expr");
    match &e.kind {
        ExprKind::Number(v) => assert!(v.is_finite()),
        ExprKind::Bool(_) => {}
        ExprKind::Name(parts) => parts.iter().for_each(|p| check_span(src, p.span, "name")),
        ExprKind::Sampled { state, event } => {
            state.iter().for_each(|p| check_span(src, p.span, "name"));
            check_span(src, event.span, "sampled event");
        }
        ExprKind::Unary(_, x) | ExprKind::Paren(x) => check_expr(src, x),
        ExprKind::Binary(_, a, b) => {
            check_expr(src, a);
            check_expr(src, b);
        }
        ExprKind::Call(f, args) => {
            check_span(src, f.span, "call");
            args.iter().for_each(|a| check_expr(src, a));
        }
        ExprKind::Learn { init, lo, hi } => {
            check_expr(src, init);
            check_expr(src, lo);
            check_expr(src, hi);
        }
    }
}

fn check_file(src: &str, f: &File) {
    for c in &f.comments {
        check_span(src, c.span, "comment");
    }
    for e in &f.errors {
        check_span(src, e.span, "error");
        check_span(src, e.statement, "error statement");
        assert!(!e.message.is_empty());
    }
    for item in &f.items {
        check_span(src, item.span(), "item");
        match item {
            Item::World(w) => {
                for en in &w.entries {
                    check_span(src, en.span, "entry");
                    match &en.value {
                        WorldValue::Expr(e) => check_expr(src, e),
                        WorldValue::Range(a, b, s) => {
                            check_expr(src, a);
                            check_expr(src, b);
                            check_span(src, *s, "range");
                        }
                        WorldValue::Off(s) => check_span(src, *s, "off"),
                        WorldValue::Unset(s) => check_span(src, *s, "key"),
                    }
                    if let Some(sp) = &en.spread {
                        check_span(src, sp.span, "spread");
                        check_expr(src, &sp.amount);
                    }
                }
            }
            Item::Event(e) | Item::End(e) => check_expr(src, &e.condition),
            Item::Control(c) => c.args.iter().for_each(|a| check_expr(src, &a.value)),
            Item::Edge(e) => {
                check_span(src, e.from.span, "from");
                check_span(src, e.to.span, "to");
                e.by.iter()
                    .chain(e.predict.iter())
                    .chain(e.after.as_deref())
                    .for_each(|x| check_expr(src, x));
            }
            Item::Maximize(m) => check_expr(src, &m.expr),
            Item::Stop(s) => check_expr(src, &s.condition),
            Item::Learn(l) => l.entries.iter().for_each(|e| check_expr(src, &e.value)),
            Item::Robot(r) => {
                if let egc::syntax::ast::RobotBody::Block(entries) = &r.body {
                    for en in entries {
                        check_span(src, en.span(), "robot entry");
                    }
                }
            }
            Item::Port(_) | Item::Start(_) => {}
        }
    }
    // Items do not overlap, nor do broken statements; a broken statement lies
    // outside every item, or inside a block (a broken world or learn entry).
    let disjoint = |mut spans: Vec<Span>| {
        spans.sort();
        for w in spans.windows(2) {
            assert!(w[0].end <= w[1].start, "overlapping statements {w:?}");
        }
    };
    disjoint(f.items.iter().map(Item::span).collect());
    disjoint(f.errors.iter().map(|e| e.statement).collect());
    for e in &f.errors {
        for item in &f.items {
            let s = item.span();
            let apart = e.statement.end <= s.start || s.end <= e.statement.start;
            let inside = matches!(item, Item::World(_) | Item::Learn(_) | Item::Robot(_))
                && s.start <= e.statement.start
                && e.statement.end <= s.end;
            assert!(apart || inside, "{:?} overlaps {s:?}", e.statement);
        }
    }
}

/// Pieces of the language, so that random text often gets deep into the grammar.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(";".to_string()),
        Just("{".to_string()),
        Just("}".to_string()),
        Just("(".to_string()),
        Just(")".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just("->".to_string()),
        Just("\"".to_string()),
        Just("/*".to_string()),
        Just("*/".to_string()),
        Just("//".to_string()),
        Just("\n".to_string()),
        Just("learn 1 in [0, 2]".to_string()),
        Just("world w {".to_string()),
        Just("event E when".to_string()),
        Just("control C on u = bell(".to_string()),
        Just("E1 -> C1.peak by".to_string()),
        Just("é".to_string()),
        "[a-z0-9 .,:=+*^!<>&|-]{0,8}",
        any::<char>().prop_map(String::from),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(s in "\\PC{0,200}") {
        let f = parse(&s);
        check_file(&s, &f);
    }

    #[test]
    fn random_fragments_never_panic(parts in prop::collection::vec(fragment(), 0..40)) {
        let s = parts.concat();
        let f = parse(&s);
        check_file(&s, &f);
    }

    #[test]
    fn mutated_examples_never_panic(
        which in 0..EXAMPLES.len(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..8, fragment()), 1..6),
    ) {
        let mut s = EXAMPLES[which].to_string();
        for (at, cut, insert) in edits {
            let mut i = at.index(s.len() + 1);
            while !s.is_char_boundary(i) {
                i -= 1;
            }
            let mut j = (i + cut).min(s.len());
            while !s.is_char_boundary(j) {
                j += 1;
            }
            s.replace_range(i..j, &insert);
        }
        let f = parse(&s);
        check_file(&s, &f);
    }
}

#[test]
fn unmutated_examples_pass_the_same_checks() {
    for src in EXAMPLES {
        let f = parse(src);
        assert!(f.errors.is_empty());
        check_file(src, &f);
    }
}

/// An expression tree of the test's own, printed with the fewest parentheses the
/// precedence table allows; parsing the text must give the tree back.
#[derive(Clone, Debug)]
enum T {
    Leaf(String),
    Unary(&'static str, Box<T>),
    Binary(&'static str, Box<T>, Box<T>),
}

const BINARY: [&str; 13] = [
    "||", "&&", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/", "^",
];

/// Binding power, lowest first, as language.md lists it.
fn prec(t: &T) -> u8 {
    match t {
        T::Leaf(_) => 8,
        T::Unary(..) => 6,
        T::Binary(op, ..) => match *op {
            "||" => 1,
            "&&" => 2,
            "+" | "-" => 4,
            "*" | "/" => 5,
            "^" => 7,
            _ => 3,
        },
    }
}

fn print(t: &T, need: u8) -> String {
    let text = match t {
        T::Leaf(s) => s.clone(),
        T::Unary(op, x) => format!("{op} {}", print(x, 6)),
        // `^` is right-associative and takes a primary on its left.
        T::Binary("^", a, b) => format!("{} ^ {}", print(a, 8), print(b, 7)),
        T::Binary(op, a, b) => {
            let p = prec(t);
            format!("{} {op} {}", print(a, p), print(b, p + 1))
        }
    };
    if prec(t) < need {
        format!("( {text} )")
    } else {
        text
    }
}

fn tree_sexpr(t: &T) -> String {
    match t {
        T::Leaf(s) => s.clone(),
        T::Unary("-", x) => format!("(neg {})", tree_sexpr(x)),
        T::Unary(_, x) => format!("(not {})", tree_sexpr(x)),
        T::Binary(op, a, b) => format!("({op} {} {})", tree_sexpr(a), tree_sexpr(b)),
    }
}

/// The parsed tree in the same notation (parentheses dropped).
fn parsed_sexpr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(v) => format!("{v}"),
        ExprKind::Name(p) => p
            .iter()
            .map(|i| i.name.as_str())
            .collect::<Vec<_>>()
            .join("."),
        ExprKind::Unary(egc::syntax::ast::UnaryOp::Neg, x) => format!("(neg {})", parsed_sexpr(x)),
        ExprKind::Unary(_, x) => format!("(not {})", parsed_sexpr(x)),
        ExprKind::Binary(op, a, b) => {
            format!("({} {} {})", op.symbol(), parsed_sexpr(a), parsed_sexpr(b))
        }
        ExprKind::Paren(x) => parsed_sexpr(x),
        other => format!("{other:?}"),
    }
}

fn tree() -> impl Strategy<Value = T> {
    let leaf = prop_oneof![
        (0u8..10).prop_map(|d| T::Leaf(d.to_string())),
        prop::sample::select(vec!["x", "y", "L0.vz", "J1.q"]).prop_map(|s| T::Leaf(s.into())),
    ];
    leaf.prop_recursive(6, 48, 2, |inner| {
        prop_oneof![
            (prop::sample::select(vec!["-", "!"]), inner.clone())
                .prop_map(|(op, x)| T::Unary(op, Box::new(x))),
            (prop::sample::select(BINARY.to_vec()), inner.clone(), inner)
                .prop_map(|(op, a, b)| T::Binary(op, Box::new(a), Box::new(b))),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn printed_trees_parse_back(t in tree()) {
        let text = print(&t, 0);
        let parsed = egc::syntax::parse_expr(&text);
        prop_assert!(parsed.is_ok(), "{text}: {:?}", parsed.err());
        if let Ok(e) = parsed {
            prop_assert_eq!(parsed_sexpr(&e), tree_sexpr(&t), "{}", text);
            // The root's span covers the whole text.
            prop_assert_eq!((e.span.start, e.span.end), (0, text.len()));
        }
    }

    #[test]
    fn parse_expr_never_panics(s in "[-+*/^!<>=&|() .0-9a-z,\\[\\]]{0,60}") {
        if let Ok(e) = egc::syntax::parse_expr(&s) {
            check_expr(&s, &e);
        }
    }
}
