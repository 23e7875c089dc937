//! Any text that checks clean, run for a short while in the built-in world and on the
//! DOT writer: neither may panic, and the run's torques stay finite unless it diverged.
#![no_main]

use egc::check::check_source;
use egc::exec::episode::{EpisodeOptions, StopReason, run_episode};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let checked = check_source(source);
    let Some(program) = &checked.program else {
        return;
    };
    let _ = egc::fmt::dot::to_dot("fuzz", source, &checked.file, program);
    let mut program = program.clone();
    // Keep each input cheap: at most 0.2 s of simulated time.
    program.world.duration = program.world.duration.min(0.2);
    let params = program.graph.initial_params();
    let options = EpisodeOptions {
        record: true,
        stop_at_objective: false,
    };
    if let Ok(ep) = run_episode(&program, &params, options)
        && !matches!(ep.stop, StopReason::Diverged(_))
    {
        for s in &ep.trajectory {
            assert!(s.ports.iter().all(|v| v.is_finite()), "finite torques");
        }
    }
});
