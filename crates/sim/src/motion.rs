//! What a motion is: flights, the centre of mass' apex in each, contacts and joint
//! excursions, read from a recorded run. `egc simulate` prints this so that a user sees
//! at a glance whether a motion is a hop, without reading the trajectory.

use serde::{Deserialize, Serialize};

use super::kinematics::initial_observation;
use super::observe::Observation;
use super::world::World;

/// What a *clean hop* needs (docs/language.md, "What a motion is").
pub mod clean {
    /// Shortest flight [s].
    pub const FLIGHT: f64 = 0.3;
    /// Least rise of the centre of mass above its take-off height [m].
    pub const RISE: f64 = 0.1;
    /// Least `R33` of the root link at the apex (the trunk within about 26° of upright).
    pub const UPRIGHT: f64 = 0.9;
    /// Least vertical span of the body at the apex ([`super::extent`]), as a share of
    /// its span with every joint at zero: the hopper's 1.5 m of 2.05 m.
    pub(crate) const EXTENT_SHARE: f64 = 1.5 / 2.05;
    /// Largest excursion of a joint past its range at any time [rad].
    pub const PAST_RANGE: f64 = 0.3;
    /// A flight in which the centre of mass rises less than this [m] is a bounce: a
    /// foot skipping on the ground, not a flight (summaries list bounces apart).
    pub const BOUNCE_RISE: f64 = 0.005;
}

/// Whether a motion of `world`'s robot is judged a hop or not: a floating robot on a
/// ground, whose links form a chain from the root to the last link (the foot), so that
/// its span at the apex ([`extent`]) means something. A fixed arm, a robot in free fall
/// and a tree with branches have no verdict.
pub fn judged(world: &World) -> bool {
    world.robot.base == super::robot::Base::Floating
        && world.ground != super::world::Ground::None
        && is_chain(world)
}

/// Whether every link hangs from the one before it (joint k joins link k and k + 1).
pub fn is_chain(world: &World) -> bool {
    world
        .robot
        .joints
        .iter()
        .enumerate()
        .all(|(k, j)| j.parent == k)
}

/// The centre of mass' highest point in a flight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Apex {
    pub time: f64,
    /// `com.z` [m].
    pub height: f64,
    /// `com.z` above its value at take-off [m].
    pub rise: f64,
    /// `L0.R33`, and the trunk's angle from upright [deg].
    pub r33: f64,
    pub tilt_deg: f64,
    /// z of L0's top end minus z of L3's tip [m]: 2.05 m when straight and upright.
    pub extent: f64,
}

/// One stretch with no link touching the ground, after the first landing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    pub take_off: f64,
    /// `None`: the run ended in the air.
    pub touch_down: Option<f64>,
    /// Take-off to touch-down, or to the end of the run.
    pub duration: f64,
    pub apex: Apex,
}

impl Flight {
    /// A bounce: the centre of mass rose less than [`clean::BOUNCE_RISE`].
    pub fn is_bounce(&self) -> bool {
        self.apex.rise < clean::BOUNCE_RISE
    }
}

/// When one link touched the trampoline: `[from, to]` intervals (`to` is `None` while
/// the run ended in contact).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contacts {
    pub link: String,
    pub intervals: Vec<(f64, Option<f64>)>,
}

/// The largest excursion of one joint past its range (0 when it stayed inside).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Excursion {
    pub joint: String,
    /// [rad, or m for a prismatic joint], and when.
    pub past: f64,
    pub time: f64,
    /// `past`'s unit: `rad`, or `m` for a prismatic joint.
    pub unit: &'static str,
}

/// The phases of a recorded run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Motion {
    pub flights: Vec<Flight>,
    pub contacts: Vec<Contacts>,
    pub excursions: Vec<Excursion>,
    /// The first flight that makes the motion a clean hop, by [`clean`]'s criteria.
    pub clean_hop: Option<usize>,
    /// The least span at the apex for this robot [m] ([`clean::EXTENT_SHARE`]).
    #[serde(skip)]
    pub extent_needed: f64,
    /// The root link's name, for the shortfall's words.
    #[serde(skip)]
    root: String,
}

/// Whether a flight meets [`clean`]'s criteria of its own (the joints are judged over
/// the run).
fn clean_flight(f: &Flight, extent_needed: f64) -> bool {
    f.duration >= clean::FLIGHT
        && f.apex.rise >= clean::RISE
        && f.apex.r33 >= clean::UPRIGHT
        && f.apex.extent >= extent_needed
}

/// One flight as a hop of a lasting motion ([`Motion::hops`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hop {
    /// [`clean`]'s criteria, the joints judged over the whole run.
    pub clean: bool,
    /// No link but the foot touched from the landing before the flight to its take-off.
    pub foot_alone: bool,
}

