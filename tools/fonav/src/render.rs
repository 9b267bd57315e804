//! `fonav render`: one episode as an animated GIF — map, reference paths, robots with their
//! trails and plans, people, and the predicted obstacles the controllers saw.

use crate::error::CliError;
use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_rt_config::Config;
use fonav_shared_types::{Decision, Ellipse, Plan, Pose, RobotTask};
use fonav_sim::{Collision, Episode, EpisodeRecord, Frame, Scenario, run_episode, run_seed};
use glam::DVec2;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

mod gif;
mod panel;

pub(crate) use gif::Gif;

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

/// What one frame shows.
pub(crate) struct Snapshot {
    /// The tick just completed.
    pub(crate) tick: u64,
    /// Robot poses, by id.
    pub(crate) robots: Vec<Pose>,
    /// Each robot's speed command in the tick just completed (signed), m/s.
    pub(crate) speeds: Vec<f64>,
    /// The way past people each robot's MPC chose in that tick (`None`: it did not choose).
    pub(crate) decisions: Vec<Option<Decision>>,
    /// Every person by id; `None` before it appears (`start_delay_s`), so it is not drawn.
    pub(crate) people: Vec<Option<DVec2>>,
    /// The plans the controllers returned this tick.
    pub(crate) plans: Vec<Plan>,
    /// The forecast's ellipses with their slot (0: now).
    pub(crate) ellipses: Vec<(usize, Ellipse)>,
}

impl Snapshot {
    /// What the observer saw after a tick; `appear` is each person's appearance tick.
    fn of(f: &Frame<'_>, appear: &[u64]) -> Self {
        let ellipses = f
            .forecast
            .slots
            .iter()
            .enumerate()
            .flat_map(|(k, s)| s.iter().map(move |e| (k, *e)))
            .collect();
        Self {
            tick: f.tick,
            robots: f.robots.clone(),
            speeds: f.commands.iter().map(|c| c.v).collect(),
            decisions: f.decisions.to_vec(),
            people: f
                .people
                .iter()
                .enumerate()
                .map(|(j, p)| (appear.get(j).is_none_or(|&a| f.tick >= a)).then_some(*p))
                .collect(),
            plans: f.plans.to_vec(),
            ellipses,
        }
    }
}

/// An episode re-run with an observer.
pub(crate) struct Recording {
    /// The episode (its record is the evaluation's: same scenario, config, run and seed).
    pub(crate) episode: Episode,
    /// Every `every`-th tick and always the last one, so the frames end on how the episode
    /// ended (the contact or the time-out).
    pub(crate) frames: Vec<Snapshot>,
}

impl Recording {
    /// The robots' start poses (the trails' first points).
    pub(crate) fn start(&self) -> Vec<Pose> {
        self.episode
            .record
            .robots
            .iter()
            .map(|r| r.poses[0])
            .collect()
    }
}

/// Runs episode `run` of `scenario` with `spec`'s algorithms seeded with `seed` (the episode's
/// own seed, `run_seed` already applied) and keeps every `every`-th frame and the last one.
/// In-process episodes are deterministic, so this is the very episode `fonav eval` ran for the
/// same (scenario, config, spec, run, seed).
pub(crate) fn record_episode(
    scenario: &Scenario,
    config: &Config,
    spec: &AgentSpec,
    run: u32,
    seed: u64,
    every: u64,
) -> Result<Recording, CliError> {
    let mut agents = spec.build(scenario, config, seed)?;
    let tick_s = config.timing.tick_s.get();
    let appear: Vec<u64> = (0..scenario.file.people.len())
        .map(|j| scenario.person_appear_tick(j, tick_s))
        .collect();
    let every = every.max(1);
    let mut frames: Vec<Snapshot> = Vec::new();
    let mut last: Option<Snapshot> = None;
    let mut observe = |f: &Frame<'_>| {
        let snap = Snapshot::of(f, &appear);
        if f.tick.is_multiple_of(every) {
            frames.push(snap);
            last = None;
        } else {
            last = Some(snap);
        }
    };
    let episode = run_episode(scenario, config, run, seed, &mut agents, Some(&mut observe));
    frames.extend(last);
    Ok(Recording { episode, frames })
}

