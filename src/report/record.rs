//! One run of a file for `egc simulate`, with what it is asked to keep: the trajectory
//! table streamed to its file as the run goes, the motion read step by step, and the
//! steps its pictures need. Nothing holds the run whole: the pictures get the steps
//! [`Kept`] keeps (all of a run that fits, so its pictures are those of every step).

use std::path::{Path, PathBuf};

use crate::exec::episode::{Episode, EpisodeOptions, Sample, run_episode_with};
use crate::graph::Program;
use crate::sim::motion::{Motion, MotionReader};

use super::kept::Kept;
use super::trajectory::Rows;

/// What a recorded run gives: the episode (its trajectory the steps kept for the
/// pictures, or the last step alone, which the summaries read) and its motion.
pub struct Recorded {
    pub episode: Episode,
    pub motion: Motion,
}

/// Why a run could not be recorded.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write `{}`: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Run(String),
}

impl Recorded {
    /// Write the pictures asked for: the film strip and the port torques as SVG into
    /// `svg` ([`super::motion_svg`]), the page that plays the motion of the file named
    /// `file` into `html` ([`super::motion_html`]).
    pub fn write_pictures(
        &self,
        program: &Program,
        file: &str,
        svg: Option<&Path>,
        html: Option<&Path>,
    ) -> Result<(), RecordError> {
        let write = |path: &Path, bytes: &[u8]| {
            crate::files::write(path, bytes).map_err(|source| RecordError::Write {
                path: path.to_path_buf(),
                source,
            })
        };
        if let Some(path) = svg {
            let doc = super::motion_svg(program, &self.episode);
            write(path, doc.to_string().as_bytes())?;
        }
        if let Some(path) = html {
            write(
                path,
                super::motion_html(file, program, &self.episode).as_bytes(),
            )?;
        }
        Ok(())
    }
}

/// Run `program` with `params` once, to its time limit: the trajectory table into
/// `csv` (by [`crate::files::stream`]'s rules) when given, and every step the pictures
/// need kept when `pictures`.
pub fn record(
    program: &Program,
    params: &[f64],
    csv: Option<&Path>,
    pictures: bool,
) -> Result<Recorded, RecordError> {
    let cannot_write = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RecordError::Write { path, source }
    };
    let mut rows = match csv {
        Some(path) => Some(
            crate::files::stream(path)
                .and_then(|out| Rows::new(program, out))
                .map_err(cannot_write(path))?,
        ),
        None => None,
    };
    let options = EpisodeOptions {
        record: false,
        stop_at_objective: false,
    };
    let mut written: std::io::Result<()> = Ok(());
    let mut motion = MotionReader::new(&program.world);
    let mut kept = Kept::new();
    let mut last: Option<Sample> = None;
    let ran = run_episode_with(program, params, options, &mut |obs, ports| {
        if let Some(rows) = &mut rows
            && written.is_ok()
        {
            written = rows.step(obs, ports);
        }
        motion.step(obs);
        if pictures {
            kept.step(obs, ports);
        } else {
            // The summaries read the last step.
            last = Some(Sample {
                obs: obs.clone(),
                ports: ports.to_vec(),
            });
        }
    });
    let mut episode = ran.map_err(|e| RecordError::Run(e.to_string()))?;
    episode.trajectory = match pictures {
        true => kept.finish(),
        false => last.into_iter().collect(),
    };
    if let (Some(path), Some(rows)) = (csv, rows) {
        written
            .and_then(|()| rows.finish()?.finish())
            .map_err(cannot_write(path))?;
    }
    Ok(Recorded {
        episode,
        motion: motion.finish(),
    })
}
