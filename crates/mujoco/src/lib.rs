//! MuJoCo beside the built-in simulator: an MJCF model loaded through MuJoCo, stepped
//! and observed through [`egc_sim::Engine`], so that the episode runs an EventGraph on
//! it exactly as on the built-in world.
//!
//! [`describe`] reads what the checker needs of a model (its bodies, joints and
//! actuators, as an [`egc_sim::robot::Robot`] that only names them); [`MujocoEngine`]
//! runs it. The mapping (docs/language.md, "MuJoCo worlds"):
//! - the model's bodies but the world body are the links, in the model's order
//!   (`torso.z` is body `torso`'s centre of mass);
//! - its hinge and slide joints are the joints (`rootz.q` is qpos of joint `rootz`,
//!   `rootz.dq` its qvel); free and ball joints have no single angle and are not named;
//! - a port on a joint drives the motor on that joint: ctrl = torque / gear, clipped to
//!   the actuator's ctrlrange, and `JOINT.u` is gear × the ctrl applied;
//! - `contact(body)` is true while one of MuJoCo's active contacts touches a geom of
//!   the body.
//!
//! A control step is `frame_skip` MuJoCo steps with ctrl held (Gymnasium's
//! `do_simulation`), followed by `mj_forward` so that the positions, velocities and
//! contacts observed are those of the new state (`mj_step` leaves the previous state's).
//! `mj_forward` changes no state: the next `mj_step` computes the same forward pass.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use egc_sim::robot::{Base, Geometry, Joint, JointKind, Link, Pose, Robot, Shape};
use egc_sim::{Actuator, Engine, Observation, SimError, World, WorldProblem};
use mujoco_rs::mujoco_c::{
    mj_forward, mj_objectVelocity, mj_resetData, mj_step, mjContact, mjData, mjModel, mjtGeom,
    mjtJoint, mjtObj, mjtTrn, mjtWarning,
};
use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a file may read and drive of a model, and its timestep.
#[derive(Clone, Debug)]
pub struct Description {
    /// Links (bodies) and joints (hinges and slides) by name. Not a tree the built-in
    /// simulator could run: a MuJoCo body may carry several joints.
    pub robot: Robot,
    /// Per joint of `robot`: the motor that drives it, if any.
    pub actuators: Vec<Option<Actuator>>,
    /// MuJoCo's timestep [s] (`<option timestep>`).
    pub timestep: f64,
    /// The model's gravity along -z [m/s^2] (`g` in the file's expressions).
    pub gravity: f64,
}

/// Models loaded in this process, by path: loading parses and compiles the XML, which
/// a learning run would otherwise do once per evaluation.
fn loaded(path: &Path) -> Result<Arc<MjModel>, String> {
    static MODELS: Mutex<Option<HashMap<PathBuf, Arc<MjModel>>>> = Mutex::new(None);
    let mut models = MODELS.lock().unwrap_or_else(|e| e.into_inner());
    let models = models.get_or_insert_with(HashMap::new);
    if let Some(m) = models.get(path) {
        return Ok(m.clone());
    }
    let model = MjModel::from_xml(path).map_err(|e| format!("MuJoCo cannot load it: {e}"))?;
    let model = Arc::new(model);
    models.insert(path.to_path_buf(), model.clone());
    Ok(model)
}

/// `n` elements from a MuJoCo array (none where `n` is 0: the pointer may be null).
///
/// # Safety
/// `p` points to at least `n` initialised elements that outlive the slice.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 {
        &[]
    } else {
        // SAFETY: the caller's promise.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// The model's raw arrays that this crate reads.
struct Arrays<'m> {
    m: &'m mjModel,
}

impl<'m> Arrays<'m> {
    fn nbody(&self) -> usize {
        self.m.nbody as usize
    }
    fn njnt(&self) -> usize {
        self.m.njnt as usize
    }
    fn nu(&self) -> usize {
        self.m.nu as usize
    }
    fn f64s(&self, p: *const f64, n: usize) -> &'m [f64] {
        // SAFETY: every array read here is sized by the model's counts as mjModel's
        // documentation gives them, and lives as long as the model.
        unsafe { slice(p, n) }
    }
    fn ints(&self, p: *const i32, n: usize) -> &'m [i32] {
        // SAFETY: as for `f64s`.
        unsafe { slice(p, n) }
    }
    fn bools(&self, p: *const bool, n: usize) -> &'m [bool] {
        // SAFETY: as for `f64s`.
        unsafe { slice(p, n) }
    }
}

