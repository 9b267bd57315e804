//! The filter on hand-built ticks: braking distances computed by hand (limits ±1 m/s², tick
//! 0.2 s; robot 0.25 m, person 0.2 m, margin 0.05 m: contact at 0.5 m between centres, growing
//! 0.4 m per second of look-ahead).

use fonav_rt_config::Config;
use fonav_safety::{SafetyFilter, SafetyParams};
use fonav_shared_types::{
    Command, Intervention, MapSpec, Observation, ObstacleForecast, Plan, Pose, Prediction,
    StaticMap, Track,
};
use glam::DVec2;

fn filter() -> SafetyFilter {
    let cfg = Config::default_config();
    let mut p = SafetyParams::from_config(&cfg);
    assert_eq!(
        (p.robot_radius, p.person_radius, p.margin),
        (0.25, 0.2, 0.05)
    );
    assert_eq!((p.deviation, p.limits.acc_min, p.ts), (0.4, -1.0, 0.2));
    // The passive filter alone (evasion has its own tests, tests/evade.rs).
    p.evade = false;
    SafetyFilter::new(p)
}

/// A person seen at `at` now and `step` earlier (one tick).
fn person(at: DVec2, step: DVec2) -> Track {
    Track {
        id: 1,
        history: vec![at - step, at],
    }
}

/// The robot at the origin heading +x at `speed`, with these people, plans and forecast.
fn observation<'a>(
    speed: f64,
    people: &'a [Track],
    fleet: &'a [Plan],
    age: f64,
    forecast: &'a ObstacleForecast,
    prediction: &'a Prediction,
) -> Observation<'a> {
    Observation {
        tick: 0,
        pose: Pose::new(0.0, 0.0, 0.0),
        last_command: Command::new(speed, 0.0),
        people,
        obstacles: forecast,
        prediction,
        fleet,
        people_age_s: age,
    }
}

fn decide(
    f: &mut SafetyFilter,
    speed: f64,
    people: &[Track],
    fleet: &[Plan],
    age: f64,
    proposed: Command,
) -> (Command, Intervention) {
    let (forecast, prediction) = (ObstacleForecast::default(), Prediction::default());
    let obs = observation(speed, people, fleet, age, &forecast, &prediction);
    f.filter(&obs, Some(0), proposed, false)
}

#[test]
fn a_command_that_stops_short_of_the_reach_passes_unchanged() {
    // 1.0 m/s, then braking: 0.2 + 0.16 + 0.12 + 0.08 + 0.04 = 0.6 m in 1.0 s. A person
    // standing 2 m ahead is 1.4 m away then, their reach 0.5 + 0.4 = 0.9 m.
    let mut f = filter();
    let people = [person(DVec2::new(2.0, 0.0), DVec2::ZERO)];
    let u = Command::new(1.0, 0.0);
    assert_eq!(
        decide(&mut f, 1.0, &people, &[], 0.0, u),
        (u, Intervention::None)
    );
}

#[test]
fn a_command_whose_braking_reaches_a_person_is_replaced_by_a_safe_slower_one() {
    // Person 1.4 m ahead. Keeping 1.0 m/s: at t = 0.85 s the robot is at 0.57 m, 0.83 m from
    // them, inside their reach of 0.5 + 0.34 = 0.84 m, still moving: unsafe. Braking hard
    // (0.8 m/s first): 0.16 + 0.12 + 0.08 + 0.04 = 0.4 m, standing at t = 0.8 s 1.0 m from
    // them, beyond 0.82 m: safe.
    let mut f = filter();
    let people = [person(DVec2::new(1.4, 0.0), DVec2::ZERO)];
    let s0 = Pose::new(0.0, 0.0, 0.0);
    let (forecast, prediction) = (ObstacleForecast::default(), Prediction::default());
    let obs = observation(1.0, &people, &[], 0.0, &forecast, &prediction);
    f.prepare(&obs, Some(0));
    let keep = f.assess(s0, Command::new(1.0, 0.0));
    assert!((keep.contact.unwrap() - 0.85).abs() < 1e-9, "{keep:?}");
    assert!((keep.closing - 0.2).abs() < 1e-9, "{keep:?}");
    assert!(f.assess(s0, Command::new(0.8, 0.0)).is_safe());

    let (u, what) = f.filter(&obs, Some(0), Command::new(1.0, 0.0), false);
    assert_eq!(what, Intervention::Replaced);
    assert!(u.v < 1.0, "{u:?}");
    assert!(f.assess(s0, u).is_safe(), "{u:?}");
}

#[test]
fn track_age_and_velocity_move_and_grow_the_reach() {
    // The person 2 m ahead of the first test: walking towards the robot at 1 m/s they are at
    // 1.0 m when it stands at 0.6 m (t = 1 s): unsafe (and so is hard braking, standing at
    // 0.4 m at t = 0.8 s with them at 1.2 m, inside 0.82 m). Standing but seen 1.5 s ago, their
    // reach at t = 1 s is 0.5 + 0.4·2.5 = 1.5 m against 1.4 m: unsafe.
    let mut f = filter();
    let u = Command::new(1.0, 0.0);
    let walking = [person(DVec2::new(2.0, 0.0), DVec2::new(-0.2, 0.0))];
    assert_eq!(
        decide(&mut f, 1.0, &walking, &[], 0.0, u).1,
        Intervention::Unavoidable
    );
    let old = [person(DVec2::new(2.0, 0.0), DVec2::ZERO)];
    assert_eq!(decide(&mut f, 1.0, &old, &[], 0.0, u).1, Intervention::None);
    assert_eq!(
        decide(&mut f, 1.0, &old, &[], 1.5, u).1,
        Intervention::Replaced
    );
}

