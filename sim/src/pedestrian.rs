//! Simulated pedestrians: the authors' noisy path follower (§3.1) with an optional modified
//! social-force repulsion from robots (§3.2).

use fonav_rt_config::{PedestrianModel, PedestrianSpec, SocialForceParams};
use glam::DVec2;
use parry2d_f64::math::Pose as IsoPose;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::Polyline;
use rand::Rng;
use std::collections::VecDeque;
use std::f64::consts::PI;

/// How one pedestrian walks: speed, per-step noise, and its reaction to robots.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Desired speed, m/s.
    pub speed: f64,
    /// Noise amplitude, m/s: each step adds s·(1, 1) with s uniform over 21 levels in ±stagger.
    pub stagger: f64,
    /// Social-force parameters, or `None` for a pedestrian that ignores robots.
    pub social_force: Option<SocialForceParams>,
    /// Blend the heading used by the force clamp towards the goal direction (\[EBM2\]).
    pub blend_desired_heading: bool,
}

impl Gait {
    /// The gait of a configured pedestrian with the given interaction model.
    pub fn from_spec(spec: &PedestrianSpec, model: PedestrianModel) -> Self {
        let social_force = match model {
            PedestrianModel::None => None,
            PedestrianModel::Sf => Some(spec.sf.clone()),
            PedestrianModel::Minisf => Some(spec.minisf.clone()),
        };
        Self {
            speed: spec.speed_m_s.get(),
            stagger: spec.stagger_m_s.get(),
            social_force,
            blend_desired_heading: spec.blend_desired_heading,
        }
    }
}

/// A robot as a pedestrian sees it: where it is and how fast it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opponent {
    /// Position, metres.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
}

/// One simulated pedestrian.
#[derive(Debug, Clone)]
pub struct Pedestrian {
    /// Identity.
    pub id: u32,
    /// Current position.
    pub position: DVec2,
    /// Heading of the last action, radians (0 at the start, as the authors').
    pub heading: f64,
    /// Every position so far at tick spacing, oldest first; a pedestrian whose route is done
    /// keeps adding its standing position, so a tracker sees someone standing, not walking.
    pub history: Vec<DVec2>,
    coming: VecDeque<DVec2>,
    path: Option<Polyline>,
    gait: Gait,
    /// Waypoints reached so far, and the one (by index) to stand at for `pause_ticks`.
    reached: usize,
    pause: Option<(usize, u32)>,
    paused_left: u32,
}

impl Pedestrian {
    /// A pedestrian at `start` that will walk through `route` (the first node may equal `start`).
    pub fn new(id: u32, start: DVec2, route: &[DVec2], gait: Gait) -> Self {
        let path = (route.len() >= 2).then(|| Polyline::new(route.to_vec(), None));
        Self {
            id,
            position: start,
            heading: 0.0,
            history: vec![start],
            coming: route.iter().copied().collect(),
            path,
            gait,
            reached: 0,
            pause: None,
            paused_left: 0,
        }
    }

    /// The same pedestrian, standing `ticks` ticks on reaching waypoint `index` of its route.
    pub fn with_pause(self, index: usize, ticks: u32) -> Self {
        Self {
            pause: Some((index, ticks)),
            ..self
        }
    }

    /// The same pedestrian, now and with its past, but bound for the end of `route` instead: its
    /// remaining waypoints become the last ones of `route`, as many as it has left. Used to
    /// branch continuations of one history (the crossroad's forward / left / right).
    pub fn rerouted(&self, route: &[DVec2]) -> Self {
        let left = self.coming.len().min(route.len());
        Self {
            coming: route[route.len() - left..].iter().copied().collect(),
            path: (route.len() >= 2).then(|| Polyline::new(route.to_vec(), None)),
            ..self.clone()
        }
    }

    /// True once the route is used up: the pedestrian stands still from then on.
    pub fn is_done(&self) -> bool {
        self.coming.is_empty()
    }

    /// Velocity over the last tick (zero before the first step).
    pub fn velocity(&self, ts: f64) -> DVec2 {
        match self.history.len() {
            n if n >= 2 => (self.history[n - 1] - self.history[n - 2]) / ts,
            _ => DVec2::ZERO,
        }
    }

