//! The `learn { }` block: settings of the optimiser, with their defaults.

use std::collections::HashMap;

use egc_diag::{Diagnostic, codes};
use egc_graph::LearnSettings;
use egc_syntax::ast::{self, BinaryOp, ExprKind, Span};

use super::expr::Lowerer;
use super::fmt_num;
use super::suggest::{self, Otherwise};

use super::settings::LEARN;

const MISSED_OBJECTIVE: &[&str] = &["end", "fail"];
const SCORES: &[&str] = &["mean", "worst"];
const OPTIMIZERS: &[&str] = &["mgg-spx", "cmaes", "sep-cmaes", "random"];
const MUTATION_MODES: &[&str] = &["individual", "gene"];

/// A name value: `cmaes`, or `sep-cmaes` (which parses as a subtraction of names).
fn name_value(e: &ast::Expr) -> Option<String> {
    match &e.kind {
        ExprKind::Name(p) if p.len() == 1 => Some(p[0].name.clone()),
        ExprKind::Binary(BinaryOp::Sub, a, b) => {
            Some(format!("{}-{}", name_value(a)?, name_value(b)?))
        }
        _ => None,
    }
}

/// The `learn` keyword at the start of a block.
fn keyword(block: Span) -> Span {
    Span::new(block.start, (block.start + 5).min(block.end))
}

