//! The simulator: state vector, RK4 integration, joint limits, trampoline coupling,
//! divergence checks and the observation (docs/robot.md, "Dynamics", "Task and initial state").

use nalgebra::{Matrix3, Quaternion, SVector, UnitQuaternion, Vector2, Vector3};

use super::dynamics::{ChainState, Kinematics, Model, articulated_body};
use super::observe::{JointObservation, LinkObservation, Observation};
use super::planar::{self, PlanarKinematics, PlanarState, PlanarVector};
use super::spatial::{SpatialVector, force_at};
use super::trampoline;
use super::world::{JointParams, N_JOINTS, N_LINKS, Trampoline, World};

/// Length of the RK4 state vector: base position (3), unit quaternion (4), joint angles
/// (3), base linear velocity (3) and angular velocity (3), joint rates (3), z_s, ż_s.
const N_STATE: usize = 21;
type StateVector = SVector<f64, N_STATE>;

// Offsets into the state vector.
const POS: usize = 0;
const QUAT: usize = 3;
const Q: usize = 7;
const VEL: usize = 10;
const OMEGA: usize = 13;
const DQ: usize = 16;
const TRAMP_Z: usize = 19;
const TRAMP_VZ: usize = 20;

/// Speeds (m/s, rad/s) beyond which a run is declared diverged.
const MAX_SPEED: f64 = 1e3;
/// Distance from the origin (m) beyond which a run is declared diverged.
const MAX_DISTANCE: f64 = 1e6;

/// Why a simulation cannot start or cannot go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state became non-finite or absurd; `quantity` is a state name such as `L0.vz`.
    #[error("simulation diverged in the step to {time:.3} s: `{quantity}` became {value}")]
    Diverged {
        time: f64,
        quantity: String,
        value: f64,
    },
    /// A world parameter is out of range; the message names its key.
    #[error("invalid world: {0}")]
    InvalidWorld(String),
}

/// The full dynamic state, in the integrator's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldState {
    /// L0's centre of mass, world frame [m].
    pub base_position: [f64; 3],
    /// L0's orientation as a quaternion `[w, x, y, z]` (normalised when set).
    pub base_orientation: [f64; 4],
    /// Joint angles q_1..q_3 [rad].
    pub q: [f64; N_JOINTS],
    /// L0's centre-of-mass velocity, world frame [m/s].
    pub base_velocity: [f64; 3],
    /// L0's angular velocity, world frame [rad/s].
    pub base_angular_velocity: [f64; 3],
    /// Joint rates [rad/s].
    pub dq: [f64; N_JOINTS],
    /// Trampoline surface height z_s [m] and speed [m/s].
    pub tramp_z: f64,
    pub tramp_vz: f64,
}

impl WorldState {
    fn to_vector(self) -> StateVector {
        let mut x = StateVector::zeros();
        let parts: [(usize, &[f64]); 6] = [
            (POS, &self.base_position),
            (QUAT, &self.base_orientation),
            (Q, &self.q),
            (VEL, &self.base_velocity),
            (OMEGA, &self.base_angular_velocity),
            (DQ, &self.dq),
        ];
        for (at, values) in parts {
            for (i, v) in values.iter().enumerate() {
                x[at + i] = *v;
            }
        }
        x[TRAMP_Z] = self.tramp_z;
        x[TRAMP_VZ] = self.tramp_vz;
        x
    }

    fn from_vector(x: &StateVector) -> WorldState {
        let three = |at: usize| [x[at], x[at + 1], x[at + 2]];
        WorldState {
            base_position: three(POS),
            base_orientation: [x[QUAT], x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]],
            q: three(Q),
            base_velocity: three(VEL),
            base_angular_velocity: three(OMEGA),
            dq: three(DQ),
            tramp_z: x[TRAMP_Z],
            tramp_vz: x[TRAMP_VZ],
        }
    }
}