    /// One tick: pick the next waypoint, add the stagger noise and the social force, move.
    pub fn step(&mut self, ts: f64, opponents: &[Opponent], rng: &mut impl Rng) {
        let force = self.social_force(ts, opponents);
        let goal = self.next_goal(ts, force != DVec2::ZERO);
        if self.paused_left > 0 {
            self.paused_left -= 1;
            self.history.push(self.position);
            return;
        }
        let Some(goal) = goal else {
            // Done: stands still. Its history must say so, or every predictor would extrapolate
            // the last walking steps into a phantom walking on (the authors' past_traj froze).
            self.history.push(self.position);
            return;
        };
        // s = ±randint(0, 10)/10 · stagger, the same on both axes (§3.1).
        let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let s = sign * f64::from(rng.random_range(0..=10u32)) / 10.0 * self.gait.stagger;
        let to_goal = goal - self.position;
        let dir = if to_goal.length() > 0.0 {
            to_goal / to_goal.length()
        } else {
            DVec2::ZERO
        };
        let mut u = dir * self.gait.speed + DVec2::splat(s);
        if force != DVec2::ZERO {
            u += self.clamp_force(force, dir);
        }
        self.position += ts * u;
        self.heading = u.y.atan2(u.x);
        self.history.push(self.position);
    }

    /// Pops the head waypoint once the pedestrian has reached it (at most one per tick).
    fn next_goal(&mut self, ts: f64, repelled: bool) -> Option<DVec2> {
        let head = *self.coming.front()?;
        let d = match (&self.path, self.coming.len() > 1) {
            (Some(path), true) => {
                // Distance along the path's nearest point, so a pedestrian pushed sideways by
                // noise still recognises that it has passed a waypoint.
                let dock = path
                    .project_point(&IsoPose::IDENTITY, self.position, false)
                    .point;
                (head - dock).length()
            }
            _ => (head - self.position).length(),
        };
        let reach = if repelled { 2.0 } else { 1.0 } * self.gait.speed * ts;
        if d < reach {
            self.coming.pop_front();
            if let Some((index, ticks)) = self.pause
                && index == self.reached
            {
                self.paused_left = ticks;
            }
            self.reached += 1;
        }
        self.coming.front().copied()
    }

    /// Σ of the robots' repulsions, capped at max_force (§3.2 steps 1–4).
    fn social_force(&self, ts: f64, opponents: &[Opponent]) -> DVec2 {
        let Some(sf) = &self.gait.social_force else {
            return DVec2::ZERO;
        };
        let (dmax, fmax) = (sf.max_distance_m.get(), sf.max_force);
        let v_h = self.velocity(ts);
        let mut f = DVec2::ZERO;
        for o in opponents {
            let rp = self.position - o.position;
            let rv = v_h - o.velocity;
            let d = rp.length();
            if d == 0.0 || d > dmax {
                continue;
            }
            // Only robots that approach (or are within 0.5 m) push.
            if d > 0.5 && rv.length() != 0.0 && (rp / d).dot(rv / rv.length()) > -0.2 {
                continue;
            }
            let mag = (1.5 * fmax * (1.0 - d / dmax) * (-d / dmax).exp()).min(fmax);
            f += mag * rp / d;
        }
        if f.length() > fmax {
            f * (fmax / f.length())
        } else {
            f
        }
    }

