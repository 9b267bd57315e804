//! TEB-MPC in closed loop with the simulator.

use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_rt_config::Config;
use fonav_sim::{EndReason, Scenario, run_episode};

#[test]
fn teb_mpc_follows_the_s1_path_to_its_goal_without_people() {
    // S1's route alone (14.5 m, two turns round shelves): the band is the route, the MPC
    // tracks it to the goal at about the 1.2 m/s reference (12 s; < 25 s).
    let mut s = Scenario::load("s1").unwrap();
    s.file.people.clear();
    s.person_routes.clear();
    let cfg = ConfigLayers::default().build(Some(&s)).unwrap();
    let mut agents = AgentSpec::new(ControllerKind::TebMpc, PredictorKind::None)
        .build(&s, &cfg, 1)
        .unwrap();
    assert_eq!(agents.controllers[0].name(), "teb-mpc");
    let ep = run_episode(&s, &cfg, 0, 1, &mut agents, None);
    assert_eq!(ep.record.end, EndReason::Success);
    assert!(
        (60..125).contains(&ep.record.ticks),
        "{} ticks",
        ep.record.ticks
    );
}

#[test]
fn teb_mpc_passes_a_person_standing_on_its_route() {
    // Someone walks to warehouse node 10, on the robot's route, and stands there (the MPC's
    // test of the same): the band swerves round them, the MPC itself seeing nobody, and the
    // robot reaches its goal never within the 0.45 m contact distance.
    let text = "name = \"t\"\ndescription = \"t\"\nmap = \"warehouse\"\ntime_limit_s = 40.0\n\
                [[robots]]\nstart = [1.0, -1.7]\nheading_deg = 90.0\nroute = [12, 11, 10, 9, 8]\n\
                [[people]]\nstart = [1.0, 4.0]\nroute = [10]\n";
    let s = Scenario::from_toml("t", text).unwrap();
    let cfg = Config::default_config();
    let mut agents = AgentSpec::new(ControllerKind::TebMpc, PredictorKind::None)
        .build(&s, &cfg, 1)
        .unwrap();
    let ep = run_episode(&s, &cfg, 0, 1, &mut agents, None);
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
    assert!(closest > 0.45, "closest {closest}");
}
