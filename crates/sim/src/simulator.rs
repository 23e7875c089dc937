//! The simulator: state vector, RK4 integration, joint limits, trampoline coupling,
//! divergence checks and the observation (docs/robot.md, "Dynamics", "Task and initial state").

use std::sync::Arc;

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector2, Vector3, Vector4};

use super::dynamics::{self, AbaWorkspace, Kinematics, TreeState, articulated_body};
use super::floor::FloorContact;
use super::model::Model;
use super::observe::{JointObservation, LinkObservation, Observation};
use super::planar::{self, PlanarKinematics, PlanarState, PlanarVector, PlanarWorkspace};
use super::robot::{Joint, Robot};
use super::spatial::{SpatialVector, force_at};
pub use super::state::WorldState;
use super::state::{Layout, MAX_SPEED};
use super::trampoline;
use super::world::{Ground, Trampoline, World};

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
    /// A world parameter is out of range; the message names its key.
    #[error("invalid world: {0}")]
    InvalidWorld(String),
}

/// What does not change over a run: the world, the model and the state's layout.
/// Clones of a simulator share it, so that a clone copies only the state (a copy of
/// the world and the state's names was most of a clone's allocations).
#[derive(Debug)]
struct Plant {
    world: World,
    model: Model,
    layout: Layout,
    /// The moving joints (`Robot::joints` indices), per degree of freedom.
    moving: Vec<usize>,
    /// Whether the robot keeps a planar motion planar (`planar::keeps_plane`).
    keeps_plane: bool,
    /// The floor and the robot's contact points, if the ground is a floor.
    floor: Option<FloorContact>,
    /// The state `new` set, for `reset`.
    initial: Vec<f64>,
    /// Per state entry: its bound and its name (`first_bad`).
    bounds: Vec<f64>,
    names: Vec<String>,
}

/// Storage a step works in and keeps nothing in: the derivative's buffers, RK4's
/// stage derivatives and stage state. Every entry is written before it is read, so one
/// set per thread serves every simulator of the same shape ([`with_scratch`]): a
/// simulator is only its state, a clone copies that alone, and the step's working
/// memory stays in cache whichever simulator the thread steps.
#[derive(Debug)]
struct Scratch {
    buf: Buffers,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    stage_kin: PlanarKinematics,
}

impl Scratch {
    fn new(plant: &Plant) -> Scratch {
        let model = &plant.model;
        let (links, n, len) = (model.n_links(), plant.layout.n, plant.layout.len);
        Scratch {
            buf: Buffers {
                kin: Kinematics::new(model),
                ws: dynamics::workspace(model),
                planar_ws: planar::workspace(model),
                f_ext: vec![SpatialVector::zeros(); links],
                planar_f_ext: vec![PlanarVector::zeros(); links],
                tau: vec![0.0; n],
                qdd: vec![0.0; n],
            },
            k: std::array::from_fn(|_| vec![0.0; len]),
            stage: vec![0.0; len],
            stage_kin: PlanarKinematics::new(model),
        }
    }

    /// Whether this scratch has `plant`'s sizes (every buffer's follows from these).
    fn fits(&self, plant: &Plant) -> bool {
        self.buf.f_ext.len() == plant.model.n_links()
            && self.buf.kin.ends.len() == plant.model.segments.len()
            && self.buf.tau.len() == plant.layout.n
            && self.stage.len() == plant.layout.len
    }
}

/// Robot shapes whose scratch a thread keeps at a time.
const SCRATCH_SHAPES: usize = 4;

/// Runs `f` with this thread's scratch for `plant`'s shape, made on first use; a thread
/// keeps up to [`SCRATCH_SHAPES`] of them (the oldest goes first).
fn with_scratch<R>(plant: &Plant, f: impl FnOnce(&mut Scratch) -> R) -> R {
    use std::cell::RefCell;
    thread_local! {
        static SCRATCH: RefCell<Vec<Scratch>> = const { RefCell::new(Vec::new()) };
    }
    SCRATCH.with_borrow_mut(|all| {
        let i = match all.iter().position(|s| s.fits(plant)) {
            Some(i) => i,
            None => {
                if all.len() == SCRATCH_SHAPES {
                    all.remove(0);
                }
                all.push(Scratch::new(plant));
                all.len() - 1
            }
        };
        f(&mut all[i])
    })
}

