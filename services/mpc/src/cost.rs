//! The true (non-convexified) cost of a rolled-out plan: eqs. (2)–(6) as the authors implement
//! them (§5.3), with the "hard" constraints priced as the QP prices their slacks. SCP keeps the
//! iterate whose merit is lowest.

use crate::constraints::{fleet_at, hard_discs, now_ellipses};
use crate::obstacles;
use crate::params::MpcParams;
use crate::problem::TickProblem;
use crate::sweep;
use fonav_shared_types::geometry::closest_on_segment;
use fonav_shared_types::kinematics::wrap_angle_diff;
use fonav_shared_types::{Command, Ellipse, Pose};
use glam::DVec2;

/// Price of a unit of violation of a "hard" constraint (per metre, linear and quadratic): the
/// people now and their constant-velocity positions over N_crit, parked robots, static
/// polygons. (The fleet's critical distance is priced `mpc.q_fleet_crit`, by default the same.)
pub const HARD_PRICE: f64 = 1e3;

/// The price of the hard static constraint, ten times [`HARD_PRICE`]: with the hard margin only
/// 0.05 m beyond the robot's radius, a plan that trades 0.05 m of wall for its reference
/// touches the wall (and its safety filter then holds it there).
pub const STATIC_PRICE: f64 = 1e4;

/// The price of the robot's body coming within `CONTACT_GAP_M` of a wall, a hundred times
/// [`STATIC_PRICE`]: the safety filter refuses every command that closes on a wall there, so
/// a plan through it is one the robot cannot follow (at a corridor junction, a plan cutting the
/// corner 0.25 m off the wall was refused 192 ticks in a row).
pub const CONTACT_PRICE: f64 = 1e6;

/// The least gap between the robot's body and a wall that plans keep before `CONTACT_PRICE`.
pub const CONTACT_GAP_M: f64 = 0.02;

/// The mode weight α_m of an ellipse: its cluster share (authors) or 1 (paper).
pub(crate) fn alpha(p: &MpcParams, e: &Ellipse) -> f64 {
    if p.cfg.use_mode_weights {
        e.weight
    } else {
        1.0
    }
}

/// The authors' ellipse penetration I = 1 − (d_x'/a)² − (d_y'/b)² (positive inside).
fn inside_measure(e: &Ellipse, extra: f64, q: DVec2) -> f64 {
    let (s, c) = e.angle.sin_cos();
    let d = q - e.centre;
    let (a, b) = (e.semi_axes.x + extra + 1e-6, e.semi_axes.y + extra + 1e-6);
    1.0 - ((c * d.x + s * d.y) / a).powi(2) - ((-s * d.x + c * d.y) / b).powi(2)
}

/// The exact penalty w·(v + v²) of a constraint whose gap is `gap` (violation v = max(0, −gap)).
fn priced(w: f64, gap: f64) -> f64 {
    let v = (-gap).max(0.0);
    w * (v + v * v)
}

