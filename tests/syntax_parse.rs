//! Parser tests: the shipped examples, precedence, recovery, messages and spans.

use egc::syntax::ast::{
    BinaryOp, Expr, ExprKind, File, Item, Limit, SyntaxErrorKind, UnaryOp, Unclosed, WorldValue,
};
use egc::syntax::{parse, parse_expr};

const HOP: &str = include_str!("../examples/thesis/hop.egraph");
const LOOSE: &str = include_str!("../examples/thesis/hop_loose_hip.egraph");
const BALANCE: &str = include_str!("../examples/thesis/hop_loose_hip_balance.egraph");

/// An s-expression of the tree, written independently of the parser: `(+ a (* b c))`.
fn sexpr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(v) => format!("{v}"),
        ExprKind::Bool(b) => format!("{b}"),
        ExprKind::Name(parts) => parts
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join("."),
        ExprKind::Unary(UnaryOp::Neg, x) => format!("(neg {})", sexpr(x)),
        ExprKind::Unary(UnaryOp::Not, x) => format!("(not {})", sexpr(x)),
        ExprKind::Binary(op, a, b) => format!("({} {} {})", op.symbol(), sexpr(a), sexpr(b)),
        ExprKind::Call(f, args) => {
            let args: Vec<_> = args.iter().map(sexpr).collect();
            format!("({} {})", f.name, args.join(" ")).replace(" )", ")")
        }
        ExprKind::Learn { init, lo, hi } => {
            format!("(learn {} {} {})", sexpr(init), sexpr(lo), sexpr(hi))
        }
        ExprKind::Paren(x) => sexpr(x),
        ExprKind::Sampled { state, event } => {
            let state: Vec<_> = state.iter().map(|p| p.name.as_str()).collect();
            format!("(@ {} {})", state.join("."), event.name)
        }
    }
}

fn expr(src: &str) -> String {
    match parse_expr(src) {
        Ok(e) => sexpr(&e),
        Err(e) => panic!("`{src}` did not parse: {}", e.message),
    }
}

fn counts(file: &File) -> (usize, usize, usize, usize, usize) {
    let mut c = (0, 0, 0, 0, 0); // ports, events (incl. start/end), controls, edges, other
    for item in &file.items {
        match item {
            Item::Port(_) => c.0 += 1,
            Item::Start(_) | Item::Event(_) | Item::End(_) => c.1 += 1,
            Item::Control(_) => c.2 += 1,
            Item::Edge(_) => c.3 += 1,
            _ => c.4 += 1,
        }
    }
    c
}

#[test]
fn examples_parse_without_errors() {
    for (name, src) in [("hop", HOP), ("loose", LOOSE), ("balance", BALANCE)] {
        let f = parse(src);
        assert!(f.errors.is_empty(), "{name}: {:?}", f.errors);
        assert!(!f.comments.is_empty(), "{name}: comments kept");
    }
    // 3 ports, Es/E1/E2/Ee, 12 or 15 C-nodes, 3 EE edges + one edge per C-node,
    // world + maximize + learn.
    assert_eq!(counts(&parse(HOP)), (3, 4, 12, 15, 3));
    assert_eq!(counts(&parse(LOOSE)), (3, 4, 12, 15, 3));
    assert_eq!(counts(&parse(BALANCE)), (3, 4, 15, 18, 3));
}

#[test]
fn loose_hip_sets_the_hip_range() {
    for (src, loose) in [(HOP, false), (LOOSE, true), (BALANCE, true)] {
        let f = parse(src);
        let Some(Item::World(w)) = f.items.first() else {
            panic!("world block first");
        };
        let range = w.entries.iter().find(|e| e.key_text() == "J1.range");
        assert_eq!(range.is_some(), loose);
        if let Some(e) = range {
            let WorldValue::Range(lo, hi, _) = &e.value else {
                panic!("a range");
            };
            // Unary minus binds tighter than `/`.
            assert_eq!(sexpr(lo), "(/ (neg pi) 2)");
            assert_eq!(sexpr(hi), "(/ pi 2)");
        }
    }
}

