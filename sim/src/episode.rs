//! Runs one episode in-process: the world, one controller per robot, a predictor and an optional
//! grouper, ticking as fast as the CPU allows. Produces a deterministic record (a function of
//! config, scenario and seed) and, separately, the wall-clock timings.

use crate::scenario::Scenario;
use crate::world::{Collision, EndReason, World};
use fonav_rt_config::Config;
use fonav_shared_types::{
    Command, Controller, Decision, Ellipse, Grouper, Intervention, Observation, ObstacleForecast,
    Outcome, Plan, Pose, Prediction, Predictor, RobotTask, Track, thread_cpu_ns,
};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

/// One robot's trajectory in a record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotTrace {
    /// Poses from the start to the end of the episode or until the robot completed.
    pub poses: Vec<Pose>,
    /// Commands applied while active (`poses.len() − 1` of them).
    pub commands: Vec<Command>,
    /// Tick at which it completed, if it did.
    pub completed_at: Option<u64>,
    /// How many ticks each controller outcome (solved / fallbacks) occurred.
    pub outcomes: BTreeMap<Outcome, u64>,
    /// How many ticks the safety filter replaced the command, by how (absent when never).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub safety: BTreeMap<Intervention, u64>,
    /// Tick from which the base took commands (`start_delay_s`; absent when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub start_tick: u64,
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

/// Everything deterministic about one episode: byte-identical for the same config, scenario and
/// seed. Wall-clock timings are kept out of it on purpose (see [`EpisodeTiming`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Index of the run within an evaluation.
    pub run: u32,
    /// The seed the world's random draws came from.
    pub seed: u64,
    /// How it ended.
    pub end: EndReason,
    /// What collided, if anything.
    pub collision: Option<Collision>,
    /// Ticks simulated.
    pub ticks: u64,
    /// Per robot, by id.
    pub robots: Vec<RobotTrace>,
    /// Per tick (0..=ticks), every person's position `[x, y]` (one not yet present at its start).
    pub people: Vec<Vec<[f64; 2]>>,
    /// Per person, the tick from which it is present; empty when everyone is there from tick 0.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub people_appear: Vec<u64>,
}

impl EpisodeRecord {
    /// True if person `j` is present at tick `t`.
    pub fn person_present(&self, j: usize, t: usize) -> bool {
        self.people_appear.get(j).is_none_or(|&a| t as u64 >= a)
    }
}

/// Wall-clock timings of one episode (not deterministic).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeTiming {
    /// Controller time per robot-tick, seconds, in tick order (robot-major within a tick).
    pub solve_s: Vec<f64>,
    /// Prediction (+ grouping) time per tick, seconds.
    pub predict_s: Vec<f64>,
    /// Prediction alone, as CPU time of the episode's thread (other episodes' load does not
    /// count; with `predictor.intra_threads` = 1 ONNX Runtime runs on it), divided by the
    /// people predicted, per tick with anyone, seconds.
    #[serde(default)]
    pub predict_per_person_s: Vec<f64>,
}

/// A finished episode.
#[derive(Debug, Clone)]
pub struct Episode {
    /// The deterministic record.
    pub record: EpisodeRecord,
    /// The timings.
    pub timing: EpisodeTiming,
    /// The tasks the robots were given.
    pub tasks: Vec<RobotTask>,
}

/// What an observer sees after each tick (for rendering).
pub struct Frame<'a> {
    /// Tick just completed.
    pub tick: u64,
    /// Robot poses after the tick.
    pub robots: Vec<Pose>,
    /// People positions after the tick.
    pub people: Vec<DVec2>,
    /// The plans the controllers returned this tick.
    pub plans: &'a [Plan],
    /// The command each robot applied this tick, by id (zero for a robot that is done).
    pub commands: &'a [Command],
    /// The way past people each robot's controller chose this tick, by id (`None`: no choice
    /// made). Only in-process: it is not on the wire, so not in the record either.
    pub decisions: &'a [Option<Decision>],
    /// The obstacle forecast the controllers saw this tick.
    pub forecast: &'a ObstacleForecast,
}

