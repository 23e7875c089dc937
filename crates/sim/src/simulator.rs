//! The simulator: a run's state and its public face (new, step, observe, reset), the
//! world's validation and the divergence checks (docs/robot.md, "Dynamics", "Task and
//! initial state"). What a step computes lives below it: the forces (`forces`), ẋ =
//! f(x, u) (`ode`), the RK4 step (`integrate`) and the observation (`observe`), all on
//! the run's [`Plant`].

use std::sync::Arc;

use nalgebra::Vector3;

use super::dynamics::Kinematics;
use super::integrate::with_scratch;
use super::model::Model;
use super::observe::Observation;
use super::planar::PlanarKinematics;
use super::plant::Plant;
use super::problem::WorldProblem;
use super::robot::Robot;
use super::state::MAX_SPEED;
pub use super::state::WorldState;
use super::world::World;

/// Why a simulation cannot start or cannot go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state became non-finite or absurd; `quantity` is a state name such as `L0.vz`.
    #[error(
        "simulation diverged in the step to {time:.3} s: `{quantity}` became {}",
        crate::compact(*value)
    )]
    Diverged {
        time: f64,
        quantity: String,
        value: f64,
    },
    /// The world (or a state set on it) cannot be run; the problem names its key.
    #[error("invalid world: {0}")]
    InvalidWorld(WorldProblem),
}

/// A world's simulator: one RK4 step of `world.dt` at a time.
#[derive(Clone, Debug)]
pub struct Simulator {
    plant: Arc<Plant>,
    x: Vec<f64>,
    steps: u64,
    torques: Vec<f64>,
    obs: Observation,
    /// The planar kinematics of `x`, valid when `x_planar`: the observation computes
    /// them, and the next step's first RK4 stage reuses them.
    x_kin: PlanarKinematics,
    x_planar: bool,
    /// Whether states in the x-z plane take the planar path (`planar`).
    planar_path: bool,
    /// Whether observations carry the whole body's quantities ([`Self::set_whole_body`]).
    whole_body: bool,
    /// The next state, its observation and its planar kinematics, kept only if the
    /// step succeeds.
    next: Vec<f64>,
    next_obs: Observation,
    next_kin: PlanarKinematics,
}

/// Checks every number of `world`; the message names the offending key.
pub fn validate(world: &World) -> Result<(), SimError> {
    use super::settings::{self, WORLD};
    // Each number by its need in the settings table, the one the checker holds a file's
    // values to.
    let holds = |owner: Option<&str>, field: &str, v: f64| {
        let need = settings::need(WORLD, owner, field);
        if need.holds(v) {
            Ok(())
        } else {
            let key = owner.map_or(field.to_string(), |o| format!("{o}.{field}"));
            Err(SimError::InvalidWorld(WorldProblem::OutOfBound {
                key,
                bound: need.bound().to_string(),
            }))
        }
    };
    let robot = &world.robot;
    robot
        .validate()
        .map_err(|why| SimError::InvalidWorld(WorldProblem::Robot(why)))?;
    for link in &robot.links {
        for shape in &link.shapes {
            use super::robot::Geometry;
            let sizes = match shape.geometry {
                Geometry::Sphere { radius } => vec![radius],
                Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
                    vec![radius, length]
                }
                Geometry::Box { size } => size.iter().copied().collect(),
            };
            if !sizes.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(SimError::InvalidWorld(WorldProblem::ShapeSize {
                    link: link.name.clone(),
                }));
            }
        }
    }
    for joint in &robot.joints {
        let (lo, hi) = joint.range;
        // An infinite end is allowed: that side has no limit.
        if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(SimError::InvalidWorld(WorldProblem::EmptyRange {
                joint: joint.name.clone(),
            }));
        }
    }
    match &world.ground {
        super::world::Ground::None => {}
        super::world::Ground::Trampoline(t) => {
            let tramp = |field, v| holds(Some("trampoline"), field, v);
            tramp("mass", t.mass)?;
            tramp("stiffness", t.stiffness)?;
            tramp("damping", t.damping)?;
            tramp("depth_stiffness", t.depth_stiffness)?;
            tramp("depth_damping", t.depth_damping)?;
        }
        super::world::Ground::Floor(f) => {
            let floor = |field, v| holds(Some("floor"), field, v);
            floor("stiffness", f.stiffness)?;
            floor("damping", f.damping)?;
            floor("friction", f.friction)?;
            floor("slip_speed", f.slip_speed)?;
        }
    }
    holds(None, "gravity", world.gravity)?;
    for (field, v) in ["x0", "y0", "z0"].into_iter().zip(world.base_position) {
        holds(Some("ROOT"), field, v)?;
    }
    holds(None, "dt", world.dt)?;
    holds(None, "duration", world.duration)?;
    steps(world).map(|_| ())
}

/// Most steps one run may take: 10^7, 10,000 s at the default 1 ms (several minutes of
/// computing). A `dt` so small that a run would take longer is a mistake, not a wish.
pub const MAX_STEPS: f64 = 1e7;

