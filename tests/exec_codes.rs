//! Every code a running graph reports has a case here that shows it: a file `egc check`
//! accepts, with the warnings `egc simulate` prints for it, or, where no such file can
//! show the code, a graph built by hand and run by the dispatcher. (The checker's codes
//! have their fixtures under `tests/ui/`.)

mod exec_common;

use std::process::Command;

use assert_cmd::cargo::CommandCargoExt;
use egc::diag::codes::{self, Stage};
use egc::exec::Dispatcher;
use egc::graph::{Expr, PortId};
use egc_exec::testing::{GraphBuilder, ScriptedPlant, drive, trace};
use exec_common::KNEE_PULSE;

/// How a case shows its code.
enum Case {
    /// A file `egc check` accepts; `egc simulate` reports the code while it runs.
    Source(&'static str),
    /// A graph built by hand, run by the dispatcher: its trace.
    Built(fn() -> String),
}

/// A case's file: its `comment`, the hopper for 0.3 s with its end at 0.2 s and port
/// `u1` on J1, then the `rest`.
macro_rules! short_run {
    ($comment:literal, $rest:literal) => {
        concat!(
            $comment,
            "world hopper { duration = 0.3; }
port u1 -> J1;
start Es;
end Ee when t > 0.2;
Es -> Ee;
",
            $rest
        )
    };
}

/// (code, case name, case), in code order.
const CASES: &[(&str, &str, Case)] = &[
    (
        "EX001",
        "nan_metric",
        Case::Source(short_run!(
            "// `sqrt` of a negative number: the metric is NaN when it is estimated and when
// `Es` occurs.
",
            "control C1 on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);
Es -> C1.start by sqrt(L0.z - 100);
"
        )),
    ),
    (
        "EX002",
        "nan_width",
        Case::Source(short_run!(
            "// The width is NaN when it is estimated and when `C1` starts.
",
            "control C1 on u1 = bell(width_b: 0.05 + sqrt(L0.z - 100), width_f: 0.05, peak: 1);
Es -> C1.start by 0.01;
"
        )),
    ),
    ("EX003", "timing_cycle", Case::Built(timing_cycle)),
    ("EX004", "param_count", Case::Built(param_count)),
    ("EX005", "unanchored_node", Case::Built(unanchored_node)),
    ("EX006", "limit_overrun", Case::Source(KNEE_PULSE)),
    (
        "EX007",
        "nan_value",
        Case::Source(short_run!(
            "// The peak is NaN when `C` starts: an error, and the node outputs nothing.
",
            "control C on u1 = bell(width_b: 0.05, width_f: 0.05, peak: sqrt(L0.z - 100));
Es -> C.start by 0.01;
"
        )),
    ),
    (
        "EX008",
        "nan_objective",
        Case::Source(short_run!(
            "// The objective is NaN when `Ee` occurs: the run has no score.
",
            "control C on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);
Es -> C.start by 0.01;
maximize at Ee: sqrt(L0.z - 100);
"
        )),
    ),
];

/// A builder with port `u1` on joint 1 and the end `Ee` `seconds` after the start.
fn ends_after(seconds: f64) -> (GraphBuilder, PortId) {
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let ee = b.end("Ee", Expr::Const(0.0));
    b.ee(b.start(), ee, Some(Expr::Const(seconds)), None);
    (b, u1)
}

/// The trace of `b`'s graph driven for `seconds` by a plant where nothing happens.
fn run(b: GraphBuilder, seconds: f64) -> String {
    let g = b.build();
    let mut plant = ScriptedPlant::new();
    let mut d = Dispatcher::new(&g, &[], &plant);
    drive(&mut d, &mut plant, 0.01, seconds, |_| {});
    trace(&d)
}

/// Re-timing that never settles: `C1.peak` is placed at `C1.end` (its `width_f` is 0),
/// `C2` hangs from `C1.peak` and `C1.end` from `C2.peak`, each 0.1 s later: every round
/// moves them all 0.1 s + `C2.width_b` further.
fn timing_cycle() -> String {
    let (mut b, u1) = ends_after(1.0);
    let c1 = b.const_bell("C1", u1, 0.1, 0.0, 1.0);
    let c2 = b.const_bell("C2", u1, 0.1, 0.1, 1.0);
    b.edge(b.ev(b.start()), b.cp(c1, 0), 0.1);
    b.edge(b.cp(c1, 1), b.cp(c2, 0), 0.1);
    b.edge(b.cp(c2, 1), b.cp(c1, 2), 0.1);
    let g = b.build();
    let d = Dispatcher::new(&g, &[], &ScriptedPlant::new());
    trace(&d)
}

/// A graph with one parameter, given none: it runs with the initial value.
fn param_count() -> String {
    let (mut b, u1) = ends_after(1.0);
    let peak = b.param(
        "C1.peak",
        2.0,
        0.0,
        5.0,
        egc::graph::ParamSite::PrimitiveArg { node: 0, arg: 2 },
    );
    let c1 = b.bell("C1", u1, Expr::Const(0.1), Expr::Const(0.1), peak);
    b.edge(b.ev(b.start()), b.cp(c1, 0), 0.1);
    run(b, 0.3)
}

/// A node none of whose points has an incoming edge.
fn unanchored_node() -> String {
    let (mut b, u1) = ends_after(0.1);
    b.const_bell("C1", u1, 0.1, 0.1, 1.0);
    run(b, 0.2)
}

/// `egc simulate FILE --format json` of `source`: its warnings, one line each.
/// An error-level code makes `egc simulate` exit 1; a warning leaves it 0.
fn simulate(code: &str, name: &str, source: &str) -> String {
    let checked = egc::check::check_source(source);
    assert!(
        checked.diagnostics.is_empty(),
        "{name}: {:?}",
        checked.diagnostics
    );
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.egraph"));
    std::fs::write(&path, source).expect("the case is written");
    let out = Command::cargo_bin("egc")
        .expect("the binary is built")
        .arg("simulate")
        .arg(&path)
        .args(["--format", "json"])
        .output()
        .expect("egc runs");
    let want = if codes::RUN_ERRORS.contains(&code) {
        1
    } else {
        0
    };
    assert_eq!(
        out.status.code(),
        Some(want),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let warnings = v["warnings"].as_array().expect("a list of warnings");
    let mut lines = String::new();
    for w in warnings {
        lines.push_str(&format!(
            "{} at {:.4}: {}\n",
            w["code"].as_str().unwrap_or("?"),
            w["time"].as_f64().unwrap_or(f64::NAN),
            w["message"].as_str().unwrap_or("?")
        ));
    }
    format!("{source}\n==== egc simulate {name}.egraph --format json: warnings\n{lines}")
}

#[test]
fn every_runtime_code_has_a_case() {
    let have: Vec<&str> = CASES.iter().map(|(code, _, _)| *code).collect();
    let want: Vec<&str> = codes::ALL
        .iter()
        .filter(|c| c.stage == Stage::Run)
        .map(|c| c.code)
        .collect();
    assert_eq!(have, want);
}

#[test]
fn each_case_reports_its_code() {
    for (code, name, case) in CASES {
        let shown = match case {
            Case::Source(source) => simulate(code, name, source),
            Case::Built(run) => run(),
        };
        // Source lines start with the code; trace lines too.
        let reports = shown.lines().any(|l| l.starts_with(&format!("{code} at ")));
        assert!(reports, "{name} does not report {code}:\n{shown}");
        insta::assert_snapshot!(format!("{code}__{name}"), shown);
    }
}