/// The derivative's buffers.
#[derive(Debug)]
struct Buffers {
    kin: Kinematics,
    ws: AbaWorkspace,
    planar_ws: PlanarWorkspace,
    f_ext: Vec<SpatialVector>,
    planar_f_ext: Vec<PlanarVector>,
    tau: Vec<f64>,
    qdd: Vec<f64>,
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
    /// The next state, its observation and its planar kinematics, kept only if the
    /// step succeeds.
    next: Vec<f64>,
    next_obs: Observation,
    next_kin: PlanarKinematics,
}

/// Checks every number of `world`; the message names the offending key.
pub fn validate(world: &World) -> Result<(), SimError> {
    fn positive(key: &str, v: f64) -> Result<(), SimError> {
        if v.is_nan() || v <= 0.0 {
            return Err(SimError::InvalidWorld(format!("`{key}` must be > 0")));
        }
        finite(key, v)
    }
    fn non_negative(key: &str, v: f64) -> Result<(), SimError> {
        if v.is_nan() || v < 0.0 {
            return Err(SimError::InvalidWorld(format!("`{key}` must be >= 0")));
        }
        finite(key, v)
    }
    fn finite(key: &str, v: f64) -> Result<(), SimError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(SimError::InvalidWorld(format!("`{key}` must be finite")))
        }
    }
    let robot = &world.robot;
    robot.validate().map_err(SimError::InvalidWorld)?;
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
                return Err(SimError::InvalidWorld(format!(
                    "link `{}`: a shape's sizes must be > 0",
                    link.name
                )));
            }
        }
    }
    for joint in &robot.joints {
        let (lo, hi) = joint.range;
        // An infinite end is allowed: that side has no limit.
        if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(SimError::InvalidWorld(format!(
                "`{}.range` must be an interval [lo, hi] with lo <= hi",
                joint.name
            )));
        }
    }
    match &world.ground {
        super::world::Ground::None => {}
        super::world::Ground::Trampoline(t) => {
            positive("trampoline.mass", t.mass)?;
            non_negative("trampoline.stiffness", t.stiffness)?;
            non_negative("trampoline.damping", t.damping)?;
            non_negative("trampoline.depth_stiffness", t.depth_stiffness)?;
            non_negative("trampoline.depth_damping", t.depth_damping)?;
        }
        super::world::Ground::Floor(f) => {
            non_negative("floor.stiffness", f.stiffness)?;
            non_negative("floor.damping", f.damping)?;
            non_negative("floor.friction", f.friction)?;
            positive("floor.slip_speed", f.slip_speed)?;
        }
    }
    finite("gravity", world.gravity)?;
    for v in world.base_position {
        finite("base_position", v)?;
    }
    positive("dt", world.dt)?;
    non_negative("duration", world.duration)?;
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
        return Err(SimError::InvalidWorld(format!(
            "`dt` ({dt} s) is larger than `duration` ({duration} s): the run would have no step"
        )));
    }
    if n > MAX_STEPS {
        return Err(SimError::InvalidWorld(format!(
            "`duration` / `dt` is {n:.3e} steps, more than the {MAX_STEPS:.0e} one run may take"
        )));
    }
    Ok(n as usize)
}

/// Torque (force) of a joint's limit spring/damper, zero inside the range
/// (docs/robot.md, "Joint limits"), plus its viscous friction.
#[inline]
pub fn limit_torque(joint: &Joint, q: f64, dq: f64) -> f64 {
    let (lo, hi) = joint.range;
    let limit = if q < lo {
        -joint.stiffness * (q - lo) - joint.damping * dq
    } else if q > hi {
        -joint.stiffness * (q - hi) - joint.damping * dq
    } else {
        0.0
    };
    if joint.friction == 0.0 {
        limit
    } else {
        limit - joint.friction * dq
    }
}