/// Read `path`'s model: its links, joints and motors.
pub fn describe(path: &Path) -> Result<Description, String> {
    let model = loaded(path)?;
    Ok(description(&model))
}

/// Each body's geoms that egc can draw (spheres, capsules, cylinders and boxes; an
/// ellipsoid as the sphere of its largest semi-axis), in the body's frame, in the
/// model's order: the pictures draw a link by the axis of its first capsule, cylinder or
/// box (`report::picture`). MuJoCo keeps its own collision geometry; these only draw.
fn geoms(a: &Arrays) -> Vec<Vec<Shape>> {
    let n = a.m.ngeom as usize;
    let body = a.ints(a.m.geom_bodyid, n);
    let kind = a.ints(a.m.geom_type, n);
    let size = a.f64s(a.m.geom_size, 3 * n);
    let pos = a.f64s(a.m.geom_pos, 3 * n);
    let quat = a.f64s(a.m.geom_quat, 4 * n);
    let mut out = vec![Vec::new(); a.nbody()];
    for g in 0..n {
        let s = &size[3 * g..3 * g + 3];
        let geometry = match kind[g] {
            k if k == mjtGeom::mjGEOM_SPHERE as i32 => Geometry::Sphere { radius: s[0] },
            k if k == mjtGeom::mjGEOM_ELLIPSOID as i32 => Geometry::Sphere {
                radius: s[0].max(s[1]).max(s[2]),
            },
            // MuJoCo's sizes are half-lengths.
            k if k == mjtGeom::mjGEOM_CAPSULE as i32 => Geometry::Capsule {
                radius: s[0],
                length: 2.0 * s[1],
            },
            k if k == mjtGeom::mjGEOM_CYLINDER as i32 => Geometry::Cylinder {
                radius: s[0],
                length: 2.0 * s[1],
            },
            k if k == mjtGeom::mjGEOM_BOX as i32 => Geometry::Box {
                size: Vector3::new(2.0 * s[0], 2.0 * s[1], 2.0 * s[2]),
            },
            _ => continue,
        };
        let q = &quat[4 * g..4 * g + 4];
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
            .to_rotation_matrix()
            .into_inner();
        out[body[g] as usize].push(Shape {
            pose: Pose {
                translation: Vector3::new(pos[3 * g], pos[3 * g + 1], pos[3 * g + 2]),
                rotation,
            },
            geometry,
        });
    }
    out
}

/// The joints egc names: hinges and slides, in the model's order, as model joint ids.
fn named_joints(a: &Arrays) -> Vec<usize> {
    let types = a.ints(a.m.jnt_type, a.njnt());
    (0..a.njnt())
        .filter(|&j| {
            types[j] == mjtJoint::mjJNT_HINGE as i32 || types[j] == mjtJoint::mjJNT_SLIDE as i32
        })
        .collect()
}

