//! Spreads on world settings (`drop_height = 2.4 +/- 0.3;`, `trampoline.stiffness +/-
//! 20%;`): the world a file declares becomes a distribution of worlds
//! ([`sim::vary::Variation`]; docs/language.md, "Worlds that vary").
//!
//! Which settings may vary, and how: the numbers that shape one run's physics and its
//! start. A spread in `%` needs a quantity that scales (a mass, a stiffness); positions
//! and angles take spreads in their own unit. Every world of the distribution must be
//! one the checker would accept on its own: its extremes are checked here.

use std::collections::HashMap;

use egc_diag::Diagnostic;
use egc_diag::problems::spreads::{
    FixedSetting, PercentOfPosition, ShareTooLarge, SpreadCrossesZero, SpreadIntoGround,
    SpreadNotFinite,
};
use egc_sim::vary::{FloorKnob, JointKnob, Knob, Spread, TrampolineKnob, Variation, Varied};
use egc_sim::{self as sim, World, names::Names};
use egc_syntax::ast::{self, Span};

use super::expr::Lowerer;

/// What a knob's values must stay within, at both ends of its spread.
#[derive(Clone, Copy, PartialEq)]
enum Keep {
    Positive,
    NonNegative,
    Any,
}

/// The knob a key names, whether its spread may be a share (`%`), and what its values
/// must stay within; `Err` with why it cannot vary.
fn knob_of(
    parts: &[&str],
    names: &Names,
    world: &World,
    hopper: bool,
) -> Result<(Knob, bool, Keep), String> {
    let joint = |name: &str| world.robot.joints.iter().position(|j| j.name == name);
    let link = |name: &str| world.robot.links.iter().position(|l| l.name == name);
    let root = names.links.first().map(|l| l.name.as_str());
    Ok(match parts {
        ["drop_height"] if hopper => (Knob::BasePosition(2), false, Keep::Any),
        ["gravity"] => (Knob::Gravity, true, Keep::NonNegative),
        ["trampoline", field] => {
            let k = match *field {
                "mass" => TrampolineKnob::Mass,
                "stiffness" => TrampolineKnob::Stiffness,
                "damping" => TrampolineKnob::Damping,
                "depth_stiffness" => TrampolineKnob::DepthStiffness,
                "depth_damping" => TrampolineKnob::DepthDamping,
                _ => return Err(String::new()),
            };
            let keep = if k == TrampolineKnob::Mass {
                Keep::Positive
            } else {
                Keep::NonNegative
            };
            (Knob::Trampoline(k), true, keep)
        }
        ["floor", field] => {
            let k = match *field {
                "stiffness" => FloorKnob::Stiffness,
                "damping" => FloorKnob::Damping,
                "friction" => FloorKnob::Friction,
                "slip_speed" => FloorKnob::SlipSpeed,
                _ => return Err(String::new()),
            };
            let keep = if k == FloorKnob::SlipSpeed {
                Keep::Positive
            } else {
                Keep::NonNegative
            };
            (Knob::Floor(k), true, keep)
        }
        [r, axis @ ("x0" | "y0" | "z0")] if Some(*r) == root => {
            let i = match *axis {
                "x0" => 0,
                "y0" => 1,
                _ => 2,
            };
            (Knob::BasePosition(i), false, Keep::Any)
        }
        [l, "mass"] if link(l).is_some() => {
            (Knob::LinkMass(link(l).unwrap_or(0)), true, Keep::Positive)
        }
        [j, field] if joint(j).is_some() => {
            let k = match *field {
                "stiffness" => JointKnob::Stiffness,
                "damping" => JointKnob::Damping,
                "armature" => JointKnob::Armature,
                "friction" => JointKnob::Friction,
                "q0" => JointKnob::Q0,
                "range" => return Err("a joint's range is a bound, not a physical quantity".into()),
                _ => return Err(String::new()),
            };
            let (share, keep) = if k == JointKnob::Q0 {
                (false, Keep::Any)
            } else {
                (true, Keep::NonNegative)
            };
            (Knob::Joint(joint(j).unwrap_or(0), k), share, keep)
        }
        ["dt"] | ["duration"] => {
            return Err("the step and the time limit are the same in every world".into());
        }
        ["ground"] | ["base"] | ["trampoline"] => return Err("it is a choice, not a number".into()),
        [_, "length" | "diameter"] => {
            return Err("a link's shape is the robot's; vary its `mass` instead".into());
        }
        _ => return Err(String::new()),
    })
}

