//! Dynamic Window Approach with constant-velocity predictions, the \[WTA\] DWA-CVM baseline (§8 of
//! the reference notes; the paper copies its starred numbers).
//!
//! Each tick samples (v, ω) on a grid inside the dynamic window, holds each constant for N ticks
//! along exact unicycle arcs, rejects rollouts that come too close, and applies the cheapest:
//! q_speed·|v − v_target| + q_goal·|end heading error| + q_ref·end deviation from the reference
//! + q_stc/static clearance + q_dyn/dynamic clearance + q_social·personal-space intrusion.
//!
//! The \[WTA\] thresholds ("static thre 0.5, dynamic thre 0.2") are read as follows. Static: the
//! distance from the robot's centre to an obstacle's surface (0.25 m beyond the 0.25 m radius),
//! because 0.5 m beyond the radius would close the 1.1 m passages of the warehouse graph (edges
//! 2–9, 3–10, 16–27). Dynamic: the gap between the robot's and the person's bodies, because 0.2 m
//! between centres would already be a collision.

use fonav_rt_config::Config;
use fonav_shared_types::kinematics::wrap_angle;
use fonav_shared_types::reference::Progress;
use fonav_shared_types::{
    Command, ControlOutput, Controller, Observation, Outcome, Plan, Pose, ReferenceSample,
    RobotTask, StaticMap,
};
use glam::DVec2;

/// Tuning of [`Dwa`]: the \[WTA\] `dwa_test.yaml` values, plus the thresholds of its cost notes.
#[derive(Debug, Clone, PartialEq)]
pub struct DwaParams {
    /// Rollout length N, ticks.
    pub horizon: usize,
    /// Grid step of the linear speed inside the window, m/s.
    pub vel_resolution: f64,
    /// Grid step of the angular speed inside the window, rad/s.
    pub ang_resolution: f64,
    /// When both the chosen and the current speed are below this, the robot is stuck and turns
    /// in place towards the reference as fast as the window allows, m/s.
    pub stuck_threshold: f64,
    /// Weight on the end heading error to the local reference point, per rad.
    pub q_goal_dir: f64,
    /// Weight on the end point's distance to the nearest local reference sample, per m.
    pub q_ref_deviation: f64,
    /// Weight on |v − v_target|, per m/s.
    pub q_speed: f64,
    /// Numerator of q/clearance for static obstacles (clearance beyond the robot radius), m.
    pub q_stc_obstacle: f64,
    /// Numerator of q/clearance for people and other robots (the gap between bodies), m.
    pub q_dyn_obstacle: f64,
    /// Weight on the mean over the rollout of max(0, personal_space − gap to the nearest body).
    pub q_social: f64,
    /// Closest a rollout may come to a static obstacle, from the robot's centre, m.
    pub static_threshold_m: f64,
    /// Smallest gap a rollout may keep between the robot's body and a person's or robot's, m.
    pub dynamic_threshold_m: f64,
    /// Gap to a person or robot below which the social term counts (fonav's, not \[WTA\]), m.
    pub personal_space_m: f64,
    /// Static clearance beyond which walls and shelves cost nothing, m (fonav's: without it the
    /// 1/d term pulls the robot off its reference towards the widest free space).
    pub static_influence_m: f64,
    /// Clearance to people beyond which they cost nothing, m (fonav's, same reason).
    pub dynamic_influence_m: f64,
    /// Distance to the goal below which the target speed slows as in RPP, m.
    pub goal_slowdown_m: f64,
}

impl Default for DwaParams {
    fn default() -> Self {
        Self {
            horizon: 20,
            vel_resolution: 0.1,
            ang_resolution: 0.1,
            stuck_threshold: 0.001,
            q_goal_dir: 0.05,
            q_ref_deviation: 0.1,
            q_speed: 1.0,
            q_stc_obstacle: 2.0,
            q_dyn_obstacle: 2.0,
            q_social: 0.1,
            static_threshold_m: 0.5,
            dynamic_threshold_m: 0.2,
            personal_space_m: 1.0,
            static_influence_m: 1.0,
            dynamic_influence_m: 2.0,
            goal_slowdown_m: 1.0,
        }
    }
}