/// The true (non-convexified) cost of a rolled-out plan, with hard constraints priced as in the
/// QP; used to keep the best iterate.
pub fn merit(p: &MpcParams, tp: &TickProblem<'_>, u: &[Command], x: &[Pose]) -> f64 {
    let ts = p.ts;
    let extra_soft = p.cfg.obstacle_extra_m.get();
    let (fleet_safe, fleet_crit) = (
        p.cfg.fleet_safe_distance_m.get(),
        p.cfg.fleet_crit_distance_m.get(),
    );
    let mut j = 0.0;
    for k in 0..p.n {
        let q = x[k + 1].position();
        let (ra, rb) = (
            tp.local.points[k],
            tp.local.points[(k + 1).min(tp.local.points.len() - 1)],
        );
        // Eq. (3): distance of p_{k+1} to the segment [r_k, r_{k+1}].
        j += p.cfg.q_rpd * q.distance_squared(closest_on_segment(q, ra, rb));
        // Eq. (4): speed reference, reverse speed and accelerations (Δ/ts).
        j += p.cfg.q_vel * (u[k].v - tp.local.v_ref).powi(2);
        j += p.cfg.q_reverse * u[k].v.min(0.0).powi(2);
        let prev = if k == 0 { tp.last } else { u[k - 1] };
        j += p.cfg.q_acc_lin * ((u[k].v - prev.v) / ts).powi(2)
            + p.cfg.q_acc_ang * ((u[k].omega - prev.omega) / ts).powi(2);
        let kk = k + 1;
        // Eq. (5): the predicted ellipses at step k + 1, weighted β_k·α_m.
        let beta = p.cfg.beta.get(k).copied().unwrap_or(0.0);
        if let Some(slot) = tp.forecast.slots.get(kk) {
            j += slot
                .iter()
                .map(|e| beta * alpha(p, e) * inside_measure(e, extra_soft, q).max(0.0).powi(2))
                .sum::<f64>();
        }
        for e in now_ellipses(p, tp, kk) {
            j += p.cfg.q_crit_dyn * alpha(p, e) * inside_measure(e, extra_soft, q).max(0.0).powi(2);
            let h = obstacles::ellipse(e, p.extra_hard, q, DVec2::X);
            j += priced(HARD_PRICE, h.gap);
        }
        j += hard_discs(p, tp, kk)
            .map(|(c, r)| priced(HARD_PRICE, q.distance(c) - r))
            .sum::<f64>();
        for poly in tp.statics {
            let gap = obstacles::polygon(poly, q).gap;
            if p.static_relief > 0.0 {
                j += p.cfg.q_static * (-gap).max(0.0).powi(2);
            }
            j += priced(STATIC_PRICE, gap + p.static_relief);
            if let Some(r) = p.contact_relief {
                j += priced(CONTACT_PRICE, gap + r);
            }
        }
        for plan in tp.fleet.iter() {
            let Some(c) = fleet_at(plan, kk) else {
                continue;
            };
            // A stand-in for a plan that stopped coming is kept further off by its margin.
            let d = q.distance(c) - plan.margin_m;
            j += p.cfg.q_fleet * (fleet_safe - d).max(0.0).powi(2);
            if kk <= p.n_crit {
                j += priced(p.cfg.q_fleet_crit, d - fleet_crit);
            }
        }
    }
    // Eq. (6): terminal position and heading.
    let g = tp.local.points[tp.local.points.len() - 1];
    let xn = x[p.n];
    // The plan's end off the walkers' paths (`mpc.q_sweep`, crate::sweep).
    j += sweep::sweeps(p, &tp.neighbours.walkers)
        .map(|s| s.cost(p.q_sweep, xn.position()))
        .sum::<f64>();
    j += p.cfg.q_terminal_pos * xn.position().distance_squared(g);
    j + p.cfg.q_terminal_heading * wrap_angle_diff(tp.local.final_heading - xn.theta).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::FleetScene;
    use fonav_rt_config::Config;

    #[test]
    fn the_fleet_inside_its_critical_distance_is_priced_q_fleet_crit() {
        // Standing still, the other robot 0.4 m away at every step: over N_crit = 5 steps the
        // critical distance 1 m is short by 0.6 m, priced 5·w·(0.6 + 0.36) = 4.8·w.
        let mut p = MpcParams::from_config(&Config::default_config());
        assert_eq!((p.n_crit, p.cfg.q_fleet_crit), (5, HARD_PRICE));
        let scene = FleetScene::new(p.n);
        let tp = scene.problem();
        let u = vec![Command::default(); p.n];
        let x = vec![Pose::default(); p.n + 1];
        let at_default = merit(&p, &tp, &u, &x);
        p.cfg.q_fleet_crit = 0.0;
        let unpriced = merit(&p, &tp, &u, &x);
        assert!(
            (at_default - unpriced - 4800.0).abs() < 1e-9,
            "{at_default} {unpriced}"
        );
    }
}