#[test]
fn a_standing_robot_is_never_at_fault_even_when_someone_walks_into_it() {
    let mut f = filter();
    let people = [person(DVec2::new(0.8, 0.0), DVec2::new(-0.3, 0.0))];
    let stand = Command::new(0.0, 0.0);
    assert_eq!(
        decide(&mut f, 0.0, &people, &[], 0.0, stand),
        (stand, Intervention::None)
    );
    // Driving at them from rest is not: 0.2 m/s for a tick, then 0: 0.04 m, while they close
    // in at 1.5 m/s.
    let (u, what) = decide(&mut f, 0.0, &people, &[], 0.0, Command::new(0.2, 0.0));
    assert_eq!(what, Intervention::Replaced);
    assert!(u.v <= 0.0, "{u:?}");
}

#[test]
fn with_no_safe_command_the_latest_contact_is_hard_braking() {
    // 1.5 m/s with a person 1.0 m ahead: even hard braking (1.3 m/s first, 1.4 s to stand,
    // 0.26 + 0.22 + 0.18 + 0.14 + 0.1 + 0.06 + 0.02 = ~0.98 m) runs into the reach.
    let mut f = filter();
    let people = [person(DVec2::new(1.0, 0.0), DVec2::ZERO)];
    let (u, what) = decide(&mut f, 1.5, &people, &[], 0.0, Command::new(1.5, 0.0));
    assert_eq!(what, Intervention::Unavoidable);
    assert!((u.v - 1.3).abs() < 1e-9, "{u:?}");
}

#[test]
fn walls_count_like_people() {
    // A wall face 1.0 m ahead, grown by the robot's 0.25 m: its centre may not pass 0.75 m.
    // 1.0 m/s stands at 0.6 m: passes. 1.2 m/s: 0.24 + 0.2 + 0.16 + 0.12 + 0.08 + 0.04 =
    // 0.84 m: replaced.
    let spec = MapSpec {
        name: "wall".into(),
        boundary: vec![[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]],
        obstacles: vec![vec![[1.0, -5.0], [2.0, -5.0], [2.0, 5.0], [1.0, 5.0]]],
    };
    let map = StaticMap::from_spec(&spec).expect("map");
    let mut f = filter();
    f.reset(&map);
    let u = Command::new(1.0, 0.0);
    assert_eq!(
        decide(&mut f, 1.0, &[], &[], 0.0, u),
        (u, Intervention::None)
    );
    let (v, what) = decide(&mut f, 1.0, &[], &[], 0.0, Command::new(1.2, 0.0));
    assert_eq!(what, Intervention::Replaced);
    assert!(v.v < 1.2, "{v:?}");
}

#[test]
fn another_robot_is_followed_along_its_plan() {
    // Robot 1 planned to come from 3 m ahead towards this one at 1 m/s: at t = 1 s it is
    // 2 m ahead of the start, 1.4 m from where this robot stands (0.6 m), beyond 0.55 + 0.4
    // = 0.95 m: safe. From 2.4 m it is 0.8 m away: unsafe. Its own plan is skipped by id.
    let mut f = filter();
    let plan = |x: f64, id: u32| Plan {
        robot_id: id,
        states: (0..4)
            .map(|k| Pose::new(x - 0.2 * f64::from(k - 1), 0.0, std::f64::consts::PI))
            .collect(),
        margin_m: 0.0,
    };
    let u = Command::new(1.0, 0.0);
    assert_eq!(
        decide(&mut f, 1.0, &[], &[plan(3.0, 1)], 0.0, u).1,
        Intervention::None
    );
    assert_eq!(
        decide(&mut f, 1.0, &[], &[plan(2.4, 1)], 0.0, u).1,
        Intervention::Replaced
    );
    assert_eq!(
        decide(&mut f, 1.0, &[], &[plan(2.4, 0)], 0.0, u).1,
        Intervention::None
    );
}

#[test]
fn a_predicted_turn_towards_the_robot_counts_like_a_track() {
    // A person standing 1.5 m to the side of the line 0.9 m ahead (their track alone is
    // harmless: 1.53 m from where the robot stands, reach 0.9 m), predicted to walk onto it
    // at 1.5 m/s: at step 4 (0.8 s) the ellipse, 0.3 m grown by 0.25 + 0.05, is centred at
    // (0.9, 0.3) and holds the robot (0.56 m on, closing in).
    let people = [person(DVec2::new(0.9, 1.5), DVec2::ZERO)];
    let ellipse = |k: usize| fonav_shared_types::Ellipse {
        centre: DVec2::new(0.9, (1.5 - 0.3 * k as f64).max(0.0)),
        semi_axes: DVec2::splat(0.3),
        angle: 0.0,
        weight: 1.0,
    };
    let forecast = ObstacleForecast {
        slots: (0..=20).map(|k| vec![ellipse(k)]).collect(),
    };
    let prediction = Prediction::default();
    let obs = observation(1.0, &people, &[], 0.0, &forecast, &prediction);
    let u = Command::new(1.0, 0.0);
    let mut cfg = Config::default_config();
    cfg.safety.predictions = true;
    cfg.safety.evade = false;
    let mut seeing = SafetyFilter::new(SafetyParams::from_config(&cfg));
    assert_ne!(seeing.filter(&obs, Some(0), u, false).1, Intervention::None);
    // Off (the default): the track alone, harmless.
    let mut blind = filter();
    assert_eq!(
        blind.filter(&obs, Some(0), u, false),
        (u, Intervention::None)
    );
}