/// The algorithms that drive an episode.
pub struct Agents<'a> {
    /// One controller per robot, by id.
    pub controllers: Vec<Box<dyn Controller + 'a>>,
    /// The predictor.
    pub predictor: Box<dyn Predictor + 'a>,
    /// Turns predictions into ellipses; without one, the forecast holds only the people now.
    pub grouper: Option<Box<dyn Grouper + 'a>>,
}

/// The world side of an episode, one tick at a time: hands out what the algorithms see and
/// books what they answer into the record. [`run_episode`] drives it in-process; the world
/// service drives the same stepper from shared memory, which is why the two give identical
/// records for the same (config, scenario, seed).
pub struct Stepper {
    world: World,
    tasks: Vec<RobotTask>,
    run: u32,
    seed: u64,
    history: usize,
    traces: Vec<RobotTrace>,
    people: Vec<Vec<[f64; 2]>>,
    was_done: Vec<bool>,
}

impl Stepper {
    /// A new episode of `scenario` under `config`, its random draws seeded with `seed`.
    pub fn new(scenario: &Scenario, config: &Config, run: u32, seed: u64) -> Self {
        let world = World::new(scenario, config, seed);
        let tasks = world.tasks();
        let n = world.robot_count();
        let traces = (0..n)
            .map(|i| RobotTrace {
                poses: vec![world.robot_pose(i)],
                commands: Vec::new(),
                completed_at: None,
                outcomes: BTreeMap::new(),
                safety: BTreeMap::new(),
                start_tick: world.start_tick(i),
            })
            .collect();
        let people = vec![world.people_positions().map(|p| p.to_array()).collect()];
        Self {
            world,
            tasks,
            run,
            seed,
            history: config.predictor.history.max(2),
            traces,
            people,
            was_done: Vec::with_capacity(n),
        }
    }

    /// The simulated world (read-only: it advances only through [`step`](Self::step)).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The tasks the robots were given, by robot id.
    pub fn tasks(&self) -> &[RobotTask] {
        &self.tasks
    }

    /// True once the episode has ended (all robots done, a collision or the time limit).
    pub fn finished(&self) -> bool {
        self.world.end().is_some()
    }

    /// The tracker's output now: every person with the configured history length.
    pub fn tracks(&self, out: &mut Vec<Track>) {
        self.world.tracks(self.history, out);
    }

    /// Applies one command per robot (ignored for robots already done) and books it, with the
    /// controller's outcome where there is one, into the record.
    pub fn step(&mut self, commands: &[Command], outcomes: &[Option<(Outcome, Intervention)>]) {
        let n = self.world.robot_count();
        for (trace, outcome) in self.traces.iter_mut().zip(outcomes) {
            if let Some((o, s)) = outcome {
                *trace.outcomes.entry(*o).or_default() += 1;
                if *s != Intervention::None {
                    *trace.safety.entry(*s).or_default() += 1;
                }
            }
        }
        self.was_done.clear();
        self.was_done.extend((0..n).map(|i| self.world.is_done(i)));
        let applied = self.world.step(commands);
        for (i, (trace, command)) in self.traces.iter_mut().zip(applied).enumerate() {
            if self.was_done[i] {
                continue;
            }
            trace.commands.push(command);
            trace.poses.push(self.world.robot_pose(i));
            if self.world.is_done(i) {
                trace.completed_at = Some(self.world.tick());
            }
        }
        self.people.push(
            self.world
                .people_positions()
                .map(|p| p.to_array())
                .collect(),
        );
    }

    /// The record of the episode so far (its end reason is a timeout while it still runs).
    pub fn finish(self) -> (EpisodeRecord, Vec<RobotTask>) {
        let (end, collision) = self.world.end().unwrap_or((EndReason::Timeout, None));
        let record = EpisodeRecord {
            run: self.run,
            seed: self.seed,
            end,
            collision,
            ticks: self.world.tick(),
            robots: self.traces,
            people: self.people,
            people_appear: self.world.appear_ticks(),
        };
        (record, self.tasks)
    }
}

