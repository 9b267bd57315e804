//! Evasion on hand-built ticks (limits ±1 m/s², v −0.5..1.5 m/s, tick 0.2 s; robot 0.25 m,
//! person 0.2 m, evasion margin 0.1 m: a constant-velocity disc reaches the robot's centre at
//! 0.55 m; horizon 3 s).

use fonav_rt_config::Config;
use fonav_safety::{SafetyFilter, SafetyParams};
use fonav_shared_types::{
    Command, Intervention, Observation, ObstacleForecast, Pose, Prediction, Track,
};
use glam::DVec2;

fn filter() -> SafetyFilter {
    let mut p = SafetyParams::from_config(&Config::default_config());
    // Off by default (issue 15's notes).
    assert!(!p.evade);
    p.evade = true;
    assert_eq!((p.evade_horizon, p.evade_margin), (3.0, 0.1));
    assert_eq!((p.limits.acc_max, p.limits.v_max, p.ts), (1.0, 1.5, 0.2));
    SafetyFilter::new(p)
}

/// A person at `at` walking at `velocity` (seen a tick earlier one step back).
fn person(at: DVec2, velocity: DVec2) -> Track {
    Track {
        id: 1,
        history: vec![at - 0.2 * velocity, at],
    }
}

/// The filter's answer for the robot at the origin heading +x at `speed`.
fn decide(
    f: &mut SafetyFilter,
    speed: f64,
    people: &[Track],
    proposed: Command,
    planned: bool,
) -> (Command, Intervention) {
    let (forecast, prediction) = (ObstacleForecast::default(), Prediction::default());
    let obs = Observation {
        tick: 0,
        pose: Pose::new(0.0, 0.0, 0.0),
        last_command: Command::new(speed, 0.0),
        people,
        obstacles: &forecast,
        prediction: &prediction,
        fleet: &[],
        people_age_s: 0.0,
    };
    f.filter(&obs, Some(0), proposed, planned)
}

#[test]
fn a_standing_robot_steps_out_of_the_way_of_someone_walking_at_it() {
    // Walking +x at 1.5 m/s from 3 m behind: the disc reaches the standing robot at
    // (3 − 0.55) / 1.5 = 1.63 s. Standing, turning or reversing meets them sooner or as soon;
    // only driving off does not: the first tick accelerates, 0.2 m/s.
    let people = [person(DVec2::new(-3.0, 0.0), DVec2::new(1.5, 0.0))];
    let stand = Command::new(0.0, 0.0);
    let (u, what) = decide(&mut filter(), 0.0, &people, stand, false);
    assert_eq!(what, Intervention::Evaded);
    assert!((u.v - 0.2).abs() < 1e-9, "{u:?}");
}

#[test]
fn nobody_walking_at_the_robot_leaves_the_command_alone() {
    // The same person walking away (−x), and one passing 2 m to the side (+x): neither disc
    // comes within 0.55 m of the standing robot.
    let people = [
        person(DVec2::new(-3.0, 0.0), DVec2::new(-1.5, 0.0)),
        person(DVec2::new(-3.0, 2.0), DVec2::new(1.5, 0.0)),
    ];
    let stand = Command::new(0.0, 0.0);
    assert_eq!(
        decide(&mut filter(), 0.0, &people, stand, false),
        (stand, Intervention::None)
    );
}

#[test]
fn braking_in_front_of_someone_walking_behind_keeps_going_a_plan_is_left_alone() {
    // At 1 m/s with someone 2 m behind at 1 m/s. Braking (0.8 m/s for a tick, then 0.2 m/s
    // less each tick) stops 0.4 m on at 0.8 s, where their disc arrives at 2 + 0.4 − 0.55 =
    // 1.85 s: the brake becomes 1 m/s held (0.5 m/s held ends 0.08 m clear, under 0.3 m).
    let people = [person(DVec2::new(-2.0, 0.0), DVec2::new(1.0, 0.0))];
    let brake = Command::new(0.8, 0.0);
    let (u, what) = decide(&mut filter(), 1.0, &people, brake, false);
    assert_eq!((u, what), (Command::new(1.0, 0.0), Intervention::Evaded));
    // The same command as the first tick of the controller's plan: its way, left alone.
    assert_eq!(
        decide(&mut filter(), 1.0, &people, brake, true),
        (brake, Intervention::None)
    );
}

#[test]
fn evasion_off_sends_the_brake() {
    let mut f = SafetyFilter::new(SafetyParams::from_config(&Config::default_config()));
    let people = [person(DVec2::new(-3.0, 0.0), DVec2::new(1.5, 0.0))];
    let stand = Command::new(0.0, 0.0);
    assert_eq!(
        decide(&mut f, 0.0, &people, stand, false),
        (stand, Intervention::None)
    );
}