const ROBOT_COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];
const PERSON: RGBColor = RGBColor(214, 39, 40);
const WALL: RGBColor = RGBColor(60, 60, 60);
/// Outside the map's boundary (seen where a cropped window reaches past it).
const OUTSIDE: RGBColor = RGBColor(225, 225, 225);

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
    let every = args.every.max(1);
    let rec = record_episode(&scenario, &config, &spec, args.run, seed, every)?;
    let ep = &rec.episode;
    let gif = Gif {
        path: &args.out,
        scene: Scene {
            scenario: &scenario,
            config: &config,
            tasks: &ep.tasks,
        },
        scale: args.scale,
        delay_ms: frame_delay_ms(&config, every),
        contact: ep.record.collision,
        hold_frames: 0,
    };
    gif.write(&rec.start(), &rec.frames)?;
    eprintln!(
        "{}: {} frames, episode ended {:?} after {} ticks",
        args.out.display(),
        rec.frames.len(),
        ep.record.end,
        ep.record.ticks
    );
    if let Some(tally) = panel::decision_tally(&rec.frames) {
        eprintln!("decisions in the drawn frames: {tally}");
    }
    Ok(())
}

/// Milliseconds a frame stands for when every `every`-th tick is drawn.
pub(crate) fn frame_delay_ms(config: &Config, every: u64) -> u32 {
    (config.timing.tick_s.get() * 1000.0 * every as f64) as u32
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
    let mut ticks: Vec<u64> = (0..=record.ticks).step_by(every as usize).collect();
    if ticks.last() != Some(&record.ticks) {
        ticks.push(record.ticks);
    }
    let frames: Vec<Snapshot> = ticks
        .into_iter()
        .map(|t| Snapshot {
            tick: t,
            robots: record
                .robots
                .iter()
                .map(|r| r.poses[(t as usize).min(r.poses.len() - 1)])
                .collect(),
            // commands[t - 1] moved the robot to poses[t]; none before the first tick or
            // after the robot finished.
            speeds: record
                .robots
                .iter()
                .map(|r| {
                    (t as usize)
                        .checked_sub(1)
                        .and_then(|k| r.commands.get(k))
                        .map_or(0.0, |c| c.v)
                })
                .collect(),
            people: record
                .people
                .get(t as usize)
                .map(|ps| {
                    ps.iter()
                        .enumerate()
                        .map(|(j, p)| {
                            record
                                .person_present(j, t as usize)
                                .then(|| DVec2::new(p[0], p[1]))
                        })
                        .collect()
                })
                .unwrap_or_default(),
            decisions: Vec::new(),
            plans: Vec::new(),
            ellipses: Vec::new(),
        })
        .collect();
    let gif = Gif {
        path,
        scene: Scene {
            scenario,
            config,
            tasks,
        },
        scale: 16.0,
        delay_ms: frame_delay_ms(config, every),
        contact: record.collision,
        hold_frames: 0,
    };
    gif.write(&start, &frames)
}

/// What every frame of an episode shares: the map, the robots' tasks and the radii.
#[derive(Clone, Copy)]
pub(crate) struct Scene<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) config: &'a Config,
    pub(crate) tasks: &'a [RobotTask],
}

impl Scene<'_> {
    /// The map's bounds (min, max), world metres.
    pub(crate) fn bounds(&self) -> (DVec2, DVec2) {
        self.scenario.map.geometry.boundary.bounds()
    }
}

/// The trails drawn behind robots and people, grown frame by frame.
pub(crate) struct Trails {
    robots: Vec<Vec<(f64, f64)>>,
    people: Vec<Vec<(f64, f64)>>,
}

impl Trails {
    /// Trails that start at the robots' start poses (people's start where they appear).
    pub(crate) fn new(start: &[Pose]) -> Self {
        Self {
            robots: start.iter().map(|p| vec![(p.x, p.y)]).collect(),
            people: Vec::new(),
        }
    }

    /// Extends every trail with a frame's positions (absent people add none).
    pub(crate) fn push(&mut self, snap: &Snapshot) {
        self.robots.resize_with(snap.robots.len(), Vec::new);
        for (t, p) in self.robots.iter_mut().zip(&snap.robots) {
            t.push((p.x, p.y));
        }
        self.people.resize_with(snap.people.len(), Vec::new);
        for (t, p) in self.people.iter_mut().zip(&snap.people) {
            if let Some(p) = p {
                t.push((p.x, p.y));
            }
        }
    }
}

