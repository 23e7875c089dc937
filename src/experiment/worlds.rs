//! The worlds a candidate is scored on: drawn from the file's spreads
//! ([`egc_sim::vary::Variation`]) with a seed, the same whatever the number of threads
//! or machines. Learning draws its worlds from the experiment's seed, `egc simulate
//! --worlds` its held-out ones from `--seed`, each from a stream of its own, so that the
//! same number never gives a held-out world that learning saw.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::graph::Program;

/// Whose worlds: each draws from its own stream of the same seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// The worlds every candidate of a learning experiment is scored on.
    Learning,
    /// Worlds for measuring a result, never those of learning.
    HeldOut,
}

impl Stream {
    fn id(self) -> u64 {
        match self {
            Stream::Learning => 0x6c65_6172_6e00_0000,
            Stream::HeldOut => 0x6865_6c64_6f75_7400,
        }
    }
}

/// Whether `program`'s worlds differ from one another: it declares spreads, or it is a
/// MuJoCo world with reset noise (each world then has a reset seed of its own).
pub fn vary(program: &Program) -> bool {
    !program.variation.is_empty()
        || program
            .world
            .mujoco
            .as_ref()
            .is_some_and(|mj| mj.reset_noise > 0.0)
}

/// `count` worlds drawn from `program`'s spreads with `seed`, as programs that differ
/// only in their world; a MuJoCo world (which has no spreads, EG157) gets a reset seed
/// drawn for each, so that its worlds are as many reset-noise draws. World `i` depends
/// on the seed, the stream and `i` alone.
pub fn draw(program: &Program, seed: u64, stream: Stream, count: usize) -> Vec<Program> {
    (0..count)
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ stream.id());
            rng.set_stream(i as u64);
            let mut world = program
                .variation
                .world(&program.world, &mut || rng.random_range(-1.0..=1.0));
            if let Some(mj) = &mut world.mujoco {
                std::sync::Arc::make_mut(mj).seed = rng.random();
            }
            Program {
                world,
                ..program.clone()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn program() -> Program {
        let source = "world hopper { drop_height = 2.4 +/- 0.3; trampoline.stiffness +/- 20%; }\n\
                      start S; end E when t > 0.1; S -> E;";
        let checked = crate::check::check_source(source);
        checked.program.expect("checks")
    }

    #[test]
    fn world_i_is_the_same_however_many_are_drawn() {
        let p = program();
        let few = draw(&p, 7, Stream::Learning, 3);
        let many = draw(&p, 7, Stream::Learning, 10);
        assert_eq!(few[..], many[..3]);
        // The worlds differ from each other, and the streams give other worlds.
        assert_ne!(few[0].world, few[1].world);
        let held = draw(&p, 7, Stream::HeldOut, 3);
        assert!(held.iter().all(|h| few.iter().all(|f| f.world != h.world)));
    }

    /// The file's program, run as a MuJoCo world with `reset_noise` (its model is never
    /// loaded here: drawing only sets the worlds' reset seeds).
    fn mujoco(reset_noise: f64) -> Program {
        let mut p = crate::check::check_source("start S; end E when t > 0.1; S -> E;")
            .program
            .expect("checks");
        p.world.mujoco = Some(std::sync::Arc::new(egc_sim::MujocoWorld {
            path: "hopper.xml".into(),
            frame_skip: 4,
            reset_noise,
            seed: 0,
            actuators: Vec::new(),
        }));
        p
    }

    fn seeds(worlds: &[Program]) -> Vec<u64> {
        worlds
            .iter()
            .map(|w| w.world.mujoco.as_ref().expect("still MuJoCo").seed)
            .collect()
    }

    #[test]
    fn a_mujoco_world_with_reset_noise_varies_by_its_reset_seed() {
        assert!(vary(&mujoco(5e-3)));
        assert!(!vary(&mujoco(0.0)), "without noise every world is the same");
        assert!(vary(&program()));
        let plain = crate::check::check_source("start S; end E when t > 0.1; S -> E;");
        assert!(!vary(&plain.program.expect("checks")));
        let p = mujoco(5e-3);
        let learning = seeds(&draw(&p, 7, Stream::Learning, 8));
        assert_eq!(learning[..3], seeds(&draw(&p, 7, Stream::Learning, 3))[..]);
        let mut distinct = learning.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 8, "{learning:?}");
        // Another experiment seed, or the held-out stream, gives other reset seeds.
        let other = seeds(&draw(&p, 8, Stream::Learning, 8));
        let held = seeds(&draw(&p, 7, Stream::HeldOut, 8));
        for s in other.iter().chain(&held) {
            assert!(!learning.contains(s), "{s}");
        }
        // Nothing but the seed changes.
        let w = &draw(&p, 7, Stream::HeldOut, 1)[0];
        assert_eq!(w.world.mujoco.as_ref().unwrap().reset_noise, 5e-3);
        assert_eq!(w.graph, p.graph);
    }

    #[test]
    fn drawn_values_stay_within_their_spreads() {
        let p = program();
        let z0 = p.world.base_position[2];
        let egc_sim::Ground::Trampoline(t0) = p.world.ground else {
            panic!("the hopper is on its trampoline");
        };
        let worlds = draw(&p, 1, Stream::HeldOut, 200);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for w in &worlds {
            let dz = w.world.base_position[2] - z0;
            assert!(dz.abs() <= 0.3 + 1e-12, "{dz}");
            let egc_sim::Ground::Trampoline(t) = w.world.ground else {
                panic!("still a trampoline");
            };
            let share = t.stiffness / t0.stiffness - 1.0;
            assert!(share.abs() <= 0.2 + 1e-12, "{share}");
            lo = lo.min(dz);
            hi = hi.max(dz);
        }
        // Uniform over the spread: 200 draws reach well into both ends.
        assert!(lo < -0.25 && hi > 0.25, "{lo} {hi}");
    }
}

/// One held-out world's outcome ([`held_out`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WorldOutcome {
    /// Its index among the held-out worlds of the seed.
    pub world: usize,
    /// The objective as `egc simulate` reads it (`None`: the file has none, or the run
    /// diverged).
    pub objective: Option<f64>,
    /// The longest run of consecutive clean hops, each landed on the foot alone.
    pub hops_in_a_row: usize,
    /// Whether it gave at least the hops asked for.
    pub succeeded: bool,
}

/// `count` held-out worlds of `seed` ([`Stream::HeldOut`]), each run once with `params`
/// on `pool`; a world succeeds with at least `hops` clean hops in a row. The outcomes
/// are in world order, whatever the number of threads.
pub fn held_out(
    program: &Program,
    params: &[f64],
    seed: u64,
    count: usize,
    hops: usize,
    pool: &rayon::ThreadPool,
) -> Vec<WorldOutcome> {
    use rayon::prelude::*;
    let worlds = draw(program, seed, Stream::HeldOut, count);
    let options = crate::exec::episode::EpisodeOptions {
        record: false,
        stop_at_objective: false,
    };
    pool.install(|| {
        worlds
            .par_iter()
            .enumerate()
            .map(|(world, p)| {
                let mut motion = crate::sim::motion::MotionReader::new(&p.world);
                let ran =
                    crate::exec::episode::run_episode_with(p, params, options, &mut |obs, _| {
                        motion.step(obs)
                    });
                let hops_in_a_row = motion.finish().hops().in_a_row;
                let objective = ran.ok().and_then(|e| e.objective.filter(|v| v.is_finite()));
                WorldOutcome {
                    world,
                    objective,
                    hops_in_a_row,
                    succeeded: hops_in_a_row >= hops,
                }
            })
            .collect()
    })
}
