//! The `world` block (settings of the built-in `hopper` world) and the `learn { }` block
//! (settings of the optimiser, with their defaults).

use std::collections::HashMap;

use crate::diag::{Diagnostic, codes};
use crate::graph::LearnSettings;
use crate::sim::{self, N_JOINTS, N_LINKS, SimError, World};
use crate::syntax::ast::{self, BinaryOp, ExprKind, Span, WorldValue};

use super::expr::{Lowerer, joint_number, link_number};
use super::fmt_num;
use super::suggest::{self, Otherwise};

/// Every world key, for "did you mean".
fn world_keys() -> Vec<String> {
    let mut v: Vec<String> = [
        "drop_height",
        "dt",
        "duration",
        "gravity",
        "trampoline",
        "trampoline.mass",
        "trampoline.stiffness",
        "trampoline.damping",
        "trampoline.depth_stiffness",
        "trampoline.depth_damping",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for j in 1..=N_JOINTS {
        for k in ["range", "stiffness", "damping", "armature", "q0"] {
            v.push(format!("J{j}.{k}"));
        }
    }
    for l in 0..N_LINKS {
        for k in ["mass", "length", "diameter"] {
            v.push(format!("L{l}.{k}"));
        }
    }
    v
}

/// What a value must satisfy.
#[derive(Clone, Copy)]
enum Need {
    Finite,
    Positive,
    NonNegative,
}

impl Need {
    fn holds(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Need::Finite => true,
                Need::Positive => x > 0.0,
                Need::NonNegative => x >= 0.0,
            }
    }
    fn text(self) -> &'static str {
        match self {
            Need::Finite => "a finite number",
            Need::Positive => "positive",
            Need::NonNegative => "zero or positive",
        }
    }
}

/// The names of the built-in worlds.
const WORLDS: &[&str] = &["hopper"];

