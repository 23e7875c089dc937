//! Keeps the editor grammars in step with `grammar/eventgraph.pest` and with each other,
//! and checks that the VS Code extension's JSON files parse and refer to what exists.
//!
//! The highlighting itself is tested by `editors/test.sh` (vscode-tmgrammar-test over
//! annotated samples, and the same samples through Vim); this file catches drift: a
//! keyword added to the language but not to an editor, or one editor's list changed
//! without the other.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;

const PEST: &str = "grammar/eventgraph.pest";
const TM_GRAMMAR: &str = "editors/vscode/syntaxes/eventgraph.tmLanguage.json";
const VIM_SYNTAX: &str = "editors/vim/syntax/eventgraph.vim";
const PACKAGE_JSON: &str = "editors/vscode/package.json";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(relative: &str) -> String {
    let path = root().join(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {relative}: {e}"))
}

fn read_json(relative: &str) -> Value {
    serde_json::from_str(&read(relative))
        .unwrap_or_else(|e| panic!("{relative} is not valid JSON: {e}"))
}

/// The words a user types: every quoted literal of the pest grammar made of letters
/// (and `_`). Single letters are left out: they are the exponent marker of numbers
/// (`e`, `E`) and the letters of string escapes (`\n`, `\t`), never a word alone.
fn pest_keywords(pest: &str) -> BTreeSet<String> {
    let mut words = BTreeSet::new();
    let mut chars = pest.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '"' => {
                let mut literal = String::new();
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            if let Some(escaped) = chars.next() {
                                literal.push('\\');
                                literal.push(escaped);
                            }
                        }
                        '"' => break,
                        _ => literal.push(c),
                    }
                }
                if literal.len() >= 2
                    && literal.chars().all(|c| c.is_ascii_alphabetic() || c == '_')
                {
                    words.insert(literal);
                }
            }
            _ => {}
        }
    }
    words
}

/// The identifier-like words of a regular expression once its escapes (`\b`, `\s`,
/// `\w`, Vim's `\<`, `\zs`, `\%(`) are removed.
fn regex_words(pattern: &str) -> BTreeSet<String> {
    let mut plain = String::new();
    let mut chars = pattern.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\\' {
            // Vim's `\zs` / `\ze` are three characters long.
            if chars.next() == Some('z') {
                chars.next();
            }
            plain.push(' ');
        } else {
            plain.push(c);
        }
    }
    plain
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Scope-name prefixes of the TextMate rules that highlight fixed words.
const WORD_SCOPES: [&str; 5] = [
    "keyword.",
    "storage.type.",
    "constant.language.",
    "support.function.",
    "variable.language.",
];

/// Every `match` / `begin` regex of the TextMate grammar, with the scope names its
/// rule gives (its `name` and the names of its captures).
fn tm_rules(node: &Value, out: &mut Vec<(String, Vec<String>)>) {
    match node {
        Value::Object(map) => {
            let mut scopes = Vec::new();
            if let Some(Value::String(name)) = map.get("name") {
                scopes.push(name.clone());
            }
            for key in ["captures", "beginCaptures"] {
                if let Some(Value::Object(captures)) = map.get(key) {
                    for capture in captures.values() {
                        if let Some(Value::String(name)) = capture.get("name") {
                            scopes.push(name.clone());
                        }
                    }
                }
            }
            for key in ["match", "begin"] {
                if let Some(Value::String(regex)) = map.get(key) {
                    out.push((regex.clone(), scopes.clone()));
                }
            }
            for value in map.values() {
                tm_rules(value, out);
            }
        }
        Value::Array(items) => items.iter().for_each(|item| tm_rules(item, out)),
        _ => {}
    }
}

/// The words the TextMate grammar highlights as keywords, constants, functions or
/// state, optionally only in rules with a scope starting with `scope_prefix`.
fn tm_words(grammar: &Value, scope_prefix: Option<&str>) -> BTreeSet<String> {
    let mut rules = Vec::new();
    tm_rules(grammar, &mut rules);
    rules
        .iter()
        .filter(|(_, scopes)| {
            scopes.iter().any(|s| match scope_prefix {
                Some(prefix) => s.starts_with(prefix),
                None => WORD_SCOPES.iter().any(|p| s.starts_with(p)),
            })
        })
        .flat_map(|(regex, _)| regex_words(regex))
        .collect()
}

