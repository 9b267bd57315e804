//! Regulated Pure Pursuit, the paper's stop-and-wait baseline (§8 of the reference notes).
//!
//! The authors' curvature regulation is inverted (it slows on straights, never in curves); here
//! it slows when the turning radius is below `r_min`, as Nav2's RPP intends.

use fonav_rt_config::Config;
use fonav_shared_types::reference::Progress;
use fonav_shared_types::{
    Command, ControlOutput, Controller, Observation, Outcome, Pose, ReferenceSample, RobotTask,
    StaticMap,
};

/// Tuning of [`Rpp`] (the authors' `rpp.yaml`).
#[derive(Debug, Clone, PartialEq)]
pub struct RppParams {
    /// Lookahead time: the carrot is the first reference point at least v·lt ahead, s.
    pub lookahead_s: f64,
    /// Shortest lookahead distance, so a robot at rest still has a carrot ahead of it, m.
    pub min_lookahead_m: f64,
    /// Radius below which the robot slows in proportion, m.
    pub r_min_m: f64,
    /// Distance to a person below which the robot slows towards a stop, m.
    pub d_prox_m: f64,
    /// Distance to the goal below which the robot slows in proportion, m.
    pub goal_slowdown_m: f64,
    /// Reference points looked at ahead of the docking point.
    pub window: usize,
}

impl Default for RppParams {
    fn default() -> Self {
        Self {
            lookahead_s: 1.5,
            min_lookahead_m: 0.3,
            r_min_m: 2.0,
            d_prox_m: 1.5,
            goal_slowdown_m: 1.0,
            window: 20,
        }
    }
}

/// The RPP controller for one robot.
#[derive(Debug, Clone)]
pub struct Rpp {
    params: RppParams,
    ts: f64,
    v_max: f64,
    v_target: f64,
    acc: f64,
    omega_max: f64,
    alpha_max: f64,
    robot_radius: f64,
    reference: Vec<ReferenceSample>,
    window: Vec<ReferenceSample>,
    goal: Pose,
    progress: Progress,
    robot_id: u32,
}

impl Rpp {
    /// An RPP controller with the robot limits and reference speed of `config`.
    pub fn new(config: &Config, params: RppParams) -> Self {
        let r = &config.robot;
        Self {
            params,
            ts: config.timing.tick_s.get(),
            v_max: r.v_max_m_s.get(),
            v_target: r.nominal_speed_ratio * r.v_max_m_s.get(),
            acc: r.acc_max_m_s2.get().min(-r.acc_min_m_s2.get()),
            omega_max: r.omega_max_rad_s.get(),
            alpha_max: r.alpha_max_rad_s2.get(),
            robot_radius: r.radius_m.get(),
            reference: Vec::new(),
            window: Vec::new(),
            goal: Pose::default(),
            progress: Progress::new(),
            robot_id: 0,
        }
    }

    /// Curvature 2·y_L/L² of the arc through the carrot, in the robot frame.
    fn curvature(pose: Pose, carrot: glam::DVec2) -> f64 {
        let d = carrot - pose.position();
        let (s, c) = pose.theta.sin_cos();
        let lateral = -s * d.x + c * d.y;
        let l2 = d.length_squared();
        if l2 < 1e-12 { 0.0 } else { 2.0 * lateral / l2 }
    }
}

impl Controller for Rpp {
    fn name(&self) -> &str {
        "rpp"
    }

    fn reset(&mut self, task: &RobotTask, _map: &StaticMap) {
        self.reference = task.reference.clone();
        self.goal = task.goal;
        self.progress = Progress::new();
        self.robot_id = task.robot_id;
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let p = &self.params;
        let pos = obs.pose.position();
        let last = obs.last_command;
        self.progress.update(&self.reference, pos);
        self.progress
            .window(&self.reference, p.window, &mut self.window);
        let lookahead = (last.v.abs() * p.lookahead_s).max(p.min_lookahead_m);
        let carrot = self
            .window
            .iter()
            .find(|r| r.position.distance(pos) >= lookahead)
            .or(self.window.last())
            .map_or(self.goal.position(), |r| r.position);
        let kappa = Self::curvature(obs.pose, carrot);
        let mut v = self.v_target;
        // Regulated by curvature: slow in turns tighter than r_min.
        if kappa.abs() * p.r_min_m > 1.0 {
            v = v.min(self.v_target / (p.r_min_m * kappa.abs()));
        }
        // Regulated by proximity: crawl towards a stop near people (the "stop-and-wait").
        let d_person = obs
            .people
            .iter()
            .filter_map(|t| t.current())
            .map(|h| h.distance(pos) - 0.1 - self.robot_radius)
            .fold(f64::INFINITY, f64::min);
        if d_person <= p.d_prox_m {
            v = v.min(self.v_target * 0.1 * d_person.max(0.0) / p.d_prox_m);
        }
        let d_goal = self.goal.position().distance(pos);
        if d_goal <= p.goal_slowdown_m {
            v = v.min((self.v_target * d_goal).max(0.05));
        }
        let v = v
            .clamp(last.v - self.acc * self.ts, last.v + self.acc * self.ts)
            .clamp(0.0, self.v_max);
        let omega = (v * kappa)
            .clamp(
                last.omega - self.alpha_max * self.ts,
                last.omega + self.alpha_max * self.ts,
            )
            .clamp(-self.omega_max, self.omega_max);
        ControlOutput::new(Command::new(v, omega), None, Outcome::Solved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curvature_of_a_carrot_to_the_left() {
        // Carrot 1 m ahead and 1 m left: κ = 2·1/2 = 1.
        let k = Rpp::curvature(Pose::new(0.0, 0.0, 0.0), glam::DVec2::new(1.0, 1.0));
        assert!((k - 1.0).abs() < 1e-12);
        // Facing +y, a carrot at +x is to the right.
        let k = Rpp::curvature(
            Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            glam::DVec2::new(1.0, 1.0),
        );
        assert!((k + 1.0).abs() < 1e-12);
    }
}
