//! Go / pass-right / pass-left / yield: near people the MPC solves one problem per way past
//! them, each from its own warm start, and keeps the one whose plan costs least on the common
//! problem (the route as it is) plus its encounter with the walkers (`crate::encounter`), with
//! hysteresis so that it does not dither (after T-MPC's one MPC per passing topology, solved in
//! parallel).

use crate::crossing::first_on_path;
use crate::lane::{Lane, LaneParams, Side};
use crate::neighbours::{Lean, Neighbours, Walker};
use crate::params::MpcParams;
use crate::problem::TickProblem;
use crate::reference::LocalReference;
use crate::scp::{Workspace, solve};
pub use fonav_shared_types::Decision;
use fonav_shared_types::{Command, Outcome, StaticMap};
use glam::DVec2;
use std::time::Instant;

/// One decision's problem and solution, kept from tick to tick for its warm start.
#[derive(Debug, Default)]
pub(crate) struct Candidate {
    pub local: LocalReference,
    pub neighbours: Neighbours,
    /// Its last solution (its warm start, shifted), `None` after a brake or while unused.
    pub previous: Option<Vec<Command>>,
    pub warm: Vec<Command>,
    pub work: Workspace,
    pub outcome: Option<Outcome>,
}

/// What `reference_for` needs besides the base reference.
pub(crate) struct Scene<'a> {
    pub walkers: &'a [Walker],
    pub lane: &'a LaneParams,
    pub free: &'a StaticMap,
    /// Gap the yield reference leaves to the people's path, m.
    pub yield_gap: f64,
    /// Least centre distance to a person, m (the yield reference's clearance).
    pub contact: f64,
    /// The horizon N·ts, s: how far along their velocity a walker's path is taken.
    pub horizon_s: f64,
}

/// The reference of `d` from the base `local` (already docked and detoured), in `out`; `false`
/// when the decision is no different from going on (no room to that side, nobody to yield to).
pub(crate) fn reference_for(
    d: Decision,
    base: &LocalReference,
    scene: &Scene<'_>,
    lane: &mut Lane,
    out: &mut LocalReference,
    lean: &mut Lean,
) -> bool {
    out.clone_from(base);
    *lean = Lean::Right;
    match d {
        Decision::Go => true,
        Decision::PassRight | Decision::PassLeft => {
            let side = if d == Decision::PassRight {
                Side::Right
            } else {
                Side::Left
            };
            *lean = Lean::None;
            lane.aside_to(&mut out.points, scene.walkers, scene.lane, scene.free, side)
                .is_some()
        }
        Decision::Yield => yield_short(out, scene),
    }
}

/// Cuts the reference `scene.yield_gap` before the first point that some walker's
/// constant-velocity path over the horizon passes within contact distance of, so the plan
/// stops there; `false` when no walker's path crosses it.
fn yield_short(local: &mut LocalReference, scene: &Scene<'_>) -> bool {
    // The nearest point of the reference on anyone's path, less the gap.
    let first = scene
        .walkers
        .iter()
        .filter_map(|w| first_on_path(&local.points, w, scene.horizon_s, scene.contact))
        .map(|(_, arc)| arc)
        .reduce(f64::min);
    let Some(arc) = first else {
        return false;
    };
    local.stop_at((arc - scene.yield_gap).max(0.0), scene.horizon_s);
    true
}

/// One candidate's solve: its problem and the buffers it writes.
pub(crate) struct Job<'a> {
    pub tp: TickProblem<'a>,
    pub had_previous: bool,
    pub warm: &'a mut Vec<Command>,
    pub work: &'a mut Workspace,
    pub outcome: &'a mut Option<Outcome>,
}

