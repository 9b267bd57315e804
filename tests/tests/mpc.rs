//! The MPC in closed loop with the simulator: the behaviours issue 3 asks for.

use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_rt_config::Config;
use fonav_shared_types::{Outcome, Pose, StaticMap};
use fonav_sim::{EndReason, Episode, Frame, Scenario, run_episode};

/// The MPC on every robot, CVM predictions grouped by CGF (or none when `predict` is false).
fn mpc_agents(scenario: &Scenario, config: &Config, predict: bool) -> fonav_sim::Agents<'static> {
    let predictor = if predict {
        PredictorKind::Cvm
    } else {
        PredictorKind::None
    };
    AgentSpec::new(ControllerKind::Mpc, predictor)
        .build(scenario, config, 1)
        .unwrap()
}

fn run(scenario: &Scenario, config: &Config, predict: bool) -> Episode {
    let mut agents = mpc_agents(scenario, config, predict);
    run_episode(scenario, config, 0, 1, &mut agents, None)
}

fn min_static_clearance(ep: &Episode, map: &StaticMap) -> f64 {
    ep.record
        .robots
        .iter()
        .flat_map(|r| &r.poses)
        .map(|p| map.obstacle_distance(p.position()))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn one_robot_follows_the_s1_path_to_its_goal() {
    let mut s = Scenario::load("s1").unwrap();
    s.file.people.clear();
    s.person_routes.clear();
    let cfg = ConfigLayers::default().build(Some(&s)).unwrap();
    let ep = run(&s, &cfg, false);
    assert_eq!(ep.record.end, EndReason::Success);
    let last = ep.record.robots[0].poses.last().unwrap();
    assert!(
        (last.x - 1.0).abs() < 0.1 && (last.y - 12.3).abs() < 0.1,
        "{last:?}"
    );
    // 14.5 m at the 1.2 m/s reference: ≥ 12 s, and it should not dawdle (< 25 s).
    assert!(
        (60..125).contains(&ep.record.ticks),
        "{} ticks",
        ep.record.ticks
    );
}

#[test]
fn a_static_obstacle_is_never_entered() {
    // A route that cuts straight through a shelf block (warehouse node 2 → 9 passes between
    // shelves; 3 → 10 → 11 → 4 is an aisle loop): the MPC must keep out of the inflated polygons
    // even though the reference line crosses them. Route 9 → 3 runs diagonally across shelves.
    let text = "name = \"t\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 30.0\n\
                [[robots]]\nstart = [1.0, 6.8]\nheading_deg = -90.0\nroute = [9, 3]\n";
    let s = Scenario::from_toml("t", text).unwrap();
    let cfg = Config::default_config();
    let ep = run(&s, &cfg, false);
    let map = s.map.geometry.inflated(cfg.robot.radius_m.get());
    assert_ne!(
        ep.record.end,
        EndReason::Collision,
        "{:?}",
        ep.record.collision
    );
    assert!(min_static_clearance(&ep, &map) > 0.0);
}

#[test]
fn the_1_m_gap_between_shelves_is_driven_through_not_frozen_in_front_of() {
    // Leg 10 → 3 passes (−0.2, 3.9) between obstacles[18] and [24], ~1 m apart: with an
    // all-hard 0.45 m margin the robot's centre had 0.1 m, and arriving at an angle it stopped
    // there until the time limit (before the reseed when nearly standing, which frees it too).
    // Hard at 0.3 m, soft to 0.45 m, it gets through without touching either shelf.
    let text = "name = \"t\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 40.0\n\
                [[robots]]\nstart = [8.5, 2.3]\nheading_deg = 180.0\nroute = [16, 32, 10, 3]\n";
    let s = Scenario::from_toml("t", text).unwrap();
    let cfg = Config::default_config();
    assert_eq!(cfg.mpc.static_hard_margin_m.get(), 0.3);
    let ep = run(&s, &cfg, false);
    assert_eq!(ep.record.end, EndReason::Success);
    let map = s.map.geometry.inflated(cfg.robot.radius_m.get());
    assert!(min_static_clearance(&ep, &map) > 0.0);
}

#[test]
fn a_person_standing_on_the_path_is_avoided() {
    for decisions in ["false", "true"] {
        standing_person_avoided(decisions);
    }
}

/// With `mpc.decisions` on, the go / pass / yield candidates are solved on two threads, and
/// the decision made reaches the observer on each tick near the person (off, and with the
/// stall trigger off, on none).
fn standing_person_avoided(decisions: &str) {
    let text = "name = \"t\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 40.0\n\
                [[robots]]\nstart = [1.0, -1.7]\nheading_deg = 90.0\nroute = [12, 11, 10, 9, 8]\n\
                [[people]]\nstart = [1.0, 4.0]\nroute = [10]\n";
    let s = Scenario::from_toml("t", text).unwrap();
    let cfg = Config::builder()
        .set("mpc.decisions", decisions)
        .set("mpc.stall_decisions_s", "0")
        .build()
        .unwrap();
    let mut agents = mpc_agents(&s, &cfg, true);
    let mut decided = 0;
    let mut count = |f: &Frame<'_>| decided += f.decisions.iter().flatten().count();
    let ep = run_episode(&s, &cfg, 0, 1, &mut agents, Some(&mut count));
    if decisions == "true" {
        // People are within keep_aside_far_m (5 m) of the reference for most of the drive.
        assert!(decided > 10, "{decided} ticks decided");
    } else {
        assert_eq!(decided, 0);
    }
    assert_eq!(
        ep.record.end,
        EndReason::Success,
        "{:?}",
        ep.record.collision
    );
    let closest = ep.record.robots[0]
        .poses
        .iter()
        .map(|p| p.position().distance(glam::DVec2::new(1.0, 4.0)))
        .fold(f64::INFINITY, f64::min);
    // Never within the 0.45 m collision distance; it went round, not through.
    assert!(closest > 0.45, "decisions {decisions}: closest {closest}");
}

#[test]
fn two_robots_head_on_pass_without_collision() {
    let text = "name = \"t\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 40.0\n\
                [[robots]]\nstart = [8.5, -5.2]\nheading_deg = 90.0\nroute = [17, 15]\n\
                [[robots]]\nstart = [8.5, 12.3]\nheading_deg = -90.0\nroute = [15, 17]\n";
    let s = Scenario::from_toml("t", text).unwrap();
    let cfg = Config::default_config();
    let ep = run(&s, &cfg, false);
    assert_eq!(
        ep.record.end,
        EndReason::Success,
        "{:?}",
        ep.record.collision
    );
    let (a, b) = (&ep.record.robots[0].poses, &ep.record.robots[1].poses);
    let closest = a
        .iter()
        .zip(b)
        .map(|(p, q)| p.position().distance(q.position()))
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 0.5, "closest {closest}");
}

