//! Seeded procedural scenarios: families of robot–person interactions on a built-in map, each
//! candidate checked for solvability, and the built-in suites made of them.
//!
//! Every generated scenario has one robot route (or two or three, for
//! [`Family::RobotsMeeting`]) that is a shortest path by edge length on the map's graph between
//! two nodes, at least 15 m long, using only nodes in free space and legs clear of obstacles
//! inflated by the robot radius. Robots start at their route's first node, heading towards the
//! second. People walk graph paths (nodes and legs clear for a person) at 0.5–1.8 m/s, always
//! with `speed_m_s` set, and are timed so that they reach the interaction point when the robot
//! does at its nominal speed (ratio · v_max, after v_nom / (2 · acc_max) s of acceleration),
//! give or take a seeded jitter of up to 1.5 s: by starting part way along their path, or at its
//! beginning with a `start_delay_s`.
//!
//! The families ([`Family`]):
//! - `crossing`: a person comes in from a side branch of an interior node of the robot's route
//!   and leaves by another branch (on the hospital's T junctions, where a node has one side
//!   branch, it turns into the robot's corridor);
//! - `head-on`: a person walks at least 4 m of the robot's route the other way;
//! - `overtaking`: a walker at 0.5–0.7 m/s ahead on the robot's route, whom the robot catches
//!   up with just before the walker leaves by a side branch;
//! - `group-crossing`: 2–4 people as a `[groups]` group, abreast or in file, 0.6–0.8 m apart,
//!   crossing like `crossing`;
//! - `standing`: a person standing for good on a node of the route (often a corner), having
//!   walked in from a side branch or standing there from the start, or crossing and pausing
//!   3–8 s on the route (`pause_at`/`pause_s`) as the robot arrives;
//! - `emerging`: a person appearing late (`start_delay_s` >= 1.5 s) 0.8–2.5 m up a side branch
//!   of a node just ahead of the robot, where possible hidden from it by a shelf, and crossing;
//! - `from-behind`: a person at 1.5–1.8 m/s joins the route behind the robot and overtakes it;
//! - `robots-meeting`: 2 or 3 robots whose routes share a node, the later ones delayed so that
//!   they arrive there together, plus 0–2 crossing people;
//! - `crowd`: 6–12 people on shortest paths between random nodes that pass within 1 m of the
//!   robot's route, each timed to its first close point.
//!
//! [`scaling`] builds load scenarios with a given number of robots and people instead.
//!
//! A candidate is kept only if it passes [`Scenario::from_file`] and [`check_solvable`]; its
//! `time_limit_s` is [`required_time_limit`]. Each family is tried up to 200 times per scenario
//! before [`generate`] gives up with an error.

mod build;
mod families;
mod routes;
mod scaling;
mod solvable;

pub use scaling::scaling;
pub use solvable::{check_solvable, required_time_limit};

use crate::episode::run_seed;
use crate::error::SimError;
use crate::map::Map;
use crate::scenario::{Scenario, ScenarioFile};
use build::Ctx;
use fonav_rt_config::Config;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use routes::Roads;
use serde::{Deserialize, Serialize};
use solvable::Sizes;

/// Draws per scenario before the generator gives up.
const TRIES: usize = 200;

/// A kind of interaction a generated scenario tests (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// A person crosses the robot's route at a junction.
    Crossing,
    /// A person comes the other way along the robot's aisle or corridor.
    HeadOn,
    /// The robot catches up with a slow walker (0.5–0.7 m/s) ahead on its route.
    Overtaking,
    /// 2–4 people walking as a group (abreast or in file) cross at a junction.
    GroupCrossing,
    /// A person stands on the robot's route (or pauses there).
    Standing,
    /// A person appears late near a junction just ahead of the robot and crosses.
    Emerging,
    /// A faster person (1.5–1.8 m/s) comes from behind on the robot's route.
    FromBehind,
    /// 2 or 3 robots whose routes cross or run head-on, plus 0–2 people.
    RobotsMeeting,
    /// 6–12 people on random graph routes through the robot's area.
    Crowd,
}

