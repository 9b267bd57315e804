//! The RPP baseline behaves as the paper's stop-and-wait controller.

use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_sim::{EndReason, Scenario, run_episode};

#[test]
fn rpp_follows_an_empty_aisle_to_its_goal() {
    // S1's route with the person removed: nothing stops the robot.
    let mut scenario = Scenario::load("s1").unwrap();
    scenario.file.people.clear();
    scenario.person_routes.clear();
    let config = ConfigLayers::default().build(Some(&scenario)).unwrap();
    let mut agents = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None)
        .build(&scenario, &config, 1)
        .unwrap();
    let ep = run_episode(&scenario, &config, 0, 1, &mut agents, None);
    assert_eq!(ep.record.end, EndReason::Success);
    let last = ep.record.robots[0].poses.last().unwrap();
    assert!(
        (last.x - 1.0).abs() < 0.1 && (last.y - 12.3).abs() < 0.1,
        "{last:?}"
    );
    // 14.5 m at ≤ 1.2 m/s takes at least 12 s = 60 ticks.
    assert!(ep.record.ticks >= 60, "{}", ep.record.ticks);
}

#[test]
fn rpp_waits_behind_a_person_standing_in_the_aisle() {
    // A person standing on node 10 = (1, 4) of S1's route: the robot must crawl towards a stop.
    let text = "name = \"wait\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 20.0\n\
                [[robots]]\nstart = [1.0, -1.7]\nheading_deg = 90.0\nroute = [12, 11, 10, 9, 8]\n\
                [[people]]\nstart = [1.0, 4.0]\nroute = [10]\n";
    let scenario = Scenario::from_toml("wait", text).unwrap();
    let config = ConfigLayers::default().build(Some(&scenario)).unwrap();
    let mut agents = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None)
        .build(&scenario, &config, 1)
        .unwrap();
    let ep = run_episode(&scenario, &config, 0, 1, &mut agents, None);
    let trace = &ep.record.robots[0];
    // Beyond d_prox = 1.5 m (+0.35 m buffer) of the person it cruises at 1.2 m/s …
    let cruise = trace.commands.iter().map(|c| c.v).fold(0.0, f64::max);
    assert!((cruise - 1.2).abs() < 1e-9, "{cruise}");
    // … and once inside, it never speeds up again and ends below 0.12·(d/1.5) < 0.1 m/s.
    let first_near = trace
        .poses
        .iter()
        .position(|p| p.position().distance(glam::DVec2::new(1.0, 4.0)) - 0.35 <= 1.5)
        .expect("the robot reaches the person");
    for w in trace.commands[first_near..].windows(2) {
        assert!(
            w[1].v <= w[0].v + 1e-12,
            "speeds up near the person: {} → {}",
            w[0].v,
            w[1].v
        );
    }
    assert!(trace.commands.last().unwrap().v < 0.1);
    assert_ne!(ep.record.end, EndReason::Success);
}
