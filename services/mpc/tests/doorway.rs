//! A doorway narrower than twice the static margin: the soft part of the margin gives way and
//! the hard part (robot radius plus a little) still leaves a lane that the plan keeps to.
//! (The closed-loop freeze an all-hard margin caused is in `fonav-tests`' `mpc.rs`.)

use fonav_mpc::{Instance, LocalReference, Mpc, MpcParams};
use fonav_rt_config::Config;
use fonav_shared_types::{Command, ObstacleForecast, Polygon, Pose};
use glam::DVec2;

/// Walls 0.85 m apart (|y| ≥ 0.425) for x in [1.5, 2.5], the robot 0.25 m off the centre line
/// at 0.8 m/s, the reference straight down the middle.
const HALF: f64 = 0.425;

fn doorway(p: &MpcParams) -> Instance {
    let v = 0.8;
    let margin = p.cfg.static_margin_m.get();
    let wall = |y0: f64, y1: f64| {
        Polygon::rectangle(DVec2::new(1.5, y0), DVec2::new(2.5, y1))
            .expect("wall")
            .inflated(margin)
            .vertices()
            .iter()
            .map(|q| q.to_array())
            .collect()
    };
    Instance {
        robot_id: 0,
        tick: 0,
        s0: Pose::new(0.0, 0.25, 0.0),
        last: Command::new(v, 0.0),
        local: LocalReference {
            points: (0..=p.n)
                .map(|k| DVec2::new(v * p.ts * k as f64, 0.0))
                .collect(),
            final_heading: 0.0,
            v_ref: v,
        },
        forecast: ObstacleForecast::default(),
        statics: vec![wall(HALF, 3.0), wall(-3.0, -HALF)],
        fleet: Vec::new(),
        warm: vec![Command::new(v, 0.0); p.n],
        had_previous: true,
        neighbours: Default::default(),
    }
}

fn solve(hard: &str) -> (f64, f64) {
    let cfg = Config::builder()
        .set("mpc.static_hard_margin_m", hard)
        .build()
        .expect("config");
    let p = MpcParams::from_config(&cfg);
    let inst = doorway(&p);
    // Real-time iteration warms up over ticks; a few solves from the last one stand in.
    let mut mpc = Mpc::new(p.clone());
    let mut warm = inst.clone();
    let mut sol = mpc.solve_instance(&warm);
    for _ in 0..5 {
        warm.warm.clone_from(&sol.u);
        sol = mpc.solve_instance(&warm);
    }
    let mut xs = Vec::new();
    fonav_mpc::rollout(inst.s0, &sol.u, p.ts, &mut xs);
    // Clearance to the raw walls (|y| = 0.425) while inside the doorway, and the progress.
    let clearance = xs
        .iter()
        .filter(|s| (1.5..=2.5).contains(&s.x))
        .map(|s| HALF - s.y.abs())
        .fold(f64::INFINITY, f64::min);
    (xs[p.n].x, clearance)
}

#[test]
fn a_robot_passes_an_85_cm_doorway_with_the_hard_margin_inside_the_soft() {
    // Hard at 0.3 m: a lane |y| <= 0.125 m; the soft 0.45 m terms of both walls balance in it.
    let (reach, clearance) = solve("0.3");
    assert!(
        reach > 2.5,
        "the plan ends at x = {reach:.2}, before the doorway's end"
    );
    assert!(clearance >= 0.3 - 0.02, "clearance {clearance:.3} m");
}
