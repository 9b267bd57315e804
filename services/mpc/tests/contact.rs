//! A robot whose body nearly touches a wall pays `CONTACT_PRICE`: the safety filter refuses every
//! command that closes on the wall there, so the MPC must not plan through it.

use fonav_mpc::{
    CONTACT_GAP_M, CONTACT_PRICE, Instance, LocalReference, MpcParams, Neighbours, STATIC_PRICE,
};
use fonav_rt_config::Config;
use fonav_shared_types::{Command, ObstacleForecast, Pose};
use glam::DVec2;

/// The robot standing still for the whole horizon `gap` metres (centre) from a wall along y = 0,
/// its reference where it stands; the wall as the MPC has it, inflated by static_margin_m 0.45.
fn beside_a_wall(p: &MpcParams, gap: f64) -> (Instance, Vec<Command>) {
    let at = DVec2::new(0.0, gap);
    let wall = vec![
        [-10.45, -5.45],
        [10.45, -5.45],
        [10.45, 0.45],
        [-10.45, 0.45],
    ];
    let inst = Instance {
        robot_id: 0,
        tick: 0,
        s0: Pose::new(at.x, at.y, 0.0),
        last: Command::default(),
        local: LocalReference {
            points: vec![at; p.n + 1],
            final_heading: 0.0,
            v_ref: 0.0,
        },
        forecast: ObstacleForecast::default(),
        statics: vec![wall],
        fleet: Vec::new(),
        warm: vec![Command::default(); p.n],
        had_previous: true,
        neighbours: Neighbours::default(),
    };
    (inst, vec![Command::default(); p.n])
}

#[test]
fn nearly_touching_a_wall_is_priced_a_hundred_times_the_hard_margin() {
    let p = MpcParams::from_config(&Config::default_config());
    assert_eq!((p.n, p.radius), (20, 0.25));
    assert_eq!(
        (STATIC_PRICE, CONTACT_PRICE, CONTACT_GAP_M),
        (1e4, 1e6, 0.02)
    );
    // 0.28 m off the wall (body 0.03 m): 0.17 m inside the 0.45 m margin, soft
    // q_static·0.17² = 28.9; 0.02 m inside the hard 0.3 m, 1e4·(0.02 + 0.0004) = 204; clear
    // of the contact gap. 20 steps: 4658.
    let (inst, still) = beside_a_wall(&p, 0.28);
    let merit = inst.merit(&p, &still);
    assert!((merit - 4658.0).abs() < 1e-6, "{merit}");
    // 0.26 m off (body 0.01 m, 0.01 m inside the 0.02 m contact gap): soft 1000·0.19² = 36.1,
    // hard 1e4·(0.04 + 0.0016) = 416, contact 1e6·(0.01 + 0.0001) = 10 100. 20 steps: 211 042.
    let (inst, still) = beside_a_wall(&p, 0.26);
    let merit = inst.merit(&p, &still);
    assert!((merit - 211_042.0).abs() < 1e-6, "{merit}");
}
