//! The predictor service: tracks in, probability-map stacks out. ONNX Runtime writes each stack
//! straight into the loaned shared-memory sample, which is then converted to probabilities in
//! place and sent: no copy of a map stack between inference and the grouper.

use crate::error::{NodeError, Result, ipc};
use fonav_ipc::ports::{self, MAX_STACK_LEN};
use fonav_ipc::{NodeArgs, NodeContext, attach, drain, read_tracks, wait_once, waitset};
use fonav_latency::LatencyRecorder;
use fonav_predictor::energy::{MapInference, PersonMaps};
use fonav_shared_types::Track;
use fonav_shared_types::wire::{
    CropGeometry, MAX_PEOPLE, ProbMapStackHeader, ProcessKind, TRACK_CONSTANT_VELOCITY,
    TRACK_DROPPED, TRACK_MAPPED, TRACK_STANDING, monotonic_ns,
};
use std::path::PathBuf;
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

/// Runs the predictor service until SIGTERM.
pub fn run(args: &PredictorArgs) -> Result<()> {
    let mut ctx = NodeContext::start(ProcessKind::Predictor, 0, &args.node)?;
    let cfg = ctx.config.clone();
    let horizon = cfg.timing.horizon_steps;
    let mut inference = MapInference::load(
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
    let tracks_ch = ports::tracks(&ctx.node, &ctx.prefix)?;
    let tracks_sub = tracks_ch.subscriber()?;
    let tracks_l = tracks_ch.listener()?;
    let maps_ch = ports::probmaps(&ctx.node, &ctx.prefix)?;
    let maps_pub = maps_ch.publisher()?;
    let maps_n = maps_ch.notifier()?;
    let rec = LatencyRecorder::builder()
        .stage("inference_per_person", 3.0)
        .stage("predict_tick", 50.0)
        .stage("prepare_input", 5.0)
        .stage("to_probabilities", 5.0)
        .stage("hop_tracks", 1.0)
        .spawn(&args.node.run_dir, "predictor")?;
    let (s_inf, s_tick, s_hop) = (
        rec.stage_id("inference_per_person"),
        rec.stage_id("predict_tick"),
        rec.stage_id("hop_tracks"),
    );
    let parts = Parts {
        rec: &rec,
        prepare: rec.stage_id("prepare_input"),
        convert: rec.stage_id("to_probabilities"),
    };
    let ws = waitset()?;
    let _guard = attach(&ws, &tracks_l)?;
    let (mut tracks, mut people) = (Vec::<Track>::new(), Vec::<PersonMaps>::new());
    let mut last_tick = 0;
    ctx.beat(0);
    while ctx.running() {
        wait_once(&ws, Duration::from_millis(100));
        drain(&tracks_l);
        let mut fresh = None;
        loop {
            let sample = match tracks_sub.receive() {
                Ok(Some(s)) => s,
                Ok(None) => break,
                Err(e) => {
                    tracing::warn!("receiving tracks: {e}");
                    break;
                }
            };
            if let Some(id) = s_hop {
                rec.record(id, sample.header.age_ns(monotonic_ns()));
            }
            match read_tracks(&sample, &mut tracks) {
                Ok(()) => fresh = Some(sample.header.tick),
                Err(e) => tracing::warn!("tracks refused: {e}"),
            }
        }
        if let Some(tick) = fresh {
            let t0 = Instant::now();
            let people_n = tracks.len();
            publish_stack(
                &ctx,
                tick,
                &tracks,
                &mut people,
                &mut inference,
                &maps_pub,
                cfg.predictor.threshold_ratio,
                horizon,
                &parts,
            )?;
            if let Err(e) = maps_n.notify() {
                tracing::warn!("notifying the grouper: {e}");
            }
            if let Some(id) = s_tick {
                rec.record_since(id, t0);
            }
            if let (Some(id), Some(us)) = (s_inf, last_inference_us(&inference, people_n)) {
                rec.record(id, us * 1_000);
            }
            last_tick = tick;
        }
        ctx.beat(last_tick);
    }
    Ok(())
}

/// The latest per-person inference time, µs, if the tick ran the network.
fn last_inference_us(inference: &MapInference, people: usize) -> Option<u64> {
    (people > 0 && inference.output_len() > 0).then(|| inference.last_per_person_us())
}

/// Where the parts of a tick outside ONNX Runtime are recorded.
struct Parts<'a> {
    rec: &'a LatencyRecorder,
    prepare: Option<fonav_latency::StageId>,
    convert: Option<fonav_latency::StageId>,
}

