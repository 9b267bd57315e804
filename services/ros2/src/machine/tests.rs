use super::*;
use crate::msg::{Header as RosHeader, Point, PoseWithCovariance, Quaternion, TwistWithCovariance};
use fonav_shared_types::Outcome;

fn config() -> Config {
    // tick 0.2 s, command timeout 0.5 s (hold two ticks), inputs stale after 0.5 s.
    Config::builder().build().expect("the default config")
}

fn odom(frame: &str, x: f64, yaw: f64, v: f64, omega: f64) -> Odometry {
    let mut pose = PoseWithCovariance {
        pose: Default::default(),
        covariance: [0.0; 36],
    };
    pose.pose.position = Point { x, y: 1.0, z: 0.0 };
    pose.pose.orientation = Quaternion::from_yaw(yaw);
    let mut twist = TwistWithCovariance {
        twist: Default::default(),
        covariance: [0.0; 36],
    };
    twist.twist.linear.x = v;
    twist.twist.angular.z = omega;
    Odometry {
        header: RosHeader {
            stamp: Default::default(),
            frame_id: frame.into(),
        },
        child_frame_id: "base_link".into(),
        pose,
        twist,
    }
}

const MS: u64 = 1_000_000;

fn no_people() -> Option<Arrived<PeopleSample<'static, Vec<PersonIn<'static>>>>> {
    None
}

fn command(tick: u64, v: f64) -> CommandMsg {
    CommandMsg::new(
        Header::at(tick, 0, 0),
        0,
        Command::new(v, 0.1),
        Outcome::Solved,
    )
    .with_docking(7)
}

#[test]
fn fresh_odometry_in_the_map_frame_becomes_the_robot_state() {
    let mut m = BridgeMachine::new(0, &config());
    let o = odom("map", 2.0, 0.5, 0.8, -0.2);
    let arrived = Some(Arrived {
        msg: &o,
        at_ns: 1_000 * MS,
    });
    let (state, tracks) = m.open_tick(Header::at(3, 0, 0), 1_100 * MS, arrived, no_people());
    let s = state.expect("fresh odometry gives a state");
    assert!(tracks.is_empty());
    assert_eq!((s.pose.x, s.pose.y), (2.0, 1.0));
    assert!((s.pose.theta - 0.5).abs() < 1e-12);
    assert_eq!((s.v, s.omega), (0.8, -0.2));
    assert_eq!(s.header.tick, 3);
    assert_eq!(m.counts().stale_people, 1);
}

#[test]
fn stale_or_foreign_odometry_gives_no_state_and_is_counted() {
    let mut m = BridgeMachine::new(0, &config());
    let o = odom("map", 0.0, 0.0, 0.0, 0.0);
    // 0.6 s old > max_input_age_s = 0.5 s.
    let old = Some(Arrived {
        msg: &o,
        at_ns: 1_000 * MS,
    });
    assert!(
        m.open_tick(Header::at(0, 0, 0), 1_600 * MS, old, no_people())
            .0
            .is_none()
    );
    let odom_frame = odom("odom", 0.0, 0.0, 0.0, 0.0);
    let foreign = Some(Arrived {
        msg: &odom_frame,
        at_ns: 1_600 * MS,
    });
    assert!(
        m.open_tick(Header::at(1, 0, 0), 1_600 * MS, foreign, no_people())
            .0
            .is_none()
    );
    let nan = odom("map", f64::NAN, 0.0, 0.0, 0.0);
    let bad = Some(Arrived {
        msg: &nan,
        at_ns: 1_600 * MS,
    });
    assert!(
        m.open_tick(Header::at(2, 0, 0), 1_600 * MS, bad, no_people())
            .0
            .is_none()
    );
    let c = m.counts();
    assert_eq!((c.stale_odom, c.wrong_frame, c.non_finite), (1, 1, 1));
}

#[test]
fn the_command_of_the_open_tick_is_sent_once_and_a_silent_mpc_is_held_then_braked() {
    // 0.5 s timeout at 0.2 s ticks: held at the two ticks after the last command, zero after.
    let mut m = BridgeMachine::new(0, &config());
    m.open_tick(Header::at(0, 0, 0), 0, None, no_people());
    assert_eq!(m.on_command(&command(0, 0.6)), Some(Command::new(0.6, 0.1)));
    assert_eq!(m.on_command(&command(0, 0.9)), None, "already answered");
    assert_eq!(m.close_tick(), None, "sent when it came");
    let mut sent = Vec::new();
    for k in 1..=4 {
        m.open_tick(Header::at(k, 0, 0), 0, None, no_people());
        assert_eq!(m.on_command(&command(k - 1, 0.9)), None, "late");
        sent.push(m.close_tick().map(|c| c.v));
    }
    assert_eq!(sent, [Some(0.6), Some(0.6), Some(0.0), Some(0.0)]);
    let c = m.counts();
    assert_eq!(
        (c.fresh_commands, c.held, c.braked, c.late_commands),
        (1, 2, 2, 5)
    );
}

#[test]
fn people_in_the_map_frame_become_tracks_and_a_new_route_starts_an_episode() {
    let mut m = BridgeMachine::new(0, &config());
    let o = odom("map", 0.0, 0.0, 0.0, 0.0);
    let walker = PersonIn {
        key: "7",
        position: DVec2::new(3.0, 1.0),
        velocity: DVec2::new(-1.0, 0.0),
    };
    let people = |frame| {
        Some(Arrived {
            msg: PeopleSample {
                frame,
                people: vec![walker],
            },
            at_ns: 0,
        })
    };
    let fresh = Some(Arrived { msg: &o, at_ns: 0 });
    let (_, tracks) = m.open_tick(Header::at(0, 0, 0), 0, fresh, people("map"));
    assert_eq!(tracks.len(), 1);
    // Walking at −1 m/s: a tick earlier they were 0.2 m further along +x.
    let h = &tracks[0].history;
    assert!((h[h.len() - 2].x - 3.2).abs() < 1e-12);
    let (_, tracks) = m.open_tick(Header::at(1, 0, 0), 0, fresh, people("odom"));
    assert!(tracks.is_empty());
    assert_eq!(m.counts().wrong_frame, 1);
    m.open_tick(Header::at(5, 0, 0), 0, None, no_people());
    m.new_route();
    let (state, _) = m.open_tick(Header::at(6, 0, 0), 0, fresh, no_people());
    let s = state.expect("a state");
    assert_eq!((s.episode, s.episode_tick, s.docking), (1, 1, 0));
}