/// Draws one frame onto all of `area`, showing the world window `window` (min, max corners,
/// metres; its aspect should match the area's): the map, reference paths, forecast ellipses,
/// people and robots with their trails and plans, and — with `contact` — a black ring around
/// each party of the collision. The GIFs and the gallery's stills both draw with this.
pub(crate) fn draw_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene<'_>,
    window: (DVec2, DVec2),
    trails: &Trails,
    snap: &Snapshot,
    contact: Option<Collision>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let Scene {
        scenario, config, ..
    } = *scene;
    let (min, max) = window;
    let (xs, ys) = area.get_pixel_range();
    let scale = f64::from(xs.end - xs.start) / (max.x - min.x);
    area.fill(&OUTSIDE)?;
    // The y range is given top-down because pixel rows grow downwards.
    let chart = area.apply_coord_spec(Cartesian2d::<RangedCoordf64, RangedCoordf64>::new(
        min.x..max.x,
        max.y..min.y,
        (xs, ys),
    ));
    let ring = |v: &[DVec2]| v.iter().map(|v| (v.x, v.y)).collect::<Vec<_>>();
    let boundary = ring(scenario.map.geometry.boundary.vertices());
    chart.draw(&Polygon::new(boundary, WHITE.filled()))?;
    for o in &scenario.map.geometry.obstacles {
        chart.draw(&Polygon::new(ring(o.vertices()), WALL.filled()))?;
    }
    for (i, task) in scene.tasks.iter().enumerate() {
        let c = ROBOT_COLOURS[i % ROBOT_COLOURS.len()].mix(0.35);
        let pts: Vec<(f64, f64)> = task
            .reference
            .iter()
            .map(|r| (r.position.x, r.position.y))
            .collect();
        chart.draw(&PathElement::new(pts, c.stroke_width(1)))?;
    }
    for &(k, e) in &snap.ellipses {
        let alpha = if k == 0 {
            0.6
        } else {
            0.25 * (1.0 - k as f64 / 21.0).max(0.1)
        };
        chart.draw(&Polygon::new(
            ellipse_outline(&e),
            PERSON.mix(alpha * e.weight.clamp(0.2, 1.0)).filled(),
        ))?;
    }
    let person_r = config.pedestrian.radius_m.get();
    for (t, p) in trails.people.iter().zip(&snap.people) {
        if p.is_some() {
            chart.draw(&PathElement::new(
                t.clone(),
                PERSON.mix(0.5).stroke_width(1),
            ))?;
        }
    }
    for plan in &snap.plans {
        let c = ROBOT_COLOURS[plan.robot_id as usize % ROBOT_COLOURS.len()];
        let pts: Vec<(f64, f64)> = plan.states.iter().map(|s| (s.x, s.y)).collect();
        chart.draw(&PathElement::new(pts, c.stroke_width(2)))?;
    }
    let robot_r = config.robot.radius_m.get();
    for (i, (p, trail)) in snap.robots.iter().zip(&trails.robots).enumerate() {
        let c = ROBOT_COLOURS[i % ROBOT_COLOURS.len()];
        chart.draw(&PathElement::new(trail.clone(), c.stroke_width(2)))?;
        chart.draw(&Circle::new((p.x, p.y), metres(robot_r, scale), c.filled()))?;
        let nose = (
            p.x + 2.0 * robot_r * p.theta.cos(),
            p.y + 2.0 * robot_r * p.theta.sin(),
        );
        chart.draw(&PathElement::new(
            vec![(p.x, p.y), nose],
            BLACK.stroke_width(2),
        ))?;
    }
    // People after robots, outlined: a person a robot ran into stays visible on top of it.
    for p in snap.people.iter().flatten() {
        let r = metres(person_r, scale);
        chart.draw(&Circle::new((p.x, p.y), r, PERSON.filled()))?;
        chart.draw(&Circle::new((p.x, p.y), r, WHITE.stroke_width(1)))?;
    }
    for (at, r) in contact_parties(contact, snap, robot_r, person_r) {
        chart.draw(&Circle::new(
            (at.x, at.y),
            metres(r, scale) + 4,
            BLACK.stroke_width(2),
        ))?;
    }
    Ok(())
}

/// Where each party of a collision stands in `snap`, with its radius.
fn contact_parties(
    contact: Option<Collision>,
    snap: &Snapshot,
    robot_r: f64,
    person_r: f64,
) -> Vec<(DVec2, f64)> {
    let robot = |i: u32| snap.robots.get(i as usize).map(|p| (p.position(), robot_r));
    match contact {
        None => Vec::new(),
        Some(Collision::RobotRobot { a, b }) => robot(a).into_iter().chain(robot(b)).collect(),
        Some(Collision::RobotStatic { robot: i }) => robot(i).into_iter().collect(),
        Some(Collision::RobotPerson { robot: i, person }) => robot(i)
            .into_iter()
            .chain(
                snap.people
                    .get(person as usize)
                    .copied()
                    .flatten()
                    .map(|p| (p, person_r)),
            )
            .collect(),
    }
}

pub(crate) fn metres(m: f64, scale: f64) -> i32 {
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