impl Parts<'_> {
    fn record(&self, stage: Option<fonav_latency::StageId>, since: Instant) {
        if let Some(id) = stage {
            self.rec.record_since(id, since);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn publish_stack(
    ctx: &NodeContext,
    tick: u64,
    tracks: &[Track],
    people: &mut Vec<PersonMaps>,
    inference: &mut MapInference,
    publisher: &iceoryx2::port::publisher::Publisher<ports::Ipc, [f32], ProbMapStackHeader>,
    threshold_ratio: f64,
    horizon: usize,
    parts: &Parts,
) -> Result<()> {
    let t = Instant::now();
    inference.prepare(&tracks[..tracks.len().min(MAX_PEOPLE)], people);
    parts.record(parts.prepare, t);
    let mut header = ProbMapStackHeader {
        header: ctx.header(tick),
        maps_per_person: inference.maps_per_person() as u32,
        n_tracks: people.len() as u32,
        ..Default::default()
    };
    let mut k = 0;
    for (i, (p, t)) in people.iter().zip(tracks).enumerate() {
        header.track_status[i] = match p {
            PersonMaps::Dropped => TRACK_DROPPED,
            PersonMaps::Standing => TRACK_STANDING,
            PersonMaps::ConstantVelocity => TRACK_CONSTANT_VELOCITY,
            PersonMaps::Mapped(g) => {
                header.people[k] = CropGeometry {
                    id: t.id,
                    width: g.width as u32,
                    height: g.height as u32,
                    _pad: 0,
                    min_x: g.min.x,
                    min_y: g.min.y,
                    resolution: g.resolution,
                };
                k += 1;
                TRACK_MAPPED
            }
        };
    }
    header.n_people = k as u32;
    let mut sample = publisher
        .loan_slice_uninit(inference.output_len())
        .map_err(|e| ipc("loaning a map stack", &e))?;
    match inference.infer(sample.payload_mut()) {
        Ok(()) => {
            // SAFETY: `infer` returned Ok, so ORT wrote every element of the payload.
            let mut sample = unsafe { sample.assume_init() };
            let t = Instant::now();
            inference.to_probabilities(horizon, threshold_ratio, sample.payload_mut());
            parts.record(parts.convert, t);
            // Stamped at the hop itself: the hop's latency excludes the inference before it.
            header.header.stamp_ns = monotonic_ns();
            *sample.user_header_mut() = header;
            sample.send().map_err(|e| ipc("sending a map stack", &e))?;
        }
        Err(e) => {
            // The grouper must not go blind: an empty stack telling it to extrapolate.
            tracing::error!("inference failed: {e}; constant velocity this tick");
            drop(sample);
            for s in &mut header.track_status[..people.len()] {
                if *s == TRACK_MAPPED {
                    *s = TRACK_CONSTANT_VELOCITY;
                }
            }
            header.n_people = 0;
            let sample = publisher
                .loan_slice_uninit(0)
                .map_err(|e| ipc("loaning a map stack", &e))?;
            let mut sample = sample.write_from_fn(|_| 0.0);
            *sample.user_header_mut() = header;
            sample.send().map_err(|e| ipc("sending a map stack", &e))?;
        }
    }
    Ok(())
}
