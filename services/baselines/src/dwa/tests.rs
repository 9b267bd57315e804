use super::*;
use fonav_shared_types::reference::{route_goal, sample_route};
use fonav_shared_types::{ObstacleForecast, Polygon, Prediction, Track};

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
    Polygon::rectangle(DVec2::new(x0, y0), DVec2::new(x1, y1)).unwrap()
}

/// Walls along y = ±1.5 (plus `extra`), route (0, 0) → (10, 0), robot 7, default config.
fn corridor(extra: &[Polygon]) -> Dwa {
    let mut obstacles = vec![rect(-5.0, 1.5, 15.0, 2.0), rect(-5.0, -2.0, 15.0, -1.5)];
    obstacles.extend_from_slice(extra);
    let boundary = rect(-5.0, -5.0, 15.0, 5.0);
    let map = StaticMap {
        name: "corridor".into(),
        boundary,
        obstacles,
    };
    let route = vec![DVec2::ZERO, DVec2::new(10.0, 0.0)];
    let (reference, goal) = (sample_route(&route, 0.3), route_goal(&route));
    let task = RobotTask {
        robot_id: 7,
        route,
        reference,
        goal,
    };
    let mut dwa = Dwa::new(&Config::default_config(), DwaParams::default());
    dwa.reset(&task, &map);
    dwa
}

/// One tick with people standing still (their CVM prediction: the current position).
fn tick(dwa: &mut Dwa, pose: Pose, last: Command, people: &[Track]) -> ControlOutput {
    let samples = people
        .iter()
        .map(|t| vec![vec![t.history[0]]; 20])
        .collect();
    let prediction = Prediction {
        ids: people.iter().map(|t| t.id).collect(),
        samples,
    };
    let obstacles = &ObstacleForecast::default();
    let (prediction, fleet) = (&prediction, &[]);
    let last_command = last;
    dwa.control(&Observation {
        tick: 0,
        pose,
        last_command,
        people,
        obstacles,
        prediction,
        fleet,
        people_age_s: 0.0,
    })
}

#[test]
fn accelerates_straight_down_an_empty_corridor() {
    let out = tick(&mut corridor(&[]), Pose::default(), Command::default(), &[]);
    // From rest: v = a_max·ts = 1.0·0.2 m/s, no turn; 20 ticks of it end 0.8 m ahead.
    assert_eq!(out.outcome, Outcome::Solved);
    assert!((out.command.v - 0.2).abs() < 1e-9 && out.command.omega.abs() < 1e-9);
    let plan = out.plan.unwrap();
    assert_eq!((plan.robot_id, plan.states.len()), (7, 21));
    assert!((plan.states[20].x - 0.8).abs() < 1e-9 && plan.states[20].y.abs() < 1e-9);
}

#[test]
fn keeps_the_threshold_to_a_person_standing_ahead() {
    let mut dwa = corridor(&[]);
    let person = DVec2::new(1.0, 0.0);
    let people = [Track {
        id: 3,
        history: vec![person],
    }];
    // The gap between bodies (0.25 + 0.2 m) must stay ≥ the dynamic threshold 0.2 m.
    let gap = |p: &Pose| p.position().distance(person) - 0.45;
    // With the [WTA] weights it stays put (2/gap past the person costs more than the speed
    // gained) and, stuck, turns in place.
    let out = tick(&mut dwa, Pose::default(), Command::default(), &people);
    assert!(
        out.outcome == Outcome::Brake || out.command.omega.abs() > 1e-9,
        "{out:?}"
    );
    assert!(
        out.plan
            .unwrap()
            .states
            .iter()
            .all(|s| gap(s) >= 0.2 - 1e-9)
    );
    // Closed loop for 15 s: it never drives into the person.
    let (mut pose, mut last) = (Pose::default(), Command::default());
    for _ in 0..75 {
        last = tick(&mut dwa, pose, last, &people).command;
        pose = arc(pose, last, 0.2);
        assert!(gap(&pose) >= 0.2 - 1e-9, "{pose:?}");
    }
}

#[test]
fn window_stays_within_the_rate_limits() {
    // Default limits over ts = 0.2 s: Δv ∈ [−0.2, 0.2], |Δω| ≤ 0.6, v ∈ [0, 1.5], |ω| ≤ 0.5.
    let mut dwa = corridor(&[]);
    for (v0, w0) in [
        (0.0, 0.0),
        (1.0, 0.3),
        (1.5, -0.5),
        (0.05, 0.45),
        (0.7, 0.5),
    ] {
        let last = Command::new(v0, w0);
        let (vs, ws) = dwa.dynamic_window(last);
        let ok_v = |v: f64| (0.0..=1.5).contains(&v) && (v - v0).abs() <= 0.2 + 1e-12;
        let ok_w = |w: f64| w.abs() <= 0.5 && (w - w0).abs() <= 0.6 + 1e-12;
        assert!(
            vs.iter().all(|&v| ok_v(v)) && ws.iter().all(|&w| ok_w(w)),
            "{last:?}"
        );
        // The current command is a candidate, and so is the chosen one.
        assert!(vs.contains(&v0) && ws.contains(&w0), "{last:?}");
        let u = tick(&mut dwa, Pose::default(), last, &[]).command;
        assert!(
            vs.contains(&u.v) && ws.contains(&u.omega),
            "{u:?} from {last:?}"
        );
    }
    // Reversing at v_min, v ≥ 0 is out of reach: the window is the hardest deceleration.
    let (vs, _) = dwa.dynamic_window(Command::new(-0.5, 0.0));
    assert!(vs.len() == 1 && (vs[0] + 0.3).abs() < 1e-12, "{vs:?}");
}

#[test]
fn brakes_when_every_direction_is_blocked() {
    // A 2 m box: at ≥ 0.8 m/s and |ω| ≤ 0.5 rad/s held for 4 s, every rollout hits a wall.
    let walls = [
        rect(1.0, -2.0, 1.2, 2.0),
        rect(-1.2, -2.0, -1.0, 2.0),
        rect(-2.0, 1.0, 2.0, 1.2),
        rect(-2.0, -1.2, 2.0, -1.0),
    ];
    let out = tick(
        &mut corridor(&walls),
        Pose::default(),
        Command::new(1.0, 0.3),
        &[],
    );
    // −1 m/s² and 3 rad/s² over 0.2 s: v 1.0 → 0.8, ω 0.3 → 0.
    assert_eq!(out.outcome, Outcome::Brake);
    assert!((out.command.v - 0.8).abs() < 1e-12 && out.command.omega.abs() < 1e-12);
    // Braking on to rest covers 0.2·(0.8 + 0.6 + 0.4 + 0.2) = 0.4 m.
    let states = out.plan.unwrap().states;
    assert!(
        states.len() == 21 && (states[20].x - 0.4).abs() < 1e-9,
        "{states:?}"
    );
}