/// The built-in world's simulator: one RK4 step of `world.dt` at a time.
#[derive(Clone, Debug)]
pub struct Simulator {
    world: World,
    model: Model,
    /// The state `new` set, for `reset`.
    initial: StateVector,
    x: StateVector,
    steps: u64,
    torques: [f64; N_JOINTS],
    obs: Observation,
    /// The planar kinematics of `x` when it takes the planar path: the observation
    /// computes them, and the next step's first RK4 stage reuses them.
    kinematics: Option<PlanarKinematics>,
    /// Whether a state in the x-z plane takes the planar path (`planar`).
    planar_path: bool,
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
    for (k, link) in world.robot.links.iter().enumerate() {
        positive(&format!("L{k}.mass"), link.mass)?;
        positive(&format!("L{k}.length"), link.length)?;
        positive(&format!("L{k}.diameter"), link.diameter)?;
    }
    for (j, joint) in world.robot.joints.iter().enumerate() {
        let name = format!("J{}", j + 1);
        let (lo, hi) = joint.range;
        // An infinite end is allowed: that side has no limit.
        if lo.is_nan() || hi.is_nan() || lo > hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(SimError::InvalidWorld(format!(
                "`{name}.range` must be an interval [lo, hi] with lo <= hi"
            )));
        }
        non_negative(&format!("{name}.stiffness"), joint.stiffness)?;
        non_negative(&format!("{name}.damping"), joint.damping)?;
        non_negative(&format!("{name}.armature"), joint.armature)?;
        finite(&format!("{name}.q0"), joint.initial_angle())?;
    }
    if let Some(t) = &world.trampoline {
        positive("trampoline.mass", t.mass)?;
        non_negative("trampoline.stiffness", t.stiffness)?;
        non_negative("trampoline.damping", t.damping)?;
        non_negative("trampoline.depth_stiffness", t.depth_stiffness)?;
        non_negative("trampoline.depth_damping", t.depth_damping)?;
    }
    finite("gravity", world.gravity)?;
    finite("drop_height", world.drop_height)?;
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
    let n = (world.duration / world.dt).round();
    if world.dt > world.duration {
        return Err(SimError::InvalidWorld(format!(
            "`dt` ({} s) is larger than `duration` ({} s): the run would have no step",
            world.dt, world.duration
        )));
    }
    if n > MAX_STEPS {
        return Err(SimError::InvalidWorld(format!(
            "`duration` / `dt` is {n:.3e} steps, more than the {MAX_STEPS:.0e} one run may take"
        )));
    }
    Ok(n as usize)
}

/// Torque of J_j's limit spring/damper: zero inside the range (docs/robot.md, "Joint limits").
#[inline]
pub fn limit_torque(joint: &JointParams, q: f64, dq: f64) -> f64 {
    let (lo, hi) = joint.range;
    if q < lo {
        -joint.stiffness * (q - lo) - joint.damping * dq
    } else if q > hi {
        -joint.stiffness * (q - hi) - joint.damping * dq
    } else {
        0.0
    }
}

impl Simulator {
    /// Validates the world and sets the initial state of docs/robot.md, "Task and initial
    /// state": at rest, base upright, joints at their initial angles, the top of L0 at
    /// `drop_height` above the unloaded surface z_s = 0.
    pub fn new(world: &World) -> Result<Simulator, SimError> {
        validate(world)?;
        let half = world.robot.links[0].length / 2.0;
        let state = WorldState {
            base_position: [0.0, 0.0, world.drop_height - half],
            base_orientation: [1.0, 0.0, 0.0, 0.0],
            q: world.robot.joints.map(|j| j.initial_angle()),
            base_velocity: [0.0; 3],
            base_angular_velocity: [0.0; 3],
            dq: [0.0; N_JOINTS],
            tramp_z: 0.0,
            tramp_vz: 0.0,
        };
        let mut sim = Simulator {
            world: *world,
            model: Model::new(&world.robot),
            initial: StateVector::zeros(),
            x: StateVector::zeros(),
            steps: 0,
            torques: [0.0; N_JOINTS],
            obs: Observation::default(),
            kinematics: None,
            planar_path: true,
        };
        sim.set_state(&state)?;
        sim.initial = sim.x;
        Ok(sim)
    }