fn description(model: &MjModel) -> Description {
    let a = Arrays { m: model.ffi() };
    let name = |kind: MjtObjBase, id: usize, fallback: &str| {
        model
            .id_to_name(kind, id)
            .filter(|n| !n.is_empty())
            .map_or_else(|| format!("{fallback}{id}"), str::to_string)
    };
    let nbody = a.nbody();
    let mass = a.f64s(a.m.body_mass, nbody);
    let ipos = a.f64s(a.m.body_ipos, 3 * nbody);
    let inertia = a.f64s(a.m.body_inertia, 3 * nbody);
    let parent = a.ints(a.m.body_parentid, nbody);
    let mut shapes = geoms(&a);
    let links = (1..nbody)
        .map(|b| Link {
            name: name(MjtObjBase::mjOBJ_BODY, b, "body"),
            role: None,
            mass: mass[b],
            com: Vector3::new(ipos[3 * b], ipos[3 * b + 1], ipos[3 * b + 2]),
            // In the body's inertial frame, not its own: the built-in simulator never
            // runs this robot, and MuJoCo keeps its own inertias.
            inertia: Matrix3::from_diagonal(&Vector3::new(
                inertia[3 * b],
                inertia[3 * b + 1],
                inertia[3 * b + 2],
            )),
            shapes: std::mem::take(&mut shapes[b]),
        })
        .collect();
    let njnt = a.njnt();
    let types = a.ints(a.m.jnt_type, njnt);
    let body = a.ints(a.m.jnt_bodyid, njnt);
    let limited = a.bools(a.m.jnt_limited, njnt);
    let range = a.f64s(a.m.jnt_range, 2 * njnt);
    let axis = a.f64s(a.m.jnt_axis, 3 * njnt);
    let adr = a.ints(a.m.jnt_qposadr, njnt);
    let qpos0 = a.f64s(a.m.qpos0, a.m.nq as usize);
    let joints: Vec<usize> = named_joints(&a);
    let robot_joints = joints
        .iter()
        .map(|&j| {
            let slide = types[j] == mjtJoint::mjJNT_SLIDE as i32;
            let (kind, range) = match (slide, limited[j]) {
                (_, true) => (
                    if slide {
                        JointKind::Prismatic
                    } else {
                        JointKind::Revolute
                    },
                    (range[2 * j], range[2 * j + 1]),
                ),
                (true, false) => (JointKind::Prismatic, (f64::NEG_INFINITY, f64::INFINITY)),
                (false, false) => (JointKind::Continuous, (f64::NEG_INFINITY, f64::INFINITY)),
            };
            let b = body[j] as usize;
            Joint {
                name: name(MjtObjBase::mjOBJ_JOINT, j, "joint"),
                role: None,
                kind,
                // Link indices are body ids less one; a joint of a body on the world body
                // hangs from the first link, as the root's do in egc.
                parent: (parent[b] as usize).saturating_sub(1),
                origin: Pose::IDENTITY,
                axis: Vector3::new(axis[3 * j], axis[3 * j + 1], axis[3 * j + 2]),
                range,
                stiffness: 0.0,
                damping: 0.0,
                armature: 0.0,
                friction: 0.0,
                q0: Some(qpos0[adr[j] as usize]),
            }
        })
        .collect();
    let nu = a.nu();
    let trntype = a.ints(a.m.actuator_trntype, nu);
    let trnid = a.ints(a.m.actuator_trnid, 2 * nu);
    let gear = a.f64s(a.m.actuator_gear, 6 * nu);
    let ctrllimited = a.bools(a.m.actuator_ctrllimited, nu);
    let ctrlrange = a.f64s(a.m.actuator_ctrlrange, 2 * nu);
    let actuators = joints
        .iter()
        .map(|&j| {
            (0..nu)
                .find(|&u| trntype[u] == mjtTrn::mjTRN_JOINT as i32 && trnid[2 * u] as usize == j)
                .map(|u| Actuator {
                    index: u,
                    gear: gear[6 * u],
                    ctrl_range: ctrllimited[u].then(|| (ctrlrange[2 * u], ctrlrange[2 * u + 1])),
                })
        })
        .collect();
    Description {
        robot: Robot {
            name: model
                .id_to_name(MjtObjBase::mjOBJ_UNKNOWN, 0)
                .unwrap_or("mujoco")
                .to_string(),
            base: Base::Floating,
            links,
            joints: robot_joints,
        },
        actuators,
        timestep: model.ffi().opt.timestep,
        gravity: -model.ffi().opt.gravity[2],
    }
}

/// An MJCF model running under a graph's control.
pub struct MujocoEngine {
    /// The model `data` runs on, shared with it (never copied per step).
    model: Arc<MjModel>,
    data: MjData<Arc<MjModel>>,
    /// Per observed joint: its qpos and qvel addresses.
    joints: Vec<(usize, usize)>,
    actuators: Vec<Option<Actuator>>,
    frame_skip: u32,
    /// Bodies' masses, for the whole-body quantities.
    mass: Vec<f64>,
    total_mass: f64,
    obs: Observation,
    /// MuJoCo's count of each warning that means the state went bad, as last seen.
    bad_warnings: [i32; 3],
}

/// The warnings after which MuJoCo resets the state by itself: for egc, a divergence.
const BAD: [mjtWarning; 3] = [
    mjtWarning::mjWARN_BADQPOS,
    mjtWarning::mjWARN_BADQVEL,
    mjtWarning::mjWARN_BADQACC,
];

