//! The `learn { }` block: settings of the optimiser, with their defaults.

use std::collections::HashMap;

use egc_diag::problems::learn::{
    BadChoice, BadCount, BadFraction, BadSigma0, BudgetBelowPopulation, ChoiceNotName,
    CountTooLarge, DuplicateLearnBlock, TooManyParents, TwoBudgets, UnknownLearnSetting,
};
use egc_diag::{Diagnostic, thousands};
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

/// The file's `learn { }` blocks, read in the setting's world. Learning settings are
/// constants: they never make parameters.
pub(crate) fn lower_learn_blocks(
    file: &ast::File,
    setting: &super::setting::Setting,
    sink: &mut Vec<Diagnostic>,
) -> LearnSettings {
    let blocks: Vec<&ast::LearnBlock> = file
        .items
        .iter()
        .filter_map(|item| match item {
            ast::Item::Learn(l) => Some(l),
            _ => None,
        })
        .collect();
    let mut unused = Vec::new();
    let mut lw = Lowerer::new(sink, &mut unused, setting.world.gravity, &setting.names);
    lower_learn(&blocks, &mut lw)
}

/// Read the `learn { }` block.
fn lower_learn(blocks: &[&ast::LearnBlock], lw: &mut Lowerer) -> LearnSettings {
    let mut s = LearnSettings::default();
    let Some(block) = blocks.first() else {
        return s;
    };
    for extra in &blocks[1..] {
        lw.diagnostics.push(
            DuplicateLearnBlock {
                span: keyword(extra.span),
                first: keyword(block.span),
            }
            .into(),
        );
    }
    let mut seen: HashMap<String, Span> = HashMap::new();
    for entry in &block.entries {
        let key = entry.key.name.as_str();
        if !LEARN.iter().any(|s| s.key == key) {
            let suggestion = suggest::help(
                key,
                LEARN.iter().map(|s| s.key),
                Otherwise::List("the settings are"),
            );
            lw.diagnostics.push(
                UnknownLearnSetting {
                    key: key.to_string(),
                    span: entry.key.span,
                    suggestion,
                }
                .into(),
            );
            continue;
        }
        if !lw.first_setting(&mut seen, key, entry.key.span) {
            continue;
        }
        let span = entry.value.span;
        let bad = |lw: &mut Lowerer, problem: Diagnostic| lw.diagnostics.push(problem);
        let choice = |lw: &mut Lowerer, options: &[&str]| -> Option<String> {
            match name_value(&entry.value) {
                Some(v) if options.contains(&v.as_str()) => Some(v),
                Some(v) => {
                    let help = suggest::help(
                        &v,
                        options.iter().copied(),
                        Otherwise::List("choose one of"),
                    );
                    let (key, value, suggestion) = (key.to_string(), v, help);
                    bad(
                        lw,
                        BadChoice {
                            key,
                            value,
                            span,
                            suggestion,
                        }
                        .into(),
                    );
                    None
                }
                None => {
                    let choices = suggest::code_list(options);
                    let key = key.to_string();
                    bad(lw, ChoiceNotName { key, choices, span }.into());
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
                    let value = egc_sim::compact(x);
                    bad(lw, BadSigma0 { value, span }.into());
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
                    let (key, value) = (key.to_string(), egc_sim::compact(x));
                    bad(
                        lw,
                        BadFraction {
                            key,
                            range,
                            value,
                            span,
                        }
                        .into(),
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
                    let (key, value) = (key.to_string(), egc_sim::compact(x));
                    bad(
                        lw,
                        BadCount {
                            key,
                            what,
                            value,
                            span,
                        }
                        .into(),
                    );
                    continue;
                }
                if let Some(max) = egc_learn::most(key)
                    && x > max as f64
                {
                    let (key, max, value) = (key.to_string(), thousands(max), fmt_num(x));
                    bad(
                        lw,
                        CountTooLarge {
                            key,
                            max,
                            value,
                            span,
                        }
                        .into(),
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
            TwoBudgets {
                span: second,
                first,
            }
            .into(),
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
            BudgetBelowPopulation {
                evaluations: e,
                key: key.to_string(),
                size: n,
                span,
                set: seen.get(key).copied().unwrap_or(span),
            }
            .into(),
        );
    }
    if let (Some(p), Some(n)) = (s.parents, s.population)
        && p > n
        && let Some(span) = seen.get("parents")
    {
        lw.diagnostics.push(
            TooManyParents {
                parents: p,
                population: n,
                span: *span,
            }
            .into(),
        );
    }
    s
}