#[test]
fn example_control_nodes_and_objective() {
    let f = parse(BALANCE);
    let names: Vec<String> = f
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Control(c) => Some(c.name.name.clone()),
            _ => None,
        })
        .collect();
    let mut expected = Vec::new();
    for phase in 1..=5 {
        for joint in 1..=3 {
            expected.push(format!("C{joint}{phase}"));
        }
    }
    let mut sorted = names.clone();
    sorted.sort_by_key(|n| (n.as_bytes()[2], n.as_bytes()[1]));
    assert_eq!(sorted, expected);
    for item in &f.items {
        if let Item::Control(c) = item {
            assert_eq!(c.primitive.name, "bell");
            let args: Vec<_> = c.args.iter().map(|a| a.name.name.as_str()).collect();
            assert_eq!(args, ["width_b", "width_f", "peak"]);
            for a in &c.args {
                assert!(matches!(a.value.kind, ExprKind::Learn { .. }));
            }
        }
    }
    let max = f.items.iter().find_map(|i| match i {
        Item::Maximize(m) => Some(m),
        _ => None,
    });
    let Some(max) = max else { panic!("maximize") };
    assert_eq!(max.at.as_ref().map(|a| a.name.as_str()), Some("Ee"));
    // The objective is eq. 5.7 as written in the language reference.
    let eq57 = parse_expr(
        "2.5 * height + 2 * (1 + L0.R33)^2 + 4 / (1 + norm(L0.wx, L0.wy, L0.wz))
         + (1 + cos(J1.q))^2 + 2 / (1 + J1.dq^2) + (1 + cos(J2.q))^2 + 2 / (1 + J2.dq^2)
         + (1 + cos(J3.q))^2 + 2 / (1 + J3.dq^2)",
    );
    let Ok(eq57) = eq57 else { panic!("eq. 5.7") };
    assert_eq!(sexpr(&max.expr), sexpr(&eq57));
}

#[test]
fn lead_edges_are_negative_and_delays_non_negative() {
    for src in [HOP, LOOSE, BALANCE] {
        for item in parse(src).items {
            let Item::Edge(e) = item else { continue };
            let Some(by) = &e.by else { continue };
            let ExprKind::Learn { lo, hi, .. } = &by.kind else {
                panic!("learnable offsets")
            };
            let bound = |x: &Expr| -> f64 {
                match &x.kind {
                    ExprKind::Number(v) => *v,
                    ExprKind::Unary(UnaryOp::Neg, y) => match y.kind {
                        ExprKind::Number(v) => -v,
                        _ => f64::NAN,
                    },
                    _ => f64::NAN,
                }
            };
            let (lo, hi) = (bound(lo), bound(hi));
            if e.to.point.as_ref().map(|p| p.name.as_str()) == Some("peak") {
                assert!(hi < 0.0, "lead edge range below zero");
                assert!(lo >= -0.20, "room for width_b before Es");
            } else {
                assert!(lo >= 0.0, "delays are >= 0");
            }
        }
    }
}

#[test]
fn precedence_and_associativity() {
    assert_eq!(expr("1 + 2 * 3"), "(+ 1 (* 2 3))");
    assert_eq!(expr("1 - 2 - 3"), "(- (- 1 2) 3)");
    assert_eq!(expr("8 / 4 / 2"), "(/ (/ 8 4) 2)");
    assert_eq!(expr("2 ^ 3 ^ 2"), "(^ 2 (^ 3 2))");
    assert_eq!(expr("-x^2"), "(neg (^ x 2))");
    assert_eq!(expr("-x * y"), "(* (neg x) y)");
    assert_eq!(expr("2^-x"), "(^ 2 (neg x))");
    assert_eq!(expr("!a && b || c"), "(|| (&& (not a) b) c)");
    assert_eq!(expr("a || b && c"), "(|| a (&& b c))");
    assert_eq!(expr("a + 1 < b * 2 && c"), "(&& (< (+ a 1) (* b 2)) c)");
    assert_eq!(expr("x == 1 || y != 2"), "(|| (== x 1) (!= y 2))");
    assert_eq!(expr("a <= b"), "(<= a b)");
    assert_eq!(expr("a >= -b"), "(>= a (neg b))");
    assert_eq!(expr("(1 + 2) * 3"), "(* (+ 1 2) 3)");
    assert_eq!(expr("- - x"), "(neg (neg x))");
    assert_eq!(expr("!contact()"), "(not (contact))");
    assert_eq!(expr("contact(L3)"), "(contact L3)");
    assert_eq!(expr("max(1, L0.vz, 3)"), "(max 1 L0.vz 3)");
    assert_eq!(
        expr("learn -0.1 in [-0.4, -0.001] * 2"),
        "(* (learn (neg 0.1) (neg 0.4) (neg 0.001)) 2)"
    );
    assert_eq!(expr("true && false"), "(&& true false)");
}

