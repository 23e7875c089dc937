//! One execution of a compiled graph in its world (thesis Algorithm 1's loop): observe,
//! advance the dispatcher, apply the port torques held over the step, integrate. The
//! loop drives any [`Engine`]; [`run_episode_with`] picks the world's.

use std::f64::consts::FRAC_PI_2;

use crate::problems::{LimitOverrun, NanObjective};
use crate::{Dispatcher, RuntimeDiagnostic};
use egc_graph::{EventGraph, EventId, PointId, Program};
use egc_sim::{Engine, Observation, SimError, Simulator, World};

/// What to keep of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct EpisodeOptions {
    /// Keep every step's observation and port outputs.
    pub record: bool,
    /// Stop as soon as the objective's event has occurred (learning does this).
    pub stop_at_objective: bool,
}

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// The world's `duration` was reached.
    TimeLimit,
    /// The end node occurred and nothing waits, is active or predicts.
    GraphOver,
    /// The objective's event occurred and the options asked to stop there.
    Objective,
    /// The file's `stop when` rule held.
    StopRule,
    /// The simulation diverged.
    Diverged(SimError),
}

/// One recorded step: the state at `obs.t` and the port outputs computed at that instant
/// (the torques held over [t, t + dt)).
#[derive(Clone, Debug)]
pub struct Sample {
    pub obs: Observation,
    pub ports: Vec<f64>,
}

/// The outcome of one execution.
#[derive(Clone, Debug)]
pub struct Episode {
    pub events: Vec<(EventId, f64)>,
    pub points: Vec<(PointId, f64)>,
    pub end_reached: bool,
    /// The objective's value, if the file has one (NaN if the run diverged first).
    pub objective: Option<f64>,
    /// Time at which the objective was read, and whether its event occurred (false: it
    /// was read at the time limit).
    pub objective_time: f64,
    pub objective_event_occurred: bool,
    pub diagnostics: Vec<RuntimeDiagnostic>,
    pub stop: StopReason,
    pub final_time: f64,
    pub trajectory: Vec<Sample>,
}

impl Episode {
    /// The fitness for learning: the objective, NaN when there is none or the run
    /// diverged (ranks below every real value).
    pub fn fitness(&self) -> f64 {
        match (&self.stop, self.objective) {
            (StopReason::Diverged(_), _) | (_, None) => f64::NAN,
            (_, Some(v)) => v,
        }
    }
}

/// Sum the port outputs into joint torques, one per moving joint (J1..J3), into `u`.
fn joint_torques(graph: &EventGraph, ports: &[f64], u: &mut [f64]) {
    u.fill(0.0);
    for (port, &value) in graph.ports.iter().zip(ports) {
        u[port.joint as usize - 1] += value;
    }
}

/// Run the program once with the given parameter vector.
pub fn run_episode(
    program: &Program,
    params: &[f64],
    options: EpisodeOptions,
) -> Result<Episode, SimError> {
    // Only the graph sees the steps (and the trajectory, if recorded): the whole body's
    // quantities are computed only if one of them reads them.
    let whole_body = options.record || program.graph.reads_whole_body();
    run_episode_seen(program, params, options, whole_body, &mut |_, _| {})
}

/// [`run_episode`], handing every step's observation and port outputs to `each` as it
/// is taken: a caller that keeps what it needs of a long run need not record it whole.
pub fn run_episode_with(
    program: &Program,
    params: &[f64],
    options: EpisodeOptions,
    each: &mut dyn FnMut(&Observation, &[f64]),
) -> Result<Episode, SimError> {
    run_episode_seen(program, params, options, true, each)
}

/// [`run_episode_with`], the built-in simulator's observations carrying the whole body's
/// quantities only if `whole_body`.
fn run_episode_seen(
    program: &Program,
    params: &[f64],
    options: EpisodeOptions,
    whole_body: bool,
    each: &mut dyn FnMut(&Observation, &[f64]),
) -> Result<Episode, SimError> {
    if program.world.mujoco.is_some() {
        #[cfg(feature = "mujoco")]
        {
            let engine = egc_mujoco::MujocoEngine::new(&program.world)?;
            return run_episode_on(engine, program, params, options, each);
        }
        // The checker refuses such a file in an egc without MuJoCo (EG170).
        #[cfg(not(feature = "mujoco"))]
        return Err(SimError::InvalidWorld(egc_sim::WorldProblem::NoMujoco));
    }
    let mut sim = Simulator::new(&program.world)?;
    if !whole_body {
        sim.set_whole_body(false);
    }
    run_episode_on(sim, program, params, options, each)
}

