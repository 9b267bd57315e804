//! The grouper service: map stacks (and the tracks of the same tick) in, ellipse sets out. It
//! samples the stack where the predictor left it in shared memory, clusters the samples (CGF)
//! and publishes the horizon's ellipses to every MPC.
//!
//! The per-tick logic is [`GrouperMachine`]; this module is the iceoryx2 loop around it.

mod machine;

pub use machine::{GrouperMachine, Sampled, Stack, StackRefused};

use crate::error::{Result, ipc};
use fonav_grouper::Cgf;
use fonav_ipc::ports::{self, Ipc};
use fonav_ipc::{NodeArgs, NodeContext, attach, drain, wait_once, waitset};
use fonav_latency::{LatencyRecorder, StageId};
use fonav_predictor::energy::MapSampler;
use fonav_shared_types::ObstacleForecast;
use fonav_shared_types::wire::{EllipseSet, ProbMapStackHeader, ProcessKind, monotonic_ns};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::sample::Sample;
use std::time::{Duration, Instant};

type StackSample = Sample<Ipc, [f32], ProbMapStackHeader>;

/// Runs the grouper service until SIGTERM. Its samples come from a ChaCha8 stream seeded with
/// `--seed`, as the in-process predictor's do.
pub fn run(args: &NodeArgs) -> Result<()> {
    let mut ctx = NodeContext::start(ProcessKind::Grouper, 0, args)?;
    let cfg = ctx.config.clone();
    let mut machine = GrouperMachine::new(
        MapSampler::new(cfg.predictor.samples_per_map, args.seed),
        Cgf::new(&cfg.cgf, cfg.pedestrian.radius_m.get()),
        cfg.timing.horizon_steps,
    );
    let tracks_ch = ports::tracks(&ctx.node, &ctx.prefix)?;
    let tracks_sub = tracks_ch.subscriber()?;
    let tracks_l = tracks_ch.listener()?;
    let maps_ch = ports::probmaps(&ctx.node, &ctx.prefix)?;
    let maps_l = maps_ch.listener()?;
    let ell_ch = ports::ellipses(&ctx.node, &ctx.prefix)?;
    let d = &cfg.deadlines;
    let rec = LatencyRecorder::builder()
        .stage("grouping", d.grouping_s.ms())
        .stage("hop_probmaps", d.hop_s.ms())
        .spawn(&args.run_dir, "grouper")?;
    let mut io = Io {
        stacks: maps_ch.subscriber()?,
        pending: None,
        publisher: ell_ch.publisher()?,
        notifier: ell_ch.notifier()?,
        s_group: rec.stage_id("grouping"),
        s_hop: rec.stage_id("hop_probmaps"),
        rec,
    };
    let ws = waitset()?;
    let _g1 = attach(&ws, &tracks_l)?;
    let _g2 = attach(&ws, &maps_l)?;
    let mut last_tick = 0;
    ctx.beat(0);
    while ctx.running() {
        wait_once(&ws, Duration::from_millis(100));
        drain(&tracks_l);
        drain(&maps_l);
        while let Some(s) = tracks_sub
            .receive()
            .map_err(|e| ipc("receiving tracks", &e))?
        {
            if let Err(e) = machine.on_tracks(&s) {
                tracing::warn!("tracks refused: {e}");
            }
        }
        if let Some(tick) = io.answer_stacks(&ctx, &mut machine)? {
            last_tick = tick;
        }
        ctx.beat(last_tick);
    }
    Ok(())
}

/// The grouper's ports, the stack it keeps for tracks still to come, and its latency stages.
struct Io {
    stacks: Subscriber<Ipc, [f32], ProbMapStackHeader>,
    pending: Option<StackSample>,
    publisher: Publisher<Ipc, EllipseSet, ()>,
    notifier: Notifier<Ipc>,
    rec: LatencyRecorder,
    s_group: Option<StageId>,
    s_hop: Option<StageId>,
}

impl Io {
    /// Offers the kept stack, then every new one, to the machine and sends the ellipses of
    /// each it samples; stops at a stack that must wait for its tracks. Returns the last tick
    /// answered.
    fn answer_stacks(
        &mut self,
        ctx: &NodeContext,
        machine: &mut GrouperMachine,
    ) -> Result<Option<u64>> {
        let mut answered = None;
        while let Some(sample) = self.next_stack()? {
            let t0 = Instant::now();
            let sampled = match machine.on_stack(sample.user_header(), sample.payload()) {
                Stack::Sampled(s) => s,
                Stack::Wait => {
                    // Tracks of this tick not here yet: keep the stack until they are.
                    self.pending = Some(sample);
                    break;
                }
                Stack::Stale => continue,
                Stack::Refused(e) => {
                    tracing::warn!("{e}");
                    continue;
                }
            };
            // Sampling is done with the shared memory: release it before grouping.
            drop(sample);
            let tick = sampled.tick();
            let forecast = sampled.group();
            if self.send(ctx, tick, forecast)? {
                self.rec.record_since_opt(self.s_group, t0);
                answered = Some(tick);
            }
        }
        Ok(answered)
    }

    /// The kept stack, else the next received one (recording its hop).
    fn next_stack(&mut self) -> Result<Option<StackSample>> {
        if let Some(s) = self.pending.take() {
            return Ok(Some(s));
        }
        let s = self
            .stacks
            .receive()
            .map_err(|e| ipc("receiving maps", &e))?;
        if let Some(s) = &s {
            let hop = s.user_header().header.age_ns(monotonic_ns());
            self.rec.record_opt(self.s_hop, hop);
        }
        Ok(s)
    }

    /// Sends `forecast` as the ellipse set of `tick` and wakes the MPCs; false when it does
    /// not fit the message.
    fn send(&self, ctx: &NodeContext, tick: u64, forecast: &ObstacleForecast) -> Result<bool> {
        let mut out = self
            .publisher
            .loan()
            .map_err(|e| ipc("loaning ellipses", &e))?;
        if let Err(e) = out
            .payload_mut()
            .fill_from_forecast(ctx.header(tick), forecast)
        {
            // Never drop an obstacle silently: the MPCs see this tick's set as missing.
            tracing::error!("ellipses of tick {tick} not sent: {e}");
            return Ok(false);
        }
        out.send().map_err(|e| ipc("sending ellipses", &e))?;
        if let Err(e) = self.notifier.notify() {
            tracing::warn!("notifying the MPCs: {e}");
        }
        Ok(true)
    }
}