/// The variation the block's spreads declare, around `world` (the block's world, already
/// built). A spread the checker refuses is left out, with its diagnostic.
pub(crate) fn lower_spreads(
    block: &ast::WorldBlock,
    world: &World,
    names: &Names,
    hopper: bool,
    lw: &mut Lowerer,
) -> Variation {
    let mut variation = Variation::default();
    let mut lowest: HashMap<usize, (f64, Span, String)> = HashMap::new();
    for entry in &block.entries {
        let Some(spread) = &entry.spread else {
            continue;
        };
        let spread_span = spread.span;
        let key = entry.key_text();
        let parts: Vec<&str> = entry.key.iter().map(|i| i.name.as_str()).collect();
        let (knob, share, keep) = match knob_of(&parts, names, world, hopper) {
            Ok(k) => k,
            Err(why) => {
                lw.diagnostics.push(
                    FixedSetting {
                        key,
                        why: why.to_string(),
                        span: spread.span,
                    }
                    .into(),
                );
                continue;
            }
        };
        // The world has no such number (a trampoline key on a floor): the world block's
        // own check has said so.
        let Some(nominal) = knob.get(world) else {
            continue;
        };
        let Some(amount) = lw.constant(&spread.amount, "a spread") else {
            continue;
        };
        let span = spread.span;
        let bad = |lw: &mut Lowerer, problem: Diagnostic| lw.diagnostics.push(problem);
        if !(amount.is_finite() && amount >= 0.0) {
            bad(lw, SpreadNotFinite { amount, span }.into());
            continue;
        }
        let spread = if spread.percent {
            if !share {
                let problem = PercentOfPosition {
                    key,
                    value: value_text(entry).unwrap_or_else(|| "VALUE".into()),
                    amount: trim(amount / 100.0 * value_of(entry).unwrap_or(nominal).abs()),
                    span,
                };
                bad(lw, problem.into());
                continue;
            }
            if amount >= 100.0 {
                let amount = trim(amount);
                bad(lw, ShareTooLarge { key, amount, span }.into());
                continue;
            }
            Spread::Relative(amount / 100.0)
        } else {
            Spread::Absolute(amount)
        };
        let low = spread.apply(nominal, -1.0);
        let fails = match keep {
            Keep::Positive => low <= 0.0,
            Keep::NonNegative => low < 0.0,
            Keep::Any => false,
        };
        if fails {
            let must = if keep == Keep::Positive {
                "positive"
            } else {
                ">= 0"
            };
            let problem = SpreadCrossesZero {
                key,
                nominal: trim(nominal),
                low: trim(low),
                must,
                span,
            };
            bad(lw, problem.into());
            continue;
        }
        if let Knob::BasePosition(2) = knob {
            lowest.insert(2, (amount, spread_span, key.clone()));
        }
        variation.varied.push(Varied { knob, spread });
    }
    // The robot must start clear of the ground in every world: at the lowest start.
    if let Some((amount, span, key)) = lowest.remove(&2)
        && !matches!(world.ground, sim::Ground::None)
    {
        let clearance = sim::initial_observation(world).get(sim::Signal::Clearance);
        if clearance.is_finite() && clearance - amount < -1e-9 {
            lw.diagnostics.push(
                SpreadIntoGround {
                    key,
                    depth: amount - clearance,
                    clearance,
                    span,
                }
                .into(),
            );
        }
    }
    variation
}

/// The entry's value as written, when it is a plain number.
fn value_text(entry: &ast::WorldEntry) -> Option<String> {
    value_of(entry).map(trim)
}

/// The entry's value, when it is a plain number.
fn value_of(entry: &ast::WorldEntry) -> Option<f64> {
    match &entry.value {
        ast::WorldValue::Expr(e) => match &e.kind {
            ast::ExprKind::Number(x) => Some(*x),
            _ => None,
        },
        _ => None,
    }
}

/// A number as people write it: at most 6 significant digits, no trailing zeros.
fn trim(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}