/// The DWA-CVM controller for one robot.
#[derive(Debug, Clone)]
pub struct Dwa {
    params: DwaParams,
    ts: f64,
    v_max: f64,
    v_target: f64,
    acc_min: f64,
    acc_max: f64,
    omega_max: f64,
    alpha_max: f64,
    robot_radius: f64,
    person_radius: f64,
    map: Option<StaticMap>,
    reference: Vec<ReferenceSample>,
    window: Vec<ReferenceSample>,
    goal: Pose,
    progress: Progress,
    robot_id: u32,
    /// `bodies_at[k]`: (position, centre distance at contact) of every body k ticks ahead.
    bodies_at: Vec<Vec<(DVec2, f64)>>,
}

/// What every candidate of one tick is scored against.
struct Tick {
    v_target: f64,
    /// The local reference point N samples ahead, with its segment's heading.
    aim: Pose,
    static_limit: f64,
    dynamic_limit: f64,
}

impl Dwa {
    /// A DWA controller with the robot limits, radii and reference speed of `config`.
    pub fn new(config: &Config, params: DwaParams) -> Self {
        let r = &config.robot;
        Self {
            params,
            ts: config.timing.tick_s.get(),
            v_max: r.v_max_m_s.get(),
            v_target: r.nominal_speed_ratio * r.v_max_m_s.get(),
            acc_min: r.acc_min_m_s2.get(),
            acc_max: r.acc_max_m_s2.get(),
            omega_max: r.omega_max_rad_s.get(),
            alpha_max: r.alpha_max_rad_s2.get(),
            robot_radius: r.radius_m.get(),
            person_radius: config.pedestrian.radius_m.get(),
            map: None,
            reference: Vec::new(),
            window: Vec::new(),
            goal: Pose::default(),
            progress: Progress::new(),
            robot_id: 0,
            bodies_at: Vec::new(),
        }
    }

    /// The grid of the dynamic window around `last`: speeds reachable within one tick, v ≥ 0.
    fn dynamic_window(&self, last: Command) -> (Vec<f64>, Vec<f64>) {
        let (p, ts, (v, w)) = (&self.params, self.ts, (last.v, last.omega));
        let reach_v = (v + self.acc_min * ts, v + self.acc_max * ts);
        let reach_w = (w - self.alpha_max * ts, w + self.alpha_max * ts);
        let vs = axis(reach_v, (0.0, self.v_max), v, p.vel_resolution);
        let w_max = self.omega_max;
        let ws = axis(reach_w, (-w_max, w_max), w, p.ang_resolution);
        (vs, ws)
    }

    /// Fills `bodies_at` for steps 0..=N: people (predicted) and the other robots (planned).
    fn fill_bodies(&mut self, obs: &Observation<'_>) {
        let (n, me) = (self.params.horizon, self.robot_id);
        let person = self.robot_radius + self.person_radius;
        let robot = 2.0 * self.robot_radius;
        let now: Vec<DVec2> = obs.people.iter().filter_map(|t| t.current()).collect();
        self.bodies_at.resize_with(n + 1, Vec::new);
        for (k, slot) in self.bodies_at.iter_mut().enumerate() {
            slot.clear();
            if k == 0 || obs.prediction.samples.is_empty() {
                // Without a prediction, people are taken to stand still.
                slot.extend(now.iter().map(|&q| (q, person)));
            } else {
                // A short prediction holds its last step rather than dropping the person.
                let at_k = obs.prediction.samples.iter();
                let at_k = at_k.filter_map(|s| s.get(k - 1).or(s.last()));
                slot.extend(at_k.flatten().map(|&q| (q, person)));
            }
            for plan in obs.fleet.iter().filter(|p| p.robot_id != me) {
                // Their plan is one tick older than ours, as in the MPC.
                let j = (k + 1).min(plan.states.len().saturating_sub(1));
                slot.extend(plan.states.get(j).map(|s| (s.position(), robot)));
            }
        }
    }