#[test]
fn number_literals() {
    assert_eq!(expr("0.1"), "0.1");
    assert_eq!(expr("5e-3"), "0.005");
    assert_eq!(expr("1E3"), "1000");
    assert_eq!(expr(".5"), "0.5");
    assert_eq!(expr("2.5e+1"), "25");
    let Err(e) = parse_expr("1e400") else {
        panic!("overflow must be an error")
    };
    assert_eq!(e.message, "number `1e400` is too large");
    assert_eq!(e.kind, SyntaxErrorKind::NumberTooLarge);
    assert_eq!((e.span.start, e.span.end), (0, 5));
}

#[test]
fn keywords_are_not_names() {
    for kw in ["start", "end", "learn", "when", "true", "in"] {
        let f = parse(&format!("port {kw} -> J1;"));
        assert_eq!(f.errors.len(), 1, "{kw}");
        assert_eq!(
            f.errors[0].message,
            format!("expected a name, found keyword `{kw}`")
        );
    }
    let f = parse("E1 -> end;");
    assert_eq!(
        f.errors[0].message,
        "expected an event or a control point, found keyword `end`"
    );
    let f = parse("control C on u = bell(peak: 1, in: 2);");
    assert_eq!(
        f.errors[0].message,
        "expected an argument name or `)`, found keyword `in`"
    );
    // ... but point names after a dot may be keywords.
    let f = parse("C12.end -> C13.start;");
    assert!(f.errors.is_empty(), "{:?}", f.errors);
    // ... and names may begin with a keyword.
    let f = parse("port ending -> J1; start startle;");
    assert!(f.errors.is_empty(), "{:?}", f.errors);
}

#[test]
fn learn_block_values() {
    let f = parse("learn { optimizer = mgg-spx; mutation_mode = gene; seed = 7; x = a - b; }");
    assert!(f.errors.is_empty(), "{:?}", f.errors);
    let Some(Item::Learn(l)) = f.items.first() else {
        panic!("learn block")
    };
    let values: Vec<_> = l.entries.iter().map(|e| sexpr(&e.value)).collect();
    assert_eq!(values, ["mgg-spx", "gene", "7", "(- a b)"]);
    // The hyphenated word is one name, spanning exactly its text.
    let src = "learn { optimizer = mgg-spx; }";
    let f = parse(src);
    let Some(Item::Learn(l)) = f.items.first() else {
        panic!("learn block")
    };
    let s = l.entries[0].value.span;
    assert_eq!(&src[s.start..s.end], "mgg-spx");
}

#[test]
fn world_values() {
    let src = "world hopper { trampoline = off; J1.range = [-pi/2, 0]; dt = 1e-3; }";
    let f = parse(src);
    assert!(f.errors.is_empty(), "{:?}", f.errors);
    let Some(Item::World(w)) = f.items.first() else {
        panic!("world")
    };
    let keys: Vec<_> = w.entries.iter().map(|e| e.key_text()).collect();
    assert_eq!(keys, ["trampoline", "J1.range", "dt"]);
    assert!(matches!(w.entries[0].value, WorldValue::Off(_)));
    assert!(matches!(w.entries[1].value, WorldValue::Range(..)));
    assert!(matches!(w.entries[2].value, WorldValue::Expr(_)));
    let k = w.entries[1].key_span();
    assert_eq!(&src[k.start..k.end], "J1.range");
}