/// `1000000000` as `1,000,000,000`.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Read the `learn { }` block.
pub(crate) fn lower_learn(blocks: &[&ast::LearnBlock], lw: &mut Lowerer) -> LearnSettings {
    let mut s = LearnSettings::default();
    let Some(block) = blocks.first() else {
        return s;
    };
    for extra in &blocks[1..] {
        lw.diagnostics.push(
            Diagnostic::error(
                codes::DUPLICATE_LEARN_BLOCK,
                "more than one `learn` block",
                keyword(extra.span),
                "second block",
            )
            .with_secondary(keyword(block.span), "first block")
            .with_help("merge the settings into one block"),
        );
    }
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for entry in &block.entries {
        let key = entry.key.name.as_str();
        if !LEARN.iter().any(|s| s.key == key) {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::UNKNOWN_LEARN_KEY,
                    format!("unknown learning setting `{key}`"),
                    entry.key.span,
                    "unknown setting",
                )
                .with_help(suggest::help(
                    key,
                    LEARN.iter().map(|s| s.key),
                    Otherwise::List("the settings are"),
                )),
            );
            continue;
        }
        if let Some(first) = seen.get(key) {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::DUPLICATE_KEY,
                    format!("`{key}` is set twice"),
                    entry.key.span,
                    "set again here",
                )
                .with_secondary(*first, "first set here")
                .with_help("remove one of them"),
            );
            continue;
        }
        seen.insert(key, entry.key.span);
        let bad = |lw: &mut Lowerer, msg: String, help: String| {
            lw.diagnostics.push(
                Diagnostic::error(codes::BAD_LEARN_VALUE, msg, entry.value.span, "bad value")
                    .with_help(help),
            );
        };
        let choice = |lw: &mut Lowerer, options: &[&str]| -> Option<String> {
            match name_value(&entry.value) {
                Some(v) if options.contains(&v.as_str()) => Some(v),
                Some(v) => {
                    let help = suggest::help(
                        &v,
                        options.iter().copied(),
                        Otherwise::List("choose one of"),
                    );
                    bad(lw, format!("`{key}` cannot be `{v}`"), help);
                    None
                }
                None => {
                    bad(
                        lw,
                        format!("`{key}` takes a name"),
                        format!("choose one of {}", suggest::code_list(options)),
                    );
                    None
                }
            }
        };
        match key {
            "optimizer" => s.optimizer = choice(lw, OPTIMIZERS),
            "mutation_mode" => s.mutation_mode = choice(lw, MUTATION_MODES),
            "missed_objective" => s.missed_objective = choice(lw, MISSED_OBJECTIVE),
            "score" => s.score = choice(lw, SCORES),
            "sigma0" => {
                let Some(x) = lw.constant(&entry.value, "a learning setting") else {
                    continue;
                };
                if x > 0.0 && x <= 1.0 {
                    s.sigma0 = Some(x);
                } else {
                    bad(
                        lw,
                        format!("`sigma0` must be in (0, 1], not {}", egc_sim::compact(x)),
                        "`sigma0` is CMA-ES' initial step size as a fraction of each range"
                            .to_string(),
                    );
                }
            }
            "mutation" | "init_spread" => {
                let Some(x) = lw.constant(&entry.value, "a learning setting") else {
                    continue;
                };
                let ok = if key == "mutation" {
                    (0.0..=1.0).contains(&x)
                } else {
                    x > 0.0 && x <= 1.0
                };
                if !ok {
                    let range = if key == "mutation" {
                        "between 0 and 1"
                    } else {
                        "in (0, 1]"
                    };
                    bad(
                        lw,
                        format!("`{key}` must be {range}, not {}", egc_sim::compact(x)),
                        format!("`{key}` is a fraction"),
                    );
                } else if key == "mutation" {
                    s.mutation = Some(x);
                } else {
                    s.init_spread = Some(x);
                }
            }
            _ => {
                let Some(x) = lw.constant(&entry.value, "a learning setting") else {
                    continue;
                };
                let min = match key {
                    "seed" => 0.0,
                    "parents" | "lambda" => 2.0,
                    _ => 1.0,
                };
                if x.fract() != 0.0 || x < min || x > 1e15 {
                    let what = if min == 0.0 {
                        "a whole number"
                    } else if min == 2.0 {
                        "a whole number of at least 2"
                    } else {
                        "a positive whole number"
                    };
                    bad(
                        lw,
                        format!("`{key}` must be {what}, not {}", egc_sim::compact(x)),
                        "counts and seeds are whole numbers".to_string(),
                    );
                    continue;
                }
                if let Some(max) = egc_learn::most(key)
                    && x > max as f64
                {
                    bad(
                        lw,
                        format!(
                            "`{key}` must be at most {}, not {}",
                            thousands(max),
                            fmt_num(x)
                        ),
                        format!(
                            "`{key}` is capped so that a typo cannot start a learning that never ends"
                        ),
                    );
                    continue;
                }
                let n = x as usize;
                match key {
                    "population" => s.population = Some(n),
                    "children" => s.children = Some(n),
                    "parents" => s.parents = Some(n),
                    "generations" => s.generations = Some(n),
                    "evaluations" => s.evaluations = Some(n),
                    "runs" => s.runs = Some(n),
                    "lambda" => s.lambda = Some(n),
                    "restart_every" => s.restart_every = Some(n),
                    "worlds" => s.worlds = Some(n),
                    _ => s.seed = Some(x as u64),
                }
            }
        }
    }
    // One budget: generations or evaluations, as on the command line.
    if let (Some(&g), Some(&e)) = (seen.get("generations"), seen.get("evaluations")) {
        let (second, first) = if g.start > e.start { (g, e) } else { (e, g) };
        lw.diagnostics.push(
            Diagnostic::error(
                codes::BAD_LEARN_VALUE,
                "`generations` and `evaluations` both set the budget of a run",
                second,
                "a second budget",
            )
            .with_secondary(first, "the first budget")
            .with_help("keep one of them"),
        );
    }
    // A run evaluates at least one population (or CMA-ES generation) first.
    let group = [("population", s.population), ("lambda", s.lambda)];
    if let Some(e) = s.evaluations
        && let Some(&(key, Some(n))) = group
            .iter()
            .filter(|(_, n)| n.is_some_and(|n| e < n))
            .max_by_key(|(_, n)| *n)
        && let Some(&span) = seen.get("evaluations")
    {
        lw.diagnostics.push(
            Diagnostic::error(
                codes::BAD_LEARN_VALUE,
                format!("a budget of {e} evaluations is less than one `{key}` of {n}"),
                span,
                "below one population",
            )
            .with_secondary(
                seen.get(key).copied().unwrap_or(span),
                format!("`{key}` is set here"),
            )
            .with_help(format!(
                "give `evaluations` at least {n}, or a smaller `{key}`"
            )),
        );
    }
    if let (Some(p), Some(n)) = (s.parents, s.population)
        && p > n
        && let Some(span) = seen.get("parents")
    {
        lw.diagnostics.push(
            Diagnostic::error(
                codes::BAD_LEARN_VALUE,
                format!("{p} parents cannot be drawn from a population of {n}"),
                *span,
                "too many parents",
            )
            .with_help(
                "parents are drawn without replacement, so `parents` must not exceed `population`",
            ),
        );
    }
    s
}