impl MujocoEngine {
    /// The world's model at its initial state: qpos0 and zero velocity, plus the
    /// world's reset noise (uniform in ±`reset_noise` on every qpos and qvel, drawn
    /// from its seed, as Gymnasium's `reset_model` draws it from the env's).
    pub fn new(world: &World) -> Result<MujocoEngine, SimError> {
        let mj = world
            .mujoco
            .as_ref()
            .ok_or(SimError::InvalidWorld(WorldProblem::NoMujocoModel))?;
        let model = loaded(&mj.path)
            .map_err(|why| SimError::InvalidWorld(WorldProblem::MujocoLoad(why)))?;
        let a = Arrays { m: model.ffi() };
        let joints = named_joints(&a)
            .into_iter()
            .map(|j| {
                let q = a.ints(a.m.jnt_qposadr, a.njnt())[j] as usize;
                let v = a.ints(a.m.jnt_dofadr, a.njnt())[j] as usize;
                (q, v)
            })
            .collect::<Vec<_>>();
        if joints.len() != mj.actuators.len() {
            return Err(SimError::InvalidWorld(WorldProblem::MujocoChanged {
                path: mj.path.clone(),
            }));
        }
        let nbody = a.nbody();
        let mass = a.f64s(a.m.body_mass, nbody).to_vec();
        let total_mass = mass.iter().sum();
        let (nq, nv) = (a.m.nq as usize, a.m.nv as usize);
        let mut data = MjData::new(model.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(mj.seed);
        // SAFETY: `data` was made for `model`; qpos and qvel hold nq and nv numbers.
        unsafe {
            let (m, d) = (model.ffi() as *const mjModel, data.ffi_mut() as *mut mjData);
            mj_resetData(m, d);
            if mj.reset_noise > 0.0 {
                let n = mj.reset_noise;
                let qpos = std::slice::from_raw_parts_mut((*d).qpos, nq);
                for x in qpos {
                    *x += rng.random_range(-n..n);
                }
                let qvel = std::slice::from_raw_parts_mut((*d).qvel, nv);
                for x in qvel {
                    *x += rng.random_range(-n..n);
                }
            }
            mj_forward(m, d);
        }
        let mut engine = MujocoEngine {
            model,
            data,
            joints,
            actuators: mj.actuators.clone(),
            frame_skip: mj.frame_skip,
            mass,
            total_mass,
            obs: Observation::sized(nbody - 1, mj.actuators.len()),
            bad_warnings: [0; 3],
        };
        engine.bad_warnings = engine.warnings();
        engine.observe();
        Ok(engine)
    }

    fn warnings(&self) -> [i32; 3] {
        let w = &self.data.ffi().warning;
        BAD.map(|k| w[k as usize].number)
    }

    /// qpos then qvel, as Gymnasium's `state_vector()` gives them.
    pub fn state(&self) -> (Vec<f64>, Vec<f64>) {
        let m = self.data.model().ffi();
        let d = self.data.ffi();
        // SAFETY: qpos and qvel hold nq and nv numbers.
        unsafe {
            (
                slice(d.qpos, m.nq as usize).to_vec(),
                slice(d.qvel, m.nv as usize).to_vec(),
            )
        }
    }

    /// The ctrl vector applied over the last control step (all zero before the first).
    pub fn ctrl(&self) -> Vec<f64> {
        let m = self.data.model().ffi();
        // SAFETY: ctrl holds nu numbers.
        unsafe { slice(self.data.ffi().ctrl, m.nu as usize).to_vec() }
    }

    /// Fill the observation from the current (forwarded) state.
    fn observe(&mut self) {
        let m = self.model.ffi();
        let d = self.data.ffi();
        let a = Arrays { m };
        let nbody = a.nbody();
        // SAFETY: MuJoCo's arrays, sized as mjData's documentation gives them.
        let (qpos, qvel, xipos, xmat, ximat) = unsafe {
            (
                slice(d.qpos, m.nq as usize),
                slice(d.qvel, m.nv as usize),
                slice(d.xipos, 3 * nbody),
                slice(d.xmat, 9 * nbody),
                slice(d.ximat, 9 * nbody),
            )
        };
        let inertia = a.f64s(m.body_inertia, 3 * nbody);
        let obs = &mut self.obs;
        obs.t = d.time;
        for (k, link) in obs.links.iter_mut().enumerate() {
            let b = k + 1;
            link.pos = [xipos[3 * b], xipos[3 * b + 1], xipos[3 * b + 2]];
            for r in 0..3 {
                for c in 0..3 {
                    link.rot[r][c] = xmat[9 * b + 3 * r + c];
                }
            }
            let mut v = [0.0; 6];
            // SAFETY: `b` is a body of the model; `v` has room for six numbers.
            unsafe {
                mj_objectVelocity(m, d, mjtObj::mjOBJ_BODY as i32, b as i32, &mut v, 0);
            }
            link.omega = [v[0], v[1], v[2]];
            link.vel = [v[3], v[4], v[5]];
        }
        for (j, &(q, v)) in self.joints.iter().enumerate() {
            obs.joints[j].q = qpos[q];
            obs.joints[j].dq = qvel[v];
        }
        obs.contact.fill(false);
        let geom_body = a.ints(m.geom_bodyid, m.ngeom as usize);
        // SAFETY: `contact` holds `ncon` contacts.
        let contacts: &[mjContact] = unsafe { slice(d.contact, d.ncon as usize) };
        for c in contacts.iter().filter(|c| c.exclude == 0) {
            for g in c.geom {
                if g >= 0 {
                    let b = geom_body[g as usize] as usize;
                    if b >= 1 {
                        obs.contact[b - 1] = true;
                    }
                }
            }
        }
        // The whole body: the centre of mass, its velocity and the angular momentum
        // about it, h = Σ (R_b I_b R_bᵀ ω_b + m_b (p_b - c) × (v_b - v_c)), with I_b the
        // principal inertia in the body's inertial frame R_b (ximat).
        let (mut c, mut vc) = (Vector3::zeros(), Vector3::zeros());
        for (k, l) in obs.links.iter().enumerate() {
            c += self.mass[k + 1] * Vector3::from(l.pos);
            vc += self.mass[k + 1] * Vector3::from(l.vel);
        }
        if self.total_mass > 0.0 {
            c /= self.total_mass;
            vc /= self.total_mass;
        }
        let mut h = Vector3::zeros();
        for (k, l) in obs.links.iter().enumerate() {
            let b = k + 1;
            let r = Matrix3::from_row_slice(&ximat[9 * b..9 * b + 9]);
            let i = Matrix3::from_diagonal(&Vector3::new(
                inertia[3 * b],
                inertia[3 * b + 1],
                inertia[3 * b + 2],
            ));
            let w = Vector3::from(l.omega);
            let (p, v) = (Vector3::from(l.pos), Vector3::from(l.vel));
            h += r * i * r.transpose() * w + self.mass[b] * (p - c).cross(&(v - vc));
        }
        obs.com = c.into();
        obs.com_vel = vc.into();
        obs.momentum = h.into();
        // No trampoline; `height` and `top` are the lowest and highest body centre.
        let zs = obs.links.iter().map(|l| l.pos[2]);
        obs.height = zs.clone().fold(f64::INFINITY, f64::min);
        obs.top = zs.fold(f64::NEG_INFINITY, f64::max);
        obs.clearance = obs.height;
        obs.tramp_z = 0.0;
        obs.tramp_vz = 0.0;
    }
}

impl Engine for MujocoEngine {
    fn observation(&self) -> &Observation {
        &self.obs
    }