#[test]
fn spreads_follow_a_value_or_stand_alone() {
    let src =
        "world hopper { drop_height = 2.4 +/- 0.3; trampoline.stiffness ± 20%; dt = 2.2 + -0.3; }";
    let f = parse(src);
    assert!(f.errors.is_empty(), "{:?}", f.errors);
    let Some(Item::World(w)) = f.items.first() else {
        panic!("world")
    };
    let text = |s: egc::syntax::ast::Span| &src[s.start..s.end];
    let WorldValue::Expr(v) = &w.entries[0].value else {
        panic!("a value")
    };
    assert_eq!(text(v.span), "2.4");
    let spread = w.entries[0].spread.as_ref().expect("a spread");
    assert_eq!((text(spread.amount.span), spread.percent), ("0.3", false));
    assert_eq!(text(spread.span), "+/- 0.3");
    // A spread alone varies the world's own value.
    assert!(matches!(w.entries[1].value, WorldValue::Unset(_)));
    let spread = w.entries[1].spread.as_ref().expect("a spread");
    assert_eq!((text(spread.amount.span), spread.percent), ("20", true));
    // `+ -` is still a sum: no spread.
    let WorldValue::Expr(v) = &w.entries[2].value else {
        panic!("a value")
    };
    assert_eq!(text(v.span), "2.2 + -0.3");
    assert!(w.entries[2].spread.is_none());
}

#[test]
fn statement_forms() {
    let src = r#"event E1 "land \"here\"" when contact(L3);
end Ee when t > 1;
control C on u1 = bell(width_b: 0.1, width_f: 0.1, peak: 1,);
E1 -> C.start by 0.1 predict 0.2;
maximize: height;"#;
    let f = parse(src);
    assert!(f.errors.is_empty(), "{:?}", f.errors);
    let Item::Event(e) = &f.items[0] else {
        panic!("event")
    };
    assert_eq!(
        e.label.as_ref().map(|l| l.value.as_str()),
        Some("land \"here\"")
    );
    let Item::End(e) = &f.items[1] else {
        panic!("end")
    };
    assert!(e.label.is_none());
    let Item::Control(c) = &f.items[2] else {
        panic!("control")
    };
    assert_eq!(c.args.len(), 3);
    let Item::Edge(e) = &f.items[3] else {
        panic!("edge")
    };
    assert_eq!(e.by.as_ref().map(sexpr).as_deref(), Some("0.1"));
    assert_eq!(e.predict.as_ref().map(sexpr).as_deref(), Some("0.2"));
    assert_eq!(e.to.point.as_ref().map(|p| p.name.as_str()), Some("start"));
    let Item::Maximize(m) = &f.items[4] else {
        panic!("maximize")
    };
    assert!(m.at.is_none());
}

/// The text of a span.
fn text(src: &str, s: egc::syntax::ast::Span) -> &str {
    &src[s.start..s.end]
}

#[test]
fn three_broken_statements_give_three_errors() {
    let src = "port u1 -> J1;
port u2 -> ;
start Es;
event E1 when contact(L3) &&;
E1 -> E2;
control C11 on u1 = bell(peak 3);
end Ee when t > 1;
";
    let f = parse(src);
    assert_eq!(f.errors.len(), 3, "{:?}", f.errors);
    let statements: Vec<_> = f.errors.iter().map(|e| text(src, e.statement)).collect();
    assert_eq!(
        statements,
        [
            "port u2 -> ;",
            "event E1 when contact(L3) &&;",
            "control C11 on u1 = bell(peak 3);"
        ]
    );
    let messages: Vec<_> = f.errors.iter().map(|e| e.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "expected a name, found `;`",
            "expected an expression, found `;`",
            "expected `:`, found `3`"
        ]
    );
    // Each error points into its own statement.
    for e in &f.errors {
        assert!(e.statement.start <= e.span.start && e.span.end <= e.statement.end);
    }
    let kept: Vec<_> = f.items.iter().map(|i| text(src, i.span())).collect();
    assert_eq!(
        kept,
        [
            "port u1 -> J1;",
            "start Es;",
            "E1 -> E2;",
            "end Ee when t > 1;"
        ]
    );
}

#[test]
fn missing_semicolon_is_reported_after_the_last_token() {
    let src = "port u1 -> J1\nport u2 -> J2;\n";
    let f = parse(src);
    assert_eq!(f.errors.len(), 1, "{:?}", f.errors);
    let e = &f.errors[0];
    assert_eq!(e.message, "expected `;`, found `port`");
    assert_eq!((e.span.start, e.span.end), (13, 13));
    assert_eq!(text(src, e.statement), "port u1 -> J1");
    // The next statement survives.
    assert_eq!(f.items.len(), 1);
    assert_eq!(text(src, f.items[0].span()), "port u2 -> J2;");
}

