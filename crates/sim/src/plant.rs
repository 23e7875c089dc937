//! What does not change over a run ([`Plant`]: the world, the model, the state's
//! layout) and the state vector read through it: checked and normalised, as the 3-D tree
//! ([`TreeState`]) or, for a state in the x-z plane, as the planar one ([`PlanarState`]).

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector2, Vector3, Vector4};

use super::dynamics::TreeState;
use super::floor::FloorContact;
use super::forces::DofLimit;
use super::model::Model;
use super::planar::{self, PlanarState};
use super::problem::WorldProblem;
use super::simulator::SimError;
use super::state::{Layout, WorldState};
use super::world::{Ground, World};

/// What does not change over a run: the world, the model and the state's layout.
/// Clones of a simulator share it, so that a clone copies only the state (a copy of
/// the world and the state's names was most of a clone's allocations).
#[derive(Debug)]
pub(crate) struct Plant {
    pub(crate) world: World,
    pub(crate) model: Model,
    pub(crate) layout: Layout,
    /// The moving joints' limits, per degree of freedom.
    pub(crate) limits: Vec<DofLimit>,
    /// Whether the robot keeps a planar motion planar (`planar::keeps_plane`).
    pub(crate) keeps_plane: bool,
    /// The floor and the robot's contact points, if the ground is a floor.
    pub(crate) floor: Option<FloorContact>,
    /// The state `new` set, for `reset`.
    pub(crate) initial: Vec<f64>,
    /// Per state entry: its bound and its name (`first_bad`).
    pub(crate) bounds: Vec<f64>,
    pub(crate) names: Vec<String>,
}

impl Plant {
    /// The plant of a valid `world`, its initial state (docs/robot.md, "Task and initial
    /// state") normalised and checked as `set_state` does it.
    pub(crate) fn new(world: &World) -> Result<Plant, SimError> {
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
            limits: moving
                .iter()
                .map(|&j| DofLimit::of(&world.robot.joints[j]))
                .collect(),
            initial: Vec::new(),
        };
        plant.initial = plant.state_vector(&state)?;
        Ok(plant)
    }

    /// `state` as a state vector: the quaternion normalised, every number checked (see
    /// [`crate::Simulator::set_state`]).
    pub(crate) fn state_vector(&self, state: &WorldState) -> Result<Vec<f64>, SimError> {
        let layout = self.layout;
        if state.q.len() != layout.n || state.dq.len() != layout.n {
            return Err(SimError::InvalidWorld(WorldProblem::StateLength {
                joints: layout.n,
            }));
        }
        let mut x = vec![0.0; layout.len];
        layout.write(state, &mut x);
        if self.world.trampoline().is_none() {
            x[layout.tramp_z] = 0.0;
            x[layout.tramp_vz] = 0.0;
        }
        if let Some((i, value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::InvalidWorld(WorldProblem::NotFinite {
                quantity: self.names[i].clone(),
                value: *value,
            }));
        }
        if let Some((_, quat, _, _)) = layout.base {
            let n = quat_norm(&x, quat);
            if n == 0.0 {
                return Err(SimError::InvalidWorld(WorldProblem::ZeroQuaternion));
            }
            for v in &mut x[quat..quat + 4] {
                *v /= n;
            }
        }
        Ok(x)
    }

    #[inline]
    pub(crate) fn tree_state<'a>(&self, x: &'a [f64]) -> TreeState<'a> {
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
    pub(crate) fn planar_state<'a>(&self, x: &'a [f64]) -> PlanarState<'a> {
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
    pub(crate) fn is_planar(&self, x: &[f64]) -> bool {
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
}

/// The norm of the quaternion at `at` in `x`.
#[inline]
pub(crate) fn quat_norm(x: &[f64], at: usize) -> f64 {
    Vector4::new(x[at], x[at + 1], x[at + 2], x[at + 3]).norm()
}