/// Runs one episode to its end. `observer` is called after every tick.
pub fn run_episode(
    scenario: &Scenario,
    config: &Config,
    run: u32,
    seed: u64,
    agents: &mut Agents<'_>,
    mut observer: Option<&mut dyn FnMut(&Frame<'_>)>,
) -> Episode {
    let mut stepper = Stepper::new(scenario, config, run, seed);
    for (c, t) in agents.controllers.iter_mut().zip(stepper.tasks()) {
        c.reset(t, stepper.world().map());
    }
    let horizon = config.timing.horizon_steps;
    let person_radius = config.pedestrian.radius_m.get();
    let n = stepper.world().robot_count();
    let mut timing = EpisodeTiming::default();
    let (mut tracks, mut prediction, mut forecast) = (
        Vec::<Track>::new(),
        Prediction::default(),
        ObstacleForecast::default(),
    );
    let mut plans: Vec<Plan> = Vec::new();
    let mut next_plans: Vec<Plan> = Vec::new();
    let mut commands = vec![Command::default(); n];
    let mut outcomes = vec![None; n];
    let mut decisions = vec![None; n];
    while !stepper.finished() {
        stepper.tracks(&mut tracks);
        let (t0, cpu0) = (Instant::now(), thread_cpu_ns());
        agents.predictor.predict(&tracks, horizon, &mut prediction);
        if !tracks.is_empty() {
            let cpu_s = thread_cpu_ns().saturating_sub(cpu0) as f64 * 1e-9;
            timing
                .predict_per_person_s
                .push(cpu_s / tracks.len() as f64);
        }
        match agents.grouper.as_mut() {
            Some(g) => g.group(&tracks, &prediction, &mut forecast),
            None => current_positions_only(&tracks, person_radius, &mut forecast),
        }
        timing.predict_s.push(t0.elapsed().as_secs_f64());
        next_plans.clear();
        let world = stepper.world();
        for i in 0..n {
            commands[i] = Command::default();
            outcomes[i] = None;
            decisions[i] = None;
            if world.is_done(i) {
                continue;
            }
            let obs = Observation {
                tick: world.tick(),
                pose: world.robot_pose(i),
                last_command: world.last_command(i),
                people: &tracks,
                obstacles: &forecast,
                prediction: &prediction,
                fleet: &plans,
                people_age_s: 0.0,
            };
            let t0 = Instant::now();
            let out = agents.controllers[i].control(&obs);
            timing.solve_s.push(t0.elapsed().as_secs_f64());
            outcomes[i] = Some((out.outcome, out.safety));
            decisions[i] = out.decision;
            commands[i] = out.command;
            if let Some(p) = out.plan {
                next_plans.push(p);
            }
        }
        stepper.step(&commands, &outcomes);
        std::mem::swap(&mut plans, &mut next_plans);
        if let Some(obs) = observer.as_mut() {
            let world = stepper.world();
            obs(&Frame {
                tick: world.tick(),
                robots: (0..n).map(|i| world.robot_pose(i)).collect(),
                people: world.people_positions().collect(),
                plans: &plans,
                commands: &commands,
                decisions: &decisions,
                forecast: &forecast,
            });
        }
    }
    let (record, tasks) = stepper.finish();
    Episode {
        record,
        timing,
        tasks,
    }
}

/// The forecast without a predictor: one slot with each person now, as the authors do.
pub fn current_positions_only(tracks: &[Track], radius: f64, out: &mut ObstacleForecast) {
    out.slots.resize_with(1, Vec::new);
    out.slots[0].clear();
    out.slots[0].extend(tracks.iter().filter_map(|t| t.current()).map(|c| Ellipse {
        centre: c,
        semi_axes: DVec2::splat(radius),
        angle: 0.0,
        weight: 1.0,
    }));
}

/// The seed of run `run` of an evaluation seeded with `seed` (SplitMix64 of the pair), so runs
/// are independent and each can be replayed alone.
pub fn run_seed(seed: u64, run: u32) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(u64::from(run) + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