/// Solves every job from its warm start, split over `threads` threads (the calling one too).
pub(crate) fn solve_all(p: &MpcParams, jobs: Vec<Job<'_>>, deadline: Instant, threads: usize) {
    let solve = |j: Job<'_>| {
        *j.outcome = Some(solve(p, &j.tp, deadline, j.had_previous, j.warm, j.work));
    };
    let per = jobs.len().div_ceil(threads.max(1)).max(1);
    let mut groups: Vec<Vec<Job<'_>>> = Vec::new();
    for (i, job) in jobs.into_iter().enumerate() {
        if i % per == 0 {
            groups.push(Vec::with_capacity(per));
        }
        if let Some(g) = groups.last_mut() {
            g.push(job);
        }
    }
    let mut groups = groups.into_iter();
    let mine = groups.next();
    std::thread::scope(|s| {
        for g in groups {
            s.spawn(move || g.into_iter().for_each(solve));
        }
        if let Some(g) = mine {
            g.into_iter().for_each(solve);
        }
    });
}

/// The decision to follow: the cheapest judged plan, unless the one followed last tick is
/// within `hysteresis` of it (relative, plus the same in absolute cost units).
pub(crate) fn choose(
    judged: &[(Decision, f64)],
    last: Option<Decision>,
    hysteresis: f64,
) -> Option<Decision> {
    let best = judged.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let kept = last.and_then(|l| judged.iter().find(|(d, _)| *d == l).copied());
    match kept {
        Some((d, cost)) if cost <= best.1 * (1.0 + hysteresis) + hysteresis => Some(d),
        _ => Some(best.0),
    }
}

/// The people near the reference: whether any walker is within `far` of one of its points.
pub(crate) fn people_near(points: &[DVec2], walkers: &[Walker], far: f64) -> bool {
    walkers
        .iter()
        .any(|w| points.iter().any(|q| q.distance(w.position) <= far))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cheapest_wins_unless_the_last_is_close_enough() {
        let j = [(Decision::Go, 100.0), (Decision::PassRight, 95.0)];
        assert_eq!(choose(&j, None, 0.1), Some(Decision::PassRight));
        // 100 <= 95·1.1 + 0.1 = 104.6: the last one is kept.
        assert_eq!(choose(&j, Some(Decision::Go), 0.1), Some(Decision::Go));
        // Far worse: switch.
        let j = [(Decision::Go, 200.0), (Decision::PassRight, 95.0)];
        assert_eq!(
            choose(&j, Some(Decision::Go), 0.1),
            Some(Decision::PassRight)
        );
        // The last one not among the candidates this tick: the cheapest.
        assert_eq!(
            choose(&j, Some(Decision::Yield), 0.1),
            Some(Decision::PassRight)
        );
        assert_eq!(choose(&[], None, 0.1), None);
    }

    #[test]
    fn yielding_stops_the_reference_short_of_a_crossing_walker() {
        // Reference along y = 0 every 0.24 m; a walker 3 m ahead at y = −2 walking +y at 1 m/s
        // crosses it at x = 3 within the 4 s horizon: the first point closer than 0.75 m to
        // that path is x = 2.4 (0.6 m), and the reference stops 1 m before it.
        let mut local = LocalReference {
            points: (0..=20).map(|k| DVec2::new(0.24 * k as f64, 0.0)).collect(),
            final_heading: 0.0,
            v_ref: 1.2,
        };
        let walkers = [Walker {
            position: DVec2::new(3.0, -2.0),
            velocity: DVec2::new(0.0, 1.0),
        }];
        let free = crate::fixtures::corridor();
        let lane = LaneParams {
            offset: 0.6,
            near: 3.0,
            far: 5.0,
            meet_ts: 0.0,
        };
        let scene = Scene {
            walkers: &walkers,
            lane: &lane,
            free: &free,
            yield_gap: 1.0,
            contact: 0.75,
            horizon_s: 4.0,
        };
        assert!(yield_short(&mut local, &scene));
        // First point within 0.75 m of x = 3: 0.24·10 = 2.4 (2.4 is 0.6 m away). 1 m back: 1.4.
        let last = *local.points.last().unwrap();
        assert!((last.x - 1.4).abs() < 1e-9, "{last:?}");
        assert!(local.points.iter().all(|q| q.x <= 1.4 + 1e-9));
        // Arrives at rest: v_ref = 2·1.4 / 4 = 0.7 m/s.
        assert!((local.v_ref - 0.7).abs() < 1e-9, "{}", local.v_ref);
    }
}