impl Simulator {
    /// Validates the world and sets the initial state (docs/robot.md, "Task and initial
    /// state"): at rest, the root's frame at `base_position` with the identity
    /// orientation, joints at their initial positions, the trampoline at z_s = 0.
    pub fn new(world: &World) -> Result<Simulator, SimError> {
        if world.mujoco.is_some() {
            return Err(SimError::InvalidWorld(
                "the world is a MuJoCo model: the built-in simulator does not run it".into(),
            ));
        }
        validate(world)?;
        let model = Model::new(&world.robot);
        let moving: Vec<usize> = (0..world.robot.joints.len())
            .filter(|&j| world.robot.joints[j].moves())
            .collect();
        let n = moving.len();
        let layout = Layout::new(model.floating, n);
        let state = WorldState {
            base_position: world.base_position,
            base_orientation: [1.0, 0.0, 0.0, 0.0],
            q: moving
                .iter()
                .map(|&j| world.robot.joints[j].initial_position())
                .collect(),
            base_velocity: [0.0; 3],
            base_angular_velocity: [0.0; 3],
            dq: vec![0.0; n],
            tramp_z: 0.0,
            tramp_vz: 0.0,
        };
        let links = model.n_links();
        let pk = PlanarKinematics::new(&model);
        let floor = match world.ground {
            Ground::Floor(f) => Some(FloorContact::new(f, &world.robot)),
            _ => None,
        };
        // The planar path drops the floor's out-of-plane parts: exact for mirrored points.
        let floor_in_plane = floor.as_ref().is_none_or(FloorContact::mirror_symmetric);
        let mut plant = Plant {
            world: world.clone(),
            keeps_plane: planar::keeps_plane(&model) && floor_in_plane,
            floor,
            model,
            layout,
            bounds: layout.bounds(),
            names: layout.names(&world.robot, &moving),
            moving,
            initial: Vec::new(),
        };
        // The initial state, normalised and checked as `set_state` does it.
        plant.initial = plant.state_vector(&state)?;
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
            next: vec![0.0; layout.len],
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
            ..
        } = self;
        let plant = &**plant;
        let next_planar = with_scratch(plant, |scratch| {
            let Scratch {
                buf,
                k,
                stage,
                stage_kin,
            } = scratch;
            let [k1, k2, k3, k4] = k;
            let offsets = [(h / 2.0), (h / 2.0), h];
            if *x_planar {
                // x is planar, so every stage is: the planar derivatives' out-of-plane
                // parts are exactly zero. The stages start from x's kinematics.
                plant.planar_derivative_at(buf, x, x_kin, torques, k1);
                let mut previous: &Vec<f64> = k1;
                for (kk, &dt) in [&mut *k2, &mut *k3, &mut *k4].into_iter().zip(&offsets) {
                    for ((s, xi), ki) in stage.iter_mut().zip(x.iter()).zip(previous.iter()) {
                        *s = xi + ki * dt;
                    }
                    stage_kin.near(&plant.model, &plant.planar_state(stage), x_kin);
                    plant.planar_derivative_at(buf, stage, stage_kin, torques, kk);
                    previous = kk;
                }
            } else {
                plant.spatial_derivative(buf, x, torques, k1);
                let mut previous: &Vec<f64> = k1;
                for (kk, &dt) in [&mut *k2, &mut *k3, &mut *k4].into_iter().zip(&offsets) {
                    for ((s, xi), ki) in stage.iter_mut().zip(x.iter()).zip(previous.iter()) {
                        *s = xi + ki * dt;
                    }
                    plant.spatial_derivative(buf, stage, torques, kk);
                    previous = kk;
                }
            }
            let h6 = h / 6.0;
            let k23 = k2.iter().zip(k3.iter());
            for ((((n, x), a), (b, c)), d) in next
                .iter_mut()
                .zip(x.iter())
                .zip(k1.iter())
                .zip(k23)
                .zip(k4.iter())
            {
                *n = x + (a + (b + c) * 2.0 + d) * h6;
            }
            if let Some((_, quat, _, _)) = plant.layout.base {
                let n = quat_norm(next, quat);
                for v in &mut next[quat..quat + 4] {
                    *v /= n;
                }
            }
            if let Some((i, value)) = first_bad(next, &plant.bounds) {
                return Err(SimError::Diverged {
                    time,
                    quantity: plant.names[i].clone(),
                    value,
                });
            }
            Ok(plant.observe(
                &mut buf.kin,
                next,
                torques,
                *planar_path,
                next_obs,
                next_kin,
            ))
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

/// The norm of the quaternion at `at` in `x`.
#[inline]
fn quat_norm(x: &[f64], at: usize) -> f64 {
    Vector4::new(x[at], x[at + 1], x[at + 2], x[at + 3]).norm()
}

impl Plant {
    /// `state` as a state vector: the quaternion normalised, every number checked (see
    /// [`Simulator::set_state`]).
    fn state_vector(&self, state: &WorldState) -> Result<Vec<f64>, SimError> {
        let layout = self.layout;
        if state.q.len() != layout.n || state.dq.len() != layout.n {
            return Err(SimError::InvalidWorld(format!(
                "the state needs {} joint positions and rates",
                layout.n
            )));
        }
        let mut x = vec![0.0; layout.len];
        layout.write(state, &mut x);
        if self.world.trampoline().is_none() {
            x[layout.tramp_z] = 0.0;
            x[layout.tramp_vz] = 0.0;
        }
        if let Some((i, value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let quantity = &self.names[i];
            return Err(SimError::InvalidWorld(format!(
                "state `{quantity}` must be finite, got {value}"
            )));
        }
        if let Some((_, quat, _, _)) = layout.base {
            let n = quat_norm(&x, quat);
            if n == 0.0 {
                return Err(SimError::InvalidWorld(
                    "state orientation must be a non-zero quaternion".into(),
                ));
            }
            for v in &mut x[quat..quat + 4] {
                *v /= n;
            }
        }
        Ok(x)
    }

    #[inline]
    fn tree_state<'a>(&self, x: &'a [f64]) -> TreeState<'a> {
        let l = &self.layout;
        let (q, dq) = (&x[l.q..l.q + l.n], &x[l.dq..l.dq + l.n]);
        match l.base {
            Some((pos, quat, vel, omega)) => {
                let unit = UnitQuaternion::from_quaternion(Quaternion::new(
                    x[quat],
                    x[quat + 1],
                    x[quat + 2],
                    x[quat + 3],
                ));
                let base_rotation: Matrix3<f64> = unit.to_rotation_matrix().into_inner();
                TreeState {
                    base_position: Vector3::new(x[pos], x[pos + 1], x[pos + 2]),
                    base_rotation,
                    q,
                    base_velocity: Vector3::new(x[vel], x[vel + 1], x[vel + 2]),
                    base_omega: Vector3::new(x[omega], x[omega + 1], x[omega + 2]),
                    dq,
                }
            }
            None => TreeState {
                base_position: Vector3::from(self.world.base_position),
                base_rotation: Matrix3::identity(),
                q,
                base_velocity: Vector3::zeros(),
                base_omega: Vector3::zeros(),
                dq,
            },
        }
    }

    /// The planar tree of a planar state `x` (see [`Plant::is_planar`]).
    #[inline]
    fn planar_state<'a>(&self, x: &'a [f64]) -> PlanarState<'a> {
        let l = &self.layout;
        let (q, dq) = (&x[l.q..l.q + l.n], &x[l.dq..l.dq + l.n]);
        match l.base {
            Some((pos, quat, vel, omega)) => {
                // The unit quaternion (w, 0, y, 0) is a pitch θ with cos θ = 1 - 2y²,
                // sin θ = 2wy.
                let n = (x[quat] * x[quat] + x[quat + 2] * x[quat + 2]).sqrt();
                let (qw, qy) = (x[quat] / n, x[quat + 2] / n);
                PlanarState {
                    base_position: Vector2::new(x[pos], x[pos + 2]),
                    base_pitch: (1.0 - 2.0 * qy * qy, 2.0 * qw * qy),
                    q,
                    base_velocity: Vector2::new(x[vel], x[vel + 2]),
                    base_omega: x[omega + 1],
                    dq,
                }
            }
            None => {
                let p = &self.world.base_position;
                PlanarState {
                    base_position: Vector2::new(p[0], p[2]),
                    base_pitch: (1.0, 0.0),
                    q,
                    base_velocity: Vector2::zeros(),
                    base_omega: 0.0,
                    dq,
                }
            }
        }
    }

