//! The language server's behaviour against independent computations: the checker's
//! own diagnostics and parameters, hand-counted UTF-16 positions, the checker's idea
//! of which state names exist.

#[path = "lsp/client.rs"]
mod client;

use client::{Client, position_of};
use egc::check;
use egc::diag::codes;
use egc::lsp::Document;
use egc::sim::names;
use egc::syntax;
use serde_json::Value;

const HOP: &str = include_str!("../examples/thesis/hop.egraph");

fn codes_of(published: &Value) -> Vec<String> {
    published["diagnostics"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|d| d["code"].as_str().unwrap_or("").to_string())
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn published_codes_are_the_checkers() {
    let text = "port u1 -> J1;\nport u9 -> J9;\nstart Es;\nevent E1 when contact(L3);\n\
                event E1 when true;\nend Ee when L0.vz <= 0;\nEs -> E1;\nE1 -> Ee;\n\
                E1 -> Ee predict 1;\n";
    let file = syntax::parse(text);
    let expected = check::check_file(&file, None).diagnostics;
    assert!(!expected.is_empty());
    let mut client = Client::start();
    let published = client.open(text);
    let want: Vec<String> = expected.iter().map(|d| d.code.to_string()).collect();
    assert_eq!(codes_of(&published), want);
    // Severity: 1 error, 2 warning, as the checker says.
    for (d, e) in published["diagnostics"]
        .as_array()
        .into_iter()
        .flatten()
        .zip(&expected)
    {
        let severity = if e.is_error() { 1 } else { 2 };
        assert_eq!(d["severity"], severity, "{d}");
    }
    client.shutdown();
}

#[test]
fn the_examples_are_clean_and_a_change_is_rechecked() {
    let mut client = Client::start();
    let published = client.open(HOP);
    assert_eq!(codes_of(&published), Vec::<String>::new(), "{published}");
    assert_eq!(published["version"], 1);
    let broken = HOP.replace("when L0.vz <= 0", "when L0.vzz <= 0");
    let published = client.change(2, &broken);
    assert_eq!(codes_of(&published), vec![codes::UNKNOWN_NAME.to_string()]);
    assert_eq!(published["version"], 2);
    let published = client.change(3, HOP);
    assert_eq!(codes_of(&published), Vec::<String>::new());
    client.shutdown();
}

#[test]
fn positions_count_utf16_units_after_non_ascii_text() {
    // `着地` is 2 units, `🦘` is 2 (a surrogate pair), the comment's kana 1 each.
    let text = "// ジャンプ 🦘\nport u1 -> J1;\nstart Es;\nevent E1 \"着地🦘\" when nope;\n";
    let mut client = Client::start();
    let published = client.open(text);
    let unknown = published["diagnostics"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|d| d["code"] == codes::UNKNOWN_NAME)
        .cloned()
        .unwrap_or(Value::Null);
    // `event E1 "着地🦘" when ` is 9 + 1 + 2 + 2 + 1 + 6 = 21 units.
    assert_eq!(unknown["range"]["start"]["line"], 3, "{published}");
    assert_eq!(unknown["range"]["start"]["character"], 21, "{published}");
    assert_eq!(unknown["range"]["end"]["character"], 25, "{published}");
    // A hover request in UTF-16 lands on the right name: the label's units are skipped.
    let hover = client.at("textDocument/hover", 3, 6);
    let shown = hover["result"]["contents"]["value"].as_str().unwrap_or("");
    assert!(shown.contains("着地🦘"), "{hover}");
    assert_eq!(hover["result"]["range"]["start"]["character"], 6);
    assert_eq!(hover["result"]["range"]["end"]["character"], 8);
    client.shutdown();
}

#[test]
fn secondary_labels_become_related_information() {
    let text = "start Es;\nevent E1 when true;\nevent E1 when false;\n";
    let file = syntax::parse(text);
    let expected = check::check_file(&file, None).diagnostics;
    let duplicate = expected
        .iter()
        .find(|d| d.code == codes::DUPLICATE_NAME)
        .expect("the checker reports the duplicate");
    let secondary = &duplicate.secondary;
    assert!(!secondary.is_empty());
    let mut client = Client::start();
    let published = client.open(text);
    let d = published["diagnostics"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|d| d["code"] == codes::DUPLICATE_NAME)
        .cloned()
        .unwrap_or(Value::Null);
    let related = d["relatedInformation"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(related.len(), secondary.len(), "{d}");
    // The first `E1` is on line 1, characters 6..8.
    assert_eq!(related[0]["location"]["range"]["start"]["line"], 1);
    assert_eq!(related[0]["location"]["range"]["start"]["character"], 6);
    assert_eq!(related[0]["message"], secondary[0].message.as_str());
    client.shutdown();
}

#[test]
fn every_state_name_in_the_table_is_one_the_checker_accepts() {
    for name in names::Names::hopper().all_names() {
        let text = format!("start Es;\nend Ee when {name} > 0;\nEs -> Ee;\n");
        let diagnostics = check::check_file(&syntax::parse(&text), None).diagnostics;
        assert!(
            diagnostics.iter().all(|d| d.code != codes::UNKNOWN_NAME),
            "`{name}`: {diagnostics:?}"
        );
        assert!(names::Names::hopper().describe(&name).is_some());
    }
    // Names the checker rejects have no entry either.
    for name in [
        "L4.vz", "L0.q", "J0.q", "J1.vz", "tramp.x", "speed", "L0.R34",
    ] {
        let text = format!("start Es;\nend Ee when {name} > 0;\nEs -> Ee;\n");
        let diagnostics = check::check_file(&syntax::parse(&text), None).diagnostics;
        assert!(
            diagnostics.iter().any(|d| d.code == codes::UNKNOWN_NAME),
            "`{name}` is accepted by the checker"
        );
        assert!(names::Names::hopper().describe(name).is_none(), "`{name}`");
    }
}

#[test]
fn learn_hover_names_the_checkers_parameters() {
    let file = syntax::parse(HOP);
    let check::Report {
        diagnostics,
        program,
        param_spans: spans,
        ..
    } = check::check_file(&file, None);
    assert!(diagnostics.iter().all(|d| !d.is_error()), "{diagnostics:?}");
    let program = program.expect("hop.egraph lowers");
    assert_eq!(program.graph.params.len(), spans.len());
    assert!(!spans.is_empty());
    let doc = Document::new(HOP.to_string(), 1);
    for (param, span) in program.graph.params.iter().zip(&spans) {
        let hover = egc::lsp::hover(&doc, span.learn.start).expect("a hover on `learn`");
        let lsp_types::HoverContents::Markup(m) = hover.contents else {
            panic!("markdown expected");
        };
        assert!(
            m.value.contains(&format!("`{}`", param.name)),
            "{}: {}",
            param.name,
            m.value
        );
        // The lower bound as shown, read back as a number.
        let lo: f64 = m
            .value
            .split("range [`")
            .nth(1)
            .and_then(|rest| rest.split('`').next())
            .and_then(|lo| lo.parse().ok())
            .unwrap_or(f64::NAN);
        assert!((lo - param.lo).abs() < 1e-12, "{}: {}", param.name, m.value);
    }
}

#[test]
fn definition_of_every_edge_end_is_its_declaration() {
    let mut client = Client::start();
    client.open(HOP);
    let file = syntax::parse(HOP);
    for item in &file.items {
        let syntax::ast::Item::Edge(e) = item else {
            continue;
        };
        for r in [&e.from, &e.to] {
            let name = &r.node.name;
            let offset = r.node.span.start;
            let line = HOP[..offset].matches('\n').count() as u32;
            let character = (offset - HOP[..offset].rfind('\n').map_or(0, |i| i + 1)) as u32;
            let found = client.at("textDocument/definition", line, character);
            // Declarations: `event E1`, `control C11`, ... : found by text, not the AST.
            let decl = [
                format!("event {name} "),
                format!("control {name} "),
                format!("start {name};"),
                format!("end {name} "),
            ]
            .iter()
            .find_map(|d| {
                HOP.find(d.as_str())
                    .map(|i| i + d.find(name.as_str()).unwrap_or(0))
            })
            .unwrap_or_else(|| panic!("no declaration of `{name}`"));
            let (want_line, want_char) = position_of(HOP, &HOP[decl..], 0);
            let range = &found["result"]["range"]["start"];
            assert_eq!(range["line"], want_line, "{name}: {found}");
            assert_eq!(range["character"], want_char, "{name}: {found}");
        }
    }
    client.shutdown();
}

#[test]
fn unknown_requests_and_bad_parameters_get_errors_not_a_crash() {
    let mut client = Client::start();
    let r = client.request("egc/noSuchRequest", serde_json::json!({}));
    assert_eq!(r["error"]["code"], -32601, "{r}");
    let r = client.request("textDocument/rename", serde_json::json!({}));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    let r = client.request("textDocument/hover", serde_json::json!({"nonsense": 1}));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    // A document never opened: no answer, but an answer.
    let r = client.at("textDocument/hover", 0, 0);
    assert_eq!(r["result"], Value::Null, "{r}");
    client.shutdown();
}

/// Apply LSP text edits (UTF-16 ranges) to a text, counting units by hand.
fn apply_edits(text: &str, edits: &[Value]) -> String {
    let offset = |p: &Value| -> usize {
        let line = p["line"].as_u64().unwrap_or(0) as usize;
        let character = p["character"].as_u64().unwrap_or(0) as usize;
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        let mut units = 0;
        for (i, c) in text[start..].char_indices() {
            if units >= character || c == '\n' {
                return start + i;
            }
            units += c.len_utf16();
        }
        text.len()
    };
    let mut out = text.to_string();
    // Edits do not overlap; apply from the last one.
    let mut edits: Vec<&Value> = edits.iter().collect();
    edits.sort_by_key(|e| std::cmp::Reverse(offset(&e["range"]["start"])));
    for e in edits {
        let (a, b) = (offset(&e["range"]["start"]), offset(&e["range"]["end"]));
        out.replace_range(a..b, e["newText"].as_str().unwrap_or(""));
    }
    out
}

#[test]
fn formatting_gives_egc_fmts_layout() {
    let text = "// 跳躍 🦘\nport   u1->J1;\nstart Es;event E1 \"着地\" when contact( L3 );\n\
                end Ee when L0.vz<=0;\nEs->E1;E1->Ee;\n";
    let want = egc::fmt::format_source(text).expect("the text parses");
    assert_ne!(want, text);
    let mut client = Client::start();
    client.open(text);
    let options = serde_json::json!({"textDocument": {"uri": client::URI},
                                     "options": {"tabSize": 4, "insertSpaces": true}});
    let r = client.request("textDocument/formatting", options.clone());
    let edits = r["result"].as_array().cloned().unwrap_or_default();
    let formatted = apply_edits(text, &edits);
    assert_eq!(formatted, want);
    // Formatted text needs no edit.
    client.change(2, &formatted);
    let r = client.request("textDocument/formatting", options.clone());
    assert_eq!(r["result"], serde_json::json!([]), "{r}");
    // A file with a syntax error is left alone, as `egc fmt` leaves it.
    client.change(3, "start Es;\nevent E1 when ;\n");
    let r = client.request("textDocument/formatting", options);
    assert_eq!(r["result"], Value::Null, "{r}");
    client.shutdown();
}

/// The state names and units of the language reference's table, expanded (`Lk.x` for
/// k = 0..3, `Jk.q` for k = 1..3, `Lk.R11` .. `Lk.R33` for the nine elements).
fn documented_states() -> Vec<(String, String)> {
    let docs = include_str!("../docs/language.md");
    let section = docs
        .split("### State names")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("the reference has a state names table");
    let mut out = Vec::new();
    for row in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
        let unit = cells.last().copied().unwrap_or("").to_string();
        let mut names: Vec<String> = cells[0]
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        if cells[0].contains("..") {
            names = (1..=3)
                .flat_map(|i| (1..=3).map(move |j| format!("Lk.R{i}{j}")))
                .collect();
        }
        for n in names {
            if let Some(q) = n.strip_prefix("Lk.") {
                out.extend((0..4).map(|k| (format!("L{k}.{q}"), unit.clone())));
            } else if let Some(q) = n.strip_prefix("Jk.") {
                out.extend((1..4).map(|k| (format!("J{k}.{q}"), unit.clone())));
            } else {
                out.push((n, unit.clone()));
            }
        }
    }
    out
}

#[test]
fn the_state_table_is_the_references() {
    let documented = documented_states();
    let mut want: Vec<&str> = documented.iter().map(|(n, _)| n.as_str()).collect();
    let mut have = names::Names::hopper().all_names();
    want.sort_unstable();
    have.sort_unstable();
    assert_eq!(have, want);
    for (name, unit) in &documented {
        let (_, u) = names::Names::hopper().describe(name).expect("described");
        assert_eq!(u, unit, "`{name}`");
    }
}

#[test]
fn hover_and_completion_describe_the_running_aggregates() {
    let text = "start Es;\nend Ee when ever(contact(L3)) && always(L0.z > 0.5);\nEs -> Ee;\n\
                maximize: max_ever(J2.q) - min_ever(L0.z) + m;\n";
    // The cursor on the `m` being typed, where every function is offered.
    let doc = Document::new(text.to_string(), 1);
    let completions = egc::lsp::complete(&doc, text.len() - 2);
    for f in ["ever", "always", "max_ever", "min_ever"] {
        let at = text
            .find(&format!("{f}("))
            .expect("the call is in the text");
        let hover = egc::lsp::hover(&doc, at + 1).expect("a hover on the function");
        let lsp_types::HoverContents::Markup(m) = hover.contents else {
            panic!("markdown expected");
        };
        assert!(m.value.starts_with(&format!("`{f}`: `{f}(")), "{}", m.value);
        assert!(m.value.contains("so far"), "{}", m.value);
        let item = completions
            .iter()
            .find(|c| c.label == f)
            .unwrap_or_else(|| panic!("`{f}` is not offered"));
        assert_eq!(item.kind, Some(lsp_types::CompletionItemKind::FUNCTION));
        assert!(
            item.detail.as_deref().is_some_and(|d| d.contains("so far")),
            "{item:?}"
        );
    }
}

#[test]
fn a_burst_of_changes_is_analysed_once_at_its_last_version() {
    let mut client = Client::start();
    client.open(HOP);
    // 50 changes in one write, as an editor sends them while one types: all but the
    // last are clean, the last misspells a state name.
    let last = 51;
    let burst: String = (2..=last)
        .map(|version| {
            let text = if version == last {
                HOP.replace("when L0.vz <= 0", "when L0.vzz <= 0")
            } else {
                format!("{HOP}// {version}\n")
            };
            client::frame(&serde_json::json!({"jsonrpc": "2.0",
                "method": "textDocument/didChange",
                "params": {"textDocument": {"uri": client::URI, "version": version},
                           "contentChanges": [{"text": text}]}}))
        })
        .collect();
    client.send_raw(burst.as_bytes());
    // A request after the burst is answered about the last text, after its diagnostics.
    let symbols = client.request(
        "textDocument/documentSymbol",
        serde_json::json!({"textDocument": {"uri": client::URI}}),
    );
    assert!(symbols["result"].is_array(), "{symbols}");
    let published: Vec<Value> = client
        .notifications
        .drain(..)
        .filter(|n| n.method == "textDocument/publishDiagnostics")
        .map(|n| n.params)
        .collect();
    eprintln!("50 changes, {} publishDiagnostics", published.len());
    assert!(
        !published.is_empty() && published.len() < 10,
        "{} publishDiagnostics for 50 changes",
        published.len()
    );
    let versions: Vec<i64> = published
        .iter()
        .map(|p| p["version"].as_i64().unwrap_or(0))
        .collect();
    assert!(versions.is_sorted(), "{versions:?}");
    let final_one = published.last().cloned().unwrap_or(Value::Null);
    assert_eq!(final_one["version"], last, "{versions:?}");
    assert_eq!(
        codes_of(&final_one),
        vec![codes::UNKNOWN_NAME.to_string()],
        "{final_one}"
    );
    client.shutdown();
}

/// Documents nested far deeper than anyone writes, each of which a recursive parser
/// would take one stack frame (or more) per level for.
fn deeply_nested(depth: usize) -> Vec<(&'static str, String)> {
    vec![
        (
            "brackets",
            format!(
                "start Es;\nend Ee when {}L0.z{} > 0;\nEs -> Ee;\n",
                "(".repeat(depth),
                ")".repeat(depth)
            ),
        ),
        (
            "unclosed brackets",
            format!("start Es;\nend Ee when {}\n", "(".repeat(depth)),
        ),
        (
            "signs",
            format!(
                "start Es;\nend Ee when {}L0.z > 0;\nEs -> Ee;\n",
                "-".repeat(depth)
            ),
        ),
    ]
}

fn served_alive(documents: Vec<(&'static str, String)>) {
    let mut client = Client::start();
    for (what, text) in documents {
        let published = client.open(&text);
        assert_eq!(published["uri"], client::URI, "{what}: {published}");
        assert!(published["diagnostics"].is_array(), "{what}: {published}");
        if what.starts_with("unclosed") {
            assert!(!codes_of(&published).is_empty(), "{what}: {published}");
        }
        // Alive: it answers.
        let r = client.at("textDocument/hover", 1, 14);
        assert!(r.get("result").is_some(), "{what}: {r}");
    }
    client.shutdown();
}

#[test]
fn deeply_nested_brackets_get_diagnostics_and_the_server_lives() {
    served_alive(deeply_nested(8_000));
}

#[test]
fn deeply_nested_learn_prefixes_get_diagnostics_and_the_server_lives() {
    let text = format!(
        "start Es;\nend Ee when true;\nEs -> Ee by {}0.1 in [0, 1];\n",
        "learn ".repeat(8_000)
    );
    served_alive(vec![("learn prefixes", text)]);
}

#[test]
fn formatting_keeps_crlf_line_endings() {
    let lf = "// 跳躍\nport   u1->J1;\nstart Es;event E1 when contact( L3 );  /* a\nb */\n\
              end Ee when L0.vz<=0;\nEs->E1;E1->Ee;\n";
    let crlf = lf.replace('\n', "\r\n");
    let want = egc::fmt::format_source(lf)
        .expect("the text parses")
        .replace('\n', "\r\n");
    let mut client = Client::start();
    client.open(&crlf);
    let options = serde_json::json!({"textDocument": {"uri": client::URI},
                                     "options": {"tabSize": 4, "insertSpaces": true}});
    let r = client.request("textDocument/formatting", options.clone());
    let edits = r["result"].as_array().cloned().unwrap_or_default();
    let formatted = apply_edits(&crlf, &edits);
    assert_eq!(formatted, want);
    // The CRLF layout is the canonical one for a CRLF file: no edit.
    client.change(2, &formatted);
    let r = client.request("textDocument/formatting", options);
    assert_eq!(r["result"], serde_json::json!([]), "{r}");
    client.shutdown();
}

const COMPLETED: &str = "port u1 -> J1;\nstart Es;\nevent E1 \"landing\" when contact(L3);\n\
                         end Ee when L0.vz <= 0;\n\
                         control C11 on u1 = bell(width_b: 0.1, width_f: 0.1, peak: 5);\n\
                         Es -> E1;\n";

/// The labels offered with the cursor at the end of `COMPLETED` + `typed`.
fn labels_after(typed: &str) -> Vec<String> {
    let text = format!("{COMPLETED}{typed}");
    let doc = Document::new(text.clone(), 1);
    egc::lsp::complete(&doc, text.len())
        .into_iter()
        .map(|c| c.label)
        .collect()
}

#[test]
fn completion_after_an_arrow_offers_what_an_edge_may_lead_to() {
    // Neither the edge's own source `E1` nor what an edge leads into already (`E1`,
    // from `Es`) is offered.
    let targets = ["Ee", "C11", "C11.start", "C11.peak", "C11.end"];
    for typed in ["E1 -> ", "E1 ->", "E1->", "E1 -> C1", "E1 ->\n  "] {
        assert_eq!(labels_after(typed), targets, "after `{typed}`");
    }
    // Not after the arrow: as before (everything where an expression may stand).
    let metric = labels_after("E1 -> C11.peak by ");
    for offered in ["L0.vz", "sqrt", "learn", "E1"] {
        assert!(
            metric.contains(&offered.to_string()),
            "{offered}: {metric:?}"
        );
    }
    // A port's arrow leads to a joint.
    assert_eq!(labels_after("port u2 -> "), ["J1", "J2", "J3"]);
    assert_eq!(labels_after("// u2\nport u2 -> J"), ["J1", "J2", "J3"]);
}

#[test]
fn completion_inside_bell_offers_the_arguments_not_given() {
    let control = "control C12 on u1 = bell(";
    let all = ["width_b", "width_f", "peak"];
    assert_eq!(labels_after(control), all);
    assert_eq!(labels_after(&format!("{control}wid")), all);
    assert_eq!(labels_after(&format!("{control}\n    ")), all);
    assert_eq!(
        labels_after(&format!("{control}width_b: 0.1, ")),
        ["width_f", "peak"]
    );
    assert_eq!(
        labels_after(&format!(
            "{control}peak: max(1, 2), width_b: learn 0.1 in [0, 1], "
        )),
        ["width_f"]
    );
    // The arguments are the ones the checker knows.
    let graph = egc::graph::PrimitiveKind::Bell;
    let known: Vec<&str> = graph
        .width_names()
        .iter()
        .chain(graph.value_names())
        .copied()
        .collect();
    assert_eq!(known, all);
    // Where a value stands, values are offered.
    for typed in ["width_b: ", "width_b: max(1, ", "width_b: 0.1, peak: -"] {
        let offered = labels_after(&format!("{control}{typed}"));
        assert!(
            offered.contains(&"L0.vz".to_string()),
            "{typed}: {offered:?}"
        );
        assert!(
            !offered.contains(&"width_f".to_string()),
            "{typed}: {offered:?}"
        );
    }
    // Other calls take no argument names.
    let offered = labels_after("end E9 when max(");
    assert!(offered.contains(&"L0.vz".to_string()), "{offered:?}");
}

#[test]
fn a_client_that_hangs_up_ends_the_session_without_shutdown() {
    let mut client = Client::start();
    // A body nested far beyond what serde_json reads: a parse error, not a stack overflow.
    let deep = "[".repeat(100_000);
    client.send_raw(format!("Content-Length: {}\r\n\r\n{deep}", deep.len()).as_bytes());
    let refused = client.next_message();
    assert_eq!(refused["id"], Value::Null, "{refused}");
    assert_eq!(refused["error"]["code"], -32700, "{refused}");
    client.open("start Es;\n");
    assert_eq!(client.hang_up(), Ok(egc::lsp::Ended::WithoutShutdown));
}