#[test]
fn a_1_ms_deadline_still_gives_a_command_every_tick() {
    let s = Scenario::load("s2").unwrap();
    let cfg = Config::builder()
        .preset("ral2025-table1")
        .set("mpc.deadline_s", "0.001")
        .build()
        .unwrap();
    let ep = run(&s, &cfg, true);
    let trace = &ep.record.robots[0];
    let counted: u64 = trace.outcomes.values().sum();
    // One outcome per tick the robot was active, and every tick produced a command.
    assert_eq!(counted as usize, trace.commands.len());
    let fallbacks: u64 = trace
        .outcomes
        .iter()
        .filter(|(o, _)| !matches!(o, Outcome::Solved | Outcome::IterationLimit))
        .map(|(_, n)| n)
        .sum();
    assert!(
        fallbacks > 0,
        "a 1 ms budget must force fallbacks: {:?}",
        trace.outcomes
    );
}

#[test]
fn a_start_inside_an_obstacle_brakes_instead_of_panicking() {
    // (0.0, 0.0) lies inside no polygon; pick the centre of the first warehouse obstacle.
    let map = fonav_sim::Map::builtin("warehouse").unwrap();
    let (lo, hi) = map.geometry.obstacles[3].bounds();
    let c = (lo + hi) / 2.0;
    // A scenario may not start a robot inside a polygon, so the pose is put there only in the
    // controller's observation below.
    let text = "name = \"t\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 2.0\n\
         [[robots]]\nstart = [1.0, -2.2]\nheading_deg = 0.0\nroute = [12, 11]\n";
    let s = Scenario::from_toml("t", text).unwrap();
    let cfg = Config::default_config();
    let mut agents = mpc_agents(&s, &cfg, false);
    // Tick the controller directly: the world would end the episode at once on a collision.
    let task = fonav_sim::World::new(&s, &cfg, 1).tasks().remove(0);
    let c0 = &mut agents.controllers[0];
    c0.reset(&task, &s.map.geometry);
    let forecast = fonav_shared_types::ObstacleForecast::default();
    let prediction = fonav_shared_types::Prediction::default();
    let obs = fonav_shared_types::Observation {
        tick: 0,
        pose: Pose::new(c.x, c.y, 0.0),
        last_command: fonav_shared_types::Command::new(0.5, 0.0),
        people: &[],
        obstacles: &forecast,
        prediction: &prediction,
        fleet: &[],
        people_age_s: 0.0,
    };
    let out = c0.control(&obs);
    assert_eq!(out.outcome, Outcome::Brake);
    // Braking from 0.5 m/s at 1 m/s² over 0.2 s: 0.3 m/s.
    assert!(
        (out.command.v - 0.3).abs() < 1e-12 && out.command.omega == 0.0,
        "{:?}",
        out.command
    );
}

/// S1 without people, the robot started facing away from its route, with the turn in place on
/// (default) or off.
fn s1_facing_away(turn_around_deg: &str) -> Episode {
    let mut s = Scenario::load("s1").unwrap();
    s.file.people.clear();
    s.person_routes.clear();
    s.file.robots[0].heading_deg += 180.0;
    let layers = ConfigLayers {
        preset: Some("default".into()),
        sets: vec![format!("mpc.turn_around_deg={turn_around_deg}")],
        ..ConfigLayers::default()
    };
    let cfg = layers.build(Some(&s)).unwrap();
    run(&s, &cfg, false)
}

#[test]
fn a_robot_facing_away_from_its_route_turns_in_place_instead_of_reversing() {
    let ep = s1_facing_away("120");
    assert_eq!(ep.record.end, EndReason::Success);
    let trace = &ep.record.robots[0];
    // From 180° to within 20° at ω_max = 0.5 rad/s: 2.79 rad / 0.5 = 5.6 s, 28 ticks.
    let turning = trace.outcomes.get(&Outcome::TurnInPlace).copied();
    assert!(matches!(turning, Some(26..=30)), "{:?}", trace.outcomes);
    let start = trace.poses[0].position();
    let moved = trace.poses[..26]
        .iter()
        .map(|p| p.position().distance(start))
        .fold(0.0, f64::max);
    assert!(moved < 0.01, "moved {moved} m while turning");
    assert!(trace.commands.iter().all(|c| c.v > -0.05), "never reverses");
    // Without it the MPC drives backwards: reversing pays within its 4 s horizon.
    let off = s1_facing_away("0");
    let reverse = off.record.robots[0]
        .commands
        .iter()
        .map(|c| c.v)
        .fold(0.0, f64::min);
    assert!(reverse < -0.3, "least speed {reverse}");
}