/// `syn keyword GROUP word...` and `syn match GROUP "pattern"` lines of the Vim
/// syntax file, as (group, words).
fn vim_items(vim: &str) -> Vec<(String, BTreeSet<String>)> {
    let mut items = Vec::new();
    for line in vim.lines().map(str::trim) {
        let mut parts = line.splitn(3, char::is_whitespace);
        let (Some("syn"), Some(kind), Some(rest)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let rest = rest.trim_start();
        let (group, body) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
        let words = match kind {
            "keyword" => body
                .split_whitespace()
                .filter(|w| !w.contains('='))
                .filter(|w| !["contained", "skipwhite", "skipnl", "skipempty"].contains(w))
                .map(str::to_owned)
                .collect(),
            "match" => body
                .split_once('"')
                .and_then(|(_, tail)| tail.rsplit_once('"'))
                .map(|(pattern, _)| regex_words(pattern))
                .unwrap_or_default(),
            _ => continue,
        };
        items.push((group.to_owned(), words));
    }
    items
}

/// The words the Vim syntax file highlights (all groups but comments), or only
/// those of `group`.
fn vim_words(vim: &str, group: Option<&str>) -> BTreeSet<String> {
    vim_items(vim)
        .into_iter()
        .filter(|(g, _)| match group {
            Some(wanted) => g == wanted,
            None => !g.contains("Comment") && g != "egTodo",
        })
        .flat_map(|(_, words)| words)
        .collect()
}

fn missing<'a>(wanted: &'a BTreeSet<String>, have: &BTreeSet<String>) -> Vec<&'a str> {
    wanted
        .iter()
        .filter(|w| !have.contains(*w))
        .map(String::as_str)
        .collect()
}

#[test]
fn pest_keyword_extraction_skips_comments_escapes_and_single_letters() {
    let pest = r#"
        // "commented" is not a keyword
        kw_world = @{ "world" ~ !ident_char }
        esc = { "\\" ~ ("\"" | "n" | "t") }
        num = { ("e" | "E") ~ "+" }
        ci = { ^"learn" | "->" | "a1" }
    "#;
    let words: Vec<String> = pest_keywords(pest).into_iter().collect();
    assert_eq!(words, ["learn", "world"]);
}

#[test]
fn regex_words_drop_escapes() {
    let tm = regex_words(r"(?<![.\w])\b(?:sqrt|abs|bell)\b(?!\s*\.)");
    let expected: BTreeSet<String> = ["sqrt", "abs", "bell"].map(String::from).into();
    assert_eq!(tm, expected);
    let vim = regex_words(r"\<learn\ze\_s*{");
    assert!(vim.contains("learn"), "{vim:?}");
    assert!(!vim.contains("zelearn") && !vim.contains("e"), "{vim:?}");
}

#[test]
fn every_keyword_of_the_grammar_is_highlighted_by_both_editors() {
    let keywords = pest_keywords(&read(PEST));
    // A grammar without `world` or `learn` means the extraction broke, not that
    // the editors are fine.
    for word in ["world", "port", "event", "control", "learn", "maximize"] {
        assert!(
            keywords.contains(word),
            "no `{word}` among the {PEST} literals {keywords:?}"
        );
    }
    let tm = tm_words(&read_json(TM_GRAMMAR), None);
    let vim = vim_words(&read(VIM_SYNTAX), None);
    assert!(
        missing(&keywords, &tm).is_empty(),
        "keywords of {PEST} missing from {TM_GRAMMAR}: {:?}",
        missing(&keywords, &tm)
    );
    assert!(
        missing(&keywords, &vim).is_empty(),
        "keywords of {PEST} missing from {VIM_SYNTAX}: {:?}",
        missing(&keywords, &vim)
    );
}

