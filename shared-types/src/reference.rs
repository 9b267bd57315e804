//! Reference-path helpers shared by the world and the controllers: the fixed-spacing base
//! reference (authors' `_linear_sampling`) and the per-tick local window (`LocalTrajPlanner`).

use crate::domain::Pose;
use crate::traits::ReferenceSample;
use glam::DVec2;

/// Samples a route every `spacing` metres (the authors' base trajectory, §1.4).
///
/// The first node itself is not sampled; the remainder of each segment carries into the next, and
/// the last node is appended when a remainder is left, with the previous heading.
pub fn sample_route(route: &[DVec2], spacing: f64) -> Vec<ReferenceSample> {
    let mut out = Vec::new();
    let mut remainder = 0.0;
    let mut heading = 0.0;
    for (i, w) in route.windows(2).enumerate() {
        let (p1, p2) = (w[0], w[1]);
        let d = p2 - p1;
        // The authors add 1e-6 so an exact multiple still yields its end sample.
        let length = d.length() + 1e-6;
        let unit = if d.length() > 0.0 {
            d / d.length()
        } else {
            DVec2::X
        };
        heading = unit.y.atan2(unit.x);
        let n = ((length + remainder) / spacing).floor() as usize;
        for j in 1..=n {
            let s = j as f64 * spacing - remainder;
            out.push(ReferenceSample {
                position: p1 + s * unit,
                heading,
                target_node: i + 1,
            });
        }
        remainder = (length + remainder) % spacing;
    }
    if let Some(&last) = route.last()
        && remainder > 0.0
        && route.len() > 1
    {
        out.push(ReferenceSample {
            position: last,
            heading,
            target_node: route.len() - 1,
        });
    }
    out
}

/// The goal pose of a route: its last node, facing along the last segment.
pub fn route_goal(route: &[DVec2]) -> Pose {
    let n = route.len();
    let last = route.last().copied().unwrap_or(DVec2::ZERO);
    let heading = if n >= 2 {
        let d = route[n - 1] - route[n - 2];
        d.y.atan2(d.x)
    } else {
        0.0
    };
    Pose::new(last.x, last.y, heading)
}

/// Tracks progress along a base reference: where the robot is docked, as the authors do it.
#[derive(Debug, Clone, Default)]
pub struct Progress {
    docking: usize,
}

impl Progress {
    /// Starts at the beginning of the reference.
    pub fn new() -> Self {
        Self { docking: 0 }
    }

    /// Resumes at docking index `docking` (a restarted controller picking up its robot's
    /// progress); the next [`update`](Self::update) searches its window from there.
    pub fn at(docking: usize) -> Self {
        Self { docking }
    }

    /// The current docking index.
    pub fn docking(&self) -> usize {
        self.docking
    }

    /// Updates the docking index: the closest sample in `[d − 1, d + 10)` (the authors' window,
    /// upper bound exclusive), so progress can never jump to a far part of a looping route.
    pub fn update(&mut self, reference: &[ReferenceSample], position: DVec2) -> usize {
        if reference.is_empty() {
            return 0;
        }
        let lo = self.docking.saturating_sub(1);
        let hi = (self.docking + 10).min(reference.len() - 1).max(lo + 1);
        let mut best = lo;
        let mut best_d = f64::INFINITY;
        for (i, s) in reference.iter().enumerate().take(hi).skip(lo) {
            let d = s.position.distance_squared(position);
            if d < best_d {
                best_d = d;
                best = i;
            }
        }
        self.docking = best;
        best
    }

    /// True once the docked sample heads for the route's last node (the authors' "planner idle").
    pub fn is_final_leg(&self, reference: &[ReferenceSample], route_len: usize) -> bool {
        reference
            .get(self.docking)
            .is_some_and(|s| s.target_node + 1 >= route_len)
    }

    /// `n` reference samples from the docking index on, padded with the last one.
    pub fn window(&self, reference: &[ReferenceSample], n: usize, out: &mut Vec<ReferenceSample>) {
        out.clear();
        if reference.is_empty() {
            return;
        }
        for k in 0..n {
            out.push(reference[(self.docking + k).min(reference.len() - 1)]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_route_is_sampled_every_spacing() {
        let route = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0)];
        let s = sample_route(&route, 0.3);
        let xs: Vec<f64> = s.iter().map(|r| r.position.x).collect();
        // 0.3, 0.6, 0.9, then the end node for the 0.1 m left over.
        assert_eq!(xs.len(), 4);
        for (x, want) in xs.iter().zip([0.3, 0.6, 0.9, 1.0]) {
            assert!((x - want).abs() < 1e-9, "{x} vs {want}");
        }
        assert!(s.iter().all(|r| r.heading == 0.0 && r.target_node == 1));
    }

    #[test]
    fn remainder_carries_round_a_corner() {
        // 0.5 m east then north: samples at 0.3 (east), then 0.1 m up the second leg (0.2 carried).
        let route = [
            DVec2::new(0.0, 0.0),
            DVec2::new(0.5, 0.0),
            DVec2::new(0.5, 1.0),
        ];
        let s = sample_route(&route, 0.3);
        assert!((s[0].position - DVec2::new(0.3, 0.0)).length() < 1e-6);
        assert!((s[1].position - DVec2::new(0.5, 0.1)).length() < 1e-5);
        assert_eq!(s[1].target_node, 2);
        assert!((s[1].heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let goal = route_goal(&route);
        assert_eq!((goal.x, goal.y), (0.5, 1.0));
        assert!((goal.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn progress_docks_within_its_window() {
        let route = [DVec2::new(0.0, 0.0), DVec2::new(6.0, 0.0)];
        let r = sample_route(&route, 0.3);
        let mut p = Progress::new();
        // The robot is at x = 5 but the window only reaches index 9 (x = 3.0).
        assert_eq!(p.update(&r, DVec2::new(5.0, 0.0)), 9);
        // Next window [8, 19): the sample at x = 5.1 (index 16) is nearest.
        assert_eq!(p.update(&r, DVec2::new(5.0, 0.0)), 16);
        assert!(!p.is_final_leg(&r, 3));
        assert!(p.is_final_leg(&r, 2));
        let mut w = Vec::new();
        p.window(&r, 20, &mut w);
        assert_eq!(w.len(), 20);
        assert_eq!(w[19].position, r[r.len() - 1].position);
    }
}
