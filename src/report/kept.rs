//! The steps of a run kept for its pictures, in bounded memory: a step holds about a
//! kilobyte for the hopper (more for a bigger robot), and a run may have ten million.
//! Every step is kept while they fit in [`BUDGET`] bytes; past that, every second one
//! of those kept, and so on (the stride doubles each time), and always the last step.
//! A run that fits is kept whole, so its pictures are those of every step.

use crate::exec::episode::Sample;
use crate::sim::Observation;

/// Bytes the kept steps may take, about.
pub const BUDGET: usize = 64 << 20;
/// Steps kept at the least, however big each is.
const LEAST: usize = 1000;

#[derive(Default)]
pub(crate) struct Kept {
    samples: Vec<Sample>,
    /// Steps between two kept ones.
    stride: usize,
    /// Steps seen so far.
    seen: usize,
    /// The most samples kept before they are thinned out.
    most: usize,
    /// The last step seen, when it is not among the kept ones.
    last: Option<Sample>,
}

impl Kept {
    pub fn new() -> Self {
        Kept {
            stride: 1,
            ..Kept::default()
        }
    }

    /// The next step of the run.
    pub fn step(&mut self, obs: &Observation, ports: &[f64]) {
        let sample = || Sample {
            obs: obs.clone(),
            ports: ports.to_vec(),
        };
        if self.most == 0 {
            self.most = (BUDGET / size_of(obs, ports)).max(LEAST);
        }
        if self.seen.is_multiple_of(self.stride) {
            self.samples.push(sample());
            self.last = None;
            if self.samples.len() >= self.most {
                // The step just kept stays the last one until another comes.
                if self.samples.len().is_multiple_of(2) {
                    self.last = self.samples.pop();
                }
                let mut k = 0;
                self.samples.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.stride *= 2;
            }
        } else {
            match &mut self.last {
                Some(last) => {
                    last.obs.clone_from(obs);
                    last.ports.clear();
                    last.ports.extend_from_slice(ports);
                }
                None => self.last = Some(sample()),
            }
        }
        self.seen += 1;
    }

    /// The kept steps in order, the last step of the run among them.
    pub fn finish(mut self) -> Vec<Sample> {
        self.samples.extend(self.last);
        self.samples
    }
}

/// One run of `program` with `params` to its time limit, held as [`Kept`] holds it: the
/// episode with the kept steps as its trajectory, and its motion, read step by step.
/// What `learn` and `evolve` draw their best candidate's picture from: its memory is
/// bounded whatever the run's duration, as `egc simulate`'s is.
pub fn replay(
    program: &crate::graph::Program,
    params: &[f64],
) -> Result<(crate::exec::episode::Episode, crate::sim::motion::Motion), crate::sim::SimError> {
    use crate::exec::episode::{EpisodeOptions, run_episode_with};
    let options = EpisodeOptions {
        record: false,
        stop_at_objective: false,
    };
    let mut kept = Kept::new();
    let mut motion = crate::sim::motion::MotionReader::new(&program.world);
    let mut episode = run_episode_with(program, params, options, &mut |obs, ports| {
        kept.step(obs, ports);
        motion.step(obs);
    })?;
    episode.trajectory = kept.finish();
    Ok((episode, motion.finish()))
}

/// What one kept step takes, about.
fn size_of(obs: &Observation, ports: &[f64]) -> usize {
    std::mem::size_of::<Sample>()
        + std::mem::size_of_val(obs.links.as_slice())
        + std::mem::size_of_val(obs.joints.as_slice())
        + obs.contact.len()
        + std::mem::size_of_val(ports)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64) -> Observation {
        Observation {
            t,
            ..Observation::sized(2, 1)
        }
    }

    #[test]
    fn a_short_run_is_kept_whole_and_a_long_one_thinned_with_its_last_step() {
        let mut short = Kept::new();
        for k in 0..10 {
            short.step(&at(k as f64), &[k as f64]);
        }
        let kept = short.finish();
        assert_eq!(kept.len(), 10);
        assert!(kept.iter().enumerate().all(|(k, s)| s.obs.t == k as f64));

        let mut long = Kept::new();
        long.most = LEAST;
        let n = 10 * LEAST + 3;
        for k in 0..n {
            long.step(&at(k as f64), &[k as f64]);
        }
        let kept = long.finish();
        assert!(kept.len() <= LEAST + 1, "{}", kept.len());
        assert!(kept.len() > LEAST / 2, "{}", kept.len());
        let times: Vec<f64> = kept.iter().map(|s| s.obs.t).collect();
        assert!(times.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(times[0], 0.0);
        assert_eq!(*times.last().unwrap(), (n - 1) as f64);
        assert_eq!(kept.last().unwrap().ports, [(n - 1) as f64]);
        // Evenly spaced but for the last.
        let gap = times[1] - times[0];
        assert!(
            times[..times.len() - 1]
                .windows(2)
                .all(|w| w[1] - w[0] == gap)
        );
    }
}
