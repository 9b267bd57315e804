//! The predictor service: tracks in, probability-map stacks out. ONNX Runtime writes each stack
//! straight into the loaned shared-memory sample, which is then converted to probabilities in
//! place and sent: no copy of a map stack between inference and the grouper.
//!
//! The per-tick logic is [`PredictorMachine`]; this module is the iceoryx2 loop around it.

mod machine;

pub use machine::{Inference, PredictorMachine};

use crate::error::{NodeError, Result, ipc};
use fonav_ipc::ports::{self, Ipc, MAX_STACK_LEN};
use fonav_ipc::{NodeArgs, NodeContext, attach, drain, wait_once, waitset};
use fonav_latency::{LatencyRecorder, StageId};
use fonav_predictor::energy::MapInference;
use fonav_rt_config::Deadlines;
use fonav_shared_types::wire::{MAX_PEOPLE, ProbMapStackHeader, ProcessKind, Tracks, monotonic_ns};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Arguments of the predictor service.
#[derive(Debug, Clone, clap::Args)]
pub struct PredictorArgs {
    /// The ONNX model (its `.json` metadata beside it).
    #[arg(long)]
    pub model: PathBuf,
    /// Common service arguments.
    #[command(flatten)]
    pub node: NodeArgs,
}

type Machine = PredictorMachine<MapInference>;
type StackPublisher = Publisher<Ipc, [f32], ProbMapStackHeader>;

/// Runs the predictor service until SIGTERM.
pub fn run(args: &PredictorArgs) -> Result<()> {
    let mut ctx = NodeContext::start(ProcessKind::Predictor, 0, &args.node)?;
    let cfg = ctx.config.clone();
    let horizon = cfg.timing.horizon_steps;
    let inference = MapInference::load(
        &args.model,
        &cfg.predictor,
        horizon,
        cfg.timing.tick_s.get(),
        ctx.map.clone(),
    )?;
    if inference.maps_per_person() * inference.map_len() * MAX_PEOPLE > MAX_STACK_LEN {
        return Err(NodeError::Usage(format!(
            "{}: {} maps of {} pixels per person do not fit the map-stack service \
             (at most 20 maps of 64×64)",
            args.model.display(),
            inference.maps_per_person(),
            inference.map_len()
        )));
    }
    let mut machine = PredictorMachine::new(inference, horizon, cfg.predictor.threshold_ratio);
    let tracks_ch = ports::tracks(&ctx.node, &ctx.prefix)?;
    let tracks_sub = tracks_ch.subscriber()?;
    let tracks_l = tracks_ch.listener()?;
    let maps_ch = ports::probmaps(&ctx.node, &ctx.prefix)?;
    let maps_pub = maps_ch.publisher()?;
    let maps_n = maps_ch.notifier()?;
    let stages = Stages::spawn(&cfg.deadlines, &args.node.run_dir)?;
    let ws = waitset()?;
    let _guard = attach(&ws, &tracks_l)?;
    let mut last_tick = 0;
    ctx.beat(0);
    while ctx.running() {
        wait_once(&ws, Duration::from_millis(100));
        drain(&tracks_l);
        receive_tracks(&tracks_sub, &mut machine, &stages);
        if let Some(tick) = machine.take_tick() {
            let t0 = Instant::now();
            if publish_stack(&ctx, tick, &mut machine, &maps_pub, &stages)? {
                if let Err(e) = maps_n.notify() {
                    tracing::warn!("notifying the grouper: {e}");
                }
                stages.rec.record_since_opt(stages.tick, t0);
                if let Some(us) = machine.inference_us() {
                    stages.rec.record_opt(stages.inference, us * 1_000);
                }
                last_tick = tick;
            }
        }
        ctx.beat(last_tick);
    }
    Ok(())
}

/// Hands every waiting tracks message to the machine, recording each hop.
fn receive_tracks(sub: &Subscriber<Ipc, Tracks, ()>, machine: &mut Machine, stages: &Stages) {
    loop {
        let sample = match sub.receive() {
            Ok(Some(s)) => s,
            Ok(None) => break,
            Err(e) => {
                tracing::warn!("receiving tracks: {e}");
                break;
            }
        };
        let hop = sample.header.age_ns(monotonic_ns());
        stages.rec.record_opt(stages.hop, hop);
        if let Err(e) = machine.on_tracks(&sample) {
            tracing::warn!("tracks refused: {e}");
        }
    }
}

/// Runs the machine's tick into a loaned sample and sends it; on an inference failure, an
/// empty stack telling the grouper to extrapolate. False when the tick was not answered.
fn publish_stack(
    ctx: &NodeContext,
    tick: u64,
    machine: &mut Machine,
    publisher: &StackPublisher,
    stages: &Stages,
) -> Result<bool> {
    let t = Instant::now();
    let len = match machine.prepare(ctx.header(tick)) {
        Ok(len) => len,
        Err(e) => {
            tracing::error!("map stack of tick {tick} not sent: {e}");
            return Ok(false);
        }
    };
    stages.rec.record_since_opt(stages.prepare, t);
    let mut sample = publisher
        .loan_slice_uninit(len)
        .map_err(|e| ipc("loaning a map stack", &e))?;
    match machine.infer(sample.payload_mut()) {
        Ok(()) => {
            // SAFETY: `infer` returned Ok, so ORT wrote every element of the payload.
            let mut sample = unsafe { sample.assume_init() };
            let t = Instant::now();
            machine.to_probabilities(sample.payload_mut());
            stages.rec.record_since_opt(stages.convert, t);
            // Stamped at the hop itself: the hop's latency excludes the inference before it.
            *sample.user_header_mut() = machine.header(monotonic_ns());
            sample.send().map_err(|e| ipc("sending a map stack", &e))?;
        }
        Err(e) => {
            tracing::error!("inference failed: {e}; constant velocity this tick");
            drop(sample);
            let sample = publisher
                .loan_slice_uninit(0)
                .map_err(|e| ipc("loaning a map stack", &e))?;
            let mut sample = sample.write_from_fn(|_| 0.0);
            *sample.user_header_mut() = machine.header(monotonic_ns());
            sample.send().map_err(|e| ipc("sending a map stack", &e))?;
        }
    }
    Ok(true)
}

/// The predictor's latency stages, budgeted by `[deadlines]`.
struct Stages {
    rec: LatencyRecorder,
    inference: Option<StageId>,
    tick: Option<StageId>,
    prepare: Option<StageId>,
    convert: Option<StageId>,
    hop: Option<StageId>,
}

impl Stages {
    fn spawn(d: &Deadlines, run_dir: &Path) -> Result<Self> {
        let rec = LatencyRecorder::builder()
            .stage("inference_per_person", d.inference_per_person_s.ms())
            .stage("predict_tick", d.predict_tick_s.ms())
            .stage("prepare_input", d.predictor_stage_s.ms())
            .stage("to_probabilities", d.predictor_stage_s.ms())
            .stage("hop_tracks", d.hop_s.ms())
            .spawn(run_dir, "predictor")?;
        Ok(Self {
            inference: rec.stage_id("inference_per_person"),
            tick: rec.stage_id("predict_tick"),
            prepare: rec.stage_id("prepare_input"),
            convert: rec.stage_id("to_probabilities"),
            hop: rec.stage_id("hop_tracks"),
            rec,
        })
    }
}