#[test]
fn messages_are_human() {
    let cases = [
        "world hopper { dt = ; }",
        "world hopper { dt 1; }",
        "foo bar;",
        "3 + 4;",
        "event E1 \"x\" contact(L3);",
        "E1 -> C11. by 1;",
        "maximize at: 1;",
        "learn { runs = 1 }",
        "control C on u = bell(a: 1",
        "E1 -> E2 by 1 2;",
        "}",
        "event E when a < ;",
    ];
    for src in cases {
        let f = parse(src);
        assert_eq!(f.errors.len(), 1, "{src}: {:?}", f.errors);
        let m = &f.errors[0].message;
        assert_eq!(f.errors[0].kind, SyntaxErrorKind::Expected, "{src}: {m}");
        assert!(m.starts_with("expected "), "{src}: {m}");
        assert!(!m.ends_with('.'), "{src}: {m}");
        assert_eq!(m.to_lowercase(), *m, "{src}: {m}");
        // No rule name leaks: outside backticks, no `_` and no rule's name as a word.
        let plain: String = m.split('`').step_by(2).collect();
        assert!(!plain.contains('_'), "{src}: {m}");
        for word in plain.split(|c: char| !c.is_alphanumeric()) {
            assert!(
                ![
                    "EOI", "expr", "semi", "comma", "colon", "assign", "arrow", "lparen", "rparen",
                    "lbrack", "rbrack", "lbrace", "rbrace", "dotted", "member", "ident", "primary",
                    "infix", "prefix", "neg",
                ]
                .contains(&word),
                "{src}: `{m}` leaks `{word}`"
            );
        }
    }
    let first = |src: &str| parse(src).errors[0].message.clone();
    assert_eq!(
        first("world hopper { dt = ; }"),
        "expected an expression, `[` or `off`, found `;`"
    );
    assert_eq!(first("3 + 4;"), "expected a statement, found `3`");
    assert_eq!(
        first("event E1 \"x\" contact(L3);"),
        "expected `when`, found `contact`"
    );
    assert_eq!(
        first("learn { runs = 1 }"),
        "expected `;` or an operator, found `}`"
    );
    assert_eq!(
        first("E1 -> E2 by 1 2;"),
        "expected `;`, `predict` or an operator, found `2`"
    );
}

#[test]
fn unterminated_comment_and_string() {
    let src = "port u1 -> J1;\n/* never closed\nport u2 -> J2;\n";
    let f = parse(src);
    assert_eq!(f.items.len(), 1);
    assert_eq!(f.errors.len(), 1);
    assert_eq!(
        f.errors[0].message,
        "unterminated block comment: `/*` without a closing `*/`"
    );
    assert_eq!(text(src, f.errors[0].span), "/*");
    let unclosed = SyntaxErrorKind::Unterminated(Unclosed::BlockComment);
    assert_eq!(f.errors[0].kind, unclosed);

    let src = "port u1 -> J1 /* inside\n a statement;";
    let f = parse(src);
    assert_eq!(f.errors.len(), 1, "{:?}", f.errors);
    assert_eq!(f.errors[0].kind, unclosed);

    let src = "event E1 \"landing when contact(L3);\nport u2 -> J2;\n";
    let f = parse(src);
    assert_eq!(f.errors.len(), 1, "{:?}", f.errors);
    assert_eq!(
        f.errors[0].message,
        "unterminated string: `\"` without a closing `\"` on its line"
    );
    assert_eq!(f.errors[0].span.start, 9);
    assert_eq!(
        f.errors[0].kind,
        SyntaxErrorKind::Unterminated(Unclosed::String)
    );
    assert_eq!(f.items.len(), 1);
}

#[test]
fn comments_are_kept_in_order() {
    let src = "// a\nport u1 /* b */ -> J1; // c\n/* d */";
    let f = parse(src);
    assert!(f.errors.is_empty());
    let texts: Vec<_> = f.comments.iter().map(|c| c.text.as_str()).collect();
    assert_eq!(texts, ["// a", "/* b */", "// c", "/* d */"]);
    for c in &f.comments {
        assert_eq!(text(src, c.span), c.text);
    }
}

