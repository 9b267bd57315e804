//! People standing still are held off over the whole horizon (`mpc.standing_critical`), not
//! over N_crit only: priced past N_crit, a plan can no longer wait the critical horizon out and
//! squeeze past them later (every tick again: a robot frozen in front of someone standing).

use fonav_mpc::{Instance, LocalReference, MpcParams, Neighbours, Walker};
use fonav_rt_config::Config;
use fonav_shared_types::{Command, Ellipse, ObstacleForecast, Pose};
use glam::DVec2;

fn params(standing_critical: bool) -> MpcParams {
    let cfg = Config::builder()
        .set(
            "mpc.standing_critical",
            if standing_critical { "true" } else { "false" },
        )
        .build()
        .expect("default preset");
    MpcParams::from_config(&cfg)
}

/// The robot standing at the origin, its reference there too; one person 0.5 m ahead, their
/// slot-0 circle of radius 0.2 m, standing (in `neighbours.standing`) or not.
fn beside_a_person(p: &MpcParams, standing: bool) -> Instance {
    let person = DVec2::new(0.5, 0.0);
    let circle = Ellipse {
        centre: person,
        semi_axes: DVec2::splat(0.2),
        angle: 0.0,
        weight: 1.0,
    };
    Instance {
        robot_id: 0,
        tick: 0,
        s0: Pose::default(),
        last: Command::default(),
        local: LocalReference {
            points: vec![DVec2::ZERO; p.n + 1],
            final_heading: 0.0,
            v_ref: 0.0,
        },
        forecast: ObstacleForecast {
            slots: vec![vec![circle]],
        },
        statics: Vec::new(),
        fleet: Vec::new(),
        warm: vec![Command::default(); p.n],
        had_previous: true,
        neighbours: Neighbours {
            walkers: vec![Walker {
                position: person,
                velocity: DVec2::ZERO,
            }],
            standing: if standing { vec![person] } else { Vec::new() },
            ..Default::default()
        },
    }
}

#[test]
fn a_standing_person_is_priced_past_the_critical_horizon() {
    let (on, off) = (params(true), params(false));
    assert_eq!((on.n, on.n_crit), (20, 5));
    let still = vec![Command::default(); on.n];
    // Standing still 0.5 m from their centre, every step k = 1..=20. Over N_crit both price it
    // alike. Past it (15 steps), with standing_critical only: the hard ellipse 0.2 + 0.5 m is
    // 0.2 m short, priced 1000·(0.2 + 0.04) = 240; the soft one (0.2 + 0.7 m) costs
    // q_crit_dyn·I² with I = 1 − (0.5 / 0.9)² = 0.691358, I² = 0.477976: 477.98 per step.
    let inst = beside_a_person(&on, true);
    let extra = inst.merit(&on, &still) - inst.merit(&off, &still);
    let i = 1.0 - (0.5f64 / (0.9 + 1e-6)).powi(2);
    let expected = 15.0 * (240.0 + 1000.0 * i * i);
    assert!((expected - 10769.6).abs() < 0.1, "{expected}");
    assert!((extra - expected).abs() < 1e-6, "{extra} vs {expected}");
}

#[test]
fn people_who_walk_end_at_the_critical_horizon() {
    // The same circle, but its person is not standing: past N_crit nothing holds them off
    // where they are now (they will have moved), with standing_critical or without.
    let (on, off) = (params(true), params(false));
    let still = vec![Command::default(); on.n];
    let inst = beside_a_person(&on, false);
    assert_eq!(inst.merit(&on, &still), inst.merit(&off, &still));
}
