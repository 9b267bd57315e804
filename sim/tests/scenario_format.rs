//! Issue 14's scenario keys: person speed, late appearance, pauses, groups and robot start
//! delays do what they say in the world, and bad values are refused naming file, key and value.

use fonav_rt_config::Config;
use fonav_shared_types::{Command, Track};
use fonav_sim::{Scenario, SimError, World};
use glam::DVec2;

const HEAD: &str = "name = \"x\"\ndescription = \"x\"\nmap = \"warehouse\"\n";
/// Robot 0 along x = 1 from node 12 (1, −2.2) to node 10 (1, 4).
const ROBOT: &str = "[[robots]]\nstart = [1.0, -2.2]\nheading_deg = 90.0\nroute = [12, 11, 10]\n";

fn load(extra: &str) -> Result<Scenario, SimError> {
    Scenario::from_toml("x.toml", &format!("{HEAD}{ROBOT}{extra}"))
}

fn error_line(extra: &str) -> String {
    match load(extra) {
        Err(e @ SimError::Invalid { .. }) => e.to_string(),
        other => panic!("expected Invalid, got {other:?}"),
    }
}

/// A quiet configuration: pedestrians walk without noise, so positions are hand-checkable.
fn quiet() -> Config {
    Config::builder()
        .set("pedestrian.stagger_m_s", "0.0")
        .build()
        .expect("valid key")
}

#[test]
fn a_start_inside_a_polygon_names_the_polygon() {
    // (−1.6, 2) lies in obstacles[24], the box [−2.55, −0.65] × [1.25, 3.45].
    assert_eq!(
        error_line("[[people]]\nstart = [-1.6, 2.0]\nroute = [11]\n"),
        "x.toml: key `people[0].start`: (-1.600, 2.000) is inside obstacles[24] of the \
         warehouse map"
    );
    let robot_inside =
        format!("{HEAD}[[robots]]\nstart = [-1.6, 2.0]\nheading_deg = 0.0\nroute = [12, 11]\n");
    let err = Scenario::from_toml("r.toml", &robot_inside).unwrap_err();
    assert_eq!(
        err.to_string(),
        "r.toml: key `robots[0].start`: (-1.600, 2.000) is inside obstacles[24] of the \
         warehouse map"
    );
}

#[test]
fn bad_values_name_file_key_and_value() {
    let person = "[[people]]\nstart = [1.0, 4.0]\nroute = [10, 11]\n";
    assert_eq!(
        error_line(&format!("{person}speed_m_s = 4.0\n")),
        "x.toml: key `people[0].speed_m_s`: 4 is outside (0, 3] m/s"
    );
    assert_eq!(
        error_line(&format!("{person}start_delay_s = -1.0\n")),
        "x.toml: key `people[0].start_delay_s`: -1 is not a duration >= 0 s"
    );
    assert_eq!(
        error_line(&format!("{person}pause_at = 12\npause_s = 2.0\n")),
        "x.toml: key `people[0].pause_at`: node 12 is not on the person's route [10, 11]"
    );
    assert_eq!(
        error_line(&format!("{person}pause_at = 11\n")),
        "x.toml: key `people[0].pause_at`: pause_at needs pause_s (how long to stand there)"
    );
    assert_eq!(
        error_line(&format!("{person}group = \"g\"\n")),
        "x.toml: key `people[0].group`: no group `g`: the file has no [groups.g] table"
    );
    assert_eq!(
        error_line(&format!(
            "{person}group = \"g\"\n[groups.g]\nformation = \"abreast\"\nspacing_m = 0.0\n"
        )),
        "x.toml: key `groups.g.spacing_m`: 0 is outside (0, 5] m"
    );
    assert_eq!(
        error_line(&format!("{person}[groups.g]\nformation = \"file\"\n")),
        "x.toml: key `groups.g`: the group has no members"
    );
    assert_eq!(
        error_line(&format!(
            "{person}group = \"g\"\n[[people]]\nstart = [1.0, 4.0]\nroute = [10]\ngroup = \"g\"\n\
             [groups.g]\nformation = \"file\"\n"
        )),
        "x.toml: key `people[1].group`: members of group `g` share a start and route \
         (people[0]'s)"
    );
    let delayed_robot = format!(
        "{HEAD}[[robots]]\nstart = [1.0, -2.2]\nheading_deg = 90.0\nroute = [12, 11]\n\
         start_delay_s = inf\n"
    );
    assert_eq!(
        Scenario::from_toml("r.toml", &delayed_robot)
            .unwrap_err()
            .to_string(),
        "r.toml: key `robots[0].start_delay_s`: inf is not a duration >= 0 s"
    );
}