    /// Whether `x` lies exactly in the x-z plane: no y position or speed, and a base
    /// orientation and angular velocity about y only (a fixed base must sit at y = 0).
    #[inline]
    fn is_planar(&self, x: &[f64]) -> bool {
        self.keeps_plane
            && match self.layout.base {
                Some((pos, quat, vel, omega)) => {
                    x[pos + 1] == 0.0
                        && x[quat + 1] == 0.0
                        && x[quat + 3] == 0.0
                        && x[vel + 1] == 0.0
                        && x[omega] == 0.0
                        && x[omega + 2] == 0.0
                }
                None => self.world.base_position[1] == 0.0,
            }
    }

    /// The commanded torques plus each joint's limit torque, into `tau`.
    #[inline]
    fn with_limits(&self, torques: &[f64], q: &[f64], dq: &[f64], tau: &mut [f64]) {
        for (d, t) in tau.iter_mut().enumerate() {
            let joint = &self.world.robot.joints[self.moving[d]];
            *t = torques[d] + limit_torque(joint, q[d], dq[d]);
        }
    }

    /// The surface's acceleration for a total vertical reaction `f_z` on the robot
    /// (eq. E.19, weight taken by the preload).
    #[inline]
    fn surface_acceleration(tramp: &Trampoline, zs: f64, vzs: f64, f_z: f64) -> f64 {
        // M_f z̈_s = -K_f z_s - D_f ż_s - F_z
        (-tramp.stiffness * zs - tramp.damping * vzs - f_z) / tramp.mass
    }

