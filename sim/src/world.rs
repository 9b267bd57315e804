//! The simulated world: robots, people and the paper's collision / completion / time-out rules,
//! advanced one tick at a time. Every robot observes the same snapshot of tick k, then all move
//! together, so the result does not depend on the order robots are served in (the authors step
//! robots one after another; a lockstep multi-process world cannot, so fonav never does).

use crate::pedestrian::{Gait, Opponent, Pedestrian};
use crate::robot::Robot;
use crate::scenario::Scenario;
use fonav_rt_config::Config;
use fonav_shared_types::reference::{Progress, route_goal, sample_route};
use fonav_shared_types::{Command, Pose, RobotTask, StaticMap, Track};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// Every robot reached its goal and stopped.
    Success,
    /// A collision happened (see the record's `collision`).
    Collision,
    /// The time limit passed first.
    Timeout,
}

/// What collided.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Collision {
    /// Two robot centres closer than the sum of their radii.
    RobotRobot {
        /// First robot.
        a: u32,
        /// Second robot.
        b: u32,
    },
    /// A robot centre inside an obstacle inflated by the robot radius, or outside the map.
    RobotStatic {
        /// The robot.
        robot: u32,
    },
    /// A robot and a person closer than the sum of their radii.
    RobotPerson {
        /// The robot.
        robot: u32,
        /// The person.
        person: u32,
    },
}

struct Agent {
    robot: Robot,
    /// The base ignores commands before this tick (`start_delay_s`).
    start_tick: u64,
    task: RobotTask,
    progress: Progress,
    done: bool,
    previous: Pose,
}

/// One running episode.
pub struct World {
    ts: f64,
    max_ticks: u64,
    goal_tolerance: f64,
    stop_speed: f64,
    robot_radius: f64,
    person_radius: f64,
    map: StaticMap,
    collision_map: StaticMap,
    agents: Vec<Agent>,
    people: Vec<Pedestrian>,
    /// Tick from which each person is present (walks, is tracked, can collide).
    appear: Vec<u64>,
    rng: ChaCha8Rng,
    tick: u64,
    end: Option<(EndReason, Option<Collision>)>,
}

impl World {
    /// Sets a scenario up under a configuration; `seed` drives every random draw.
    pub fn new(scenario: &Scenario, config: &Config, seed: u64) -> Self {
        let ts = config.timing.tick_s.get();
        let limits = config.robot.limits();
        let spacing = config.robot.reference_spacing_m.get();
        let agents = scenario
            .file
            .robots
            .iter()
            .zip(&scenario.robot_routes)
            .enumerate()
            .map(|(i, (entry, route))| {
                let start = Pose::new(
                    entry.start[0],
                    entry.start[1],
                    entry.heading_deg.to_radians(),
                );
                let task = RobotTask {
                    robot_id: i as u32,
                    route: route.clone(),
                    reference: sample_route(route, spacing),
                    goal: route_goal(route),
                };
                Agent {
                    robot: Robot::new(start, limits),
                    start_tick: scenario.robot_start_tick(i, ts),
                    task,
                    progress: Progress::new(),
                    done: false,
                    previous: start,
                }
            })
            .collect();
        let people = scenario
            .file
            .people
            .iter()
            .zip(&scenario.person_routes)
            .enumerate()
            .map(|(i, (entry, route))| {
                let mut gait = Gait::from_spec(
                    &config.pedestrian,
                    entry.model.unwrap_or(config.pedestrian.model),
                );
                if let Some(v) = scenario.person_speeds[i] {
                    gait.speed = v;
                }
                let p = Pedestrian::new(i as u32, scenario.person_starts[i], route, gait);
                match (entry.pause_at, entry.pause_s) {
                    (Some(node), Some(s)) => {
                        let index = entry.route.iter().position(|&n| n == node).unwrap_or(0);
                        p.with_pause(index, (s / ts).round() as u32)
                    }
                    _ => p,
                }
            })
            .collect();
        let appear = (0..scenario.file.people.len())
            .map(|i| scenario.person_appear_tick(i, ts))
            .collect();
        let time_limit = scenario
            .file
            .time_limit_s
            .unwrap_or(config.eval.time_limit_s.get());
        let robot_radius = config.robot.radius_m.get();
        Self {
            ts,
            // The authors step at t = 0, ts, …, T inclusive: T/ts + 1 ticks.
            max_ticks: (time_limit / ts).round() as u64 + 1,
            goal_tolerance: config.eval.goal_tolerance_m.get(),
            stop_speed: config.eval.stop_speed_m_s.get(),
            robot_radius,
            person_radius: config.pedestrian.radius_m.get(),
            map: scenario.map.geometry.clone(),
            collision_map: scenario.map.geometry.inflated(robot_radius),
            agents,
            people,
            appear,
            rng: ChaCha8Rng::seed_from_u64(seed),
            tick: 0,
            end: None,
        }
    }

    /// The static map.
    pub fn map(&self) -> &StaticMap {
        &self.map
    }

    /// Each robot's task (route, base reference, goal), by robot id.
    pub fn tasks(&self) -> Vec<RobotTask> {
        self.agents.iter().map(|a| a.task.clone()).collect()
    }

    /// Ticks simulated so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The tick length, seconds.
    pub fn tick_s(&self) -> f64 {
        self.ts
    }

    /// Number of robots.
    pub fn robot_count(&self) -> usize {
        self.agents.len()
    }

