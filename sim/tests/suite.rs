//! The procedural scenario generator: determinism, the built-in suites' contents, and the
//! solvability check on hand-built cases.

use fonav_rt_config::Config;
use fonav_sim::scenario::{PersonEntry, RobotEntry, ScenarioFile};
use fonav_sim::suite::{self, BUILTIN_SUITES, Family, check_solvable, required_time_limit};
use fonav_sim::{Map, Scenario};
use std::collections::BTreeMap;
use std::sync::OnceLock;

fn toml_of(files: &[ScenarioFile]) -> Vec<String> {
    files
        .iter()
        .map(|f| toml::to_string(f).expect("serialises"))
        .collect()
}

/// Both built-in suites, generated once for all tests.
fn suites() -> &'static Vec<(&'static str, Vec<ScenarioFile>)> {
    static SUITES: OnceLock<Vec<(&'static str, Vec<ScenarioFile>)>> = OnceLock::new();
    SUITES.get_or_init(|| {
        BUILTIN_SUITES
            .iter()
            .map(|&(name, ..)| (name, suite::builtin_suite(name).unwrap().unwrap()))
            .collect()
    })
}

#[test]
fn same_seed_same_toml_other_seed_other_toml() {
    let a = toml_of(&suite::generate("warehouse", 18, 7).unwrap());
    let b = toml_of(&suite::generate("warehouse", 18, 7).unwrap());
    assert_eq!(a, b);
    let c = toml_of(&suite::generate("warehouse", 18, 8).unwrap());
    assert_ne!(a, c);
    // Scenario i does not depend on how many come before or after it.
    let short = toml_of(&suite::generate("warehouse", 5, 7).unwrap());
    assert_eq!(short[..], a[..5]);
}

#[test]
fn unknown_map_and_suite() {
    assert!(suite::generate("nowhere", 1, 0).is_err());
    assert!(suite::builtin_suite("nope").is_none());
}

#[test]
fn built_in_suites_are_valid_solvable_and_balanced() {
    let config = Config::default_config();
    for (suite_name, files) in suites() {
        let &(_, map, count, _) = BUILTIN_SUITES.iter().find(|s| s.0 == *suite_name).unwrap();
        assert_eq!(files.len(), count);
        let graph = Map::builtin(map).unwrap().graph;
        let mut per_family: BTreeMap<String, usize> = BTreeMap::new();
        let mut names = std::collections::BTreeSet::new();
        for (i, f) in files.iter().enumerate() {
            let family = f.family.clone().expect("every scenario has a family");
            assert_eq!(f.name, format!("{map}-{i:04}-{family}"));
            assert!(names.insert(f.name.clone()));
            assert_eq!(f.map, map);
            assert!(f.preset.is_none());
            assert!(!f.description.is_empty() && !f.description.contains('\n'));
            *per_family.entry(family).or_default() += 1;
            let s = Scenario::from_file(&f.name, f.clone())
                .unwrap_or_else(|e| panic!("{}: {e}", f.name));
            check_solvable(&s, &config).unwrap_or_else(|e| panic!("{}: {e}", f.name));
            let limit = f.time_limit_s.unwrap();
            assert_eq!(limit, required_time_limit(&s, &config), "{}", f.name);
            assert!(limit >= 30.0 && limit % 5.0 == 0.0);
            for (r, route) in f.robots.iter().zip(&s.robot_routes) {
                let len: f64 = route.windows(2).map(|w| w[0].distance(w[1])).sum();
                assert!(len >= 15.0, "{}: robot route {len} m", f.name);
                assert_eq!(r.start, [route[0].x, route[0].y], "{}", f.name);
                let d = graph.node(r.route[1]).unwrap() - graph.node(r.route[0]).unwrap();
                let heading = d.y.atan2(d.x).to_degrees();
                assert!((r.heading_deg - heading).abs() < 0.01, "{}", f.name);
            }
            for p in &f.people {
                let v = p.speed_m_s.expect("speed set");
                assert!((0.5..=1.8).contains(&v), "{}: speed {v}", f.name);
            }
        }
        assert_eq!(
            per_family.len(),
            Family::ALL.len(),
            "{suite_name}: {per_family:?}"
        );
        for (family, n) in &per_family {
            let expected = count as f64 / Family::ALL.len() as f64;
            assert!(
                (*n as f64 - expected).abs() <= 1.0,
                "{suite_name}: {family} has {n}"
            );
        }
    }
}

#[test]
fn families_keep_their_promises() {
    for (_, files) in suites() {
        for f in files {
            let family = Family::from_name(f.family.as_deref().unwrap()).unwrap();
            let speeds: Vec<f64> = f.people.iter().filter_map(|p| p.speed_m_s).collect();
            match family {
                Family::Overtaking => assert!(speeds.iter().all(|v| (0.5..=0.7).contains(v))),
                Family::FromBehind => assert!(speeds.iter().all(|v| (1.5..=1.8).contains(v))),
                Family::GroupCrossing => {
                    assert!((2..=4).contains(&f.people.len()) && f.groups.len() == 1)
                }
                Family::Emerging => assert!(f.people[0].start_delay_s.unwrap() >= 1.5),
                Family::RobotsMeeting => {
                    assert!((2..=3).contains(&f.robots.len()) && f.people.len() <= 2)
                }
                Family::Crowd => assert!((6..=12).contains(&f.people.len())),
                _ => assert_eq!((f.robots.len(), f.people.len()), (1, 1), "{}", f.name),
            }
        }
    }
}

#[test]
fn to_toml_then_from_toml_gives_the_same_file() {
    for (_, files) in suites() {
        for f in files.iter().step_by(7) {
            let s = Scenario::from_file(&f.name, f.clone()).unwrap();
            let back = Scenario::from_toml(&f.name, &s.to_toml()).unwrap();
            assert_eq!(&back.file, f);
        }
    }
}

/// A robot driving the warehouse's x = 1 aisle from node 8 (1, 12.3) down to node 12
/// (1, −2.2): 14.5 m, through 9, 10, 32 and 11.
fn warehouse_robot() -> ScenarioFile {
    ScenarioFile {
        name: "hand".into(),
        map: "warehouse".into(),
        time_limit_s: Some(200.0),
        robots: vec![RobotEntry {
            start: [1.0, 12.3],
            heading_deg: -90.0,
            route: vec![8, 9, 10, 32, 11, 12],
            start_delay_s: None,
        }],
        ..ScenarioFile::default()
    }
}

#[test]
fn check_solvable_accepts_a_crossing_and_rejects_a_person_resting_on_the_goal() {
    let config = Config::default_config();
    let mut file = warehouse_robot();
    // A person walks from node 2 (-4, 6.8) into the robot's aisle at node 9 (1, 6.8) and stays
    // there: 0.6 m either side of it, x = 0.4 and x = 1.6, is at least 0.3 m from the shelves.
    file.people.push(PersonEntry {
        start: [-4.0, 6.8],
        route: vec![2, 9],
        speed_m_s: Some(1.0),
        ..PersonEntry::default()
    });
    let s = Scenario::from_file("hand", file.clone()).unwrap();
    check_solvable(&s, &config).unwrap();
    // Robot: 14.5 m at 0.6 m/s = 24.2 s alone; the person rests after 5 m / 1 m/s = 5 s, then
    // 5 + 14.5 / 1.2 + 10 = 27.1 s: the minimum of 30 s.
    assert_eq!(required_time_limit(&s, &config), 30.0);
    // The same person walking on to node 12, the robot's goal, and staying there.
    file.people[0].route = vec![2, 9, 10, 32, 11, 12];
    let s = Scenario::from_file("hand", file.clone()).unwrap();
    let err = check_solvable(&s, &config).unwrap_err();
    assert!(err.contains("robot 0's goal"), "{err}");
    // A time limit under the rule's: 20 s.
    file.people.clear();
    file.time_limit_s = Some(20.0);
    let s = Scenario::from_file("hand", file).unwrap();
    let err = check_solvable(&s, &config).unwrap_err();
    assert!(err.contains("time limit"), "{err}");
}

/// A 1 m wide, 20 m long corridor (y in [−0.5, 0.5]) between two walls, graph nodes every 5 m.
const NARROW: &str = r#"
name = "narrow"
resolution_m_px = 0.1
boundary = [[-1.0, -3.0], [21.0, -3.0], [21.0, 3.0], [-1.0, 3.0]]
obstacles = [
    [[-1.0, 0.5], [21.0, 0.5], [21.0, 3.0], [-1.0, 3.0]],
    [[-1.0, -3.0], [21.0, -3.0], [21.0, -0.5], [-1.0, -0.5]],
]
[graph]
edges = [[1, 2], [2, 3], [3, 4], [4, 5]]
[graph.nodes]
"1" = [0.0, 0.0]
"2" = [5.0, 0.0]
"3" = [10.0, 0.0]
"4" = [15.0, 0.0]
"5" = [20.0, 0.0]
"#;

#[test]
fn check_solvable_rejects_a_person_standing_in_a_corridor_too_narrow_to_pass() {
    let dir = std::env::temp_dir().join(format!("fonav-suite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("narrow.toml");
    std::fs::write(&path, NARROW).unwrap();
    Map::from_toml("narrow", NARROW).unwrap();
    let config = Config::default_config();
    let mut file = ScenarioFile {
        name: "narrow".into(),
        map: path.to_string_lossy().into_owned(),
        time_limit_s: Some(200.0),
        robots: vec![RobotEntry {
            start: [0.0, 0.0],
            heading_deg: 0.0,
            route: vec![1, 2, 3, 4, 5],
            start_delay_s: None,
        }],
        ..ScenarioFile::default()
    };
    // The robot alone: legs 0.25 m from each wall, clear of walls inflated by 0.25 m? The
    // corridor is 1 m wide, so 0.5 m each side: clear.
    let s = Scenario::from_file("narrow", file.clone()).unwrap();
    check_solvable(&s, &config).unwrap();
    // A person standing for good at node 3 (10, 0): the points 0.6 m either side, y = ±0.6,
    // are inside the walls.
    file.people.push(PersonEntry {
        start: [10.0, 0.0],
        route: vec![3],
        ..PersonEntry::default()
    });
    let s = Scenario::from_file("narrow", file).unwrap();
    let err = check_solvable(&s, &config).unwrap_err();
    assert!(err.contains("no room to pass"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn family_names_are_kebab_case_and_round_trip() {
    assert_eq!(Family::ALL.len(), 9);
    for f in Family::ALL {
        assert_eq!(Family::from_name(f.name()), Some(f));
        let json = serde_json::to_string(&f).unwrap();
        assert_eq!(json, format!("\"{}\"", f.name()));
    }
    assert_eq!(Family::HeadOn.name(), "head-on");
}
