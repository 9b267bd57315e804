//! Scenario files: every built-in one loads, and each kind of mistake is named precisely.

use fonav_sim::{Scenario, SimError};

#[test]
fn every_builtin_scenario_loads_with_the_papers_cast() {
    let cast = |name: &str| {
        let s = Scenario::load(name).expect(name);
        (
            s.file.robots.len(),
            s.file.people.len(),
            s.map.geometry.name.clone(),
        )
    };
    assert_eq!(cast("s1"), (1, 1, "warehouse".into()));
    assert_eq!(cast("s2"), (1, 1, "warehouse".into()));
    assert_eq!(cast("s3"), (2, 4, "warehouse".into()));
    assert_eq!(cast("s4"), (1, 2, "hospital".into()));
    assert_eq!(cast("group-vs-individual"), (1, 3, "warehouse".into()));
    assert_eq!(cast("long-term"), (3, 3, "warehouse".into()));
    // S1's robot route [12, 11, 10, 9, 8] runs from (1, −2.2) to (1, 12.3): 14.5 m.
    let s1 = Scenario::load("s1").unwrap();
    let route = &s1.robot_routes[0];
    let length: f64 = route.windows(2).map(|w| w[0].distance(w[1])).sum();
    assert!((length - 14.5).abs() < 1e-9, "{length}");
}

fn invalid_key(text: &str) -> String {
    match Scenario::from_toml("bad.toml", text) {
        Err(SimError::Invalid { file, key, .. }) => {
            assert_eq!(file, "bad.toml");
            key
        }
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

const HEAD: &str = "name = \"x\"\ndescription = \"x\"\nmap = \"warehouse\"\n";

#[test]
fn mistakes_name_the_key() {
    assert_eq!(
        invalid_key(&format!(
            "{HEAD}[[robots]]\nstart = [1.0, 0.0]\nheading_deg = 0.0\nroute = [12, 99]\n"
        )),
        "robots[0].route"
    );
    assert_eq!(
        invalid_key(&format!(
            "{HEAD}[[robots]]\nstart = [100.0, 0.0]\nheading_deg = 0.0\nroute = [12, 11]\n"
        )),
        "robots[0].start"
    );
    assert_eq!(
        invalid_key(&format!(
            "{HEAD}[[robots]]\nstart = [1.0, 0.0]\nheading_deg = 0.0\nroute = [12]\n"
        )),
        "robots[0].route"
    );
    assert_eq!(invalid_key(&format!("{HEAD}robots = []\n")), "robots");
    assert_eq!(
        invalid_key("name = \"x\"\ndescription = \"x\"\nmap = \"moon\"\nrobots = []\n"),
        "map"
    );
    assert_eq!(
        invalid_key(&format!(
            "{HEAD}[[robots]]\nstart = [1.0, 0.0]\nheading_deg = 0.0\nroute = [12, 11]\n[[people]]\nstart = [1.0, 0.0]\nroute = []\n"
        )),
        "people[0].route"
    );
}

#[test]
fn unknown_keys_and_names_are_refused() {
    let unknown = Scenario::from_toml("bad.toml", &format!("{HEAD}speed = 3\nrobots = []\n"));
    match unknown {
        Err(SimError::Parse { file, message }) => {
            assert_eq!(file, "bad.toml");
            assert!(message.contains("speed"), "{message}");
        }
        other => panic!("expected a Parse error, got {other:?}"),
    }
    match Scenario::load("s9") {
        Err(SimError::UnknownScenario { name, known }) => {
            assert_eq!(name, "s9");
            assert!(known.contains("s1") && known.contains("long-term"));
        }
        other => panic!("expected UnknownScenario, got {other:?}"),
    }
}