    /// ẋ = f(x, u) for a state in the x-z plane whose kinematics are `kin`: the same
    /// equations as [`Self::spatial_derivative`] on the plane's components (`planar`).
    /// The out-of-plane derivatives are exactly zero, so RK4 keeps a planar state planar.
    #[inline]
    fn planar_derivative_at(
        &self,
        buf: &mut Buffers,
        x: &[f64],
        kin: &PlanarKinematics,
        torques: &[f64],
        dx: &mut [f64],
    ) {
        let l = &self.layout;
        let model = &self.model;
        let f_ext = &mut buf.planar_f_ext;
        for (k, f) in f_ext.iter_mut().enumerate() {
            let weight = Vector2::new(0.0, -self.world.gravity * model.mass[k]);
            *f = planar::force_at(&weight, &kin.com[k]);
        }
        let (zs, vzs) = (x[l.tramp_z], x[l.tramp_vz]);
        let mut tramp_acc = 0.0;
        if let Some(tramp) = self.world.trampoline() {
            let mut f_z = 0.0;
            for (seg, (a, b)) in model.segments.iter().zip(&kin.ends) {
                let k = seg.link;
                if let Some(r) = planar::reaction(tramp, seg.diameter, a, b, &kin.xi[k], zs, vzs) {
                    f_ext[k] += r;
                    f_z += r[1];
                }
            }
            tramp_acc = Self::surface_acceleration(tramp, zs, vzs, f_z);
        }
        if let Some(floor) = &self.floor {
            floor.add_planar_forces(kin, f_ext);
        }
        let (q, dq) = (&x[l.q..l.q + l.n], &x[l.dq..l.dq + l.n]);
        self.with_limits(torques, q, dq, &mut buf.tau);
        let Some(base) = planar::articulated_body(
            model,
            kin,
            &mut buf.planar_ws,
            dq,
            &buf.tau,
            f_ext,
            &mut buf.qdd,
        ) else {
            dx.fill(f64::NAN);
            return;
        };
        if let Some((pos, quat, vel, omega)) = l.base {
            let (position, velocity, w) = (
                kin.origin[0],
                Vector2::new(x[vel], x[vel + 2]),
                x[omega + 1],
            );
            let dw = base[2];
            // a = v̇_o + ω̇ × p + ω × v in the plane, for the root frame's origin p.
            dx[vel] = base[0] + dw * position.y + w * velocity.y;
            dx[vel + 2] = base[1] - dw * position.x - w * velocity.x;
            dx[omega + 1] = dw;
            // q̇ = ½ (0, ω) ⊗ q (ω × q_v = 0 for two y vectors).
            dx[quat] = -0.5 * w * x[quat + 2];
            dx[quat + 2] = 0.5 * w * x[quat];
            dx[pos] = velocity.x;
            dx[pos + 2] = velocity.y;
            // The out-of-plane parts, and with them every entry of dx, written without a
            // `memset` call per derivative.
            for i in [pos + 1, quat + 1, quat + 3, vel + 1, omega, omega + 2] {
                dx[i] = 0.0;
            }
        }
        for j in 0..l.n {
            dx[l.q + j] = dq[j];
            dx[l.dq + j] = buf.qdd[j];
        }
        dx[l.tramp_z] = vzs;
        dx[l.tramp_vz] = tramp_acc;
    }