    /// Clearances at step k from `p`: beyond the robot radius to static obstacles, and the gap
    /// between the robot's body and the nearest person's or robot's.
    fn clearances(&self, k: usize, p: DVec2) -> (f64, f64) {
        let stc = self
            .map
            .as_ref()
            .map_or(f64::INFINITY, |m| m.obstacle_distance(p));
        let gaps = self.bodies_at[k]
            .iter()
            .map(|&(q, contact)| q.distance(p) - contact);
        (stc - self.robot_radius, gaps.fold(f64::INFINITY, f64::min))
    }

    /// The cost of a rollout, or `None` when it comes closer than the tick's limits.
    fn cost(&self, t: &Tick, v: f64, poses: &[Pose]) -> Option<f64> {
        let p = &self.params;
        let (mut stc, mut dynamic, mut intrusion) = (f64::INFINITY, f64::INFINITY, 0.0);
        for (k, pose) in poses.iter().enumerate().skip(1) {
            let (s, d) = self.clearances(k, pose.position());
            (stc, dynamic) = (stc.min(s), dynamic.min(d));
            intrusion += (p.personal_space_m - d).max(0.0);
        }
        // The tolerance keeps a rollout that exactly holds the current clearance admissible.
        if stc < t.static_limit - 1e-9 || dynamic < t.dynamic_limit - 1e-9 {
            return None;
        }
        let end = poses.last()?;
        let to_aim = t.aim.position() - end.position();
        let bearing = if to_aim.length() > 1e-6 {
            to_aim.y.atan2(to_aim.x)
        } else {
            t.aim.theta
        };
        let deviation = self
            .window
            .iter()
            .map(|r| r.position.distance(end.position()))
            .fold(f64::INFINITY, f64::min);
        let steps = poses.len().saturating_sub(1).max(1) as f64;
        Some(
            p.q_speed * (v - t.v_target).abs()
                + p.q_goal_dir * wrap_angle(bearing - end.theta).abs()
                + p.q_ref_deviation * if deviation.is_finite() { deviation } else { 0.0 }
                // Clearance can only be ≤ 0 when the robot already is that close.
                + p.q_stc_obstacle * inverse_within(stc, p.static_influence_m)
                + p.q_dyn_obstacle * inverse_within(dynamic, p.dynamic_influence_m)
                + p.q_social * intrusion / steps,
        )
    }

    /// Decelerates within the limits with ω → 0; the plan continues the braking to rest.
    fn brake(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let ts = self.ts;
        let step = |u: Command| {
            Command::new(
                u.v - u.v.clamp(-self.acc_max * ts, -self.acc_min * ts),
                u.omega - u.omega.clamp(-self.alpha_max * ts, self.alpha_max * ts),
            )
        };
        let command = step(obs.last_command);
        let (mut pose, mut u) = (obs.pose, command);
        let mut states = vec![pose];
        for _ in 0..self.params.horizon {
            pose = arc(pose, u, ts);
            states.push(pose);
            u = step(u);
        }
        self.output(command, states, Outcome::Brake)
    }

    fn output(&self, command: Command, states: Vec<Pose>, outcome: Outcome) -> ControlOutput {
        let robot_id = self.robot_id;
        let plan = Some(Plan { robot_id, states });
        ControlOutput {
            command,
            plan,
            outcome,
        }
    }
}

/// 1/d − 1/influence inside the influence distance, 0 beyond: the \[WTA\] 1/d term made continuous
/// and local.
fn inverse_within(d: f64, influence: f64) -> f64 {
    if d < influence {
        1.0 / d.max(1e-3) - 1.0 / influence
    } else {
        0.0
    }
}

