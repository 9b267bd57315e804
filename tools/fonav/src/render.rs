//! `fonav render`: one episode as an animated GIF — map, reference paths, robots with their
//! trails and plans, people, and the predicted obstacles the controllers saw.

use crate::error::CliError;
use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_rt_config::Config;
use fonav_shared_types::{Ellipse, Plan, Pose, RobotTask};
use fonav_sim::{EpisodeRecord, Frame, Scenario, run_episode, run_seed};
use glam::DVec2;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Arguments of `fonav render`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Scenario: a built-in name or a TOML file.
    #[arg(long, default_value = "s3")]
    pub scenario: String,
    /// Controller of every robot.
    #[arg(long, value_enum, default_value = "rpp")]
    pub controller: ControllerKind,
    /// Motion predictor.
    #[arg(long, value_enum, default_value = "none")]
    pub predictor: PredictorKind,
    /// ONNX model of a learned predictor (default: the shipped `<map>-<loss>.onnx`).
    #[arg(long, value_name = "FILE")]
    pub model: Option<std::path::PathBuf>,
    /// Evaluation seed (the same as `fonav eval --seed`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Which run of that evaluation to show.
    #[arg(long, default_value_t = 0)]
    pub run: u32,
    /// Output GIF.
    #[arg(long, default_value = "fonav.gif")]
    pub out: PathBuf,
    /// Pixels per metre.
    #[arg(long, default_value_t = 16.0)]
    pub scale: f64,
    /// Draw every n-th tick.
    #[arg(long, default_value_t = 1)]
    pub every: u64,
    #[command(flatten)]
    /// Configuration.
    pub config: ConfigLayers,
}

/// What one GIF frame shows.
struct Snapshot {
    robots: Vec<Pose>,
    people: Vec<DVec2>,
    plans: Vec<Plan>,
    ellipses: Vec<(usize, Ellipse)>,
}

const ROBOT_COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];
const PERSON: RGBColor = RGBColor(214, 39, 40);
const WALL: RGBColor = RGBColor(60, 60, 60);

/// Runs one episode and writes it as a GIF.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    if !(args.scale.is_finite() && args.scale > 0.0 && args.scale <= 100.0) {
        return Err(CliError::Usage(format!(
            "--scale {} must be in (0, 100] px/m",
            args.scale
        )));
    }
    let scenario = Scenario::load(&args.scenario)?;
    let config = crate::config::build(&args.config, Some(&scenario))?;
    let seed = run_seed(args.seed, args.run);
    let mut spec = AgentSpec::new(args.controller, args.predictor);
    spec.model = args.model.clone();
    let mut agents = spec.build(&scenario, &config, seed)?;
    let every = args.every.max(1);
    let mut frames: Vec<Snapshot> = Vec::new();
    let mut record = |f: &Frame<'_>| {
        if f.tick.is_multiple_of(every) {
            let ellipses = f
                .forecast
                .slots
                .iter()
                .enumerate()
                .flat_map(|(k, s)| s.iter().map(move |e| (k, *e)))
                .collect();
            frames.push(Snapshot {
                robots: f.robots.clone(),
                people: f.people.clone(),
                plans: f.plans.to_vec(),
                ellipses,
            });
        }
    };
    let ep = run_episode(
        &scenario,
        &config,
        args.run,
        seed,
        &mut agents,
        Some(&mut record),
    );
    let start: Vec<Pose> = ep.record.robots.iter().map(|r| r.poses[0]).collect();
    let delay_ms = (config.timing.tick_s.get() * 1000.0 * every as f64) as u32;
    let gif = Gif {
        path: &args.out,
        scenario: &scenario,
        config: &config,
        tasks: &ep.tasks,
        scale: args.scale,
        delay_ms,
    };
    gif.write(&start, &frames)?;
    eprintln!(
        "{}: {} frames, episode ended {:?} after {} ticks",
        args.out.display(),
        frames.len(),
        ep.record.end,
        ep.record.ticks
    );
    Ok(())
}

/// Writes an episode's GIF from its record alone (robots and people; no plans or ellipses,
/// which a record does not keep): what `fonav run` draws after a pipeline run.
pub fn gif_from_record(
    path: &Path,
    scenario: &Scenario,
    config: &Config,
    tasks: &[RobotTask],
    record: &EpisodeRecord,
    every: u64,
) -> Result<(), CliError> {
    let every = every.max(1);
    let start: Vec<Pose> = record.robots.iter().map(|r| r.poses[0]).collect();
    let frames: Vec<Snapshot> = (0..=record.ticks)
        .step_by(every as usize)
        .map(|t| Snapshot {
            robots: record
                .robots
                .iter()
                .map(|r| r.poses[(t as usize).min(r.poses.len() - 1)])
                .collect(),
            people: record
                .people
                .get(t as usize)
                .map(|ps| ps.iter().map(|p| DVec2::new(p[0], p[1])).collect())
                .unwrap_or_default(),
            plans: Vec::new(),
            ellipses: Vec::new(),
        })
        .collect();
    let gif = Gif {
        path,
        scenario,
        config,
        tasks,
        scale: 16.0,
        delay_ms: (config.timing.tick_s.get() * 1000.0 * every as f64) as u32,
    };
    gif.write(&start, &frames)
}