/// The number of steps a run of `world` takes, or why it cannot be run: `dt` larger
/// than `duration` (no step at all), or more than [`MAX_STEPS`] of them.
pub fn steps(world: &World) -> Result<usize, SimError> {
    steps_of(world.dt, world.duration)
}

/// [`steps`] for a step `dt` and a `duration`.
pub fn steps_of(dt: f64, duration: f64) -> Result<usize, SimError> {
    let n = (duration / dt).round();
    if dt > duration {
        return Err(SimError::InvalidWorld(WorldProblem::NoStep {
            dt,
            duration,
        }));
    }
    if n > MAX_STEPS {
        return Err(SimError::InvalidWorld(WorldProblem::TooManySteps {
            steps: n,
        }));
    }
    Ok(n as usize)
}

impl Simulator {
    /// Validates the world and sets the initial state (docs/robot.md, "Task and initial
    /// state"): at rest, the root's frame at `base_position` with the identity
    /// orientation, joints at their initial positions, the trampoline at z_s = 0.
    pub fn new(world: &World) -> Result<Simulator, SimError> {
        if world.mujoco.is_some() {
            return Err(SimError::InvalidWorld(WorldProblem::MujocoWorld));
        }
        validate(world)?;
        let plant = Plant::new(world)?;
        let (links, n, len) = (plant.model.n_links(), plant.layout.n, plant.layout.len);
        let pk = PlanarKinematics::new(&plant.model);
        let obs = Observation::sized(links, n);
        let mut sim = Simulator {
            x: plant.initial.clone(),
            plant: Arc::new(plant),
            steps: 0,
            torques: vec![0.0; n],
            next_obs: obs.clone(),
            obs,
            x_kin: pk.clone(),
            next_kin: pk,
            x_planar: false,
            planar_path: true,
            whole_body: true,
            next: vec![0.0; len],
        };
        sim.observe_current();
        Ok(sim)
    }

    /// Back to the state `new` set, at time 0 with no torque applied yet (cheaper than a
    /// new simulator: the world is not validated again).
    pub fn reset(&mut self) {
        self.steps = 0;
        self.torques.fill(0.0);
        self.x.clone_from(&self.plant.initial);
        self.observe_current();
    }

    /// Simulated time [s]: the number of steps times `dt`.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.plant.world.dt
    }

    /// The observed state at `time()`; `joints[i].u` is the torque applied over the last
    /// step (0 before the first step).
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// The world this simulator runs.
    pub fn world(&self) -> &World {
        &self.plant.world
    }

    /// Whether states lying exactly in the x-z plane are integrated by the planar
    /// fast path (the default, for a robot that keeps such states planar; `planar`).
    /// Both paths implement the same equations; the switch exists so that tests and
    /// benchmarks can compare them.
    pub fn set_planar_path(&mut self, on: bool) {
        self.planar_path = on;
        self.observe_current();
    }

    /// Whether every observation carries the whole body's centre of mass, its velocity
    /// and angular momentum (the default); off, they are NaN, and a step is a few per
    /// cent cheaper for a controller that reads none of them.
    pub fn set_whole_body(&mut self, on: bool) {
        self.whole_body = on;
        // The links are observed already: only the whole body's part changes.
        self.obs.whole_body(&self.plant.model, on);
    }

    /// The robot's mass properties.
    pub fn model(&self) -> &Model {
        &self.plant.model
    }

    /// The current dynamic state.
    pub fn state(&self) -> WorldState {
        self.plant
            .layout
            .read(&self.x, &self.plant.world.base_position)
    }

    /// Replaces the dynamic state (time is kept); the quaternion is normalised. Errors if
    /// a number is not finite, the quaternion is zero or the joint vectors have the wrong
    /// length. Without a trampoline, z_s and ż_s are forced to 0.
    pub fn set_state(&mut self, state: &WorldState) -> Result<(), SimError> {
        self.x = self.plant.state_vector(state)?;
        self.observe_current();
        Ok(())
    }

    /// One RK4 step of `world.dt` with the joint torques (one per moving joint, in the
    /// robot's order) held over the step. On divergence the state is left as it was
    /// before the step.
    pub fn step(&mut self, torques: &[f64]) -> Result<(), SimError> {
        assert_eq!(
            torques.len(),
            self.plant.layout.n,
            "one torque per moving joint"
        );
        let h = self.plant.world.dt;
        let time = (self.steps + 1) as f64 * h;
        let Simulator {
            plant,
            x,
            next,
            x_kin,
            x_planar,
            next_obs,
            next_kin,
            planar_path,
            whole_body,
            ..
        } = self;
        let plant = &**plant;
        let next_planar = with_scratch(plant, |scratch| {
            plant.rk4(scratch, x, x_kin, *x_planar, torques, h, next);
            if let Some((i, value)) = first_bad(next, &plant.bounds) {
                return Err(SimError::Diverged {
                    time,
                    quantity: plant.names[i].clone(),
                    value,
                });
            }
            let planar = plant.observe(
                &mut scratch.buf.kin,
                next,
                torques,
                *planar_path,
                next_obs,
                next_kin,
            );
            next_obs.whole_body(&plant.model, *whole_body);
            Ok(planar)
        })?;
        if let Some((quantity, value)) = first_bad_link(&self.plant.world.robot, &self.next_obs) {
            return Err(SimError::Diverged {
                time,
                quantity,
                value,
            });
        }
        self.torques.copy_from_slice(torques);
        std::mem::swap(&mut self.x, &mut self.next);
        self.steps += 1;
        std::mem::swap(&mut self.obs, &mut self.next_obs);
        self.obs.t = time;
        std::mem::swap(&mut self.x_kin, &mut self.next_kin);
        self.x_planar = next_planar;
        Ok(())
    }
}

