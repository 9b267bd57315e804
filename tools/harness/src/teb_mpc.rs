//! TEB-MPC, the paper's baseline: each tick a timed elastic band (`fonav_baselines::teb`) is
//! optimised from the MPC's own local reference against the map and the people at constant
//! velocity, and fonav's MPC tracks the band, sampled every tick, as its reference.
//!
//! What the MPC sees of people: nothing, as in the authors' TEB-MPC (its slots stay default,
//! no predictor): no ellipses, no tracks (so no constant-velocity discs, lane or yielding), so
//! the band alone steers round people. The MPC still sees the map as its preset says
//! (`mpc.static_constraints`) and the other robots' plans; the safety filter, where a preset
//! has it on, wraps the whole of TEB-MPC and sees everything.

use fonav_baselines::teb::{Person, Teb, TebInput, TebParams, TebStats};
use fonav_mpc::{LocalReference, Mpc, MpcParams};
use fonav_rt_config::Config;
use fonav_shared_types::{
    ControlOutput, Controller, Observation, ObstacleForecast, Polygon, Prediction, RobotTask,
    StaticMap,
};

/// Ticks over which the band's speed is averaged into the MPC's speed reference (1 s).
const SPEED_TICKS: usize = 5;

/// One robot's TEB-MPC.
pub struct TebMpc {
    teb: Teb,
    mpc: Mpc,
    ts: f64,
    n: usize,
    /// The map's polygons, uninflated (the band keeps its own clearance from them).
    statics: Vec<Polygon>,
    people: Vec<Person>,
    /// The MPC's local reference along the task this tick: the band's first iterate.
    base: LocalReference,
    /// The band sampled every tick: what the MPC tracks.
    reference: LocalReference,
    nobody: ObstacleForecast,
    no_prediction: Prediction,
}

impl TebMpc {
    /// The band's and the MPC's parameters from `config`.
    pub fn new(config: &Config) -> Self {
        let p = MpcParams::from_config(config);
        Self {
            teb: Teb::new(TebParams::from_config(config)),
            ts: p.ts,
            n: p.n,
            mpc: Mpc::new(p),
            statics: Vec::new(),
            people: Vec::new(),
            base: LocalReference::default(),
            reference: LocalReference::default(),
            nobody: ObstacleForecast::default(),
            no_prediction: Prediction::default(),
        }
    }

    /// The last band.
    pub fn band(&self) -> &fonav_baselines::Band {
        self.teb.band()
    }

    /// Counts of the last band's optimisation.
    pub fn band_stats(&self) -> TebStats {
        self.teb.stats()
    }

    /// The reference the MPC tracked last tick (the band sampled every tick).
    pub fn reference(&self) -> &LocalReference {
        &self.reference
    }
}

impl Controller for TebMpc {
    fn name(&self) -> &str {
        "teb-mpc"
    }

