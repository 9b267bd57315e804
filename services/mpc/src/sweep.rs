//! Standing where someone will walk (`mpc.q_sweep`): the plan's end x_N is where the robot is
//! when the horizon runs out and, if it stops there, where it stays. An oblivious walker walks
//! into a robot that stands on their path, and no braking avoids that (the passive collisions
//! of issue 15). The hard discs hold the first N_crit steps off each walker's constant-velocity
//! position; this soft term holds x_N off the rest of their path, from t = N_crit·ts to
//! `sweep_s` past the horizon: the capsule of radius robot + person + `hard_margin_m` around
//! that segment, priced q_sweep·(r − dist)²₊. Its gradient points away from the walker's line,
//! so a robot met on it is pushed aside, not back along it (where a faster walker catches it).

use crate::neighbours::Walker;
use crate::obstacles::HalfPlane;
use crate::params::MpcParams;
use fonav_shared_types::geometry::closest_on_segment;
use glam::DVec2;

/// Slower than this a person is not walking anywhere (the standing detour's business), m/s.
const WALKING_M_S: f64 = 0.2;

/// The part of a walker's path the plan's end is kept off: from `from` to `to` (constant
/// velocity), with the contact radius `r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sweep {
    pub from: DVec2,
    pub to: DVec2,
    pub r: f64,
}

impl Sweep {
    /// The half-plane holding `q̄` (the iterate's end, heading `heading`) off the capsule: normal
    /// from the closest point of the segment to q̄. On the line itself, to the robot's right of
    /// the walker's line (the keep-right rule), or back along its heading if the walker comes
    /// straight across it.
    pub fn half_plane(&self, q_bar: DVec2, heading: DVec2) -> HalfPlane {
        let c = closest_on_segment(q_bar, self.from, self.to);
        let n = (q_bar - c).try_normalize().unwrap_or_else(|| {
            let along = (self.to - self.from).normalize_or(heading);
            let side = along.perp();
            let right = -heading.perp();
            match side.dot(right) {
                s if s > 1e-9 => side,
                s if s < -1e-9 => -side,
                _ => -heading,
            }
        });
        let d = n.dot(c) + self.r;
        HalfPlane {
            n,
            d,
            gap: n.dot(q_bar) - d,
        }
    }

    /// q_sweep·(r − dist)²₊ at `q` (the merit's term).
    pub fn cost(&self, w: f64, q: DVec2) -> f64 {
        let dist = q.distance(closest_on_segment(q, self.from, self.to));
        w * (self.r - dist).max(0.0).powi(2)
    }
}

/// Each walking walker's sweep this tick (none when `q_sweep` is off).
pub(crate) fn sweeps<'a>(
    p: &'a MpcParams,
    walkers: &'a [Walker],
) -> impl Iterator<Item = Sweep> + 'a {
    let on = p.q_sweep > 0.0;
    let t0 = p.n_crit.min(p.n) as f64 * p.ts;
    let t1 = p.n as f64 * p.ts + p.cfg.sweep_s.get();
    let r = p.contact;
    walkers
        .iter()
        .filter(move |w| on && w.velocity.length() >= WALKING_M_S)
        .map(move |w| Sweep {
            from: w.at(t0),
            to: w.at(t1),
            r,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_rt_config::Config;

    /// Default horizon (N = 20, N_crit = 5, ts = 0.2 s), `sweep_s` = 4 s, q_sweep = 100.
    fn params() -> MpcParams {
        let cfg = Config::builder()
            .set("mpc.q_sweep", "100")
            .build()
            .expect("config");
        MpcParams::from_config(&cfg)
    }

    fn walker(x: f64, y: f64, vx: f64, vy: f64) -> Walker {
        Walker {
            position: DVec2::new(x, y),
            velocity: DVec2::new(vx, vy),
        }
    }

    #[test]
    fn the_plan_end_on_a_walkers_line_is_priced_and_pushed_aside() {
        let p = params();
        // At (5, 0) walking at 1 m/s towards −x: the segment runs from t = N_crit·ts = 1 s,
        // (4, 0), to t = 4 + 4 = 8 s, (−3, 0); r = 0.25 + 0.2 + 0.1 = 0.55 m.
        let w = [walker(5.0, 0.0, -1.0, 0.0)];
        let s: Vec<Sweep> = sweeps(&p, &w).collect();
        assert_eq!(s.len(), 1);
        assert!(s[0].from.distance(DVec2::new(4.0, 0.0)) < 1e-12);
        assert!(s[0].to.distance(DVec2::new(-3.0, 0.0)) < 1e-12);
        assert!((s[0].r - 0.55).abs() < 1e-12);
        // The end 0.3 m beside the line: 0.25 m inside, priced 100 · 0.25² = 6.25, and the
        // half-plane y ≥ 0.55 (gap −0.25).
        let q = DVec2::new(1.0, 0.3);
        assert!((s[0].cost(p.q_sweep, q) - 6.25).abs() < 1e-9);
        let h = s[0].half_plane(q, DVec2::X);
        assert!(h.n.distance(DVec2::Y) < 1e-12 && (h.d - 0.55).abs() < 1e-12);
        assert!((h.gap + 0.25).abs() < 1e-12);
        // On the line, heading +x (met head-on): pushed to the robot's right, −y.
        let h = s[0].half_plane(DVec2::new(1.0, 0.0), DVec2::X);
        assert!(h.n.distance(-DVec2::Y) < 1e-12 && (h.gap + 0.55).abs() < 1e-12);
        // Behind where they start being swept (x > 4) or 0.55 m aside, nothing is priced.
        assert_eq!(s[0].cost(p.q_sweep, DVec2::new(4.6, 0.0)), 0.0);
        assert_eq!(s[0].cost(p.q_sweep, DVec2::new(0.0, -0.55)), 0.0);
    }

    #[test]
    fn people_standing_and_a_weight_of_zero_sweep_nothing() {
        let mut p = params();
        let w = [walker(5.0, 0.0, -0.1, 0.0), walker(0.0, 0.0, 0.0, 1.0)];
        assert_eq!(sweeps(&p, &w).count(), 1);
        p.q_sweep = 0.0;
        assert_eq!(sweeps(&p, &w).count(), 0);
    }
}