    /// Robot `i`'s pose.
    pub fn robot_pose(&self, i: usize) -> Pose {
        self.agents[i].robot.pose
    }

    /// Robot `i`'s last applied command.
    pub fn last_command(&self, i: usize) -> Command {
        self.agents[i].robot.last_command
    }

    /// True once robot `i` has completed its task (it is then parked and needs no commands).
    pub fn is_done(&self, i: usize) -> bool {
        self.agents[i].done
    }

    /// The people's current positions, by id (one not yet present stands at its start).
    pub fn people_positions(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.people.iter().map(|p| p.position)
    }

    /// True once person `j` is present (after its `start_delay_s`).
    pub fn is_present(&self, j: usize) -> bool {
        self.tick >= self.appear[j]
    }

    /// The tick from which each person is present, by id, where any appears late (empty when
    /// every person is there from the start, so records without delays are unchanged).
    pub fn appear_ticks(&self) -> Vec<u64> {
        if self.appear.iter().all(|&a| a == 0) {
            Vec::new()
        } else {
            self.appear.clone()
        }
    }

    /// The tick from which robot `i`'s base takes commands.
    pub fn start_tick(&self, i: usize) -> u64 {
        self.agents[i].start_tick
    }

    /// Fills `out` with each present person's last `history` positions (fewer at the start).
    pub fn tracks(&self, history: usize, out: &mut Vec<Track>) {
        let present = (0..self.people.len())
            .filter(|&j| self.is_present(j))
            .count();
        out.resize_with(present, Track::default);
        let people = self
            .people
            .iter()
            .enumerate()
            .filter(|(j, _)| self.is_present(*j));
        for (t, (_, p)) in out.iter_mut().zip(people) {
            t.id = p.id;
            t.history.clear();
            let from = p.history.len().saturating_sub(history);
            t.history.extend_from_slice(&p.history[from..]);
        }
    }

    /// How the episode ended, once it has.
    pub fn end(&self) -> Option<(EndReason, Option<Collision>)> {
        self.end
    }

    /// Advances one tick: people walk, every unfinished robot applies its command (clamped to its
    /// limits), then completion, collisions and the time limit are checked, in the authors' order.
    /// Returns the commands actually applied (zero for parked robots).
    pub fn step(&mut self, commands: &[Command]) -> Vec<Command> {
        let opponents: Vec<Opponent> = self
            .agents
            .iter()
            .map(|a| Opponent {
                position: a.robot.pose.position(),
                velocity: (a.robot.pose.position() - a.previous.position()) / self.ts,
            })
            .collect();
        for (p, &appear) in self.people.iter_mut().zip(&self.appear) {
            // Not there yet: no step, so no random draw and a history that starts on appearing.
            if self.tick >= appear {
                p.step(self.ts, &opponents, &mut self.rng);
            }
        }
        let mut applied = Vec::with_capacity(self.agents.len());
        for (a, cmd) in self.agents.iter_mut().zip(
            commands
                .iter()
                .copied()
                .chain(std::iter::repeat(Command::default())),
        ) {
            a.previous = a.robot.pose;
            if a.done {
                applied.push(Command::default());
                continue;
            }
            let cmd = if self.tick < a.start_tick {
                Command::default()
            } else {
                cmd
            };
            applied.push(a.robot.step(cmd, self.ts));
            a.progress
                .update(&a.task.reference, a.robot.pose.position());
            let at_goal = (a.robot.pose.x - a.task.goal.x).abs() < self.goal_tolerance
                && (a.robot.pose.y - a.task.goal.y).abs() < self.goal_tolerance;
            if a.progress
                .is_final_leg(&a.task.reference, a.task.route.len())
                && at_goal
                && a.robot.last_command.v.abs() < self.stop_speed
            {
                a.done = true;
            }
        }
        self.tick += 1;
        if let Some(c) = self.collision(&applied) {
            self.end = Some((EndReason::Collision, Some(c)));
        } else if self.agents.iter().all(|a| a.done) {
            self.end = Some((EndReason::Success, None));
        } else if self.tick >= self.max_ticks {
            self.end = Some((EndReason::Timeout, None));
        }
        applied
    }

    /// The first collision among robots that moved this tick (parked robots are out of the
    /// authors' loop, but a moving robot can still hit one).
    fn collision(&self, applied: &[Command]) -> Option<Collision> {
        for (i, a) in self.agents.iter().enumerate() {
            if a.done && applied[i] == Command::default() {
                continue;
            }
            let p = a.robot.pose.position();
            for (j, b) in self.agents.iter().enumerate() {
                if j != i && p.distance(b.robot.pose.position()) <= 2.0 * self.robot_radius {
                    return Some(Collision::RobotRobot {
                        a: i.min(j) as u32,
                        b: i.max(j) as u32,
                    });
                }
            }
            // Leaving the map counts as hitting a wall (the authors only tested polygons).
            if self.collision_map.in_obstacle(p) || !self.collision_map.boundary.contains(p) {
                return Some(Collision::RobotStatic { robot: i as u32 });
            }
            for (j, h) in self.people.iter().enumerate() {
                if self.is_present(j)
                    && p.distance(h.position) <= self.robot_radius + self.person_radius
                {
                    return Some(Collision::RobotPerson {
                        robot: i as u32,
                        person: h.id,
                    });
                }
            }
        }
        None
    }
}