/// Grid values of one window axis: `reach` ∩ `admissible`, on multiples of `res`, plus both ends
/// and `current`. An empty intersection collapses to the reachable value nearest the admissible
/// range, because the rate limits are physical and the range is not (e.g. v ≥ 0 while reversing).
fn axis(reach: (f64, f64), admissible: (f64, f64), current: f64, res: f64) -> Vec<f64> {
    let (lo, hi) = (reach.0.max(admissible.0), reach.1.min(admissible.1));
    let x = admissible.0.clamp(reach.0, reach.1);
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (x, x) };
    let mut out = vec![lo, hi, current.clamp(lo, hi)];
    if res > 0.0 {
        // On multiples of res, so that 0 (straight, at rest) is on the grid whenever reachable.
        let k0 = (lo / res - 1e-9).ceil() as i64;
        let k1 = (hi / res + 1e-9).floor() as i64;
        out.extend((k0..=k1).map(|k| (k as f64 * res).clamp(lo, hi)));
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    out
}

/// One tick of the unicycle along the exact arc of a constant command.
fn arc(p: Pose, u: Command, dt: f64) -> Pose {
    let theta = p.theta + u.omega * dt;
    let (x, y) = if u.omega.abs() < 1e-9 {
        (u.v * dt * p.theta.cos(), u.v * dt * p.theta.sin())
    } else {
        let r = u.v / u.omega;
        (
            r * (theta.sin() - p.theta.sin()),
            -r * (theta.cos() - p.theta.cos()),
        )
    };
    Pose::new(p.x + x, p.y + y, wrap_angle(theta))
}

/// N + 1 poses of `u` held constant from `start`, into `out`.
fn roll_out(start: Pose, u: Command, dt: f64, n: usize, out: &mut Vec<Pose>) {
    out.clear();
    out.push(start);
    for _ in 0..n {
        let last = out[out.len() - 1];
        out.push(arc(last, u, dt));
    }
}

impl Controller for Dwa {
    fn name(&self) -> &str {
        "dwa"
    }