/// Fill a [`World`] from the file's world block (the default world if there is none).
pub fn lower_world(blocks: &[&ast::WorldBlock], diagnostics: &mut Vec<Diagnostic>) -> World {
    let mut params = Vec::new();
    let mut world = sim::HopperWorld::default();
    let Some(block) = blocks.first() else {
        return world.world();
    };
    for extra in &blocks[1..] {
        diagnostics.push(
            Diagnostic::error(
                codes::DUPLICATE_WORLD,
                "more than one `world` block",
                extra.name.span,
                "second world",
            )
            .with_secondary(block.name.span, "first world")
            .with_help("a file runs in one world; merge the settings into the first block"),
        );
    }
    if !WORLDS.contains(&block.name.name.as_str()) {
        diagnostics.push(
            Diagnostic::error(
                codes::UNKNOWN_WORLD,
                format!("unknown world `{}`", block.name.name),
                block.name.span,
                "not a built-in world",
            )
            .with_help(suggest::help(
                &block.name.name,
                WORLDS.iter().copied(),
                Otherwise::List("the built-in world is"),
            )),
        );
    }
    let mut seen: HashMap<String, Span> = HashMap::new();
    let keys = world_keys();
    // World values are constants: they never create parameters, so the vector stays empty.
    let mut lw = Lowerer::new(diagnostics, &mut params, world.gravity);
    // `g` in later values means the gravity set here, so read `gravity` first.
    let mut entries: Vec<&ast::WorldEntry> = block.entries.iter().collect();
    entries.sort_by_key(|e| e.key_text() != "gravity");
    for entry in entries {
        let key = entry.key_text();
        let key_span = entry.key_span();
        if let Some(first) = seen.get(&key) {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::DUPLICATE_KEY,
                    format!("`{key}` is set twice"),
                    key_span,
                    "set again here",
                )
                .with_secondary(*first, "first set here")
                .with_help("remove one of them"),
            );
            continue;
        }
        seen.insert(key.clone(), key_span);
        let parts: Vec<&str> = entry.key.iter().map(|i| i.name.as_str()).collect();
        let bad = |lw: &mut Lowerer, span: Span, msg: String, help: &str| {
            lw.diagnostics.push(
                Diagnostic::error(codes::BAD_WORLD_VALUE, msg, span, "bad value")
                    .with_help(help.to_string()),
            );
        };
        // A plain number, checked against `need`.
        let number = |lw: &mut Lowerer, need: Need| -> Option<f64> {
            match &entry.value {
                WorldValue::Expr(e) => {
                    let x = lw.constant(e, "a world setting")?;
                    if need.holds(x) {
                        Some(x)
                    } else {
                        bad(
                            lw,
                            e.span,
                            format!("`{key}` must be {}, not {x}", need.text()),
                            "see the world's settings in the language reference",
                        );
                        None
                    }
                }
                WorldValue::Range(_, _, span) => {
                    bad(
                        lw,
                        *span,
                        format!("`{key}` takes a number, not a range"),
                        "write a single number",
                    );
                    None
                }
                WorldValue::Off(span) => {
                    bad(
                        lw,
                        *span,
                        format!("`{key}` cannot be `off`"),
                        "only `trampoline` can be `off`",
                    );
                    None
                }
            }
        };
        match parts.as_slice() {
            ["dt"] => {
                if let Some(x) = number(&mut lw, Need::Positive) {
                    world.dt = x;
                }
            }
            ["duration"] => {
                if let Some(x) = number(&mut lw, Need::Positive) {
                    world.duration = x;
                }
            }
            ["drop_height"] => {
                if let Some(x) = number(&mut lw, Need::Finite) {
                    world.drop_height = x;
                }
            }
            ["gravity"] => {
                if let Some(x) = number(&mut lw, Need::NonNegative) {
                    world.gravity = x;
                    lw.gravity = x;
                }
            }
            ["trampoline"] => match &entry.value {
                WorldValue::Off(_) => world.trampoline = None,
                WorldValue::Expr(e) => bad(
                    &mut lw,
                    e.span,
                    "`trampoline` takes `off`".into(),
                    "write `trampoline = off;` for free flight, or set `trampoline.stiffness` and the like",
                ),
                WorldValue::Range(_, _, s) => bad(
                    &mut lw,
                    *s,
                    "`trampoline` takes `off`".into(),
                    "write `trampoline = off;` for free flight",
                ),
            },
            ["trampoline", field]
                if [
                    "mass",
                    "stiffness",
                    "damping",
                    "depth_stiffness",
                    "depth_damping",
                ]
                .contains(field) =>
            {
                let need = if *field == "mass" {
                    Need::Positive
                } else {
                    Need::NonNegative
                };
                if let Some(x) = number(&mut lw, need)
                    && let Some(tr) = world.trampoline.as_mut()
                {
                    match *field {
                        "mass" => tr.mass = x,
                        "stiffness" => tr.stiffness = x,
                        "damping" => tr.damping = x,
                        "depth_stiffness" => tr.depth_stiffness = x,
                        _ => tr.depth_damping = x,
                    }
                }
            }
            [joint, field]
                if joint_number(joint).is_some()
                    && ["range", "stiffness", "damping", "armature", "q0"].contains(field) =>
            {
                let j = joint_number(joint).map_or(0, |j| j as usize - 1);
                if *field == "range" {
                    match &entry.value {
                        WorldValue::Range(lo, hi, span) => {
                            let a = lw.constant(lo, "a world setting");
                            let b = lw.constant(hi, "a world setting");
                            if let (Some(a), Some(b)) = (a, b) {
                                if a.is_finite() && b.is_finite() && a <= b {
                                    world.robot.joints[j].range = (a, b);
                                } else {
                                    bad(
                                        &mut lw,
                                        *span,
                                        format!(
                                            "`{key}` must be `[lo, hi]` with lo <= hi, not [{a}, {b}]"
                                        ),
                                        "write the lower bound first",
                                    );
                                }
                            }
                        }
                        WorldValue::Expr(e) => bad(
                            &mut lw,
                            e.span,
                            format!("`{key}` takes a range"),
                            "write `[lo, hi]` in radians",
                        ),
                        WorldValue::Off(s) => bad(
                            &mut lw,
                            *s,
                            format!("`{key}` cannot be `off`"),
                            "write `[lo, hi]` in radians",
                        ),
                    }
                } else {
                    let need = if *field == "q0" {
                        Need::Finite
                    } else {
                        Need::NonNegative
                    };
                    if let Some(x) = number(&mut lw, need) {
                        let jp = &mut world.robot.joints[j];
                        match *field {
                            "stiffness" => jp.stiffness = x,
                            "damping" => jp.damping = x,
                            "armature" => jp.armature = x,
                            _ => jp.q0 = Some(x),
                        }
                    }
                }
            }
            [link, field]
                if link_number(link).is_some()
                    && ["mass", "length", "diameter"].contains(field) =>
            {
                let l = link_number(link).map_or(0, |l| l as usize);
                if let Some(x) = number(&mut lw, Need::Positive) {
                    let lp = &mut world.robot.links[l];
                    match *field {
                        "mass" => lp.mass = x,
                        "length" => lp.length = x,
                        _ => lp.diameter = x,
                    }
                }
            }
            _ => {
                let first = parts.first().copied().unwrap_or("");
                let (message, help) = if parts.len() == 2
                    && first.starts_with('J')
                    && joint_number(first).is_none()
                    && first[1..].parse::<usize>().is_ok()
                {
                    (
                        format!("unknown joint `{first}`"),
                        "the hopper's joints are `J1`, `J2`, `J3`".to_string(),
                    )
                } else if parts.len() == 2
                    && first.starts_with('L')
                    && link_number(first).is_none()
                    && first[1..].parse::<usize>().is_ok()
                {
                    (
                        format!("unknown link `{first}`"),
                        "the hopper's links are `L0`, `L1`, `L2`, `L3`".to_string(),
                    )
                } else {
                    (
                        format!("unknown world setting `{key}`"),
                        suggest::help(
                            &key,
                            keys.iter().map(String::as_str),
                            Otherwise::Say(
                                "see the world's settings in the language reference".to_string(),
                            ),
                        ),
                    )
                };
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::UNKNOWN_WORLD_KEY,
                        message,
                        key_span,
                        "unknown setting",
                    )
                    .with_help(help),
                );
            }
        }
    }
    // How many steps a run takes, as the simulator will count them: none, or too many
    // to finish, is a mistake in `dt` or `duration`.
    if let Err(SimError::InvalidWorld(why)) = sim::steps_of(world.dt, world.duration) {
        let span = seen
            .get("dt")
            .or_else(|| seen.get("duration"))
            .copied()
            .unwrap_or(block.name.span);
        let help = if world.dt > world.duration {
            "make `dt` a small fraction of `duration` (the default `dt` is 0.001 s)"
        } else {
            "take a larger `dt` (the default is 0.001 s) or a shorter `duration`"
        };
        lw.diagnostics
            .push(Diagnostic::error(codes::BAD_WORLD_VALUE, why, span, "here").with_help(help));
    }
    world.world()
}

