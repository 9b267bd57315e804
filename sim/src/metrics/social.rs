//! Proxemics: how close the robot came to people, and for how long it stayed in HuNavSim's
//! intimate, personal and social zones.

use super::MetricParams;
use crate::episode::EpisodeRecord;
use glam::DVec2;

/// HuNavSim's proxemic zones, by the gap between body edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zone {
    /// Gap below 0.45 m (contact included).
    Intimate,
    /// Gap in [0.45, 1.2) m.
    Personal,
    /// Gap in [1.2, 3.6) m.
    Social,
}

/// The zone a body-edge gap (metres) falls in; None at 3.6 m and beyond.
// Body edges, not centres: with radii 0.25 + 0.2 a centre distance under 0.45 m is a contact.
pub fn zone_of_gap(gap: f64) -> Option<Zone> {
    if gap < 0.45 {
        Some(Zone::Intimate)
    } else if gap < 1.2 {
        Some(Zone::Personal)
    } else if gap < 3.6 {
        Some(Zone::Social)
    } else {
        None
    }
}

/// What [`super::robot_metrics`] takes from here.
pub(super) struct SocialMetrics {
    /// Least body-edge gap to a present person over ticks 1.., metres.
    pub min_gap_m: Option<f64>,
    /// Shares of active ticks in the intimate, personal and social zones, %.
    pub zone_pct: Option<[f64; 3]>,
}

/// The centre distance from `p` to the nearest person present at tick `t`.
pub(super) fn nearest_person(record: &EpisodeRecord, t: usize, p: DVec2) -> Option<f64> {
    record
        .people
        .get(t)?
        .iter()
        .enumerate()
        .filter(|(j, _)| record.person_present(*j, t))
        .map(|(_, h)| DVec2::from(*h).distance(p))
        .reduce(f64::min)
}

/// The body-edge gap from `p` to the nearest person present at tick `t`.
fn nearest_gap(record: &EpisodeRecord, t: usize, p: DVec2, params: &MetricParams) -> Option<f64> {
    nearest_person(record, t, p).map(|d| d - params.robot_radius - params.person_radius)
}

pub(super) fn social_metrics(
    record: &EpisodeRecord,
    robot: usize,
    params: &MetricParams,
) -> SocialMetrics {
    let trace = &record.robots[robot];
    let gap = |t: usize| nearest_gap(record, t, trace.poses[t].position(), params);
    let min_gap_m = (1..trace.poses.len()).filter_map(gap).reduce(f64::min);
    // poses[t] is the pose after commands[t − 1]; the base moves from start_tick on.
    let active = (trace.start_tick as usize + 1)..=trace.commands.len();
    let ticks = active.clone().count();
    let mut counts = [0usize; 3];
    let mut anyone = false;
    for g in active.filter_map(gap) {
        anyone = true;
        match zone_of_gap(g) {
            Some(Zone::Intimate) => counts[0] += 1,
            Some(Zone::Personal) => counts[1] += 1,
            Some(Zone::Social) => counts[2] += 1,
            None => {}
        }
    }
    let zone_pct = anyone.then(|| counts.map(|c| 100.0 * c as f64 / ticks as f64));
    SocialMetrics {
        min_gap_m,
        zone_pct,
    }
}

#[cfg(test)]
mod tests {
    use super::super::robot_metrics;
    use super::super::test_support::{params, record, straight_run, trace};
    use super::*;
    use crate::world::EndReason;
    use fonav_shared_types::{Command, Pose};

    #[test]
    fn zone_edges() {
        assert_eq!(zone_of_gap(-0.1), Some(Zone::Intimate));
        assert_eq!(zone_of_gap(0.449), Some(Zone::Intimate));
        assert_eq!(zone_of_gap(0.45), Some(Zone::Personal));
        assert_eq!(zone_of_gap(1.2), Some(Zone::Social));
        assert_eq!(zone_of_gap(3.599), Some(Zone::Social));
        assert_eq!(zone_of_gap(3.6), None);
    }