    fn reset(&mut self, task: &RobotTask, map: &StaticMap) {
        self.mpc.reset(task, map);
        self.teb.reset();
        self.statics.clone_from(&map.obstacles);
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        self.base
            .clone_from(self.mpc.local_reference(obs.pose.position()));
        self.people.clear();
        // A track with a non-finite position is left out (the band's QP would not solve).
        self.people.extend(obs.people.iter().filter_map(|t| {
            let person = Person {
                position: t.current()?,
                velocity: t.last_step() / self.ts,
            };
            (person.position.is_finite() && person.velocity.is_finite()).then_some(person)
        }));
        let input = TebInput {
            start: obs.pose,
            start_speed: obs.last_command.v.max(0.0),
            reference: &self.base.points,
            speed_limit: self.base.v_ref,
            people: &self.people,
            statics: &self.statics,
        };
        let band = self.teb.plan(&input);
        band.sample(self.ts, self.n, &mut self.reference.points);
        // The speed reference: the band's mean speed over the next second, never above the
        // MPC's own (which falls near the goal).
        let ahead = SPEED_TICKS.min(self.n);
        let run: f64 = self.reference.points[..=ahead]
            .windows(2)
            .map(|w| w[0].distance(w[1]))
            .sum();
        self.reference.v_ref = (run / (ahead as f64 * self.ts)).min(self.base.v_ref);
        self.reference.final_heading = self.base.final_heading;
        let blind = Observation {
            people: &[],
            obstacles: &self.nobody,
            prediction: &self.no_prediction,
            ..*obs
        };
        self.mpc.control_along(&blind, &self.reference)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::MapSpec;
    use fonav_shared_types::reference::{route_goal, sample_route};
    use fonav_shared_types::{Command, Plan, Pose, Track};
    use glam::DVec2;

    /// An open 30 m square, a route along y = 5 from x = 2 to x = 20.
    fn setup() -> (TebMpc, RobotTask) {
        let config = Config::default_config();
        let spec = MapSpec {
            name: "open".into(),
            boundary: vec![[0.0, 0.0], [30.0, 0.0], [30.0, 30.0], [0.0, 30.0]],
            obstacles: Vec::new(),
        };
        let map = StaticMap::from_spec(&spec).expect("map");
        let route = vec![DVec2::new(2.0, 5.0), DVec2::new(20.0, 5.0)];
        let task = RobotTask {
            robot_id: 0,
            reference: sample_route(&route, config.robot.reference_spacing_m.get()),
            goal: route_goal(&route),
            route,
        };
        let mut c = TebMpc::new(&config);
        c.reset(&task, &map);
        (c, task)
    }

    fn observe<'a>(
        people: &'a [Track],
        none: &'a ObstacleForecast,
        p: &'a Prediction,
    ) -> Observation<'a> {
        Observation {
            tick: 0,
            pose: Pose::new(2.0, 5.0, 0.0),
            last_command: Command::new(1.2, 0.0),
            people,
            obstacles: none,
            prediction: p,
            fleet: &[] as &[Plan],
            people_age_s: 0.0,
        }
    }

    #[test]
    fn a_free_route_is_tracked_at_the_nominal_speed() {
        // Nothing about: the band is the route, 0.24 m a tick at 1.2 m/s, and the MPC drives on.
        let (mut c, _) = setup();
        let (none, p) = (ObstacleForecast::default(), Prediction::default());
        let out = c.control(&observe(&[], &none, &p));
        let r = c.reference();
        assert_eq!(r.points.len(), 21);
        assert!((r.v_ref - 1.2).abs() < 0.02, "{}", r.v_ref);
        for q in &r.points {
            assert!((q.y - 5.0).abs() < 0.01, "{q}");
        }
        assert!((r.points[20].x - 6.8).abs() < 0.05, "{}", r.points[20]);
        assert!(out.command.v > 1.0, "{:?}", out.command);
    }

    #[test]
    fn a_person_standing_on_the_route_moves_the_reference_aside() {
        // Someone stands at (4.4, 5), 2.4 m ahead on the route: the band, and so the MPC's
        // reference, passes them on the right by at least the 0.75 m clearance.
        let (mut c, _) = setup();
        let person = [Track {
            id: 1,
            history: vec![DVec2::new(4.4, 5.0); 5],
        }];
        let (none, p) = (ObstacleForecast::default(), Prediction::default());
        c.control(&observe(&person, &none, &p));
        let low = c
            .reference()
            .points
            .iter()
            .map(|q| q.y)
            .fold(f64::INFINITY, f64::min);
        assert!(low <= 5.0 - 0.7, "{:?}", c.reference().points);
        let clearance = c
            .reference()
            .points
            .iter()
            .map(|q| q.distance(DVec2::new(4.4, 5.0)));
        assert!(clearance.fold(f64::INFINITY, f64::min) > 0.6);
        assert_eq!(c.name(), "teb-mpc");
    }

    #[test]
    fn a_track_with_a_non_finite_position_is_left_out() {
        // A broken track (NaN) is not a person: the band and the command stay as on a free
        // route.
        let (mut c, _) = setup();
        let broken = [Track {
            id: 7,
            history: vec![DVec2::new(f64::NAN, 5.0); 2],
        }];
        let (none, p) = (ObstacleForecast::default(), Prediction::default());
        let out = c.control(&observe(&broken, &none, &p));
        assert!(
            out.command.v.is_finite() && out.command.v > 1.0,
            "{:?}",
            out.command
        );
        assert!(
            c.reference()
                .points
                .iter()
                .all(|q| (q.y - 5.0).abs() < 0.01)
        );
    }
}
