//! The obstacle constraints of one tick as half-planes around the iterate x̄: the predicted
//! ellipses (eq. 5), the people now over N_crit (soft, and hard; those standing still over the
//! whole horizon), the hard discs of people's constant-velocity positions and of parked robots,
//! the static polygons (soft, hard, and nearly touching) and the fleet (soft, and hard over
//! N_crit), each with the weights the QP prices its slack with.

use crate::cost::{CONTACT_PRICE, HARD_PRICE, STATIC_PRICE, alpha};
use crate::neighbours::{OWN_ELLIPSE_M, Walker};
use crate::obstacles::{self, HalfPlane};
use crate::params::MpcParams;
use crate::passing;
use crate::problem::TickProblem;
use crate::sweep;
use fonav_shared_types::{Ellipse, Plan, Pose};
use glam::DVec2;

/// Half-planes farther than this from the iterate (beyond the trust region) are left out.
const PRUNE_BEYOND_M: f64 = 1.0;

/// Fleet position of `plan` at our step k (their plan is one tick older than ours).
pub fn fleet_at(plan: &Plan, k: usize) -> Option<DVec2> {
    let s = plan
        .states
        .get((k + 1).min(plan.states.len().saturating_sub(1)))?;
    Some(s.position())
}

/// The hard discs (centre, radius) that hold position p_k off people and parked robots beyond
/// the slot-0 ellipses. The paper's critical constraint is p_{t_k} ∉ D_{t_k} for
/// t_k ≤ k + N_crit (last row of its MPC problem; eq. 1 is the sufficient condition behind it):
/// the people *at t_k*. The authors hold p_k off where people stand now, which lets a robot stop
/// exactly where a walker will be a second later; each person's constant-velocity position at
/// t = k·ts is added. Parked robots stand still, so they hold over the whole horizon.
pub(crate) fn hard_discs<'a>(
    p: &'a MpcParams,
    tp: &'a TickProblem<'_>,
    k: usize,
) -> impl Iterator<Item = (DVec2, f64)> + 'a {
    let nb = tp.neighbours;
    let walking: &[Walker] = if p.cvm_critical && k <= p.n_crit {
        &nb.walkers
    } else {
        &[]
    };
    let t = k as f64 * p.ts;
    walking
        .iter()
        .map(move |w| (w.at(t), p.person_radius + p.extra_hard))
        .chain(nb.parked.iter().map(|&c| (c, p.parked_distance)))
}

/// The slot-0 ellipses (people where they are now) that hold p_k: every one over N_crit (the
/// paper's critical terms), past it those of people standing still, who will still be there.
/// Ending them at N_crit let plans wait the critical horizon out and squeeze past a standing
/// person later, every tick again: a freeze.
pub(crate) fn now_ellipses<'a>(
    p: &MpcParams,
    tp: &TickProblem<'a>,
    k: usize,
) -> impl Iterator<Item = &'a Ellipse> + 'a {
    let all = k <= p.n_crit;
    let standing: &'a [DVec2] = if p.standing_critical && !all {
        &tp.neighbours.standing
    } else {
        &[]
    };
    let now: &'a [Ellipse] = tp.forecast.slots.first().map_or(&[], Vec::as_slice);
    now.iter().filter(move |e| {
        all || standing
            .iter()
            .any(|c| c.distance(e.centre) < OWN_ELLIPSE_M)
    })
}