    /// Waits 4 ticks at the origin (start_tick 4), then drives along y = 0 at 1 m/s for 20
    /// ticks of 0.2 s; person 0 stands at (2, 0.8), person 1 at (1, 0) never appears.
    fn pass_by() -> crate::episode::EpisodeRecord {
        let mut poses = vec![Pose::new(0.0, 0.0, 0.0); 5];
        poses.extend((1..=20).map(|i| Pose::new(0.2 * f64::from(i), 0.0, 0.0)));
        let mut commands = vec![Command::new(0.0, 0.0); 4];
        commands.extend(vec![Command::new(1.0, 0.0); 20]);
        let mut robot = trace(poses, commands);
        robot.start_tick = 4;
        let mut r = record(
            EndReason::Timeout,
            24,
            vec![robot],
            vec![vec![[2.0, 0.8], [1.0, 0.0]]; 25],
        );
        r.people_appear = vec![0, 100];
        r
    }

    #[test]
    fn zones_of_a_pass_by() {
        let (_, task, map) = straight_run();
        let m = robot_metrics(&pass_by(), 0, &task, &map, &params());
        // Active ticks t = 5..=24, robot at x = 0.2 .. 4.0; gap = √((x − 2)² + 0.64) − 0.45.
        // intimate (gap < 0.45 ⇔ |x − 2| < √0.17 ≈ 0.412): |x − 2| = 0.4, 0.2, 0, 0.2, 0.4 → 5;
        // personal (< 1.2 ⇔ |x − 2| < √2.0825 ≈ 1.443): 0.6 .. 1.4 on both sides → 10;
        // social (< 3.6 ⇔ |x − 2| < √15.7625 ≈ 3.97): 1.8, 1.6 before, 1.6, 1.8, 2.0 after → 5.
        // The 4 waiting ticks at x = 0 (gap 1.70, social) are left out: 5 / 20, 10 / 20, 5 / 20.
        assert!((m.intimate_time_pct.unwrap() - 25.0).abs() < 1e-9);
        assert!((m.personal_time_pct.unwrap() - 50.0).abs() < 1e-9);
        assert!((m.social_time_pct.unwrap() - 25.0).abs() < 1e-9);
        // Closest at x = 2: 0.8 − 0.45; the absent person on the path (gap −0.45) is skipped.
        assert!((m.min_person_gap_m.unwrap() - 0.35).abs() < 1e-12);
    }

    #[test]
    fn nobody_there_gives_none() {
        let (_, task, map) = straight_run();
        let mut r = pass_by();
        r.people_appear = vec![100, 100];
        let m = robot_metrics(&r, 0, &task, &map, &params());
        assert_eq!(m.min_person_gap_m, None);
        assert_eq!(
            (m.intimate_time_pct, m.personal_time_pct, m.social_time_pct),
            (None, None, None)
        );
        r.people = vec![vec![]; 25];
        r.people_appear = vec![];
        let m = robot_metrics(&r, 0, &task, &map, &params());
        assert_eq!((m.min_person_gap_m, m.social_time_pct), (None, None));
    }

    #[test]
    fn far_ticks_count_in_no_zone() {
        let (_, task, map) = straight_run();
        let mut r = pass_by();
        // Person 0 moved to (2, 3.5): gaps ≥ 3.5 − 0.45 = 3.05 (social) only where
        // √((x − 2)² + 12.25) < 4.05 ⇔ |x − 2| < √4.1525 ≈ 2.038, i.e. all 20 active ticks;
        // at (2, 4.5) the least gap is 4.05 ≥ 3.6: no zone at all, 0 %.
        for row in &mut r.people {
            row[0] = [2.0, 3.5];
        }
        let m = robot_metrics(&r, 0, &task, &map, &params());
        assert_eq!(m.social_time_pct, Some(100.0));
        for row in &mut r.people {
            row[0] = [2.0, 4.5];
        }
        let m = robot_metrics(&r, 0, &task, &map, &params());
        assert_eq!(
            (m.intimate_time_pct, m.personal_time_pct, m.social_time_pct),
            (Some(0.0), Some(0.0), Some(0.0))
        );
    }
}
