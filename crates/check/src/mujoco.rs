//! `world NAME from "model.xml" { ... }`: a world that MuJoCo runs. The model's bodies,
//! joints and motors name the state and the ports' targets, through the one name table
//! (`egc_sim::names`); the block sets Gymnasium's conventions (frame_skip, reset noise,
//! the time limit). In an egc built without the `mujoco` feature such a file gets one
//! error that says how to build one with it, and nothing else is checked against the
//! unknown model.

use egc_diag::Diagnostic;
use egc_diag::problems::world::{CannotReadModel, NoMujoco, UnactuatedJoint};
use egc_sim::World;
use egc_sim::names::Names;
use egc_syntax::ast;

use super::setting::{Reader, Setting};
use super::world::{self, MujocoSettings};

/// Gymnasium's time limit for its MuJoCo tasks, in control steps.
#[cfg(feature = "mujoco")]
const DEFAULT_STEPS: u64 = 1000;

/// The largest model file read: far above any robot's MJCF (Gymnasium's hopper is 3 kB,
/// the Menagerie's humanoids some 100 kB), and small enough to refuse a wrong file fast.
pub(crate) const MAX_MODEL_BYTES: u64 = 16 << 20;

/// The world of `block`, whose model is `path`: MuJoCo's, or, without the feature,
/// the default world with names that excuse every name error (the one error here
/// says why). The model read joins `imports`.
pub(super) fn mujoco_world(
    block: &ast::WorldBlock,
    path: &ast::StrLit,
    reader: &Reader,
    imports: &mut Vec<super::ImportedFile>,
    sink: &mut Vec<Diagnostic>,
) -> (World, Names) {
    let settings = world::lower_mujoco_settings(block, sink);
    let full = reader.full(&path.value);
    if !cfg!(feature = "mujoco") {
        sink.push(
            NoMujoco {
                world: block.name.name.clone(),
                span: path.span,
            }
            .into(),
        );
        return (World::default(), Names::unknown(&block.name.name));
    }
    let read_error = |why: String| {
        Diagnostic::from(CannotReadModel {
            path: path.value.clone(),
            why,
            span: path.span,
        })
    };
    // A regular file of bounded size: MuJoCo is not handed a FIFO or a device, nor
    // a file it would take long to refuse.
    match std::fs::metadata(&full) {
        Ok(m) if !m.is_file() => {
            sink.push(read_error("not a regular file".into()));
            return (World::default(), Names::unknown(&block.name.name));
        }
        Ok(m) if m.len() > MAX_MODEL_BYTES => {
            sink.push(read_error(format!(
                "{} bytes, more than the {MAX_MODEL_BYTES} a model may have",
                m.len()
            )));
            return (World::default(), Names::unknown(&block.name.name));
        }
        Ok(_) => {}
        Err(e) => {
            sink.push(read_error(e.to_string()));
            return (World::default(), Names::unknown(&block.name.name));
        }
    }
    match load(&full, block, settings) {
        Ok((world, text)) => {
            // The model is an input of the run: an experiment stamps it as it stamps
            // a URDF file.
            imports.push(super::ImportedFile {
                name: full.display().to_string(),
                text,
                diagnostics: Vec::new(),
            });
            let names = Names::of(&world.robot);
            (world, names)
        }
        Err(why) => {
            sink.push(read_error(why));
            (World::default(), Names::unknown(&block.name.name))
        }
    }
}

/// EG171: a port on a joint that no motor of the model drives.
pub(super) fn check_actuated(
    setting: &Setting,
    port: &ast::PortDecl,
    joint: egc_sim::PartIndex,
    sink: &mut Vec<Diagnostic>,
) {
    let Some(mj) = &setting.world.mujoco else {
        return;
    };
    if mj
        .actuators
        .get(joint as usize - 1)
        .is_some_and(Option::is_none)
    {
        let driven: Vec<&str> = setting
            .names
            .joints
            .iter()
            .zip(&mj.actuators)
            .filter(|(_, a)| a.is_some())
            .map(|(j, _)| j.name.as_str())
            .collect();
        let help = if driven.is_empty() {
            "the model has no motor on any joint".to_string()
        } else {
            format!("the joints with a motor are: {}", driven.join(", "))
        };
        sink.push(
            UnactuatedJoint {
                joint: port.joint.name.clone(),
                span: port.joint.span,
                help,
            }
            .into(),
        );
    }
}

#[cfg(feature = "mujoco")]
fn load(
    full: &std::path::Path,
    block: &ast::WorldBlock,
    settings: MujocoSettings,
) -> Result<(World, String), String> {
    let text = std::fs::read(full)
        .map_err(|e| e.to_string())
        .and_then(egc_diag::source_text)?;
    let model = egc_mujoco::describe(full)?;
    let mut robot = model.robot;
    robot.name = block.name.name.clone();
    let dt = model.timestep * f64::from(settings.frame_skip);
    let steps = settings.steps.unwrap_or(DEFAULT_STEPS);
    let duration = settings.duration.unwrap_or(steps as f64 * dt);
    Ok((
        World {
            robot: std::sync::Arc::new(robot),
            ground: egc_sim::Ground::None,
            gravity: model.gravity,
            base_position: [0.0; 3],
            dt,
            duration,
            mujoco: Some(std::sync::Arc::new(egc_sim::MujocoWorld {
                path: full.to_path_buf(),
                frame_skip: settings.frame_skip,
                reset_noise: settings.reset_noise,
                seed: settings.seed,
                actuators: model.actuators,
            })),
        },
        text,
    ))
}

#[cfg(not(feature = "mujoco"))]
fn load(
    _: &std::path::Path,
    _: &ast::WorldBlock,
    _: MujocoSettings,
) -> Result<(World, String), String> {
    Err("this egc is built without MuJoCo".to_string())
}