#[test]
fn both_editors_know_the_same_builtins_constants_and_statements() {
    let tm = read_json(TM_GRAMMAR);
    let vim = read(VIM_SYNTAX);
    let pairs = [
        ("support.function.builtin.", "egBuiltin"),
        ("support.function.primitive.", "egPrimitive"),
        ("constant.language.boolean.", "egBoolean"),
        ("storage.type.", "egDeclaration"),
    ];
    for (scope, group) in pairs {
        let in_tm = tm_words(&tm, Some(scope));
        let in_vim = vim_words(&vim, Some(group));
        assert!(!in_vim.is_empty(), "no `{group}` words in {VIM_SYNTAX}");
        assert!(
            in_vim.is_subset(&in_tm),
            "`{group}` words missing from the `{scope}` rules of {TM_GRAMMAR}: {:?}",
            missing(&in_vim, &in_tm)
        );
    }
    // The builtin functions of the language reference, exactly.
    let functions: BTreeSet<String> = [
        "sqrt", "abs", "sin", "cos", "tan", "exp", "ln", "min", "max", "clamp", "norm", "contact",
        "ever", "always", "max_ever", "min_ever", "if",
    ]
    .map(String::from)
    .into();
    assert_eq!(vim_words(&vim, Some("egBuiltin")), functions);
    let constants: BTreeSet<String> = ["pi", "g"].map(String::from).into();
    assert_eq!(vim_words(&vim, Some("egConstant")), constants);
}

/// The body of the pest rule `name`: from the `{` after `name =` to the next `}`.
fn pest_rule<'a>(pest: &'a str, name: &str) -> &'a str {
    let head = pest
        .lines()
        .find(|l| l.split_whitespace().next() == Some(name) && l.contains('{'))
        .unwrap_or_else(|| panic!("no rule `{name}` in {PEST}"));
    let start = pest.find(head).unwrap_or(0) + head.find('{').unwrap_or(0) + 1;
    let end = start + pest[start..].find('}').unwrap_or(0);
    &pest[start..end]
}

/// The keywords that begin a statement: the first `kw_*` of each alternative of the
/// `statement` rule (`world_block = { kw_world ~ ...`), without the `kw_`.
fn statement_keywords(pest: &str) -> BTreeSet<String> {
    pest_rule(pest, "statement")
        .split('|')
        .filter_map(|alt| pest_rule(pest, alt.trim()).split_whitespace().next())
        .filter_map(|first| first.strip_prefix("kw_"))
        .map(str::to_owned)
        .collect()
}

#[test]
fn a_statement_keyword_first_on_a_line_ends_every_block_of_both_editors() {
    let statements = statement_keywords(&read(PEST));
    for word in ["world", "robot", "port", "control", "learn", "maximize"] {
        assert!(
            statements.contains(word),
            "`{word}` not found as a statement of {PEST}: {statements:?}"
        );
    }
    let tm = read_json(TM_GRAMMAR);
    let repository = tm["repository"]
        .as_object()
        .unwrap_or_else(|| panic!("no repository in {TM_GRAMMAR}"));
    let blocks: Vec<_> = repository
        .iter()
        .filter(|(_, rule)| {
            rule["name"]
                .as_str()
                .is_some_and(|n| n.starts_with("meta.block."))
        })
        .collect();
    assert!(blocks.len() >= 3, "only {} block rules", blocks.len());
    for (name, rule) in blocks {
        let end = regex_words(as_str(&rule["end"], "end"));
        assert!(
            missing(&statements, &end).is_empty(),
            "statements that do not end `{name}` of {TM_GRAMMAR}: {:?}",
            missing(&statements, &end)
        );
    }
    let vim = read(VIM_SYNTAX);
    let regions: Vec<&str> = vim
        .lines()
        .filter(|l| l.starts_with("syn region eg") && l.contains("Block "))
        .collect();
    assert!(regions.len() >= 3, "only {} block regions", regions.len());
    for region in regions {
        // The end pattern that is not the `}`.
        let end = region
            .split(" end=\"")
            .skip(1)
            .find(|e| !e.starts_with('}'))
            .and_then(|e| e.split_once('"'))
            .map(|(pattern, _)| regex_words(pattern))
            .unwrap_or_default();
        assert!(
            missing(&statements, &end).is_empty(),
            "statements that do not end this block of {VIM_SYNTAX}: {:?}\n{region}",
            missing(&statements, &end)
        );
    }
}