#[test]
fn item_spans_slice_to_their_statements() {
    let f = parse(HOP);
    for item in &f.items {
        let t = text(HOP, item.span());
        assert!(t.ends_with(';') || t.ends_with('}'), "{t}");
        let first = t.split_whitespace().next().unwrap_or("");
        match item {
            Item::World(_) => assert_eq!(first, "world"),
            Item::Robot(_) => assert_eq!(first, "robot"),
            Item::Port(_) => assert_eq!(first, "port"),
            Item::Start(_) => assert_eq!(first, "start"),
            Item::Event(_) => assert_eq!(first, "event"),
            Item::End(_) => assert_eq!(first, "end"),
            Item::Control(_) => assert_eq!(first, "control"),
            Item::Maximize(_) => assert_eq!(first, "maximize"),
            Item::Learn(_) => assert_eq!(first, "learn"),
            Item::Stop(_) => assert_eq!(first, "stop"),
            Item::Edge(e) => {
                assert_eq!(first, text(HOP, e.from.span));
                assert!(t.contains(text(HOP, e.to.span)));
            }
        }
    }
    // Expression spans slice to their text too.
    let Some(Item::Edge(e)) = f.items.iter().find(|i| matches!(i, Item::Edge(_))) else {
        panic!("edge")
    };
    let Some(p) = &e.predict else {
        panic!("predict")
    };
    assert_eq!(
        text(HOP, p.span),
        "(sqrt(2 * g * clearance + L0.vz^2) + L0.vz) / g"
    );
    if let ExprKind::Binary(BinaryOp::Div, num, den) = &p.kind {
        assert_eq!(
            text(HOP, num.span),
            "(sqrt(2 * g * clearance + L0.vz^2) + L0.vz)"
        );
        assert_eq!(text(HOP, den.span), "g");
    } else {
        panic!("a division");
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = format!("maximize: {}1{};", "(".repeat(5000), ")".repeat(5000));
    let kinds = |f: &File| f.errors.iter().map(|e| e.kind).collect::<Vec<_>>();
    assert_eq!(
        kinds(&parse(&deep)),
        [SyntaxErrorKind::TooDeep(Limit::Brackets)]
    );
    let long = format!("maximize: 1{};", " ^ 1".repeat(5000));
    assert_eq!(
        kinds(&parse(&long)),
        [SyntaxErrorKind::TooDeep(Limit::Operators)]
    );
    let ok = format!("maximize: {}1{};", "(".repeat(60), ")".repeat(60));
    assert!(parse(&ok).errors.is_empty());
    let deep = format!("{}1{}", "(".repeat(5000), ")".repeat(5000));
    assert!(parse_expr(&deep).is_err());
    let long = format!("1{}", " ^ 1".repeat(5000));
    assert!(parse_expr(&long).is_err());
    assert!(parse_expr(&format!("{}1{}", "(".repeat(60), ")".repeat(60))).is_ok());
}

#[test]
fn broken_block_entries_keep_the_block() {
    let src = "world hopper {
    drop_height = 2.7;
    dt = ;
    J1.range = [-pi/2, pi/2];
    3 = 4;
}
learn { runs = 15; optimizer = ; seed = 1; }
port u1 -> J1;
";
    let f = parse(src);
    let messages: Vec<_> = f.errors.iter().map(|e| e.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "expected an expression, `[` or `off`, found `;`",
            "expected a key or `}`, found `3`",
            "expected an expression, found `;`",
        ]
    );
    let statements: Vec<_> = f.errors.iter().map(|e| text(src, e.statement)).collect();
    assert_eq!(statements, ["dt = ;", "3 = 4;", "optimizer = ;"]);
    assert_eq!(f.items.len(), 3);
    let Item::World(w) = &f.items[0] else {
        panic!("world")
    };
    let keys: Vec<_> = w.entries.iter().map(|e| e.key_text()).collect();
    assert_eq!(keys, ["drop_height", "J1.range"]);
    assert!(text(src, w.span).starts_with("world") && text(src, w.span).ends_with('}'));
    let Item::Learn(l) = &f.items[1] else {
        panic!("learn")
    };
    let keys: Vec<_> = l.entries.iter().map(|e| e.key.name.as_str()).collect();
    assert_eq!(keys, ["runs", "seed"]);
}