/// Every flight as a hop, and the longest run of consecutive hops that are clean and
/// land on the foot alone.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Hops {
    pub verdicts: Vec<Hop>,
    pub in_a_row: usize,
}

/// z of the root's top end minus z of the last link's tip: each link's cylinder axis is
/// its frame's z, centred on its centre of mass, with the top end at +l/2 (the hopper's
/// links hang along -z in the reference posture). A link without a cylinder is a point.
pub fn extent(world: &World, obs: &Observation) -> f64 {
    let end = |k: usize, sign: f64| {
        let l = &obs.links[k];
        let length = world.robot.links[k].cylinder().map_or(0.0, |c| c.2);
        l.pos[2] + sign * l.rot[2][2] * length / 2.0
    };
    end(0, 1.0) - end(obs.links.len() - 1, -1.0)
}

/// [`extent`] with every moving joint at zero: the robot stretched out.
pub(crate) fn straight_extent(world: &World) -> f64 {
    let mut robot = (*world.robot).clone();
    for j in robot.joints.iter_mut().filter(|j| j.moves()) {
        j.q0 = Some(0.0);
    }
    let straight = World {
        robot: std::sync::Arc::new(robot),
        ..world.clone()
    };
    extent(&straight, &initial_observation(&straight))
}

/// Reads a motion step by step ([`Motion::of`] reads a recorded run with it): a long
/// run need not be kept whole to be read.
pub struct MotionReader<'w> {
    world: &'w World,
    contacts: Vec<Contacts>,
    /// The moving joints' ranges, in order.
    ranges: Vec<(f64, f64)>,
    excursions: Vec<Excursion>,
    flights: Vec<Flight>,
    landed: bool,
    /// The flight under way: its take-off time and com.z, and its apex so far.
    current: Option<(f64, f64, Apex)>,
    /// The previous step's contacts and time, once there is one.
    previous: Option<(Vec<bool>, f64)>,
}

impl<'w> MotionReader<'w> {
    pub fn new(world: &'w World) -> Self {
        let robot = &world.robot;
        let contacts = robot
            .links
            .iter()
            .map(|l| Contacts {
                link: l.name.clone(),
                intervals: Vec::new(),
            })
            .collect();
        let moving: Vec<_> = robot.joints.iter().filter(|j| j.moves()).collect();
        let excursions = moving
            .iter()
            .map(|j| Excursion {
                joint: j.name.clone(),
                past: 0.0,
                time: 0.0,
                unit: if j.kind == super::robot::JointKind::Prismatic {
                    "m"
                } else {
                    "rad"
                },
            })
            .collect();
        MotionReader {
            world,
            contacts,
            ranges: moving.iter().map(|j| j.range).collect(),
            excursions,
            flights: Vec::new(),
            landed: false,
            current: None,
            previous: None,
        }
    }

    /// The next step of the run.
    pub fn step(&mut self, o: &Observation) {
        let world = self.world;
        for (k, c) in self.contacts.iter_mut().enumerate() {
            let was = self.previous.as_ref().is_some_and(|p| p.0[k]);
            if o.contact[k] && !was {
                c.intervals.push((o.t, None));
            } else if !o.contact[k]
                && was
                && let Some(last) = c.intervals.last_mut()
            {
                last.1 = Some(o.t);
            }
        }
        for (j, e) in self.excursions.iter_mut().enumerate() {
            let (lo, hi) = self.ranges[j];
            let q = o.joints[j].q;
            let past = (lo - q).max(q - hi).max(0.0);
            if past > e.past {
                e.past = past;
                e.time = o.t;
            }
        }
        let touching = o.contact.iter().any(|&c| c);
        if touching {
            self.landed = true;
            if let Some((take_off, _, apex)) = self.current.take() {
                self.flights.push(Flight {
                    take_off,
                    touch_down: Some(o.t),
                    duration: o.t - take_off,
                    apex,
                });
            }
        } else if self.landed {
            let apex_here = |rise_from: f64| Apex {
                time: o.t,
                height: o.com[2],
                rise: o.com[2] - rise_from,
                r33: o.links[0].rot[2][2],
                tilt_deg: o.links[0].rot[2][2].clamp(-1.0, 1.0).acos().to_degrees(),
                extent: extent(world, o),
            };
            match &mut self.current {
                None => self.current = Some((o.t, o.com[2], apex_here(o.com[2]))),
                Some((_, from, apex)) => {
                    if o.com[2] > apex.height {
                        *apex = apex_here(*from);
                    }
                }
            }
        }
        match &mut self.previous {
            Some((contact, t)) => {
                contact.clone_from(&o.contact);
                *t = o.t;
            }
            None => self.previous = Some((o.contact.clone(), o.t)),
        }
    }