/// The files whose re-indentation by Vim `editors/vim/test/check.py` compares with
/// their layout by `egc fmt` (besides `examples/`, which tests/fmt_layout.rs keeps
/// canonical): they must be in that layout, or the comparison would prove nothing.
#[test]
fn the_files_vim_reindents_as_egc_fmt_lays_them_out_are_canonical() {
    let mut files = vec![root().join("editors/vim/test/robot.egraph")];
    let robots = std::fs::read_dir(root().join("robots")).expect("robots/ exists");
    files.extend(
        robots
            .map(|entry| entry.expect("directory entry").path())
            .filter(|path| path.extension().is_some_and(|e| e == "egraph")),
    );
    assert!(files.len() >= 2, "no robots in robots/");
    for path in files {
        let source = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let formatted = egc::fmt::format_source(&source)
            .unwrap_or_else(|e| panic!("{} does not parse: {e:?}", path.display()));
        assert!(
            formatted == source,
            "{} is not as `egc fmt` lays it out: run `egc fmt` on it",
            path.display()
        );
    }
}

fn as_str<'a>(value: &'a Value, what: &str) -> &'a str {
    value
        .as_str()
        .unwrap_or_else(|| panic!("{what} is not a string: {value}"))
}

#[test]
fn vscode_package_json_declares_the_language_grammar_and_setting() {
    let package = read_json(PACKAGE_JSON);
    let vscode = Path::new(PACKAGE_JSON)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let contributes = &package["contributes"];

    let languages = contributes["languages"]
        .as_array()
        .unwrap_or_else(|| panic!("no contributes.languages in {PACKAGE_JSON}"));
    let language = languages
        .iter()
        .find(|l| l["id"] == "eventgraph")
        .unwrap_or_else(|| panic!("no language `eventgraph` in {PACKAGE_JSON}"));
    assert!(
        language["extensions"]
            .as_array()
            .is_some_and(|e| e.contains(&Value::from(".egraph"))),
        "`eventgraph` is not bound to `.egraph`"
    );
    let config_path = vscode.join(as_str(&language["configuration"], "configuration"));
    let config = read_json(&config_path.to_string_lossy());
    assert_eq!(config["comments"]["lineComment"], "//");
    assert_eq!(
        config["comments"]["blockComment"],
        serde_json::json!(["/*", "*/"])
    );

    let grammar = contributes["grammars"]
        .as_array()
        .and_then(|g| g.iter().find(|g| g["language"] == "eventgraph"))
        .unwrap_or_else(|| panic!("no grammar for `eventgraph` in {PACKAGE_JSON}"));
    let grammar_path = vscode.join(as_str(&grammar["path"], "grammar path"));
    assert_eq!(grammar_path, Path::new(TM_GRAMMAR));
    let tm = read_json(TM_GRAMMAR);
    assert_eq!(grammar["scopeName"], tm["scopeName"]);

    let setting = &contributes["configuration"]["properties"]["egc.path"];
    assert_eq!(setting["type"], "string", "no string setting `egc.path`");

    let main = vscode.join(as_str(&package["main"], "main"));
    assert!(
        root().join(&main).is_file(),
        "{} does not exist",
        main.display()
    );
}

#[test]
fn vscode_lockfile_pins_the_dependencies_of_package_json() {
    let package = read_json(PACKAGE_JSON);
    let lock = read_json("editors/vscode/package-lock.json");
    let locked = &lock["packages"][""];
    for key in ["dependencies", "devDependencies"] {
        assert_eq!(
            locked[key], package[key],
            "package-lock.json is stale for `{key}`: run `npm install` in editors/vscode"
        );
    }
    for name in ["vscode-languageclient", "vscode-tmgrammar-test"] {
        let entry = &lock["packages"][format!("node_modules/{name}")];
        assert!(
            entry["integrity"].is_string(),
            "{name} is not pinned by integrity"
        );
    }
}

#[test]
fn every_include_of_the_textmate_grammar_resolves() {
    fn includes(node: &Value, out: &mut Vec<String>) {
        match node {
            Value::Object(map) => {
                if let Some(Value::String(target)) = map.get("include") {
                    out.push(target.clone());
                }
                map.values().for_each(|v| includes(v, out));
            }
            Value::Array(items) => items.iter().for_each(|v| includes(v, out)),
            _ => {}
        }
    }
    let tm = read_json(TM_GRAMMAR);
    let repository = tm["repository"]
        .as_object()
        .unwrap_or_else(|| panic!("no repository in {TM_GRAMMAR}"));
    let mut targets = Vec::new();
    includes(&tm, &mut targets);
    assert!(!targets.is_empty());
    for target in targets {
        let name = target
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("include `{target}` is not a repository reference"));
        assert!(
            repository.contains_key(name),
            "include `{target}` names no repository rule"
        );
    }
}