impl Family {
    /// Every family, in the order the generator cycles through them.
    pub const ALL: [Family; 9] = [
        Family::Crossing,
        Family::HeadOn,
        Family::Overtaking,
        Family::GroupCrossing,
        Family::Standing,
        Family::Emerging,
        Family::FromBehind,
        Family::RobotsMeeting,
        Family::Crowd,
    ];

    /// The kebab-case name (`head-on`), as in a scenario's `family` key.
    pub fn name(self) -> &'static str {
        match self {
            Family::Crossing => "crossing",
            Family::HeadOn => "head-on",
            Family::Overtaking => "overtaking",
            Family::GroupCrossing => "group-crossing",
            Family::Standing => "standing",
            Family::Emerging => "emerging",
            Family::FromBehind => "from-behind",
            Family::RobotsMeeting => "robots-meeting",
            Family::Crowd => "crowd",
        }
    }

    /// The family of a kebab-case name.
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.name() == name)
    }
}

impl std::fmt::Display for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The built-in suites: (name, map, scenario count, seed). Generated on the fly by
/// [`builtin_suite`], never stored.
pub const BUILTIN_SUITES: &[(&str, &str, usize, u64)] = &[
    ("warehouse-mixed", "warehouse", 200, 20_250_601),
    ("hospital-mixed", "hospital", 200, 20_250_602),
];

/// A built-in suite by name, generated now; `None` for an unknown name.
pub fn builtin_suite(name: &str) -> Option<Result<Vec<ScenarioFile>, SimError>> {
    BUILTIN_SUITES
        .iter()
        .find(|(n, ..)| *n == name)
        .map(|&(_, map, count, seed)| generate(map, count, seed))
}

/// `count` scenarios on the built-in map `map_name` (`warehouse`, `hospital`), cycling through
/// [`Family::ALL`]: scenario i is of family i mod 9, named `{map}-{i:04}-{family}`, and drawn
/// from its own generator seeded with `run_seed(seed, i)`, so it does not depend on `count`.
/// The same seed gives the same files, byte for byte once written as TOML.
pub fn generate(map_name: &str, count: usize, seed: u64) -> Result<Vec<ScenarioFile>, SimError> {
    let map = Map::builtin(map_name)?;
    let config = Config::default_config();
    let sizes = Sizes::of(&config);
    let roads = Roads::new(&map, sizes.robot, sizes.person);
    (0..count)
        .map(|i| {
            let family = Family::ALL[i % Family::ALL.len()];
            let name = format!("{map_name}-{i:04}-{}", family.name());
            let rng = ChaCha8Rng::seed_from_u64(run_seed(seed, i as u32));
            let mut ctx = Ctx {
                map: &map,
                roads: &roads,
                sizes,
                rng,
            };
            one(&mut ctx, &config, map_name, &name, family)
        })
        .collect()
}

/// Draws candidates of `family` until one is solvable.
fn one(
    ctx: &mut Ctx<'_>,
    config: &Config,
    map_name: &str,
    name: &str,
    family: Family,
) -> Result<ScenarioFile, SimError> {
    let mut last = String::from("no candidate could be built");
    for attempt in 0..TRIES {
        let Some(built) = families::build(family, ctx, attempt < TRIES / 2) else {
            continue;
        };
        let file = ScenarioFile {
            name: name.to_string(),
            description: format!("{}: {}", family.name(), built.what),
            family: Some(family.name().to_string()),
            map: map_name.to_string(),
            preset: None,
            time_limit_s: None,
            robots: built.drives.iter().map(build::Drive::entry).collect(),
            people: built.people,
            groups: built.groups,
        };
        let mut scenario = match Scenario::from_file(name, file) {
            Ok(s) => s,
            Err(e) => {
                last = e.to_string();
                continue;
            }
        };
        scenario.file.time_limit_s = Some(required_time_limit(&scenario, config));
        match check_solvable(&scenario, config) {
            Ok(()) => return Ok(scenario.file),
            Err(e) => last = e,
        }
    }
    Err(SimError::Invalid {
        file: name.to_string(),
        key: "family".into(),
        message: format!(
            "no solvable {family} scenario on the {map_name} map in {TRIES} draws (last: {last})"
        ),
    })
}