    /// The motion of the steps read.
    pub fn finish(mut self) -> Motion {
        let world = self.world;
        if let (Some((take_off, _, apex)), Some((_, last))) = (self.current, &self.previous) {
            self.flights.push(Flight {
                take_off,
                touch_down: None,
                duration: last - take_off,
                apex,
            });
        }
        let joints_fine = self.excursions.iter().all(|e| e.past <= clean::PAST_RANGE);
        let extent_needed = clean::EXTENT_SHARE * straight_extent(world);
        let clean_hop = self
            .flights
            .iter()
            .position(|f| joints_fine && clean_flight(f, extent_needed));
        Motion {
            flights: self.flights,
            contacts: self.contacts,
            excursions: self.excursions,
            clean_hop,
            extent_needed,
            root: world.robot.links[0].name.clone(),
        }
    }
}

impl Motion {
    /// Read the phases from every step of a run (`EpisodeOptions::record`).
    pub fn of<'a>(world: &World, trajectory: impl IntoIterator<Item = &'a Observation>) -> Motion {
        let mut reader = MotionReader::new(world);
        for o in trajectory {
            reader.step(o);
        }
        reader.finish()
    }

    /// Every flight judged as a hop of a motion that lasts: [`clean`]'s criteria, and a
    /// landing on the last link (the foot) alone, no other link touching from the
    /// touch-down before the flight (or the first landing) to its take-off.
    pub fn hops(&self) -> Hops {
        let joints_fine = self.excursions.iter().all(|e| e.past <= clean::PAST_RANGE);
        let foot = self.contacts.len().saturating_sub(1);
        let first_landing = self
            .contacts
            .iter()
            .filter_map(|c| c.intervals.first().map(|i| i.0))
            .fold(f64::INFINITY, f64::min);
        let mut verdicts = Vec::with_capacity(self.flights.len());
        let mut stance_from = first_landing;
        for f in &self.flights {
            let (from, to) = (stance_from, f.take_off);
            let others_touch = self
                .contacts
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != foot)
                .any(|(_, c)| {
                    c.intervals
                        .iter()
                        .any(|&(a, b)| a < to && b.is_none_or(|b| b > from))
                });
            verdicts.push(Hop {
                clean: joints_fine && clean_flight(f, self.extent_needed),
                foot_alone: !others_touch,
            });
            stance_from = f.touch_down.unwrap_or(f64::INFINITY);
        }
        let mut in_a_row = 0;
        let mut streak = 0;
        for v in &verdicts {
            streak = if v.clean && v.foot_alone {
                streak + 1
            } else {
                0
            };
            in_a_row = in_a_row.max(streak);
        }
        Hops { verdicts, in_a_row }
    }

    /// [`Motion::extent_needed`] to the centimetre, as the summaries print it (`1.5`).
    pub fn extent_needed_cm(&self) -> f64 {
        (self.extent_needed * 100.0).round() / 100.0
    }

    /// The flight that says what the motion is: the clean hop, else the longest flight
    /// that is not a bounce, else the longest bounce.
    pub fn telling_flight(&self) -> Option<&Flight> {
        let longest = |bounce: bool| {
            self.flights
                .iter()
                .filter(|f| f.is_bounce() == bounce)
                .max_by(|a, b| a.duration.total_cmp(&b.duration))
        };
        match self.clean_hop {
            Some(i) => self.flights.get(i),
            None => longest(false).or_else(|| longest(true)),
        }
    }

    /// Why no flight is a clean hop, in a few words ("no flight", "the trunk tilts 40°
    /// at the apex"), judged on the longest flight.
    pub fn shortfall(&self) -> Option<String> {
        if self.clean_hop.is_some() {
            return None;
        }
        let mut why = Vec::new();
        if let Some(e) = self.excursions.iter().find(|e| e.past > clean::PAST_RANGE) {
            why.push(format!(
                "{} goes {:.2} {} past its range (at most {})",
                e.joint,
                e.past,
                e.unit,
                clean::PAST_RANGE
            ));
        }
        let Some(f) = self.telling_flight() else {
            why.push("no flight after the first landing".to_string());
            return Some(why.join("; "));
        };
        if f.duration < clean::FLIGHT {
            why.push(format!(
                "the longest flight lasts {:.3} s (at least {})",
                f.duration,
                clean::FLIGHT
            ));
        }
        if f.apex.rise < clean::RISE {
            why.push(format!(
                "the centre of mass rises {:.3} m (at least {})",
                f.apex.rise,
                clean::RISE
            ));
        }
        if f.apex.r33 < clean::UPRIGHT {
            why.push(format!(
                "the trunk tilts {:.0}° at the apex ({}.R33 {:.3}, at least {})",
                f.apex.tilt_deg,
                self.root,
                f.apex.r33,
                clean::UPRIGHT
            ));
        }
        if f.apex.extent < self.extent_needed {
            why.push(format!(
                "the body spans {:.2} m at the apex (at least {})",
                f.apex.extent,
                self.extent_needed_cm()
            ));
        }
        Some(why.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Simulator, initial_observation};

    #[test]
    fn the_initial_posture_spans_the_robot() {
        // q = (0, pi/15, 0): L0 and L1 straight, L2 + L3 (1.1 m) bent by pi/15.
        let w = World::default();
        let o = initial_observation(&w);
        let expect = 0.25 + 0.7 + 1.1 * (std::f64::consts::PI / 15.0).cos();
        assert!((extent(&w, &o) - expect).abs() < 1e-12);
    }

    #[test]
    fn the_span_a_clean_hop_needs_is_the_hoppers_1_5_m() {
        // Stretched out, the hopper spans its four links: 0.25 + 0.7 + 0.7 + 0.4 m.
        let w = World::default();
        assert!((straight_extent(&w) - 2.05).abs() < 1e-12);
        let m = Motion::of(&w, std::iter::empty());
        assert!((m.extent_needed - 1.5).abs() < 1e-12);
        assert_eq!(m.extent_needed_cm(), 1.5);
    }

    #[test]
    fn a_passive_drop_lands_and_never_flies_clean() {
        let w = World {
            duration: 1.5,
            ..World::default()
        };
        let mut sim = Simulator::new(&w).unwrap();
        let mut obs = vec![sim.observation().clone()];
        while sim.time() < w.duration {
            sim.step(&[0.0; 3]).unwrap();
            obs.push(sim.observation().clone());
        }
        let m = Motion::of(&w, &obs);
        // The foot lands first, at about 0.37 s (free fall from 0.67 m).
        let foot = &m.contacts[3].intervals[0];
        assert!((foot.0 - 0.371).abs() < 0.01, "{foot:?}");
        assert_eq!(m.clean_hop, None);
        assert!(m.shortfall().is_some());
    }

    /// Three hops of 0.4 s each, from stances of 0.2 s; in `shank_in`'s stance the
    /// shank touches too.
    fn three_hops(shank_in: Option<usize>) -> Motion {
        let w = World::default();
        let base = initial_observation(&w);
        let mut obs = Vec::new();
        for k in 0..=180 {
            let t = k as f64 * 0.01;
            let lap = (t / 0.6).floor() as usize;
            let phase = t - 0.6 * lap as f64;
            let stance = phase < 0.2 - 1e-9;
            let mut o = base.clone();
            o.t = t;
            let up = if stance { 0.0 } else { phase - 0.2 };
            o.com[2] = 1.0 + 2.0 * up - 4.9 * up * up;
            let shank = stance && shank_in == Some(lap);
            o.contact = vec![false, false, shank, stance];
            obs.push(o);
        }
        Motion::of(&w, &obs)
    }

    #[test]
    fn hops_in_a_row_count_clean_flights_landed_on_the_foot_alone() {
        let all = three_hops(None).hops();
        assert_eq!(all.verdicts.len(), 3, "{all:?}");
        assert!(
            all.verdicts.iter().all(|v| v.clean && v.foot_alone),
            "{all:?}"
        );
        assert_eq!(all.in_a_row, 3);
        // The shank touches in the stance before the second flight: that hop does not
        // count, and the longest run is one hop.
        let broken = three_hops(Some(1)).hops();
        let alone: Vec<bool> = broken.verdicts.iter().map(|v| v.foot_alone).collect();
        assert_eq!(alone, [true, false, true]);
        assert_eq!(broken.in_a_row, 1);
    }

    #[test]
    fn a_ballistic_state_sequence_is_one_flight_with_its_apex() {
        // Scripted: contact until t = 0.1, then a throw upwards at 2 m/s.
        let w = World::default();
        let base = initial_observation(&w);
        let mut obs = Vec::new();
        for k in 0..=100 {
            let t = k as f64 * 0.01;
            let mut o = base.clone();
            o.t = t;
            let up = (t - 0.1).max(0.0);
            o.com[2] = 1.0 + 2.0 * up - 4.9 * up * up;
            o.contact = vec![false, false, false, t <= 0.1 || t >= 0.5];
            obs.push(o);
        }
        let m = Motion::of(&w, &obs);
        assert_eq!(m.flights.len(), 1);
        let f = m.flights[0];
        assert!((f.take_off - 0.11).abs() < 1e-9 && f.touch_down == Some(0.5));
        // The highest sample is 0.2 s after the throw (the peak is at 2 / 9.8 = 0.204 s):
        // com.z = 1.204 there, against 1.01951 at the first sample in the air.
        assert!((f.apex.time - 0.3).abs() < 1e-9, "{f:?}");
        assert!((f.apex.rise - (1.204 - 1.01951)).abs() < 1e-9, "{f:?}");
        assert_eq!(
            m.contacts[3].intervals,
            vec![(0.0, Some(0.11)), (0.5, None)]
        );
    }
}