    /// ẋ = f(x, u) in full 3-D: the ODE the RK4 step integrates when the state is not
    /// planar (or the planar path is off).
    #[inline]
    fn spatial_derivative(&self, buf: &mut Buffers, x: &[f64], torques: &[f64], dx: &mut [f64]) {
        let l = &self.layout;
        let model = &self.model;
        let cs = self.tree_state(x);
        buf.kin.update(model, &cs, true);
        let kin = &buf.kin;
        let gravity = Vector3::new(0.0, 0.0, -self.world.gravity);
        let f_ext = &mut buf.f_ext;
        for (k, f) in f_ext.iter_mut().enumerate() {
            *f = force_at(&(gravity * model.mass[k]), &kin.com[k]);
        }
        let (zs, vzs) = (x[l.tramp_z], x[l.tramp_vz]);
        let mut tramp_acc = 0.0;
        if let Some(tramp) = self.world.trampoline() {
            let mut f_z = 0.0;
            for (seg, (a, b)) in model.segments.iter().zip(&kin.ends) {
                let k = seg.link;
                if let Some(r) =
                    trampoline::reaction(tramp, seg.diameter, a, b, &kin.xi[k], zs, vzs)
                {
                    f_ext[k] += r;
                    f_z += r[2];
                }
            }
            tramp_acc = Self::surface_acceleration(tramp, zs, vzs, f_z);
        }
        if let Some(floor) = &self.floor {
            floor.add_forces(kin, f_ext);
        }
        self.with_limits(torques, cs.q, cs.dq, &mut buf.tau);
        dx.fill(0.0);
        let Some(acc) = articulated_body(
            model,
            kin,
            &mut buf.ws,
            cs.dq,
            &buf.tau,
            f_ext,
            &mut buf.qdd,
        ) else {
            dx.fill(f64::NAN);
            return;
        };
        if let Some((pos, quat, vel, omega)) = l.base {
            let w = cs.base_omega;
            let dw = super::spatial::angular(&acc);
            let dvo = super::spatial::linear(&acc);
            // Classical acceleration of the root frame's origin from the spatial one.
            let a_c = dvo + dw.cross(&cs.base_position) + w.cross(&cs.base_velocity);
            // q̇ = ½ (0, ω) ⊗ q with ω in world axes.
            let (qw, qv) = (x[quat], Vector3::new(x[quat + 1], x[quat + 2], x[quat + 3]));
            let dqv = (w * qw + w.cross(&qv)) * 0.5;
            dx[pos..pos + 3].copy_from_slice(cs.base_velocity.as_slice());
            dx[quat] = -0.5 * w.dot(&qv);
            dx[quat + 1..quat + 4].copy_from_slice(dqv.as_slice());
            dx[vel..vel + 3].copy_from_slice(a_c.as_slice());
            dx[omega..omega + 3].copy_from_slice(dw.as_slice());
        }
        for j in 0..l.n {
            dx[l.q + j] = cs.dq[j];
            dx[l.dq + j] = buf.qdd[j];
        }
        dx[l.tramp_z] = vzs;
        dx[l.tramp_vz] = tramp_acc;
    }