/// [`run_episode_with`] on a given engine, built for `program`'s world: generic, so that
/// each engine's step loop is compiled for it.
pub(crate) fn run_episode_on<E: Engine>(
    mut sim: E,
    program: &Program,
    params: &[f64],
    options: EpisodeOptions,
    each: &mut dyn FnMut(&Observation, &[f64]),
) -> Result<Episode, SimError> {
    let graph = &program.graph;
    let world = &program.world;
    let mut dispatcher = Dispatcher::new(graph, params, sim.observation());
    let steps = egc_sim::steps(world)?;
    let objective = graph.objective.as_ref();
    let mut episode = Episode {
        events: Vec::new(),
        points: Vec::new(),
        end_reached: false,
        objective: None,
        objective_time: world.duration,
        objective_event_occurred: false,
        diagnostics: Vec::new(),
        stop: StopReason::TimeLimit,
        final_time: 0.0,
        trajectory: Vec::new(),
    };
    let mut seen_events = 0;
    let mut limits = LimitWatch::default();
    let mut torques = vec![0.0; sim.observation().joints.len()];
    for k in 0..=steps {
        let t = k as f64 * world.dt;
        let obs = sim.observation();
        limits.watch(world, obs, t);
        dispatcher.step(t, obs);
        let ports = dispatcher.port_outputs();
        if options.record {
            episode.trajectory.push(Sample {
                obs: obs.clone(),
                ports: ports.to_vec(),
            });
        }
        each(obs, ports);
        episode.final_time = t;
        // The objective is read from the state at its event's occurrence, with the
        // aggregates as the dispatcher folded them at this instant.
        let occurred = dispatcher.occurred_events();
        // Without `at`, the objective is read when the end node occurs; `at stop`
        // reads it after the loop.
        if let Some(obj) = objective
            && !obj.at_stop
            && episode.objective.is_none()
            && occurred[seen_events..]
                .iter()
                .any(|&(e, _)| e == obj.at.unwrap_or(graph.end))
        {
            episode.objective = Some(dispatcher.evaluate(&obj.expr, obs));
            episode.objective_time = t;
            objective_check(&mut episode);
            episode.objective_event_occurred = true;
            if options.stop_at_objective {
                episode.stop = StopReason::Objective;
                break;
            }
        }
        seen_events = occurred.len();
        // `stop when COND;`: the run ends at this instant (its state is the last).
        if let Some(rule) = &graph.stop
            && dispatcher.evaluate(rule, obs) != 0.0
        {
            episode.stop = StopReason::StopRule;
            break;
        }
        if dispatcher.end_reached() && dispatcher.is_over() {
            episode.stop = StopReason::GraphOver;
            break;
        }
        if k == steps {
            break;
        }
        joint_torques(graph, ports, &mut torques);
        if let Err(e) = sim.step(&torques) {
            episode.stop = StopReason::Diverged(e);
            break;
        }
    }
    if let Some(obj) = objective
        && episode.objective.is_none()
        && !matches!(episode.stop, StopReason::Diverged(_))
    {
        // No event (or it never occurred): read the objective at the end of the run.
        // The loop only leaves without a divergence right after the dispatcher's step,
        // so this is the state its aggregates have taken in last.
        episode.objective = Some(dispatcher.evaluate(&obj.expr, sim.observation()));
        episode.objective_time = sim.time();
        objective_check(&mut episode);
        // `maximize at stop:` is read where it is meant to be: not a missed event.
        episode.objective_event_occurred = obj.at_stop;
    }
    episode.events = dispatcher.occurred_events().to_vec();
    episode.points = dispatcher.occurred_points().to_vec();
    episode.end_reached = dispatcher.end_reached();
    let objective_reports = std::mem::take(&mut episode.diagnostics);
    episode.diagnostics = dispatcher.diagnostics().to_vec();
    episode.diagnostics.extend(limits.found);
    episode.diagnostics.extend(objective_reports);
    // In time order; the sort is stable, so the dispatcher's come first within an instant.
    episode
        .diagnostics
        .sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(episode)
}

/// EX008: an objective that is not a number is an error of the run, not a score.
fn objective_check(episode: &mut Episode) {
    if let Some(v) = episode.objective
        && !v.is_finite()
    {
        let time = episode.objective_time;
        let problem = NanObjective { value: v };
        episode
            .diagnostics
            .push(RuntimeDiagnostic::new(time, "maximize".into(), problem));
    }
}

/// How far past its range (rad) a joint may go before EX006 says its limit does not hold.
/// A limit spring that holds lets a joint overshoot by a few hundredths of a radian; a
/// quarter turn means the torques have overpowered it.
const LIMIT_OVERRUN: f64 = FRAC_PI_2;

/// EX006: a joint far past its range, once per joint and run.
#[derive(Default)]
struct LimitWatch {
    reported: Vec<bool>,
    found: Vec<RuntimeDiagnostic>,
}

impl LimitWatch {
    fn watch(&mut self, world: &World, obs: &Observation, t: f64) {
        // MuJoCo holds its joints' ranges with constraints of its own.
        if world.mujoco.is_some() {
            return;
        }
        let moving = world.robot.joints.iter().filter(|j| j.moves());
        self.reported.resize(obs.joints.len(), false);
        for (j, joint) in moving.enumerate() {
            let q = obs.joints[j].q;
            let (lo, hi) = joint.range;
            let past = (lo - q).max(q - hi);
            if past > LIMIT_OVERRUN && !self.reported[j] {
                self.reported[j] = true;
                let problem = LimitOverrun {
                    joint: joint.name.clone(),
                    past,
                    lo,
                    hi,
                    stiffness: joint.stiffness,
                };
                self.found
                    .push(RuntimeDiagnostic::new(t, joint.name.clone(), problem));
            }
        }
    }
}
