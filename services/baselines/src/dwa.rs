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

mod score;
#[cfg(test)]
mod tests;
mod window;

use fonav_rt_config::Config;
use fonav_shared_types::kinematics::wrap_angle;
use fonav_shared_types::reference::Progress;
use fonav_shared_types::{
    Command, ControlOutput, Controller, Observation, Outcome, Plan, Pose, ReferenceSample,
    RobotTask, StaticMap,
};
use glam::DVec2;
use score::Tick;
use window::{arc, roll_out};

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
        let plan = Some(Plan {
            robot_id,
            states,
            margin_m: 0.0,
        });
        ControlOutput::new(command, plan, outcome)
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