/// Calls `f(k, half-plane, weight_quadratic, weight_linear)` for every obstacle constraint that
/// the iterate x̄ makes relevant: soft ellipses, hard ellipses, static polygons, the fleet.
pub(crate) fn for_each_constraint(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    xbar: &[Pose],
    mut f: impl FnMut(usize, HalfPlane, f64, f64),
) {
    let near = p.cfg.trust_region_m.get() + PRUNE_BEYOND_M;
    let extra_soft = p.cfg.obstacle_extra_m.get();
    let (fleet_safe, fleet_crit) = (
        p.cfg.fleet_safe_distance_m.get(),
        p.cfg.fleet_crit_distance_m.get(),
    );
    for (k, xk) in xbar.iter().enumerate().take(p.n + 1).skip(1) {
        let pb = xk.position();
        let heading = DVec2::new(xk.theta.cos(), xk.theta.sin());
        let beta = p.cfg.beta.get(k - 1).copied().unwrap_or(0.0);
        // Eq. (5): predicted ellipses at the same time as x_k, weighted β_k·α_m, leaned by the
        // keep-right rule. The people's current positions (the N_crit terms) are not leaned:
        // leaning those too pinned a robot between a standing person and a shelf on its right.
        if let Some(slot) = tp.forecast.slots.get(k) {
            for e in slot {
                let h = obstacles::ellipse(e, extra_soft, pb, -heading);
                let h = passing::lean_predicted(tp, h, e, extra_soft, pb, heading);
                if h.gap < near {
                    let r2 = (e.semi_axes.x + extra_soft) * (e.semi_axes.y + extra_soft);
                    // I ≈ 2·depth/r near the boundary, so β·α·I² ≈ β·α·4/r²·depth².
                    f(k, h, beta * alpha(p, e) * 4.0 / r2.max(1e-6), 0.0);
                }
            }
        }
        for e in now_ellipses(p, tp, k) {
            let h = obstacles::ellipse(e, extra_soft, pb, -heading);
            if h.gap < near {
                let r2 = (e.semi_axes.x + extra_soft) * (e.semi_axes.y + extra_soft);
                f(
                    k,
                    h,
                    p.cfg.q_crit_dyn * alpha(p, e) * 4.0 / r2.max(1e-6),
                    0.0,
                );
            }
            let h = obstacles::ellipse(e, p.extra_hard, pb, -heading);
            if h.gap < near {
                f(k, h, HARD_PRICE, HARD_PRICE);
            }
        }
        for (c, r) in hard_discs(p, tp, k) {
            let h = obstacles::disc(c, r, pb, -heading);
            if h.gap < near {
                f(k, h, HARD_PRICE, HARD_PRICE);
            }
        }
        for poly in tp.statics {
            // Soft at static_margin_m, hard static_relief further in (where two walls are
            // closer than twice the margin, the soft terms balance and the lane stays open),
            // and priced CONTACT_PRICE where the body would nearly touch the wall.
            let h = obstacles::polygon(poly, pb);
            if h.gap < near {
                if p.static_relief > 0.0 {
                    f(k, h, p.cfg.q_static, 0.0);
                }
                let hard = HalfPlane {
                    d: h.d - p.static_relief,
                    gap: h.gap + p.static_relief,
                    ..h
                };
                f(k, hard, STATIC_PRICE, STATIC_PRICE);
                if let Some(r) = p.contact_relief
                    && h.gap + r < near
                {
                    let contact = HalfPlane {
                        d: h.d - r,
                        gap: h.gap + r,
                        ..h
                    };
                    f(k, contact, CONTACT_PRICE, CONTACT_PRICE);
                }
            }
        }
        if k == p.n {
            for s in sweep::sweeps(p, &tp.neighbours.walkers) {
                let h = s.half_plane(pb, heading);
                if h.gap < near {
                    f(k, h, p.q_sweep, 0.0);
                }
            }
        }
        for plan in tp.fleet.iter() {
            let Some(c) = fleet_at(plan, k) else { continue };
            let dir = passing::fleet_normal(c, pb, heading);
            let h = obstacles::disc(c, fleet_safe + plan.margin_m, c + dir, dir);
            let h = HalfPlane {
                gap: h.n.dot(pb) - h.d,
                ..h
            };
            if h.gap < near {
                f(k, h, p.cfg.q_fleet, 0.0);
            }
            if k <= p.n_crit {
                let h = obstacles::disc(c, fleet_crit + plan.margin_m, c + dir, dir);
                let h = HalfPlane {
                    gap: h.n.dot(pb) - h.d,
                    ..h
                };
                if h.gap < near {
                    f(k, h, p.cfg.q_fleet_crit, p.cfg.q_fleet_crit);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::FleetScene;
    use fonav_rt_config::Config;

    #[test]
    fn the_fleet_is_soft_over_the_horizon_and_hard_at_q_fleet_crit_over_n_crit() {
        let mut p = MpcParams::from_config(&Config::default_config());
        p.cfg.q_fleet_crit = 7.0;
        let scene = FleetScene::new(p.n);
        let tp = scene.problem();
        let x = vec![Pose::default(); p.n + 1];
        let mut rows = Vec::new();
        for_each_constraint(&p, &tp, &x, |k, h, wq, wl| rows.push((k, h.gap, wq, wl)));
        // The other robot is beside us (not ahead), so the normal points straight away from
        // it and gap = distance − radius: 0.4 − 1.2 (safe) soft over N steps, 0.4 − 1
        // (critical) hard over the first N_crit = 5.
        let soft: Vec<_> = rows.iter().filter(|r| r.3 == 0.0).collect();
        let hard: Vec<_> = rows.iter().filter(|r| r.3 != 0.0).collect();
        assert_eq!(soft.len(), p.n);
        assert!(
            soft.iter()
                .all(|r| r.2 == p.cfg.q_fleet && (r.1 + 0.8).abs() < 1e-12)
        );
        assert_eq!(
            hard.iter().map(|r| r.0).collect::<Vec<_>>(),
            vec![1, 2, 3, 4, 5]
        );
        assert!(
            hard.iter()
                .all(|r| (r.2, r.3) == (7.0, 7.0) && (r.1 + 0.6).abs() < 1e-12)
        );
    }
}