const LEARN_KEYS: &[&str] = &[
    "population",
    "children",
    "parents",
    "mutation",
    "generations",
    "evaluations",
    "runs",
    "seed",
    "optimizer",
    "init_spread",
    "mutation_mode",
    "missed_objective",
    "lambda",
    "sigma0",
    "restart_every",
];
const MISSED_OBJECTIVE: &[&str] = &["end", "fail"];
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
pub fn lower_learn(blocks: &[&ast::LearnBlock], lw: &mut Lowerer) -> LearnSettings {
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
        if !LEARN_KEYS.contains(&key) {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::UNKNOWN_LEARN_KEY,
                    format!("unknown learning setting `{key}`"),
                    entry.key.span,
                    "unknown setting",
                )
                .with_help(suggest::help(
                    key,
                    LEARN_KEYS.iter().copied(),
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
            "sigma0" => {
                let Some(x) = lw.constant(&entry.value, "a learning setting") else {
                    continue;
                };
                if x > 0.0 && x <= 1.0 {
                    s.sigma0 = Some(x);
                } else {
                    bad(
                        lw,
                        format!("`sigma0` must be in (0, 1], not {x}"),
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
                        format!("`{key}` must be {range}, not {x}"),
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
                        format!("`{key}` must be {what}, not {x}"),
                        "counts and seeds are whole numbers".to_string(),
                    );
                    continue;
                }
                if let Some(max) = crate::learn::most(key)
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