#[test]
fn unclosed_block_ends_before_the_next_statement() {
    let src = "world hopper {\n    dt = 0.001;\n\nport u1 -> J1;\n";
    let f = parse(src);
    assert_eq!(f.errors.len(), 1, "{:?}", f.errors);
    assert_eq!(f.errors[0].message, "expected a key or `}`, found `port`");
    // Shown right after the last entry.
    assert_eq!(f.errors[0].span.start, src.find(';').map_or(0, |i| i + 1));
    assert_eq!(f.items.len(), 2);
    assert!(matches!(f.items[1], Item::Port(_)));
    let f = parse("learn { runs = 1;");
    assert_eq!(f.errors.len(), 1);
    assert_eq!(
        f.errors[0].message,
        "expected a key or `}`, found the end of the file"
    );
    assert!(matches!(&f.items[..], [Item::Learn(l)] if l.entries.len() == 1));
}

#[test]
fn a_statement_is_cut_where_the_next_one_begins() {
    // `learn` may continue an expression, but `learn {` at a line's start begins a
    // block: the broken statement ends before it.
    let src = "maximize: height +\nlearn { runs = 1; }\n";
    let f = parse(src);
    assert_eq!(f.errors.len(), 1, "{:?}", f.errors);
    let e = &f.errors[0];
    assert_eq!(e.message, "expected an expression, found `learn`");
    assert_eq!(text(src, e.statement), "maximize: height +");
    assert_eq!(
        (e.span.start, e.span.end),
        (e.statement.end, e.statement.end)
    );
    assert!(matches!(&f.items[..], [Item::Learn(_)]));
}

/// The abridged file of the language reference: everything parses except the two
/// control nodes it abbreviates as `bell(...)`.
#[test]
fn the_abridged_reference_file() {
    let src = r#"// hop.egraph: trampoline hopping with the human-like robot (thesis 5.3)
world hopper {
    drop_height = 2.7;        // trampoline surface to the top of the robot [m]
    dt = 0.001;               // simulator and controller step [s]
    duration = 4.0;           // give up after this much simulated time [s]
}

port u1 -> J1;                // a port sums its inputs into joint J1's torque
port u2 -> J2;
port u3 -> J3;

start Es;
event E1 "landing"  when contact(L3);
event E2 "take-off" when !contact();
end   Ee "apex"     when L0.vz <= 0;

// the order of events; landing time predicted from free fall (thesis eq. 5.6)
Es -> E1 predict (sqrt(2 * g * clearance + L0.vz^2) + L0.vz) / g;
E1 -> E2;
E2 -> Ee;

// bend the legs before landing: peaks lead the landing
control C11 on u1 = bell(width_b: learn 0.10 in [0.01, 0.40],
                         width_f: learn 0.10 in [0.01, 0.40],
                         peak:    learn 0    in [-60, 60]);
E1 -> C11.peak by learn -0.10 in [-0.40, -0.001];
// ... C21 on u2, C31 on u3 alike

// brace right after landing
control C12 on u1 = bell(width_b: learn 0.05 in [0.01, 0.30],
                         width_f: learn 0.05 in [0.01, 0.30],
                         peak:    learn 0    in [-60, 60]);
E1 -> C12.start by learn 0.01 in [0, 0.20];

// push once the trampoline has sunk: chained to the brace
control C13 on u1 = bell(...);
C12.end -> C13.start by learn 0.02 in [0, 0.30];

// balance after take-off
control C14 on u1 = bell(...);
E2 -> C14.start by learn 0.05 in [0, 0.50];

maximize at Ee:
    2.5 * height
  + 2 * (1 + L0.R33)^2
  + 4 / (1 + norm(L0.wx, L0.wy, L0.wz))
  + (1 + cos(J1.q))^2 + 2 / (1 + J1.dq^2)
  + (1 + cos(J2.q))^2 + 2 / (1 + J2.dq^2)
  + (1 + cos(J3.q))^2 + 2 / (1 + J3.dq^2);

learn {
    population = 20; children = 8; parents = 11; mutation = 0.01;
    generations = 400; runs = 15;
}
"#;
    let f = parse(src);
    let broken: Vec<_> = f.errors.iter().map(|e| text(src, e.statement)).collect();
    assert_eq!(
        broken,
        [
            "control C13 on u1 = bell(...);",
            "control C14 on u1 = bell(...);"
        ]
    );
    assert_eq!(counts(&f), (3, 4, 2, 7, 3));
}

#[test]
fn a_byte_order_mark_is_ignored() {
    let f = parse("\u{feff}port u1 -> J1;");
    assert!(f.errors.is_empty(), "{:?}", f.errors);
    assert_eq!((f.items[0].span().start, f.items[0].span().end), (3, 17));
}