    /// Keeps the force within ±max_angle of the walking heading (§3.2 direction clamp).
    fn clamp_force(&self, f: DVec2, goal_dir: DVec2) -> DVec2 {
        let phi = self
            .gait
            .social_force
            .as_ref()
            .map_or(PI, |sf| sf.max_angle_rad);
        let mut h = self.heading;
        if self.gait.blend_desired_heading {
            h = (h + 4.0 * goal_dir.y.atan2(goal_dir.x)) / 5.0;
        }
        let delta = h - f.y.atan2(f.x);
        let dir = if delta > phi {
            if delta > PI { h + phi } else { h - phi }
        } else if delta < -phi {
            if delta < -PI { h - phi } else { h + phi }
        } else {
            return f;
        };
        f.length() * DVec2::new(dir.cos(), dir.sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_rt_config::Config;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn quiet_gait() -> Gait {
        Gait {
            speed: 1.5,
            stagger: 0.0,
            social_force: None,
            blend_desired_heading: false,
        }
    }

    #[test]
    fn noiseless_walker_moves_speed_times_tick_towards_the_waypoint() {
        let route = [
            DVec2::new(0.0, 0.0),
            DVec2::new(3.0, 0.0),
            DVec2::new(3.0, 3.0),
        ];
        let mut p = Pedestrian::new(0, DVec2::ZERO, &route, quiet_gait());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        p.step(0.2, &[], &mut rng);
        // Start node popped at once (distance 0 < 0.3), then 0.3 m east.
        assert!((p.position - DVec2::new(0.3, 0.0)).length() < 1e-12);
        for _ in 0..200 {
            p.step(0.2, &[], &mut rng);
        }
        assert!(p.is_done());
        // It stops within one step (0.3 m) of the last node and then stands: the history goes
        // on at tick spacing with the same position.
        assert!((p.position - DVec2::new(3.0, 3.0)).length() < 0.3);
        let (frozen, at) = (p.history.len(), p.position);
        p.step(0.2, &[], &mut rng);
        assert_eq!(p.history.len(), frozen + 1);
        assert_eq!((p.position, p.history[frozen]), (at, at));
    }

    #[test]
    fn a_pause_stands_the_given_ticks_at_its_waypoint() {
        // East along y = 0 at 1.5 m/s; stand 5 ticks on reaching node 1 at x = 3.
        let route = [DVec2::ZERO, DVec2::new(3.0, 0.0), DVec2::new(6.0, 0.0)];
        let mut p = Pedestrian::new(0, DVec2::ZERO, &route, quiet_gait()).with_pause(1, 5);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut xs = Vec::new();
        for _ in 0..20 {
            p.step(0.2, &[], &mut rng);
            xs.push(p.position.x);
        }
        // 0.3 m a tick, then 5 ticks in one place within 0.3 m of node 1, then on.
        let still: Vec<usize> = (1..20).filter(|&t| xs[t] == xs[t - 1]).collect();
        assert_eq!(still.len(), 5, "{xs:?}");
        assert!(still.windows(2).all(|w| w[1] == w[0] + 1), "{xs:?}");
        assert!((xs[still[0]] - 3.0).abs() <= 0.3 + 1e-9, "{xs:?}");
        assert!((xs[19] - xs[18] - 0.3).abs() < 1e-9);
    }

    #[test]
    fn stagger_is_on_the_diagonal_and_bounded() {
        let gait = Gait {
            stagger: 0.5,
            ..quiet_gait()
        };
        let route = [DVec2::ZERO, DVec2::new(100.0, 0.0)];
        let mut p = Pedestrian::new(0, DVec2::ZERO, &route, gait);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let before = p.position;
            p.step(0.2, &[], &mut rng);
            let dir = (DVec2::new(100.0, 0.0) - before).normalize();
            let noise = (p.position - before) / 0.2 - 1.5 * dir;
            let s = noise.x;
            assert!(
                (noise.y - s).abs() < 1e-9,
                "same draw on both axes: {noise}"
            );
            assert!(s.abs() <= 0.5 + 1e-12);
            assert!(
                ((s / 0.05).round() * 0.05 - s).abs() < 1e-9,
                "levels of 0.05 m/s: {s}"
            );
        }
    }

    #[test]
    fn an_approaching_robot_pushes_within_the_cap() {
        let cfg = Config::default_config();
        let gait = Gait::from_spec(&cfg.pedestrian, PedestrianModel::Sf);
        let route = [DVec2::ZERO, DVec2::new(100.0, 0.0)];
        let p = Pedestrian::new(0, DVec2::ZERO, &route, gait);
        // Robot 2 m ahead driving at the person: repulsion points back (−x).
        let robot = Opponent {
            position: DVec2::new(2.0, 0.0),
            velocity: DVec2::new(-1.0, 0.0),
        };
        let f = p.social_force(0.2, &[robot]);
        // mag = min(1.5·1·(1 − 0.4)·e^−0.4, 1) = 0.603
        assert!(
            (f.x + 1.5 * 0.6 * (-0.4f64).exp()).abs() < 1e-12 && f.y == 0.0,
            "{f}"
        );
        // A robot driving away does not push.
        let leaving = Opponent {
            velocity: DVec2::new(1.0, 0.0),
            ..robot
        };
        assert_eq!(p.social_force(0.2, &[leaving]), DVec2::ZERO);
    }
}