#[test]
fn a_late_person_is_absent_until_its_delay_then_walks_at_its_own_speed() {
    // Person from node 10 (1, 4) to node 11 (1, 0.5), 0.6 m/s, appearing after 1 s = 5 ticks.
    let s = load(
        "[[people]]\nstart = [1.0, 4.0]\nroute = [10, 11]\nspeed_m_s = 0.6\nstart_delay_s = 1.0\n",
    )
    .unwrap();
    let config = quiet();
    let mut world = World::new(&s, &config, 1);
    let mut tracks: Vec<Track> = Vec::new();
    let stand = [Command::default()];
    for _ in 0..5 {
        world.tracks(8, &mut tracks);
        assert!(tracks.is_empty(), "absent before tick 5");
        world.step(&stand);
    }
    world.tracks(8, &mut tracks);
    assert_eq!(tracks.len(), 1);
    assert_eq!(tracks[0].history, vec![DVec2::new(1.0, 4.0)]);
    // From tick 5 on, 0.6 × 0.2 = 0.12 m a tick towards −y: after 5 more ticks y = 3.4.
    for _ in 0..5 {
        world.step(&stand);
    }
    let y = world.people_positions().next().unwrap().y;
    assert!((y - 3.4).abs() < 1e-9, "{y}");
    assert_eq!(world.appear_ticks(), vec![5]);
}

#[test]
fn a_delayed_robot_ignores_commands_until_its_start() {
    let text = format!(
        "{HEAD}[[robots]]\nstart = [1.0, -2.2]\nheading_deg = 90.0\nroute = [12, 11, 10]\n\
         start_delay_s = 0.5\n"
    );
    let s = Scenario::from_toml("r.toml", &text).unwrap();
    let config = quiet();
    let mut world = World::new(&s, &config, 1);
    // 0.5 s is 2.5 ticks, rounded up to 3: ticks 0, 1 and 2 apply nothing.
    assert_eq!(world.start_tick(0), 3);
    let go = [Command::new(0.5, 0.0)];
    let applied: Vec<f64> = (0..4).map(|_| world.step(&go)[0].v).collect();
    assert_eq!(applied[..3], [0.0, 0.0, 0.0]);
    assert!(applied[3] > 0.0, "{applied:?}");
}

#[test]
fn an_abreast_group_walks_side_by_side_at_its_slowest_speed() {
    // Three people on the route 10 → 11 (walking −y), 0.8 m apart: the left of −y is +x, so
    // member k stands at x = 1 + (k − 1)·0.8; all walk at the slowest member's 0.9 m/s.
    let member = |speed: f64| {
        format!(
            "[[people]]\nstart = [1.0, 4.0]\nroute = [10, 11]\nspeed_m_s = {speed}\ngroup = \"trio\"\n"
        )
    };
    let s = load(&format!(
        "{}{}{}[groups.trio]\nformation = \"abreast\"\nspacing_m = 0.8\n",
        member(1.2),
        member(0.9),
        member(1.5)
    ))
    .unwrap();
    let xs: Vec<f64> = s.person_starts.iter().map(|p| p.x).collect();
    for (x, want) in xs.iter().zip([0.2, 1.0, 1.8]) {
        assert!((x - want).abs() < 1e-9, "{xs:?}");
    }
    assert_eq!(s.person_speeds, vec![Some(0.9); 3]);
    assert!((s.person_routes[2][1] - DVec2::new(1.8, 0.5)).length() < 1e-9);
}

#[test]
fn a_group_in_file_lines_up_behind_its_first_member() {
    let member = "[[people]]\nstart = [1.0, 4.0]\nroute = [10, 11]\ngroup = \"pair\"\n";
    let s = load(&format!(
        "{member}{member}[groups.pair]\nformation = \"file\"\nspacing_m = 1.0\n"
    ))
    .unwrap();
    // Walking −y: the second member starts 1 m behind, at y = 5.
    assert_eq!(
        s.person_starts,
        vec![DVec2::new(1.0, 4.0), DVec2::new(1.0, 5.0)]
    );
}

#[test]
fn new_keys_round_trip_through_toml() {
    let s = load(
        "[[people]]\nstart = [1.0, 4.0]\nroute = [10, 11]\nspeed_m_s = 0.7\npause_at = 11\n\
         pause_s = 2.0\n",
    )
    .unwrap();
    let again = Scenario::from_toml("again.toml", &s.to_toml()).unwrap();
    assert_eq!(again.file, s.file);
}
