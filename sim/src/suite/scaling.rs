//! Load scenarios: a given number of robots and people on a built-in map, for measuring how a
//! tick's cost grows with them (`fonav-benches --bin scaling`).
//!
//! Robots are drawn as the generator's routes are (shortest paths of at least 15 m), one after
//! another, each kept only if rule 4 of [`check_solvable`] holds between it and those before
//! it. People walk shortest paths of at least 8 m between random nodes that pass within 1 m of
//! a robot's route (robot i mod M's for person i where it can be), all from the first tick (no start delay), so
//! every person is tracked, predicted and avoided from the start; each must pass rules 2–3.
//! Robots and people are drawn from separate generators, so the robots of a seed do not depend
//! on the number of people and the people of a smaller count are the first ones of a larger.

use super::build::{Ctx, Drive, centi, mm};
use super::routes::{Roads, first_near, length, nearest};
use super::solvable::Sizes;
use super::{check_solvable, required_time_limit};
use crate::episode::run_seed;
use crate::error::SimError;
use crate::map::Map;
use crate::scenario::{PersonEntry, Scenario, ScenarioFile};
use fonav_rt_config::Config;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet};

/// Draws per person (and, divided by 4, per robot) before the builder gives up.
const TRIES: usize = 400;
/// Whole fleets drawn before the builder gives up on the robots.
const FLEETS: usize = 200;
/// Shortest person path, m: long enough to keep walking for most of an episode's start.
const MIN_PERSON_PATH_M: f64 = 8.0;
/// A person's path passes this close to its robot's route, m.
const NEAR_ROUTE_M: f64 = 1.0;

/// A load scenario with `robots` robots and `people` people on the built-in map `map_name`,
/// seeded, named `scaling-{map}-p{people}-r{robots}`, with the time limit rule 5 of
/// [`check_solvable`] asks for (which it passes).
///
/// Robots are drawn as the generator's routes are (shortest paths of at least 15 m), one after
/// another, each kept only if its ends keep clear of the others' routes and theirs of its route
/// (rule 4). People walk shortest paths of at least 8 m between random nodes that pass within
/// 1 m of a robot's route (robot i mod M's for person i where it can be), all from the first
/// tick (no start delay), so every person is tracked, predicted and avoided from the start;
/// each passes rules 2–3. Robots and people come from separate generators: the robots of a seed
/// do not depend on the number of people, and fewer people are the first ones of more.
/// Fails when the map has no room for that many, or for `robots` = 0.
pub fn scaling(
    map_name: &str,
    people: usize,
    robots: usize,
    seed: u64,
) -> Result<ScenarioFile, SimError> {
    let name = format!("scaling-{map_name}-p{people}-r{robots}");
    let fail = |key: &str, message: String| SimError::Invalid {
        file: name.clone(),
        key: key.into(),
        message,
    };
    if robots == 0 {
        return Err(fail("robots", "at least one robot is needed".into()));
    }
    let map = Map::builtin(map_name)?;
    let config = Config::default_config();
    let sizes = Sizes::of(&config);
    let roads = Roads::new(&map, sizes.robot, sizes.person);
    let mut ctx = Ctx {
        map: &map,
        roads: &roads,
        sizes,
        rng: ChaCha8Rng::seed_from_u64(run_seed(seed, 0)),
    };
    // Greedy placement can paint itself into a corner (early routes covering the ends later
    // robots need), so a fleet that gets stuck is drawn again from scratch.
    let mut drives: Vec<Drive> = Vec::with_capacity(robots);
    let mut most = 0;
    for _ in 0..FLEETS {
        drives.clear();
        while drives.len() < robots {
            match (0..TRIES / 4).find_map(|_| next_robot(&mut ctx, &drives)) {
                Some(d) => drives.push(d),
                None => break,
            }
        }
        most = most.max(drives.len());
        if drives.len() == robots {
            break;
        }
    }
    if drives.len() < robots {
        return Err(fail(
            "robots",
            format!(
                "no room for {robots} robots on the {map_name} map (at most {most} in {FLEETS} \
                 fleets drawn): each one's start and goal must keep {:.2} m off the others' routes",
                2.0 * sizes.robot + 0.3
            ),
        ));
    }
    ctx.rng = ChaCha8Rng::seed_from_u64(run_seed(seed, 1));
    let mut walkers = Vec::with_capacity(people);
    while walkers.len() < people {
        // Spread over the robots: person i near robot i mod M if it can be, else near any.
        let own = &drives[walkers.len() % robots..][..1];
        let p = (0..TRIES)
            .find_map(|_| next_person(&mut ctx, own, &drives))
            .or_else(|| (0..TRIES).find_map(|_| next_person(&mut ctx, &drives, &drives)))
            .ok_or_else(|| {
                fail(
                    "people",
                    format!(
                        "no room for person {} on the {map_name} map in {TRIES} draws",
                        walkers.len()
                    ),
                )
            })?;
        walkers.push(p);
    }
    let file = ScenarioFile {
        name: name.clone(),
        description: format!(
            "load: {robots} robots and {people} people walking through their routes from the start"
        ),
        family: None,
        map: map_name.to_string(),
        preset: None,
        time_limit_s: None,
        robots: drives.iter().map(Drive::entry).collect(),
        people: walkers,
        groups: BTreeMap::new(),
    };
    let mut scenario = Scenario::from_file(&name, file)?;
    scenario.file.time_limit_s = Some(required_time_limit(&scenario, &config));
    check_solvable(&scenario, &config).map_err(|e| fail("robots", e))?;
    Ok(scenario.file)
}