    fn step(&mut self, torques: &[f64]) -> Result<(), SimError> {
        let model = Arc::clone(&self.model);
        let nu = model.ffi().nu as usize;
        // SAFETY: ctrl holds nu numbers; the model and data belong together.
        unsafe {
            let d = self.data.ffi_mut() as *mut mjData;
            let ctrl = std::slice::from_raw_parts_mut((*d).ctrl, nu);
            for ((j, act), &tau) in self.actuators.iter().enumerate().zip(torques) {
                let Some(act) = act else {
                    // The checker lets no port drive a joint without a motor.
                    self.obs.joints[j].u = 0.0;
                    continue;
                };
                let mut u = tau / act.gear;
                if let Some((lo, hi)) = act.ctrl_range {
                    u = u.clamp(lo, hi);
                }
                ctrl[act.index] = u;
                self.obs.joints[j].u = act.gear * u;
            }
            let m = model.ffi() as *const mjModel;
            for _ in 0..self.frame_skip {
                mj_step(m, d);
            }
            mj_forward(m, d);
        }
        let warnings = self.warnings();
        let went_bad = warnings != self.bad_warnings;
        self.bad_warnings = warnings;
        let time = self.data.ffi().time;
        self.observe();
        let (m, d) = (model.ffi(), self.data.ffi());
        // SAFETY: qpos and qvel hold nq and nv numbers.
        let (qpos, qvel) = unsafe { (slice(d.qpos, m.nq as usize), slice(d.qvel, m.nv as usize)) };
        if let Some(x) = qpos.iter().chain(qvel).find(|x| !x.is_finite()) {
            return Err(SimError::Diverged {
                time,
                quantity: "qpos/qvel".to_string(),
                value: *x,
            });
        }
        if went_bad {
            return Err(SimError::Diverged {
                time,
                quantity: "MuJoCo's state (it warned of a bad qpos, qvel or qacc and reset)"
                    .to_string(),
                value: f64::NAN,
            });
        }
        Ok(())
    }

    fn time(&self) -> f64 {
        self.obs.t
    }
}
