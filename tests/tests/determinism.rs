//! Same (config, scenario, seed) → byte-identical run record; another seed → another record.

use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_sim::{Scenario, run_episode, run_seed};

fn record_bytes(name: &str, seed: u64) -> String {
    let scenario = Scenario::load(name).unwrap();
    let config = ConfigLayers::default().build(Some(&scenario)).unwrap();
    let mut agents = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None)
        .build(&scenario, &config, 1)
        .unwrap();
    let ep = run_episode(&scenario, &config, 0, seed, &mut agents, None);
    serde_json::to_string(&ep.record).unwrap()
}

#[test]
fn same_seed_gives_byte_identical_records() {
    for name in ["s2", "s3", "long-term"] {
        assert_eq!(record_bytes(name, 7), record_bytes(name, 7), "{name}");
    }
}

#[test]
fn different_seeds_give_different_walks() {
    // The people's stagger noise is the only random draw; it must follow the seed.
    assert_ne!(record_bytes("s3", 1), record_bytes("s3", 2));
}

#[test]
fn run_seeds_are_distinct() {
    let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|r| run_seed(1, r)).collect();
    assert_eq!(seeds.len(), 1000);
    assert_ne!(run_seed(1, 0), run_seed(2, 0));
}
