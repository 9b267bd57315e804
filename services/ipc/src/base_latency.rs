//! The latency stages of whoever stands in for the robot bases — the world, or a bridge in its
//! place: tracks → command, the command's hop and the tick's jitter, budgets from `[deadlines]`.

use crate::{NodeContext, Result};
use fonav_latency::{LatencyRecorder, StageId};

/// The base side's recorder (`latency-<process>.*`) and its three stages.
pub struct BaseLatency {
    /// The recorder.
    pub rec: LatencyRecorder,
    /// From the tick's tracks going out to its command arriving.
    pub tracks_to_command: Option<StageId>,
    /// A command's age on arrival.
    pub hop_command: Option<StageId>,
    /// How late a real-time tick opened.
    pub tick_jitter: Option<StageId>,
}

impl BaseLatency {
    /// Starts the recorder for `process` in the run directory.
    pub fn spawn(ctx: &NodeContext, process: &str) -> Result<Self> {
        let d = &ctx.config.deadlines;
        let rec = LatencyRecorder::builder()
            .stage("tracks_to_command", d.tracks_to_command_s.ms())
            .stage("hop_command", d.hop_s.ms())
            .stage("tick_jitter", d.tick_jitter_s.ms())
            .spawn(&ctx.args.run_dir, process)?;
        Ok(Self {
            tracks_to_command: rec.stage_id("tracks_to_command"),
            hop_command: rec.stage_id("hop_command"),
            tick_jitter: rec.stage_id("tick_jitter"),
            rec,
        })
    }
}
