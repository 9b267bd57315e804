//! The grouper service: map stacks (and the tracks of the same tick) in, ellipse sets out. It
//! samples the stack where the predictor left it in shared memory, clusters the samples (CGF)
//! and publishes the horizon's ellipses to every MPC.

use crate::error::{Result, ipc};
use fonav_grouper::Cgf;
use fonav_ipc::ByTick;
use fonav_ipc::ports;
use fonav_ipc::{NodeArgs, NodeContext, attach, drain, read_tracks, wait_once, waitset};
use fonav_latency::LatencyRecorder;
use fonav_predictor::energy::{MapSampler, MapStack, PersonMaps};
use fonav_shared_types::raster::Grid;
use fonav_shared_types::wire::{
    ProbMapStackHeader, ProcessKind, TRACK_CONSTANT_VELOCITY, TRACK_MAPPED, TRACK_STANDING,
    monotonic_ns,
};
use fonav_shared_types::{Grouper, ObstacleForecast, Prediction, Track};
use glam::DVec2;
use std::time::{Duration, Instant};

/// Runs the grouper service until SIGTERM. Its samples come from a ChaCha8 stream seeded with
/// `--seed`, as the in-process predictor's do.
pub fn run(args: &NodeArgs) -> Result<()> {
    let mut ctx = NodeContext::start(ProcessKind::Grouper, 0, args)?;
    let cfg = ctx.config.clone();
    let horizon = cfg.timing.horizon_steps;
    let mut sampler = MapSampler::new(cfg.predictor.samples_per_map, args.seed);
    let mut cgf = Cgf::new(&cfg.cgf, cfg.pedestrian.radius_m.get());
    let tracks_ch = ports::tracks(&ctx.node, &ctx.prefix)?;
    let tracks_sub = tracks_ch.subscriber()?;
    let tracks_l = tracks_ch.listener()?;
    let maps_ch = ports::probmaps(&ctx.node, &ctx.prefix)?;
    let maps_sub = maps_ch.subscriber()?;
    let maps_l = maps_ch.listener()?;
    let ell_ch = ports::ellipses(&ctx.node, &ctx.prefix)?;
    let ell_pub = ell_ch.publisher()?;
    let ell_n = ell_ch.notifier()?;
    let rec = LatencyRecorder::builder()
        .stage("grouping", 50.0)
        .stage("hop_probmaps", 1.0)
        .spawn(&args.run_dir, "grouper")?;
    let (s_group, s_hop) = (rec.stage_id("grouping"), rec.stage_id("hop_probmaps"));
    let ws = waitset()?;
    let _g1 = attach(&ws, &tracks_l)?;
    let _g2 = attach(&ws, &maps_l)?;
    // The stack of tick k is answered with the tracks of tick k.
    let mut tracks = ByTick::<Vec<Track>>::default();
    let (mut people, mut prediction, mut forecast) = (
        Vec::<PersonMaps>::new(),
        Prediction::default(),
        ObstacleForecast::default(),
    );
    let mut pending = None;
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
            if let Err(e) = tracks.fill(s.header.tick, |t| read_tracks(&s, t)) {
                tracing::warn!("tracks refused: {e}");
            }
        }
        loop {
            let sample = match pending.take() {
                Some(s) => s,
                None => match maps_sub.receive().map_err(|e| ipc("receiving maps", &e))? {
                    Some(s) => {
                        if let Some(id) = s_hop {
                            let h: &ProbMapStackHeader = s.user_header();
                            rec.record(id, h.header.age_ns(monotonic_ns()));
                        }
                        s
                    }
                    None => break,
                },
            };
            let h = *sample.user_header();
            if let Err(e) = h.validate_with_payload(sample.payload().len()) {
                tracing::warn!("map stack refused: {e}");
                continue;
            }
            let tick = h.header.tick;
            let Some(tr) = tracks.get(tick) else {
                if !tracks.passed(tick) {
                    // Tracks of this tick not here yet: keep the stack until they are.
                    pending = Some(sample);
                    break;
                }
                continue; // older than the tracks we hold: stale
            };
            let t0 = Instant::now();
            if h.n_tracks as usize != tr.len() {
                tracing::warn!(
                    "map stack of tick {tick} answers {} tracks, the tracks have {}",
                    h.n_tracks,
                    tr.len()
                );
                continue;
            }
            people.clear();
            let mut k = 0;
            for &code in &h.track_status[..tr.len()] {
                people.push(match code {
                    TRACK_STANDING => PersonMaps::Standing,
                    TRACK_CONSTANT_VELOCITY => PersonMaps::ConstantVelocity,
                    TRACK_MAPPED => {
                        let c = &h.people[k];
                        k += 1;
                        PersonMaps::Mapped(Grid {
                            min: DVec2::new(c.min_x, c.min_y),
                            resolution: c.resolution,
                            width: c.width as usize,
                            height: c.height as usize,
                        })
                    }
                    _ => PersonMaps::Dropped,
                });
            }
            let (h_px, w_px) = h.map_shape();
            let stack = MapStack {
                maps: sample.payload(),
                maps_per_person: h.maps_per_person as usize,
                map_len: h_px * w_px,
            };
            sampler.sample(tr, &people, stack, horizon, &mut prediction);
            drop(sample);
            cgf.group(tr, &prediction, &mut forecast);
            let mut out = ell_pub.loan().map_err(|e| ipc("loaning ellipses", &e))?;
            if let Err(e) = out
                .payload_mut()
                .fill_from_forecast(ctx.header(tick), &forecast)
            {
                // Never drop an obstacle silently: the MPCs see this tick's set as missing.
                tracing::error!("ellipses of tick {tick} not sent: {e}");
                continue;
            }
            out.send().map_err(|e| ipc("sending ellipses", &e))?;
            if let Err(e) = ell_n.notify() {
                tracing::warn!("notifying the MPCs: {e}");
            }
            if let Some(id) = s_group {
                rec.record_since(id, t0);
            }
            last_tick = tick;
        }
        ctx.beat(last_tick);
    }
    Ok(())
}