/// What a GIF is drawn from besides its frames.
struct Gif<'a> {
    path: &'a Path,
    scenario: &'a Scenario,
    config: &'a Config,
    tasks: &'a [RobotTask],
    scale: f64,
    delay_ms: u32,
}

impl Gif<'_> {
    fn write(&self, start: &[Pose], frames: &[Snapshot]) -> Result<(), CliError> {
        let Self {
            path,
            scenario,
            config,
            tasks,
            scale,
            delay_ms,
        } = *self;
        let (min, max) = scenario.map.geometry.boundary.bounds();
        let size = ((max - min) * scale).ceil();
        let (w, h) = (size.x as u32, size.y as u32);
        let root = BitMapBackend::gif(path, (w, h), delay_ms)
            .map_err(|e| CliError::Run(format!("{}: {e}", path.display())))?
            .into_drawing_area();
        let draw_err = |e: DrawingAreaErrorKind<_>| {
            CliError::Run(format!("drawing {}: {e:?}", path.display()))
        };
        let mut trails: Vec<Vec<(f64, f64)>> = start.iter().map(|p| vec![(p.x, p.y)]).collect();
        let mut people_trails: Vec<Vec<(f64, f64)>> = Vec::new();
        for snap in frames {
            root.fill(&WHITE).map_err(draw_err)?;
            let chart = root.apply_coord_spec(Cartesian2d::<RangedCoordf64, RangedCoordf64>::new(
                min.x..max.x,
                max.y..min.y,
                (0..w as i32, 0..h as i32),
            ));
            // The y range is given top-down because pixel rows grow downwards.
            for o in &scenario.map.geometry.obstacles {
                let pts: Vec<(f64, f64)> = o.vertices().iter().map(|v| (v.x, v.y)).collect();
                chart
                    .draw(&Polygon::new(pts, WALL.filled()))
                    .map_err(draw_err)?;
            }
            for (i, task) in tasks.iter().enumerate() {
                let c = ROBOT_COLOURS[i % ROBOT_COLOURS.len()].mix(0.35);
                let pts: Vec<(f64, f64)> = task
                    .reference
                    .iter()
                    .map(|r| (r.position.x, r.position.y))
                    .collect();
                chart
                    .draw(&PathElement::new(pts, c.stroke_width(1)))
                    .map_err(draw_err)?;
            }
            for &(k, e) in &snap.ellipses {
                let alpha = if k == 0 {
                    0.6
                } else {
                    0.25 * (1.0 - k as f64 / 21.0).max(0.1)
                };
                chart
                    .draw(&Polygon::new(
                        ellipse_outline(&e),
                        PERSON.mix(alpha * e.weight.clamp(0.2, 1.0)).filled(),
                    ))
                    .map_err(draw_err)?;
            }
            people_trails.resize_with(snap.people.len(), Vec::new);
            for (t, p) in people_trails.iter_mut().zip(&snap.people) {
                t.push((p.x, p.y));
                chart
                    .draw(&PathElement::new(
                        t.clone(),
                        PERSON.mix(0.5).stroke_width(1),
                    ))
                    .map_err(draw_err)?;
                chart
                    .draw(&Circle::new(
                        (p.x, p.y),
                        metres(config.pedestrian.radius_m.get(), scale),
                        PERSON.filled(),
                    ))
                    .map_err(draw_err)?;
            }
            for plan in &snap.plans {
                let c = ROBOT_COLOURS[plan.robot_id as usize % ROBOT_COLOURS.len()];
                let pts: Vec<(f64, f64)> = plan.states.iter().map(|s| (s.x, s.y)).collect();
                chart
                    .draw(&PathElement::new(pts, c.stroke_width(2)))
                    .map_err(draw_err)?;
            }
            for (i, (p, trail)) in snap.robots.iter().zip(trails.iter_mut()).enumerate() {
                let c = ROBOT_COLOURS[i % ROBOT_COLOURS.len()];
                trail.push((p.x, p.y));
                chart
                    .draw(&PathElement::new(trail.clone(), c.stroke_width(2)))
                    .map_err(draw_err)?;
                let r = config.robot.radius_m.get();
                chart
                    .draw(&Circle::new((p.x, p.y), metres(r, scale), c.filled()))
                    .map_err(draw_err)?;
                let nose = (p.x + 2.0 * r * p.theta.cos(), p.y + 2.0 * r * p.theta.sin());
                chart
                    .draw(&PathElement::new(
                        vec![(p.x, p.y), nose],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(draw_err)?;
            }
            root.present().map_err(draw_err)?;
        }
        Ok(())
    }
}

fn metres(m: f64, scale: f64) -> i32 {
    (m * scale).round().max(1.0) as i32
}

fn ellipse_outline(e: &Ellipse) -> Vec<(f64, f64)> {
    let (s, c) = e.angle.sin_cos();
    (0..24)
        .map(|i| {
            let t = i as f64 / 24.0 * std::f64::consts::TAU;
            let (x, y) = (e.semi_axes.x * t.cos(), e.semi_axes.y * t.sin());
            (e.centre.x + c * x - s * y, e.centre.y + s * x + c * y)
        })
        .collect()
}
