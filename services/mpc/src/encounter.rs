//! How close a plan comes to where the walkers will be: the decisions' judge beside the merit.
//! The merit holds the plan off predicted ellipses, but not off a walker's path where the plan
//! slows or stops on it, and oblivious walkers walk into a robot standing there (issue 15's
//! passive collisions). Each walker is taken at constant velocity; at step k the plan pays
//! (r(t_k) − |p_k − w(t_k)|)²₊, and its end, where the robot stands if it stops, pays the same
//! against the walker's path from t_N to `sweep_s` past the horizon.

use crate::neighbours::Walker;
use crate::params::MpcParams;
use crate::sweep::Sweep;
use fonav_shared_types::Pose;

/// A walker's position is less certain the further ahead: the contact radius grows by this, m/s.
const GROWTH_M_S: f64 = 0.1;

/// Σ over walkers and steps of the squared depth of `states` (x_0 … x_N) inside each walker's
/// contact disc, plus the plan end's depth in their path past the horizon, m².
pub(crate) fn encounter(p: &MpcParams, walkers: &[Walker], states: &[Pose]) -> f64 {
    let r0 = p.contact;
    let Some(end) = states.last() else {
        return 0.0;
    };
    let t_n = (states.len() - 1) as f64 * p.ts;
    let tail = p.cfg.sweep_s.get();
    walkers
        .iter()
        .map(|w| {
            let along: f64 = states
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, s)| {
                    let t = k as f64 * p.ts;
                    let r = r0 + GROWTH_M_S * t;
                    (r - s.position().distance(w.at(t))).max(0.0).powi(2)
                })
                .sum();
            // The end against the path past the horizon: the sweep's capsule, weight 1.
            let past = Sweep {
                from: w.at(t_n),
                to: w.at(t_n + tail),
                r: r0 + GROWTH_M_S * t_n,
            };
            along + past.cost(1.0, end.position())
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_rt_config::Config;
    use glam::DVec2;

    /// A walker at (5, 0) coming down −x at 1 m/s; N = 20, ts = 0.2 s, sweep_s = 4 s, contact
    /// radius 0.25 + 0.2 + 0.1 = 0.55 m growing 0.02 m a step.
    fn setup() -> (MpcParams, [Walker; 1]) {
        let p = MpcParams::from_config(&Config::default_config());
        let w = Walker {
            position: DVec2::new(5.0, 0.0),
            velocity: DVec2::new(-1.0, 0.0),
        };
        (p, [w])
    }

    fn plan(f: impl Fn(usize) -> DVec2) -> Vec<Pose> {
        (0..=20).map(|k| Pose::new(f(k).x, f(k).y, 0.0)).collect()
    }

    #[test]
    fn standing_on_a_walkers_path_costs_and_stepping_off_it_does_not() {
        let (p, w) = setup();
        // Standing at the origin: at step k the walker is 5 − 0.2k away, beyond 0.55 + 0.02k
        // up to k = 20 (1.0 against 0.95); the end lies on their path from (1, 0) to (−3, 0):
        // depth 0.95, cost 0.9025.
        let stand = plan(|_| DVec2::ZERO);
        assert!((encounter(&p, &w, &stand) - 0.9025).abs() < 1e-9);
        // A metre to the side: never within 0.95 m.
        assert_eq!(encounter(&p, &w, &plan(|_| DVec2::new(0.0, 1.0))), 0.0);
    }

    #[test]
    fn driving_at_the_walker_costs_each_step_inside_their_disc() {
        let (p, w) = setup();
        // At 0.5 m/s, x_k = 0.1k: distance |5 − 0.3k|, radius 0.55 + 0.02k. Inside at
        // k = 14…19 by 0.03, 0.35, 0.67, 0.79, 0.51, 0.23 m; the end (2, 0) is 1 m past the
        // start (1, 0) of their path beyond the horizon, outside 0.95 m.
        let go = plan(|k| DVec2::new(0.1 * k as f64, 0.0));
        let by_hand = [0.03f64, 0.35, 0.67, 0.79, 0.51, 0.23]
            .iter()
            .map(|d| d * d)
            .sum::<f64>();
        assert!((encounter(&p, &w, &go) - by_hand).abs() < 1e-9);
        assert_eq!(encounter(&p, &[], &go), 0.0);
    }
}