    /// The observation of state `x` into `obs` (time not set), with `torques` as the
    /// joints' `u`; returns whether `x` takes the planar path, whose kinematics are then
    /// in `pk`.
    fn observe(
        &self,
        kin: &mut Kinematics,
        x: &[f64],
        torques: &[f64],
        planar_path: bool,
        obs: &mut Observation,
        pk: &mut PlanarKinematics,
    ) -> bool {
        let l = &self.layout;
        let model = &self.model;
        let zs = x[l.tramp_z];
        obs.tramp_z = zs;
        obs.tramp_vz = x[l.tramp_vz];
        let planar = planar_path && self.is_planar(x);
        // The lowest and highest z of each cylinder's axis.
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        obs.contact.fill(false);
        let tramp = self.world.trampoline().is_some();
        let mut ends = |k: usize, a: f64, b: f64| {
            let (low, high) = (a.min(b), a.max(b));
            lowest = lowest.min(low);
            highest = highest.max(high);
            obs.contact[k] |= tramp && low < zs;
        };
        if planar {
            pk.update(model, &self.planar_state(x));
            for (seg, (a, b)) in model.segments.iter().zip(&pk.ends) {
                ends(seg.link, a.y, b.y);
            }
            if let Some(floor) = &self.floor {
                floor.touching_planar(pk, &mut obs.contact);
            }
            for (k, link) in obs.links.iter_mut().enumerate() {
                let ((c, s), com, xi) = (pk.pitch[k], pk.com[k], pk.xi[k]);
                *link = LinkObservation {
                    pos: [com.x, 0.0, com.y],
                    // v_o + ω × c in the plane.
                    vel: [xi[0] + xi[2] * com.y, 0.0, xi[1] - xi[2] * com.x],
                    omega: [0.0, xi[2], 0.0],
                    rot: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
                };
            }
        } else {
            kin.update(model, &self.tree_state(x), false);
            for (seg, (a, b)) in model.segments.iter().zip(&kin.ends) {
                ends(seg.link, a.z, b.z);
            }
            if let Some(floor) = &self.floor {
                floor.touching(kin, &mut obs.contact);
            }
            for (k, link) in obs.links.iter_mut().enumerate() {
                let r = &kin.rot[k];
                *link = LinkObservation {
                    pos: kin.com[k].into(),
                    vel: kin.com_velocity(k).into(),
                    omega: super::spatial::angular(&kin.xi[k]).into(),
                    rot: [
                        [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                        [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                        [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
                    ],
                };
            }
        }
        // A link without cylinders counts by its centre of mass (the hopper's lie between
        // its axis' ends, so they change nothing there).
        for link in &obs.links {
            lowest = lowest.min(link.pos[2]);
            highest = highest.max(link.pos[2]);
        }
        for (j, joint) in obs.joints.iter_mut().enumerate() {
            *joint = JointObservation {
                q: x[l.q + j],
                dq: x[l.dq + j],
                u: torques[j],
            };
        }
        obs.height = lowest;
        obs.top = highest;
        obs.clearance = lowest - zs;
        obs.fill_whole_body(model);
        planar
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
