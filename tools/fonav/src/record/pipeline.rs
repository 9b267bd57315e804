//! `fonav run --record FILE`: the recording of a pipeline run, made after it from what the run
//! directory keeps. A record holds poses, commands and people per tick but no plans or
//! forecasts, which pass between processes and are not stored; in lockstep the pipeline's
//! episodes are deterministic, so each is replayed in-process from the same seed with the same
//! model, and where the replay's record equals the pipeline's (bit for bit) its plans and
//! forecasts are recorded too — the file then equals `fonav eval --record`'s. A real-time run,
//! or a lockstep episode whose replay differs, is recorded from its record alone.

use super::{EpisodeView, Seen, watch};
use crate::error::CliError;
use crate::run::{Prepared, RunArgs};
use fonav_harness::{AgentSpec, ControllerKind};
use fonav_shared_types::RobotTask;
use fonav_sim::{EndReason, EpisodeRecord, Stepper, run_episode, run_seed};
use std::path::Path;

/// True if `replay` is the pipeline's episode `run`: equal, or — where `--duration` cut the
/// pipeline's episode short — its first `run.ticks` ticks equal, bit for bit.
fn replays(replay: &EpisodeRecord, run: &EpisodeRecord) -> bool {
    if replay == run {
        return true;
    }
    run.end == EndReason::Timeout
        && replay.ticks > run.ticks
        && replay.robots.len() == run.robots.len()
        && replay
            .robots
            .iter()
            .zip(&run.robots)
            .all(|(a, b)| prefix(&a.poses, &b.poses) && prefix(&a.commands, &b.commands))
        && prefix(&replay.people, &run.people)
}

/// True if `b` is the start of `a`.
fn prefix<T: PartialEq>(a: &[T], b: &[T]) -> bool {
    a.len() >= b.len() && a[..b.len()] == *b
}

/// What an episode's recording is made of.
struct Source {
    tasks: Vec<RobotTask>,
    seen: Option<Vec<Seen>>,
}

/// Writes the run's episodes (`records`, in order) to `path`; returns how many of them carry
/// plans and forecasts (replayed in lockstep).
pub(crate) fn write(
    path: &Path,
    p: &Prepared,
    records: &[EpisodeRecord],
    args: &RunArgs,
) -> Result<usize, CliError> {
    let spec = AgentSpec::new(ControllerKind::Mpc, args.predictor).with_model(&p.model);
    let sources = records
        .iter()
        .map(|r| {
            let seed = run_seed(args.seed, r.run);
            if !args.lockstep {
                let stepper = Stepper::new(&p.scenario, &p.config, r.run, seed);
                return Ok(Source {
                    tasks: stepper.tasks().to_vec(),
                    seen: None,
                });
            }
            let mut agents = spec.build(&p.scenario, &p.config, seed)?;
            let mut seen = Vec::new();
            let ep = run_episode(
                &p.scenario,
                &p.config,
                r.run,
                seed,
                &mut agents,
                Some(&mut watch(&mut seen)),
            );
            let same = replays(&ep.record, r);
            if !same {
                tracing::warn!(
                    "--record: episode {} replayed in-process differs from the pipeline's \
                     record (a chained episode after the first need not equal `fonav eval`'s \
                     run); its recording has the record only: no plans or forecasts",
                    r.run
                );
            }
            seen.truncate(r.ticks as usize);
            Ok(Source {
                tasks: ep.tasks,
                seen: same.then_some(seen),
            })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let views: Vec<EpisodeView<'_>> = records
        .iter()
        .zip(&sources)
        .map(|(record, s)| EpisodeView {
            scenario: &p.scenario,
            config: &p.config,
            tasks: &s.tasks,
            record,
            seen: s.seen.as_deref(),
            timing: None,
        })
        .collect();
    super::write_file(path, &views)?;
    Ok(sources.iter().filter(|s| s.seen.is_some()).count())
}