/// A robot route whose start and goal keep clear of the others' routes, and whose route keeps
/// clear of their starts and goals (rule 4), or `None` for this draw.
fn next_robot(ctx: &mut Ctx<'_>, drives: &[Drive]) -> Option<Drive> {
    let used: BTreeSet<u32> = drives
        .iter()
        .flat_map(|d| [d.route[0], d.route[d.route.len() - 1]])
        .collect();
    let d = ctx.robot_route(&used)?;
    let apart = 2.0 * ctx.sizes.robot + 0.3;
    let ends = |d: &Drive| [d.poly[0], d.poly[d.poly.len() - 1]];
    let clear = drives.iter().all(|o| {
        ends(&d).iter().all(|&p| nearest(&o.poly, p).0 >= apart)
            && ends(o).iter().all(|&p| nearest(&d.poly, p).0 >= apart)
    });
    clear.then_some(d)
}

/// A person on a shortest path between two random nodes that passes near the route of one of
/// `near`, walking from the first tick, valid against every robot (rules 2–3), or `None` for
/// this draw.
fn next_person(ctx: &mut Ctx<'_>, near: &[Drive], drives: &[Drive]) -> Option<PersonEntry> {
    let nodes = ctx.roads.walk.nodes();
    let (a, b) = (ctx.pick(&nodes)?, ctx.pick(&nodes)?);
    let path = ctx.roads.walk.path(ctx.roads, a, b)?;
    let poly = ctx.roads.poly(&path);
    if length(&poly) < MIN_PERSON_PATH_M {
        return None;
    }
    near.iter()
        .find_map(|d| first_near(&poly, &d.poly, NEAR_ROUTE_M, 0.1))?;
    let speed = centi(ctx.uniform(0.5, 1.8));
    let p = PersonEntry {
        start: [mm(poly[0].x), mm(poly[0].y)],
        route: path[1..].to_vec(),
        speed_m_s: Some(speed),
        ..PersonEntry::default()
    };
    ctx.person_ok(drives, &p).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_the_asked_numbers_of_robots_and_people() {
        for (people, robots) in [(1, 1), (8, 3), (16, 1), (4, 6)] {
            let f = scaling("warehouse", people, robots, 1).expect("room on the warehouse");
            assert_eq!((f.people.len(), f.robots.len()), (people, robots));
            assert_eq!(f.name, format!("scaling-warehouse-p{people}-r{robots}"));
            // Everyone walks from the first tick; the time limit is a multiple of 5 s ≥ 30 s.
            assert!(f.people.iter().all(|p| p.start_delay_s.is_none()));
            assert!(f.robots.iter().all(|r| r.start_delay_s.is_none()));
            let limit = f.time_limit_s.expect("time limit set");
            assert!(limit >= 30.0 && limit % 5.0 == 0.0, "{limit}");
        }
    }

    #[test]
    fn is_seeded_and_more_people_extend_fewer() {
        let a = scaling("warehouse", 4, 2, 7).expect("built");
        let b = scaling("warehouse", 4, 2, 7).expect("built");
        assert_eq!(a, b);
        // Same robots whatever the number of people; 2 people = the first 2 of 4.
        let two = scaling("warehouse", 2, 2, 7).expect("built");
        assert_eq!(two.robots, a.robots);
        assert_eq!(two.people[..], a.people[..2]);
        assert_ne!(scaling("warehouse", 4, 2, 8).expect("built"), a);
    }

    #[test]
    fn no_robot_is_refused() {
        let e = scaling("warehouse", 1, 0, 1).expect_err("0 robots");
        assert!(e.to_string().contains("at least one robot"), "{e}");
    }
}