    fn reset(&mut self, task: &RobotTask, map: &StaticMap) {
        self.map = Some(map.clone());
        self.reference = task.reference.clone();
        self.goal = task.goal;
        self.progress = Progress::new();
        self.robot_id = task.robot_id;
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let (n, ts) = (self.params.horizon, self.ts);
        let pos = obs.pose.position();
        let last = obs.last_command;
        self.progress.update(&self.reference, pos);
        self.progress
            .window(&self.reference, n + 1, &mut self.window);
        self.fill_bodies(obs);
        let p = &self.params;
        let d_goal = self.goal.position().distance(pos);
        let mut v_target = self.v_target;
        if d_goal <= p.goal_slowdown_m {
            v_target = v_target.min((self.v_target * d_goal).max(0.05));
        }
        let aim = self.window.last().map_or(self.goal, |r| {
            Pose::new(r.position.x, r.position.y, r.heading)
        });
        // Already inside a threshold, the limit is the current clearance: any rollout that gets
        // no closer stays admissible, so the robot can back out instead of freezing.
        let (stc, dynamic) = self.clearances(0, pos);
        let tick = Tick {
            v_target,
            aim,
            static_limit: (p.static_threshold_m - self.robot_radius).min(stc),
            dynamic_limit: p.dynamic_threshold_m.min(dynamic),
        };
        let (vs, ws) = self.dynamic_window(last);
        let mut best: Option<(f64, Command)> = None;
        let mut standing = Vec::new();
        let mut rollout = Vec::with_capacity(n + 1);
        for u in vs
            .iter()
            .flat_map(|&v| ws.iter().map(move |&w| Command::new(v, w)))
        {
            roll_out(obs.pose, u, ts, n, &mut rollout);
            let Some(c) = self.cost(&tick, u.v, &rollout) else {
                continue;
            };
            if u.v.abs() < self.params.stuck_threshold {
                standing.push(u);
            }
            if best.is_none_or(|(b, _)| c < b) {
                best = Some((c, u));
            }
        }
        let Some((_, mut command)) = best else {
            return self.brake(obs);
        };
        let stuck = self.params.stuck_threshold;
        if command.v.abs() < stuck && last.v.abs() < stuck {
            // Facing a blocked path, the cost keeps the robot still forever; turning in place
            // towards the reference changes what the next window can reach.
            let d = aim.position() - pos;
            let side = wrap_angle(d.y.atan2(d.x) - obs.pose.theta).signum();
            if let Some(&turn) = standing
                .iter()
                .max_by(|a, b| (side * a.omega).total_cmp(&(side * b.omega)))
            {
                command = turn;
            }
        }
        roll_out(obs.pose, command, ts, n, &mut rollout);
        self.output(command, rollout, Outcome::Solved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::reference::{route_goal, sample_route};
    use fonav_shared_types::{ObstacleForecast, Polygon, Prediction, Track};

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
        Polygon::rectangle(DVec2::new(x0, y0), DVec2::new(x1, y1)).unwrap()
    }

    /// Walls along y = ±1.5 (plus `extra`), route (0, 0) → (10, 0), robot 7, default config.
    fn corridor(extra: &[Polygon]) -> Dwa {
        let mut obstacles = vec![rect(-5.0, 1.5, 15.0, 2.0), rect(-5.0, -2.0, 15.0, -1.5)];
        obstacles.extend_from_slice(extra);
        let boundary = rect(-5.0, -5.0, 15.0, 5.0);
        let map = StaticMap {
            name: "corridor".into(),
            boundary,
            obstacles,
        };
        let route = vec![DVec2::ZERO, DVec2::new(10.0, 0.0)];
        let (reference, goal) = (sample_route(&route, 0.3), route_goal(&route));
        let task = RobotTask {
            robot_id: 7,
            route,
            reference,
            goal,
        };
        let mut dwa = Dwa::new(&Config::default_config(), DwaParams::default());
        dwa.reset(&task, &map);
        dwa
    }

    /// One tick with people standing still (their CVM prediction: the current position).
    fn tick(dwa: &mut Dwa, pose: Pose, last: Command, people: &[Track]) -> ControlOutput {
        let samples = people
            .iter()
            .map(|t| vec![vec![t.history[0]]; 20])
            .collect();
        let prediction = Prediction {
            ids: people.iter().map(|t| t.id).collect(),
            samples,
        };
        let obstacles = &ObstacleForecast::default();
        let (prediction, fleet) = (&prediction, &[]);
        let last_command = last;
        dwa.control(&Observation {
            tick: 0,
            pose,
            last_command,
            people,
            obstacles,
            prediction,
            fleet,
        })
    }

    #[test]
    fn accelerates_straight_down_an_empty_corridor() {
        let out = tick(&mut corridor(&[]), Pose::default(), Command::default(), &[]);
        // From rest: v = a_max·ts = 1.0·0.2 m/s, no turn; 20 ticks of it end 0.8 m ahead.
        assert_eq!(out.outcome, Outcome::Solved);
        assert!((out.command.v - 0.2).abs() < 1e-9 && out.command.omega.abs() < 1e-9);
        let plan = out.plan.unwrap();
        assert_eq!((plan.robot_id, plan.states.len()), (7, 21));
        assert!((plan.states[20].x - 0.8).abs() < 1e-9 && plan.states[20].y.abs() < 1e-9);
    }

    #[test]
    fn keeps_the_threshold_to_a_person_standing_ahead() {
        let mut dwa = corridor(&[]);
        let person = DVec2::new(1.0, 0.0);
        let people = [Track {
            id: 3,
            history: vec![person],
        }];
        // The gap between bodies (0.25 + 0.2 m) must stay ≥ the dynamic threshold 0.2 m.
        let gap = |p: &Pose| p.position().distance(person) - 0.45;
        // With the [WTA] weights it stays put (2/gap past the person costs more than the speed
        // gained) and, stuck, turns in place.
        let out = tick(&mut dwa, Pose::default(), Command::default(), &people);
        assert!(
            out.outcome == Outcome::Brake || out.command.omega.abs() > 1e-9,
            "{out:?}"
        );
        assert!(
            out.plan
                .unwrap()
                .states
                .iter()
                .all(|s| gap(s) >= 0.2 - 1e-9)
        );
        // Closed loop for 15 s: it never drives into the person.
        let (mut pose, mut last) = (Pose::default(), Command::default());
        for _ in 0..75 {
            last = tick(&mut dwa, pose, last, &people).command;
            pose = arc(pose, last, 0.2);
            assert!(gap(&pose) >= 0.2 - 1e-9, "{pose:?}");
        }
    }

    #[test]
    fn window_stays_within_the_rate_limits() {
        // Default limits over ts = 0.2 s: Δv ∈ [−0.2, 0.2], |Δω| ≤ 0.6, v ∈ [0, 1.5], |ω| ≤ 0.5.
        let mut dwa = corridor(&[]);
        for (v0, w0) in [
            (0.0, 0.0),
            (1.0, 0.3),
            (1.5, -0.5),
            (0.05, 0.45),
            (0.7, 0.5),
        ] {
            let last = Command::new(v0, w0);
            let (vs, ws) = dwa.dynamic_window(last);
            let ok_v = |v: f64| (0.0..=1.5).contains(&v) && (v - v0).abs() <= 0.2 + 1e-12;
            let ok_w = |w: f64| w.abs() <= 0.5 && (w - w0).abs() <= 0.6 + 1e-12;
            assert!(
                vs.iter().all(|&v| ok_v(v)) && ws.iter().all(|&w| ok_w(w)),
                "{last:?}"
            );
            // The current command is a candidate, and so is the chosen one.
            assert!(vs.contains(&v0) && ws.contains(&w0), "{last:?}");
            let u = tick(&mut dwa, Pose::default(), last, &[]).command;
            assert!(
                vs.contains(&u.v) && ws.contains(&u.omega),
                "{u:?} from {last:?}"
            );
        }
        // Reversing at v_min, v ≥ 0 is out of reach: the window is the hardest deceleration.
        let (vs, _) = dwa.dynamic_window(Command::new(-0.5, 0.0));
        assert!(vs.len() == 1 && (vs[0] + 0.3).abs() < 1e-12, "{vs:?}");
    }

    #[test]
    fn brakes_when_every_direction_is_blocked() {
        // A 2 m box: at ≥ 0.8 m/s and |ω| ≤ 0.5 rad/s held for 4 s, every rollout hits a wall.
        let walls = [
            rect(1.0, -2.0, 1.2, 2.0),
            rect(-1.2, -2.0, -1.0, 2.0),
            rect(-2.0, 1.0, 2.0, 1.2),
            rect(-2.0, -1.2, 2.0, -1.0),
        ];
        let out = tick(
            &mut corridor(&walls),
            Pose::default(),
            Command::new(1.0, 0.3),
            &[],
        );
        // −1 m/s² and 3 rad/s² over 0.2 s: v 1.0 → 0.8, ω 0.3 → 0.
        assert_eq!(out.outcome, Outcome::Brake);
        assert!((out.command.v - 0.8).abs() < 1e-12 && out.command.omega.abs() < 1e-12);
        // Braking on to rest covers 0.2·(0.8 + 0.6 + 0.4 + 0.2) = 0.4 m.
        let states = out.plan.unwrap().states;
        assert!(
            states.len() == 21 && (states[20].x - 0.4).abs() < 1e-9,
            "{states:?}"
        );
    }
}