impl Simulator {
    /// Observes `x` into `obs` (and the planar kinematics), at the current time.
    fn observe_current(&mut self) {
        let plant = &*self.plant;
        self.x_planar = with_scratch(plant, |scratch| {
            plant.observe(
                &mut scratch.buf.kin,
                &self.x,
                &self.torques,
                self.planar_path,
                &mut self.obs,
                &mut self.x_kin,
            )
        });
        self.obs.whole_body(&plant.model, self.whole_body);
        self.obs.t = self.time();
    }

    /// The 3-D kinematics of the current state.
    fn kinematics(&self) -> Kinematics {
        let mut kin = Kinematics::new(&self.plant.model);
        let x = &self.x;
        kin.update(&self.plant.model, &self.plant.tree_state(x), true);
        kin
    }

    /// Kinetic energy of the links (with the armature's ½ μ q̇²) plus their gravitational
    /// potential energy [J]. Conserved in free flight without limits or damping.
    pub fn energy(&self) -> f64 {
        let kin = self.kinematics();
        let model = &self.plant.model;
        let mut e = 0.0;
        for k in 0..model.n_links() {
            let m = model.mass[k];
            let v = kin.com_velocity(k);
            let w = super::spatial::angular(&kin.xi[k]);
            e += 0.5 * m * v.norm_squared() + 0.5 * w.dot(&(kin.inertia_com[k] * w));
            e += m * self.plant.world.gravity * kin.com[k].z;
        }
        let dq = self.plant.layout.dq;
        for (j, mu) in model.armature.iter().enumerate() {
            e += 0.5 * mu * self.x[dq + j].powi(2);
        }
        e
    }

    /// Total linear momentum of the links [kg m/s].
    pub fn linear_momentum(&self) -> [f64; 3] {
        let kin = self.kinematics();
        let mut p = Vector3::zeros();
        for (k, m) in self.plant.model.mass.iter().enumerate() {
            p += kin.com_velocity(k) * *m;
        }
        p.into()
    }

    /// The robot's centre of mass [m].
    pub fn centre_of_mass(&self) -> [f64; 3] {
        let kin = self.kinematics();
        let mut c = Vector3::zeros();
        for (k, m) in self.plant.model.mass.iter().enumerate() {
            c += kin.com[k] * *m;
        }
        (c / self.plant.model.total_mass()).into()
    }

    /// Angular momentum about the robot's centre of mass [kg m^2/s] (armature rotors
    /// not included: eq. E.11 gives them no angular momentum of their own).
    pub fn angular_momentum_about_com(&self) -> [f64; 3] {
        let kin = self.kinematics();
        let c = Vector3::from(self.centre_of_mass());
        let mut l = Vector3::zeros();
        for (k, m) in self.plant.model.mass.iter().enumerate() {
            let w = super::spatial::angular(&kin.xi[k]);
            l += kin.inertia_com[k] * w + (kin.com[k] - c).cross(&(kin.com_velocity(k) * *m));
        }
        l.into()
    }
}

/// The first non-finite or absurd entry of a state vector, by its index.
fn first_bad(x: &[f64], bounds: &[f64]) -> Option<(usize, f64)> {
    // One pass without branches for the usual case (`|v| <= bound` is false for NaN),
    // then the search for the index: about 1 % of a step against a loop with a `match`.
    let all_fine = x
        .iter()
        .zip(bounds)
        .fold(true, |fine, (v, bound)| fine & (v.abs() <= *bound));
    if all_fine {
        return None;
    }
    let i = (0..x.len()).find(|&i| x[i].is_nan() || x[i].abs() > bounds[i])?;
    Some((i, x[i]))
}

/// The first link speed beyond [`MAX_SPEED`] (the base's is checked in the state).
fn first_bad_link(robot: &Robot, obs: &Observation) -> Option<(String, f64)> {
    let all_fine = obs.links.iter().fold(true, |fine, l| {
        l.vel
            .iter()
            .chain(&l.omega)
            .fold(fine, |f, v| f & (v.abs() <= MAX_SPEED))
    });
    if all_fine {
        return None;
    }
    for (l, link) in obs.links.iter().zip(&robot.links) {
        let name = &link.name;
        for (axis, v) in ["x", "y", "z"].iter().zip(l.vel) {
            if v.is_nan() || v.abs() > MAX_SPEED {
                return Some((format!("{name}.v{axis}"), v));
            }
        }
        for (axis, w) in ["x", "y", "z"].iter().zip(l.omega) {
            if w.is_nan() || w.abs() > MAX_SPEED {
                return Some((format!("{name}.w{axis}"), w));
            }
        }
    }
    None
}
