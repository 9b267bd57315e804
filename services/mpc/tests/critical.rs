//! The hard critical-horizon constraints against people who walk and robots that park, on
//! hand-built instances of the long-term geometry: a robot driving down an aisle towards
//! someone walking up it.

use fonav_mpc::{
    Instance, LocalReference, Mpc, MpcParams, Neighbours, PanocExit, PanocSettings, Walker,
};
use fonav_rt_config::Config;
use fonav_shared_types::{Command, Ellipse, ObstacleForecast, Pose};
use glam::DVec2;

fn params(cvm_critical: bool) -> MpcParams {
    let cfg = Config::builder()
        .preset("ral2025-s4-longterm")
        .set(
            "mpc.cvm_critical",
            if cvm_critical { "true" } else { "false" },
        )
        .build()
        .expect("preset");
    MpcParams::from_config(&cfg)
}

/// The robot at the origin heading +x at 0.8 m/s along a straight reference; one person at
/// `person` with velocity `velocity`. The forecast has their circle now and nothing ahead
/// (the predictor's ellipses can be sparse: the long-term runs had steps with none).
fn head_on(p: &MpcParams, person: DVec2, velocity: DVec2, parked: Vec<DVec2>) -> Instance {
    let v = 0.8;
    let points = (0..=p.n)
        .map(|k| DVec2::new(v * p.ts * k as f64, 0.0))
        .collect();
    let circle = Ellipse {
        centre: person,
        semi_axes: DVec2::splat(p.person_radius),
        angle: 0.0,
        weight: 1.0,
    };
    Instance {
        robot_id: 0,
        tick: 0,
        s0: Pose::default(),
        last: Command::new(v, 0.0),
        local: LocalReference {
            points,
            final_heading: 0.0,
            v_ref: v,
        },
        forecast: ObstacleForecast {
            slots: vec![vec![circle]],
        },
        statics: Vec::new(),
        fleet: Vec::new(),
        warm: vec![Command::new(v, 0.0); p.n],
        had_previous: true,
        neighbours: Neighbours {
            walkers: vec![Walker {
                position: person,
                velocity,
            }],
            parked,
            ..Default::default()
        },
    }
}

/// Positions x_1 … x_N of the SCP solution's roll-out.
fn plan(p: &MpcParams, inst: &Instance) -> Vec<DVec2> {
    let mut mpc = Mpc::new(p.clone());
    positions(p, inst, &mpc.solve_instance(inst).u)
}

/// Positions x_1 … x_N of `u` rolled out from the instance's x_0.
fn positions(p: &MpcParams, inst: &Instance, u: &[Command]) -> Vec<DVec2> {
    let mut xs = Vec::new();
    fonav_mpc::rollout(inst.s0, u, p.ts, &mut xs);
    xs[1..].iter().map(|s| s.position()).collect()
}

/// Nobody walking, another robot parked 3.4 m ahead on the route.
fn parked_ahead(p: &MpcParams) -> Instance {
    let mut inst = head_on(
        p,
        DVec2::new(30.0, 5.0),
        DVec2::ZERO,
        vec![DVec2::new(3.4, 0.0)],
    );
    inst.forecast.slots[0].clear();
    inst.neighbours.walkers.clear();
    inst
}

/// The plan's closest approach to `c`.
fn closest_to(plan: &[DVec2], c: DVec2) -> f64 {
    plan.iter()
        .map(|q| q.distance(c))
        .fold(f64::INFINITY, f64::min)
}

/// Closest approach over N_crit between the plan and the person walking on at constant velocity.
/// 2.6 m ahead, walking at the robot at 1.5 m/s.
fn oncoming() -> Walker {
    Walker {
        position: DVec2::new(2.6, 0.0),
        velocity: DVec2::new(-1.5, 0.0),
    }
}

fn closest_over_crit(p: &MpcParams, plan: &[DVec2], w: &Walker) -> f64 {
    (1..=p.n_crit)
        .map(|k| plan[k - 1].distance(w.at(k as f64 * p.ts)))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_plan_is_held_off_where_a_walker_will_be_not_only_where_they_are() {
    // 2.6 m ahead, walking at us at 1.5 m/s: within the 1 s critical horizon they close 1.5 m
    // and we, cruising, 0.8 m, which leaves 0.3 m. Braking at 1 m/s² we cover 0.32 m and keep
    // 0.78 m, so 0.55 m is within reach. Against their position now alone, the plan cruises on
    // into where they will be.
    let on = params(true);
    let w = oncoming();
    let inst = head_on(&on, w.position, w.velocity, Vec::new());
    let touching = on.person_radius + on.extra_hard;
    let with_cvm = closest_over_crit(&on, &plan(&on, &inst), &w);
    assert!(
        with_cvm >= touching - 0.05,
        "with the constant-velocity constraints the plan keeps {with_cvm:.3} m of {touching} m"
    );
    let off = params(false);
    let without = closest_over_crit(&off, &plan(&off, &inst), &w);
    assert!(
        without < 0.45,
        "without them it comes to {without:.3} m, inside the collision distance 0.45 m"
    );
}

#[test]
fn the_hard_gap_to_people_is_at_least_robot_radius_plus_margin() {
    // The long-term preset grows people's hard ellipses by only 0.25 m = the robot's radius:
    // a plan on that boundary touches. hard_margin_m (0.1) keeps a gap.
    let p = params(true);
    assert!(
        (p.extra_hard - (0.25 + 0.1)).abs() < 1e-12,
        "{}",
        p.extra_hard
    );
    assert!((p.parked_distance - (0.5 + 0.1)).abs() < 1e-12);
}

#[test]
fn a_parked_robot_is_not_driven_into() {
    // Another robot parked 3.4 m ahead on the route, nobody walking: the plan stops short.
    // (The warm start cruises to x = 3.2, inside the disc but short of its centre, as on the
    // tick it comes into the 4 s horizon; an iterate past the centre is pushed through.)
    let p = params(true);
    let closest = closest_to(&plan(&p, &parked_ahead(&p)), DVec2::new(3.4, 0.0));
    assert!(closest >= p.parked_distance - 0.05, "{closest:.3}");
}

#[test]
fn panoc_holds_the_plan_off_walkers_and_parked_robots_too() {
    // mpc.solver = "panoc" solves the same cost: the walker of the first test (its
    // constant-velocity discs over N_crit) and a robot parked 3.4 m ahead, both kept off.
    let p = params(true);
    let w = oncoming();
    let inst = head_on(&p, w.position, w.velocity, Vec::new());
    let sol = inst.solve_panoc(&p, &PanocSettings::default());
    assert_ne!(sol.exit, PanocExit::Error);
    let touching = p.person_radius + p.extra_hard;
    let kept = closest_over_crit(&p, &positions(&p, &inst, &sol.u), &w);
    assert!(kept >= touching - 0.05, "{kept:.3} of {touching} m");
    let parked = parked_ahead(&p);
    let sol = parked.solve_panoc(&p, &PanocSettings::default());
    let closest = closest_to(&positions(&p, &parked, &sol.u), DVec2::new(3.4, 0.0));
    assert!(closest >= p.parked_distance - 0.05, "{closest:.3}");
}
