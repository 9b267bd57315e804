//! The reverse-speed price q_reverse (\[EBM2\]'s q_vel·10·min(0, v)²): a robot whose route lies
//! behind it turns round instead of backing along the route at v_min.

use fonav_mpc::{Instance, LocalReference, Mpc, MpcParams};
use fonav_rt_config::Config;
use fonav_shared_types::{Command, ObstacleForecast, Pose};
use glam::DVec2;

fn params(q_reverse: f64) -> MpcParams {
    let cfg = Config::builder()
        .preset("ral2025-s4-longterm")
        .set("mpc.q_reverse", &q_reverse.to_string())
        .build()
        .expect("preset");
    MpcParams::from_config(&cfg)
}

/// At rest at the origin facing +x; the reference runs from there along −x at 0.8 m/s.
fn route_behind(p: &MpcParams) -> Instance {
    let v = 0.8;
    Instance {
        robot_id: 0,
        tick: 0,
        s0: Pose::default(),
        last: Command::new(0.0, 0.0),
        local: LocalReference {
            points: (0..=p.n)
                .map(|k| DVec2::new(-v * p.ts * k as f64, 0.0))
                .collect(),
            final_heading: std::f64::consts::PI,
            v_ref: v,
        },
        forecast: ObstacleForecast::default(),
        statics: Vec::new(),
        fleet: Vec::new(),
        warm: vec![Command::new(0.0, 0.0); p.n],
        had_previous: false,
        neighbours: Default::default(),
    }
}

/// Distance the plan covers backwards, m: Σ max(0, −v_k)·ts.
fn backed(p: &MpcParams) -> f64 {
    let sol = Mpc::new(p.clone()).solve_instance(&route_behind(p));
    sol.u.iter().map(|u| (-u.v).max(0.0) * p.ts).sum()
}

#[test]
fn a_priced_reverse_turns_round_instead_of_backing_along_the_route() {
    // Unpriced, backing is the cheap way along a route behind: v_min = −0.5 m/s, reached in
    // 0.5 s at 1 m/s², covers up to 0.5·(4 − 0.25) ≈ 1.9 m of the 4 s horizon.
    let free = backed(&params(0.0));
    // Here (nobody near, the whole horizon behind) the trade is close: q_reverse = 5 still backs
    // 1.4 m, 50 about 0.5 m, 200 0.15 m.
    let priced = backed(&params(50.0));
    assert!(free > 1.0, "unpriced it backs {free:.3} m");
    assert!(priced < 0.5 * free, "priced it still backs {priced:.3} m");
}