    /// Back to the state `new` set, at time 0 with no torque applied yet (cheaper than a
    /// new simulator: the world is not validated again).
    pub fn reset(&mut self) {
        self.steps = 0;
        self.torques = [0.0; N_JOINTS];
        self.x = self.initial;
        (self.obs, self.kinematics) = self.observe(&self.initial);
    }

    /// Simulated time [s]: the number of steps times `dt`.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.world.dt
    }

    /// The observed state at `time()`; `joints[i].u` is the torque applied over the last
    /// step (0 before the first step).
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// The world this simulator runs.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Whether states lying exactly in the x-z plane are integrated by the planar
    /// fast path (the default; `planar`). Both paths implement the same equations; the
    /// switch exists so that tests and benchmarks can compare them.
    pub fn set_planar_path(&mut self, on: bool) {
        self.planar_path = on;
        (self.obs, self.kinematics) = self.observe(&self.x);
    }

    /// The robot's mass properties.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The current dynamic state.
    pub fn state(&self) -> WorldState {
        WorldState::from_vector(&self.x)
    }

    /// Replaces the dynamic state (time is kept); the quaternion is normalised. Errors if
    /// a number is not finite or the quaternion is zero. Without a trampoline, z_s and
    /// ż_s are forced to 0.
    pub fn set_state(&mut self, state: &WorldState) -> Result<(), SimError> {
        let mut x = state.to_vector();
        if self.world.trampoline.is_none() {
            x[TRAMP_Z] = 0.0;
            x[TRAMP_VZ] = 0.0;
        }
        if let Some((i, value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let quantity = STATE_NAMES[i];
            return Err(SimError::InvalidWorld(format!(
                "state `{quantity}` must be finite, got {value}"
            )));
        }
        let n = x.fixed_rows::<4>(QUAT).norm();
        if n == 0.0 {
            return Err(SimError::InvalidWorld(
                "state orientation must be a non-zero quaternion".into(),
            ));
        }
        x.fixed_rows_mut::<4>(QUAT).unscale_mut(n);
        self.x = x;
        (self.obs, self.kinematics) = self.observe(&x);
        Ok(())
    }

    /// One RK4 step of `world.dt` with the joint torques (J1..J3) held over the step.
    /// On divergence the state is left as it was before the step.
    pub fn step(&mut self, torques: [f64; N_JOINTS]) -> Result<(), SimError> {
        let h = self.world.dt;
        let x = self.x;
        let (k1, k2, k3, k4) = if let Some(kin) = &self.kinematics {
            // x is planar, so every stage is: the planar derivatives' out-of-plane parts
            // are exactly zero. The stages start from x's kinematics.
            let stage = |xs: &StateVector| {
                let near = PlanarKinematics::near(&self.model, &planar_state(xs), kin);
                self.planar_derivative_at(xs, &near, &torques)
            };
            let k1 = self.planar_derivative_at(&x, kin, &torques);
            let k2 = stage(&(x + k1 * (h / 2.0)));
            let k3 = stage(&(x + k2 * (h / 2.0)));
            let k4 = stage(&(x + k3 * h));
            (k1, k2, k3, k4)
        } else {
            let k1 = self.spatial_derivative(&x, &torques);
            let k2 = self.spatial_derivative(&(x + k1 * (h / 2.0)), &torques);
            let k3 = self.spatial_derivative(&(x + k2 * (h / 2.0)), &torques);
            let k4 = self.spatial_derivative(&(x + k3 * h), &torques);
            (k1, k2, k3, k4)
        };
        let mut next = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        let n = next.fixed_rows::<4>(QUAT).norm();
        next.fixed_rows_mut::<4>(QUAT).unscale_mut(n);
        let time = (self.steps + 1) as f64 * h;
        if let Some((quantity, value)) = first_bad(&next) {
            return Err(SimError::Diverged {
                time,
                quantity: quantity.into(),
                value,
            });
        }
        let prev_torques = self.torques;
        self.torques = torques;
        let (obs, kinematics) = self.observe(&next);
        if let Some((quantity, value)) = first_bad_link(&obs) {
            self.torques = prev_torques;
            return Err(SimError::Diverged {
                time,
                quantity,
                value,
            });
        }
        self.x = next;
        self.steps += 1;
        self.obs = obs;
        self.obs.t = time;
        self.kinematics = kinematics;
        Ok(())
    }

    /// Kinetic energy of the links (with the armature's ½ μ q̇²) plus their gravitational
    /// potential energy [J]. Conserved in free flight without limits or damping.
    pub fn energy(&self) -> f64 {
        let kin = self.kinematics(&self.x);
        let mut e = 0.0;
        for k in 0..N_LINKS {
            let m = self.model.mass[k];
            let v = kin.com_velocity(k);
            let w = super::spatial::angular(&kin.xi[k]);
            e += 0.5 * m * v.norm_squared() + 0.5 * w.dot(&(kin.inertia_com[k] * w));
            e += m * self.world.gravity * kin.com[k].z;
        }
        for j in 0..N_JOINTS {
            e += 0.5 * self.model.armature[j] * self.x[DQ + j].powi(2);
        }
        e
    }

    /// Total linear momentum of the links [kg m/s].
    pub fn linear_momentum(&self) -> [f64; 3] {
        let kin = self.kinematics(&self.x);
        let mut p = Vector3::zeros();
        for k in 0..N_LINKS {
            p += kin.com_velocity(k) * self.model.mass[k];
        }
        p.into()
    }

    /// The robot's centre of mass [m].
    pub fn centre_of_mass(&self) -> [f64; 3] {
        let kin = self.kinematics(&self.x);
        let mut c = Vector3::zeros();
        for k in 0..N_LINKS {
            c += kin.com[k] * self.model.mass[k];
        }
        (c / self.model.total_mass()).into()
    }

    /// Angular momentum about the robot's centre of mass [kg m^2/s] (armature rotors
    /// not included: eq. E.11 gives them no angular momentum of their own).
    pub fn angular_momentum_about_com(&self) -> [f64; 3] {
        let kin = self.kinematics(&self.x);
        let c = Vector3::from(self.centre_of_mass());
        let mut l = Vector3::zeros();
        for k in 0..N_LINKS {
            let w = super::spatial::angular(&kin.xi[k]);
            l += kin.inertia_com[k] * w
                + (kin.com[k] - c).cross(&(kin.com_velocity(k) * self.model.mass[k]));
        }
        l.into()
    }

    #[inline]
    fn chain_state(x: &StateVector) -> ChainState {
        let quat = UnitQuaternion::from_quaternion(Quaternion::new(
            x[QUAT],
            x[QUAT + 1],
            x[QUAT + 2],
            x[QUAT + 3],
        ));
        let base_rotation: Matrix3<f64> = quat.to_rotation_matrix().into_inner();
        ChainState {
            base_position: x.fixed_rows::<3>(POS).into(),
            base_rotation,
            q: [x[Q], x[Q + 1], x[Q + 2]],
            base_velocity: x.fixed_rows::<3>(VEL).into(),
            base_omega: x.fixed_rows::<3>(OMEGA).into(),
            dq: [x[DQ], x[DQ + 1], x[DQ + 2]],
        }
    }

    #[inline]
    fn kinematics(&self, x: &StateVector) -> Kinematics {
        Kinematics::new(&self.model, &Self::chain_state(x))
    }

    /// ẋ = f(x, u) for a state in the x-z plane whose kinematics are `kin`: the same
    /// equations as [`Self::spatial_derivative`] on the plane's components (`planar`).
    /// The out-of-plane derivatives are exactly zero, so RK4 keeps a planar state planar.
    #[inline]
    fn planar_derivative_at(
        &self,
        x: &StateVector,
        kin: &PlanarKinematics,
        torques: &[f64; N_JOINTS],
    ) -> StateVector {
        let (position, velocity, w) = (kin.com[0], Vector2::new(x[VEL], x[VEL + 2]), x[OMEGA + 1]);
        let (q, dq) = ([x[Q], x[Q + 1], x[Q + 2]], [x[DQ], x[DQ + 1], x[DQ + 2]]);
        let mut f_ext = [PlanarVector::zeros(); N_LINKS];
        for (k, f) in f_ext.iter_mut().enumerate() {
            let weight = Vector2::new(0.0, -self.world.gravity * self.model.mass[k]);
            *f = planar::force_at(&weight, &kin.com[k]);
        }
        let (zs, vzs) = (x[TRAMP_Z], x[TRAMP_VZ]);
        let tramp_acc = self.add_trampoline(&mut f_ext, zs, vzs, |tramp, k| {
            let d = self.model.diameter[k];
            planar::reaction(tramp, d, &kin.top[k], &kin.bottom[k], &kin.xi[k], zs, vzs)
                .map(|r| (r, r[1]))
        });
        let tau = self.with_limits(torques, &q, &dq);
        let mut dx = StateVector::zeros();
        let Some((base, qdd)) = planar::articulated_body(&self.model, kin, &dq, &tau, &f_ext)
        else {
            dx.fill(f64::NAN);
            return dx;
        };
        let dw = base[2];
        // a_c = v̇_o + ω̇ × p + ω × v in the plane.
        dx[VEL] = base[0] + dw * position.y + w * velocity.y;
        dx[VEL + 2] = base[1] - dw * position.x - w * velocity.x;
        dx[OMEGA + 1] = dw;
        // q̇ = ½ (0, ω) ⊗ q (ω × q_v = 0 for two y vectors).
        dx[QUAT] = -0.5 * w * x[QUAT + 2];
        dx[QUAT + 2] = 0.5 * w * x[QUAT];
        dx[POS] = velocity.x;
        dx[POS + 2] = velocity.y;
        for j in 0..N_JOINTS {
            dx[Q + j] = dq[j];
            dx[DQ + j] = qdd[j];
        }
        dx[TRAMP_Z] = vzs;
        dx[TRAMP_VZ] = tramp_acc;
        dx
    }

    /// Adds the trampoline's reaction on each link to `f_ext` (`reaction` gives a link's
    /// force and its vertical component) and returns the surface's acceleration; 0 and
    /// nothing added without a trampoline.
    #[inline]
    fn add_trampoline<V: Copy + std::ops::AddAssign>(
        &self,
        f_ext: &mut [V; N_LINKS],
        zs: f64,
        vzs: f64,
        reaction: impl Fn(&Trampoline, usize) -> Option<(V, f64)>,
    ) -> f64 {
        let Some(tramp) = &self.world.trampoline else {
            return 0.0;
        };
        let mut f_z = 0.0;
        for (k, f) in f_ext.iter_mut().enumerate() {
            if let Some((r, vertical)) = reaction(tramp, k) {
                *f += r;
                f_z += vertical;
            }
        }
        // M_f z̈_s = -K_f z_s - D_f ż_s - F_z (eq. E.19, weight taken by the preload).
        (-tramp.stiffness * zs - tramp.damping * vzs - f_z) / tramp.mass
    }

    /// The commanded torques plus each joint's limit torque.
    #[inline]
    fn with_limits(
        &self,
        torques: &[f64; N_JOINTS],
        q: &[f64; N_JOINTS],
        dq: &[f64; N_JOINTS],
    ) -> [f64; N_JOINTS] {
        let mut tau = *torques;
        for (j, t) in tau.iter_mut().enumerate() {
            *t += limit_torque(&self.world.robot.joints[j], q[j], dq[j]);
        }
        tau
    }

    /// ẋ = f(x, u) in full 3-D: the ODE the RK4 step integrates when the state is not
    /// planar (or the planar path is off).
    #[inline]
    fn spatial_derivative(&self, x: &StateVector, torques: &[f64; N_JOINTS]) -> StateVector {
        let cs = Self::chain_state(x);
        let kin = Kinematics::new(&self.model, &cs);
        let gravity = Vector3::new(0.0, 0.0, -self.world.gravity);
        let mut f_ext = [SpatialVector::zeros(); N_LINKS];
        for (k, f) in f_ext.iter_mut().enumerate() {
            *f = force_at(&(gravity * self.model.mass[k]), &kin.com[k]);
        }
        let (zs, vzs) = (x[TRAMP_Z], x[TRAMP_VZ]);
        let tramp_acc = self.add_trampoline(&mut f_ext, zs, vzs, |tramp, k| {
            let d = self.model.diameter[k];
            trampoline::reaction(tramp, d, &kin.top[k], &kin.bottom[k], &kin.xi[k], zs, vzs)
                .map(|r| (r, r[2]))
        });
        let tau = self.with_limits(torques, &cs.q, &cs.dq);
        let mut dx = StateVector::zeros();
        let Some(acc) = articulated_body(&self.model, &kin, &cs.dq, &tau, &f_ext) else {
            dx.fill(f64::NAN);
            return dx;
        };
        let w = cs.base_omega;
        let dw = super::spatial::angular(&acc.base);
        let dvo = super::spatial::linear(&acc.base);
        // Classical acceleration of L0's centre of mass from the spatial one.
        let a_c = dvo + dw.cross(&cs.base_position) + w.cross(&cs.base_velocity);
        // q̇ = ½ (0, ω) ⊗ q with ω in world axes.
        let (qw, qv) = (x[QUAT], Vector3::new(x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]));
        let dqv = (w * qw + w.cross(&qv)) * 0.5;
        dx.fixed_rows_mut::<3>(POS).copy_from(&cs.base_velocity);
        dx[QUAT] = -0.5 * w.dot(&qv);
        dx.fixed_rows_mut::<3>(QUAT + 1).copy_from(&dqv);
        for j in 0..N_JOINTS {
            dx[Q + j] = cs.dq[j];
            dx[DQ + j] = acc.qdd[j];
        }
        dx.fixed_rows_mut::<3>(VEL).copy_from(&a_c);
        dx.fixed_rows_mut::<3>(OMEGA).copy_from(&dw);
        dx[TRAMP_Z] = vzs;
        dx[TRAMP_VZ] = tramp_acc;
        dx
    }

    /// The observation of state `x` (time not set), and its planar kinematics if `x`
    /// takes the planar path.
    fn observe(&self, x: &StateVector) -> (Observation, Option<PlanarKinematics>) {
        let zs = x[TRAMP_Z];
        let mut obs = Observation {
            t: self.time(),
            tramp_z: zs,
            tramp_vz: x[TRAMP_VZ],
            ..Observation::default()
        };
        // The z of each link's two axis ends.
        let mut ends = [(0.0, 0.0); N_LINKS];
        let mut planar_kinematics = None;
        if self.planar_path && is_planar(x) {
            let kin = PlanarKinematics::new(&self.model, &planar_state(x));
            planar_kinematics = Some(kin);
            for (k, end) in ends.iter_mut().enumerate() {
                let ((c, s), com, xi) = (kin.pitch[k], kin.com[k], kin.xi[k]);
                obs.links[k] = LinkObservation {
                    pos: [com.x, 0.0, com.y],
                    // v_o + ω × c in the plane.
                    vel: [xi[0] + xi[2] * com.y, 0.0, xi[1] - xi[2] * com.x],
                    omega: [0.0, xi[2], 0.0],
                    rot: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
                };
                *end = (kin.top[k].y, kin.bottom[k].y);
            }
        } else {
            let kin = Kinematics::geometry(&self.model, &Self::chain_state(x));
            for (k, end) in ends.iter_mut().enumerate() {
                let r = &kin.rot[k];
                obs.links[k] = LinkObservation {
                    pos: kin.com[k].into(),
                    vel: kin.com_velocity(k).into(),
                    omega: super::spatial::angular(&kin.xi[k]).into(),
                    rot: [
                        [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                        [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                        [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
                    ],
                };
                *end = (kin.top[k].z, kin.bottom[k].z);
            }
        }
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        for (k, (top, bottom)) in ends.into_iter().enumerate() {
            let (low, high) = (top.min(bottom), top.max(bottom));
            lowest = lowest.min(low);
            highest = highest.max(high);
            obs.contact[k] = self.world.trampoline.is_some() && low < zs;
        }
        for j in 0..N_JOINTS {
            obs.joints[j] = JointObservation {
                q: x[Q + j],
                dq: x[DQ + j],
                u: self.torques[j],
            };
        }
        obs.height = lowest;
        obs.top = highest;
        obs.clearance = lowest - zs;
        obs.fill_whole_body(&self.model);
        (obs, planar_kinematics)
    }
}

/// The chain of a planar state `x` (see [`is_planar`]).
#[inline]
fn planar_state(x: &StateVector) -> PlanarState {
    // The unit quaternion (w, 0, y, 0) is a pitch θ with cos θ = 1 - 2y², sin θ = 2wy.
    let n = (x[QUAT] * x[QUAT] + x[QUAT + 2] * x[QUAT + 2]).sqrt();
    let (qw, qy) = (x[QUAT] / n, x[QUAT + 2] / n);
    PlanarState {
        base_position: Vector2::new(x[POS], x[POS + 2]),
        base_pitch: (1.0 - 2.0 * qy * qy, 2.0 * qw * qy),
        q: [x[Q], x[Q + 1], x[Q + 2]],
        base_velocity: Vector2::new(x[VEL], x[VEL + 2]),
        base_omega: x[OMEGA + 1],
        dq: [x[DQ], x[DQ + 1], x[DQ + 2]],
    }
}

/// Whether `x` lies exactly in the x-z plane: no y position or speed, and a base
/// orientation and angular velocity about y only.
#[inline]
fn is_planar(x: &StateVector) -> bool {
    x[POS + 1] == 0.0
        && x[QUAT + 1] == 0.0
        && x[QUAT + 3] == 0.0
        && x[VEL + 1] == 0.0
        && x[OMEGA] == 0.0
        && x[OMEGA + 2] == 0.0
}

/// The first non-finite or absurd entry of a state vector, by its state name.
fn first_bad(x: &StateVector) -> Option<(&'static str, f64)> {
    // One pass without branches for the usual case (`|v| <= bound` is false for NaN),
    // then the search for the name: about 1 % of a step against a loop with a `match`.
    let all_fine = x
        .iter()
        .zip(&STATE_BOUNDS)
        .fold(true, |fine, (v, bound)| fine & (v.abs() <= *bound));
    if all_fine {
        return None;
    }
    let i = (0..N_STATE).find(|&i| x[i].is_nan() || x[i].abs() > STATE_BOUNDS[i])?;
    Some((STATE_NAMES[i], x[i]))
}

/// Bound on the magnitude of each state vector entry: positions and angles within
/// [`MAX_DISTANCE`], quaternion entries within 2, speeds within [`MAX_SPEED`].
const STATE_BOUNDS: [f64; N_STATE] = {
    let mut b = [MAX_SPEED; N_STATE];
    let mut i = 0;
    while i < N_STATE {
        if i < QUAT || (i >= Q && i < VEL) || i == TRAMP_Z {
            b[i] = MAX_DISTANCE;
        } else if i < Q {
            b[i] = 2.0;
        }
        i += 1;
    }
    b
};

/// Names of the state vector's entries (the language's state names where it has one).
const STATE_NAMES: [&str; N_STATE] = [
    "L0.x", "L0.y", "L0.z", "L0.qw", "L0.qx", "L0.qy", "L0.qz", "J1.q", "J2.q", "J3.q", "L0.vx",
    "L0.vy", "L0.vz", "L0.wx", "L0.wy", "L0.wz", "J1.dq", "J2.dq", "J3.dq", "tramp.z", "tramp.vz",
];

/// The first link speed beyond [`MAX_SPEED`] (the base's is checked in the state).
fn first_bad_link(obs: &Observation) -> Option<(String, f64)> {
    let all_fine = obs.links.iter().fold(true, |fine, l| {
        l.vel
            .iter()
            .chain(&l.omega)
            .fold(fine, |f, v| f & (v.abs() <= MAX_SPEED))
    });
    if all_fine {
        return None;
    }
    for (k, l) in obs.links.iter().enumerate() {
        for (axis, v) in ["x", "y", "z"].iter().zip(l.vel) {
            if v.is_nan() || v.abs() > MAX_SPEED {
                return Some((format!("L{k}.v{axis}"), v));
            }
        }
        for (axis, w) in ["x", "y", "z"].iter().zip(l.omega) {
            if w.is_nan() || w.abs() > MAX_SPEED {
                return Some((format!("L{k}.w{axis}"), w));
            }
        }
    }
    None
}
