//! One builder per [`Family`]: a robot route, the people (or robots) of the family, timed so
//! that they meet the robot. A builder returns `None` when this draw does not work out; the
//! generator then draws again.

use super::Family;
use super::build::{Ctx, Drive, MIN_ROBOT_ROUTE_M, centi, mm, node_set, place};
use super::routes::{arclengths, first_near, length, point_at};
use crate::scenario::{Formation, GroupEntry, PersonEntry};
use rand::Rng;
use std::collections::{BTreeMap, BTreeSet};

/// What a builder made.
pub(crate) struct Built {
    pub(crate) drives: Vec<Drive>,
    pub(crate) people: Vec<PersonEntry>,
    pub(crate) groups: BTreeMap<String, GroupEntry>,
    /// One line on what happens.
    pub(crate) what: String,
}

impl Built {
    fn one(drive: Drive, people: Vec<PersonEntry>, what: String) -> Self {
        Self {
            drives: vec![drive],
            people,
            groups: BTreeMap::new(),
            what,
        }
    }
}

/// Builds one candidate of `family`; `strict` asks for the family's preferred variant (an
/// emerging person hidden from the robot when it appears).
pub(crate) fn build(family: Family, ctx: &mut Ctx<'_>, strict: bool) -> Option<Built> {
    match family {
        Family::Crossing => crossing(ctx),
        Family::HeadOn => head_on(ctx),
        Family::Overtaking => overtaking(ctx),
        Family::GroupCrossing => group_crossing(ctx),
        Family::Standing => standing(ctx),
        Family::Emerging => emerging(ctx, strict),
        Family::FromBehind => from_behind(ctx),
        Family::RobotsMeeting => robots_meeting(ctx),
        Family::Crowd => crowd(ctx),
    }
}

/// A path through interior node k of `drive`, in from a side branch and out through another
/// neighbour (a side branch where there is one): `(nodes, arc length of node k, k)`.
fn crossing_path(ctx: &mut Ctx<'_>, drive: &Drive) -> Option<(Vec<u32>, f64, usize)> {
    let sides: Vec<(usize, Vec<u32>)> = drive
        .sides(ctx.roads)
        .into_iter()
        .filter(|(_, s)| !s.is_empty())
        .collect();
    let (k, side) = sides
        .get(ctx.rng.random_range(0..sides.len().max(1)))?
        .clone();
    let j = drive.route[k];
    let avoid = node_set(&[drive]);
    let a = ctx.pick(&side)?;
    let want = ctx.uniform(4.0, 12.0);
    let up = ctx.walk_in(j, a, want, &avoid);
    let off: Vec<u32> = side.iter().copied().filter(|&n| n != a).collect();
    let all: Vec<u32> = ctx
        .roads
        .walk
        .neighbours(j)
        .iter()
        .copied()
        .filter(|&n| n != a)
        .collect();
    let b = ctx.pick(if off.is_empty() { &all } else { &off })?;
    let want = ctx.uniform(3.0, 8.0);
    let down = ctx.walk_away(j, b, want, &avoid);
    let x = length(&ctx.roads.poly(&up));
    let mut nodes = up;
    nodes.extend_from_slice(&down[1..]);
    Some((nodes, x, k))
}

/// A robot route and a person walking `speed_lo..speed_hi` m/s across it, timed to meet the
/// robot at route node `k`: (drive, person, k).
fn crossing_person(
    ctx: &mut Ctx<'_>,
    speed_lo: f64,
    speed_hi: f64,
) -> Option<(Drive, PersonEntry, usize)> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let (nodes, x, k) = crossing_path(ctx, &drive)?;
    let speed = ctx.uniform(speed_lo, speed_hi);
    let t = drive.time_at(drive.cum[k], ctx.sizes) + ctx.jitter();
    let p = place(ctx.roads, &nodes, speed, x, t, None)?;
    ctx.person_ok(std::slice::from_ref(&drive), &p)
        .then_some((drive, p, k))
}

fn crossing(ctx: &mut Ctx<'_>) -> Option<Built> {
    let (drive, p, k) = crossing_person(ctx, 0.8, 1.5)?;
    let what = format!(
        "a person at {:.2} m/s crosses the robot's route at node {}",
        p.speed_m_s.unwrap_or_default(),
        drive.route[k]
    );
    Some(Built::one(drive, vec![p], what))
}

fn head_on(ctx: &mut Ctx<'_>) -> Option<Built> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let n = drive.route.len();
    let pairs: Vec<(usize, usize)> = (1..n - 1)
        .flat_map(|j| (j + 1..n - 1).map(move |k| (j, k)))
        .filter(|&(j, k)| drive.cum[k] - drive.cum[j] >= 4.0)
        .collect();
    let (j, k) = ctx.pick(&pairs)?;
    let sides = drive.sides(ctx.roads);
    let avoid = node_set(&[&drive]);
    let mut nodes = match ctx.pick(&sides[k - 1].1) {
        Some(a) => {
            let want = ctx.uniform(2.0, 6.0);
            ctx.walk_in(drive.route[k], a, want, &avoid)
        }
        None => vec![drive.route[k]],
    };
    let up = length(&ctx.roads.poly(&nodes));
    nodes.extend(drive.route[j..k].iter().rev());
    if let Some(b) = ctx.pick(&sides[j - 1].1) {
        let want = ctx.uniform(3.0, 6.0);
        nodes.extend_from_slice(&ctx.walk_away(drive.route[j], b, want, &avoid)[1..]);
    }
    let meet = ctx.uniform(drive.cum[j] + 1.0, drive.cum[k] - 1.0);
    let speed = ctx.uniform(0.8, 1.5);
    let t = drive.time_at(meet, ctx.sizes) + ctx.jitter();
    let p = place(ctx.roads, &nodes, speed, up + drive.cum[k] - meet, t, None)?;
    ctx.person_ok(std::slice::from_ref(&drive), &p).then(|| {
        let what = format!(
            "a person at {:.2} m/s walks towards the robot between nodes {} and {}",
            p.speed_m_s.unwrap_or(speed),
            drive.route[k],
            drive.route[j]
        );
        Built::one(drive, vec![p], what)
    })
}

/// Interior nodes `k` (with `cum[k] >= min_s`) that have a side branch to leave by.
fn exits(ctx: &Ctx<'_>, drive: &Drive, min_s: f64) -> Vec<(usize, Vec<u32>)> {
    drive
        .sides(ctx.roads)
        .into_iter()
        .filter(|(k, s)| !s.is_empty() && drive.cum[*k] >= min_s)
        .collect()
}

fn overtaking(ctx: &mut Ctx<'_>) -> Option<Built> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let ex = exits(ctx, &drive, 6.0);
    let (k, side) = ex.get(ctx.rng.random_range(0..ex.len().max(1)))?.clone();
    let avoid = node_set(&[&drive]);
    let b = ctx.pick(&side)?;
    let want = ctx.uniform(3.0, 6.0);
    let down = ctx.walk_away(drive.route[k], b, want, &avoid);
    let x = drive.cum[k] - ctx.uniform(1.0, 2.5);
    let speed = centi(ctx.uniform(0.5, 0.7));
    let t = drive.time_at(x, ctx.sizes) + ctx.jitter();
    let start = x - speed * t;
    if start < 2.0 {
        return None;
    }
    let mut nodes = drive.route[..=k].to_vec();
    nodes.extend_from_slice(&down[1..]);
    let p = place(ctx.roads, &nodes, speed, x, t, Some(start))?;
    ctx.person_ok(std::slice::from_ref(&drive), &p).then(|| {
        let what = format!(
            "the robot catches up with a person walking at {speed:.2} m/s ahead of it, who \
             leaves at node {}",
            drive.route[k]
        );
        Built::one(drive, vec![p], what)
    })
}

fn from_behind(ctx: &mut Ctx<'_>) -> Option<Built> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let n = drive.route.len();
    let ex = exits(ctx, &drive, 0.0);
    let pairs: Vec<(usize, usize)> = (1..n - 1)
        .flat_map(|j| ex.iter().map(move |(k, _)| (j, *k)))
        .filter(|&(j, k)| j < k && drive.cum[k] - drive.cum[j] >= 7.0)
        .collect();
    let (j, k) = ctx.pick(&pairs)?;
    let avoid = node_set(&[&drive]);
    let side_k = ex.iter().find(|(kk, _)| *kk == k)?.1.clone();
    let mut nodes = match ctx.pick(&drive.sides(ctx.roads)[j - 1].1) {
        Some(a) => {
            let want = ctx.uniform(2.0, 5.0);
            ctx.walk_in(drive.route[j], a, want, &avoid)
        }
        None => vec![drive.route[j]],
    };
    let up = length(&ctx.roads.poly(&nodes));
    nodes.extend_from_slice(&drive.route[j + 1..=k]);
    let b = ctx.pick(&side_k)?;
    let want = ctx.uniform(3.0, 6.0);
    nodes.extend_from_slice(&ctx.walk_away(drive.route[k], b, want, &avoid)[1..]);
    let x_route = drive.cum[k] - ctx.uniform(0.5, 1.5);
    let speed = centi(ctx.uniform(1.5, 1.8));
    let t = drive.time_at(x_route, ctx.sizes) + ctx.uniform(-0.5, 1.5);
    // It must join the route behind the robot, not ahead of it.
    let joins = t - (x_route - drive.cum[j]) / speed;
    if joins < drive.time_at(drive.cum[j], ctx.sizes) + 0.5 {
        return None;
    }
    let p = place(
        ctx.roads,
        &nodes,
        speed,
        up + x_route - drive.cum[j],
        t,
        None,
    )?;
    ctx.person_ok(std::slice::from_ref(&drive), &p).then(|| {
        let what = format!(
            "a person at {speed:.2} m/s joins the robot's route behind it at node {} and \
             overtakes it",
            drive.route[j]
        );
        Built::one(drive, vec![p], what)
    })
}

fn group_crossing(ctx: &mut Ctx<'_>) -> Option<Built> {
    let (drive, p, k) = crossing_person(ctx, 0.8, 1.3)?;
    let size = ctx.rng.random_range(2..=4usize);
    let formation = if ctx.rng.random_bool(0.5) {
        Formation::Abreast
    } else {
        Formation::File
    };
    let spacing_m = centi(ctx.uniform(0.6, 0.8));
    let member = PersonEntry {
        group: Some("group".into()),
        ..p
    };
    let what = format!(
        "a group of {size} ({}, {spacing_m:.2} m apart) crosses the robot's route at node {}",
        if formation == Formation::Abreast {
            "abreast"
        } else {
            "in file"
        },
        drive.route[k]
    );
    let mut built = Built::one(drive, vec![member; size], what);
    built.groups.insert(
        "group".into(),
        GroupEntry {
            formation,
            spacing_m,
        },
    );
    Some(built)
}

fn standing(ctx: &mut Ctx<'_>) -> Option<Built> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let n = drive.route.len();
    let corners = drive.corners();
    let interior: Vec<usize> = (1..n - 1).collect();
    let at_corner = !corners.is_empty() && ctx.rng.random_bool(0.5);
    let k = ctx.pick(if at_corner { &corners } else { &interior })?;
    let j = drive.route[k];
    let arrive = drive.time_at(drive.cum[k], ctx.sizes);
    let speed = ctx.uniform(0.8, 1.4);
    let avoid = node_set(&[&drive]);
    let (p, how) = match ctx.rng.random_range(0..3u32) {
        0 => {
            let q = ctx.roads.pos(j);
            let p = PersonEntry {
                start: [mm(q.x), mm(q.y)],
                route: vec![j],
                speed_m_s: Some(centi(speed)),
                ..PersonEntry::default()
            };
            (p, "stands")
        }
        1 => {
            let side = drive.sides(ctx.roads)[k - 1].1.clone();
            let a = ctx.pick(&side)?;
            let want = ctx.uniform(2.0, 6.0);
            let nodes = ctx.walk_in(j, a, want, &avoid);
            let x = length(&ctx.roads.poly(&nodes));
            let t = (arrive - ctx.uniform(3.0, 8.0)).max(x / speed);
            (
                place(ctx.roads, &nodes, speed, x, t, None)?,
                "walks in and stands",
            )
        }
        _ => {
            let sides = drive.sides(ctx.roads);
            if sides[k - 1].1.is_empty() {
                return None;
            }
            let (nodes, x, kk) = crossing_path(ctx, &drive)?;
            if kk != k {
                return None;
            }
            let t = arrive - ctx.uniform(0.5, 2.5);
            let mut p = place(ctx.roads, &nodes, speed, x, t, None)?;
            p.pause_at = Some(j);
            p.pause_s = Some(centi(ctx.uniform(3.0, 8.0)));
            (p, "stops for a while")
        }
    };
    ctx.person_ok(std::slice::from_ref(&drive), &p).then(|| {
        let what = format!(
            "a person {how} on the robot's route at node {j}{}",
            if at_corner { " (a corner)" } else { "" }
        );
        Built::one(drive, vec![p], what)
    })
}

fn emerging(ctx: &mut Ctx<'_>, hidden: bool) -> Option<Built> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let (nodes, x, k) = crossing_path(ctx, &drive)?;
    let poly = ctx.roads.poly(&nodes);
    let cum = arclengths(&poly);
    let at = cum.iter().position(|&c| (c - x).abs() < 1e-9)?;
    let side_leg = if at > 0 { cum[at] - cum[at - 1] } else { 0.0 };
    let d = ctx.uniform(1.0, 2.5).min(side_leg);
    if d < 0.8 {
        return None;
    }
    let speed = ctx.uniform(0.8, 1.5);
    let t = drive.time_at(drive.cum[k], ctx.sizes) + ctx.jitter();
    let p = place(ctx.roads, &nodes, speed, x, t, Some(x - d))?;
    let delay = p.start_delay_s.unwrap_or(0.0);
    if delay < 1.5 {
        return None;
    }
    let robot_s = ((delay - drive.delay_s - ctx.sizes.lag_s) * ctx.sizes.v_nom).max(0.0);
    let robot_at = point_at(&drive.poly, robot_s).0;
    let occluded = !ctx
        .map
        .geometry
        .segment_clear(robot_at, glam::DVec2::from(p.start));
    if hidden && !occluded {
        return None;
    }
    ctx.person_ok(std::slice::from_ref(&drive), &p).then(|| {
        let what = format!(
            "a person appears {d:.1} m before node {} after {delay:.1} s{} and crosses at {:.2} m/s",
            drive.route[k],
            if occluded { ", hidden from the robot" } else { "" },
            p.speed_m_s.unwrap_or(speed)
        );
        Built::one(drive, vec![p], what)
    })
}

/// A second (or third) robot whose route passes node k of another, delayed so that both reach
/// it together, and that shares no leg with the others in the same direction (it crosses or
/// meets them head-on, never follows).
fn meeting_robot(ctx: &mut Ctx<'_>, others: &[Drive]) -> Option<Drive> {
    let o = ctx.rng.random_range(0..others.len());
    let other = &others[o];
    let k = ctx.rng.random_range(1..other.route.len() - 1);
    let j = other.route[k];
    let avoid = node_set(&others.iter().collect::<Vec<_>>());
    let nodes = ctx.drive_nodes_except(&avoid);
    for _ in 0..20 {
        let (a, b) = (ctx.pick(&nodes)?, ctx.pick(&nodes)?);
        let (Some(mut route), Some(rest)) = (
            ctx.roads.drive.path(ctx.roads, a, j),
            ctx.roads.drive.path(ctx.roads, j, b),
        ) else {
            continue;
        };
        let at = route.len() - 1;
        route.extend_from_slice(&rest[1..]);
        let unique: BTreeSet<u32> = route.iter().copied().collect();
        let mut drive = Drive::new(ctx.roads, route, 0.0);
        // Following another robot along a shared leg is not meeting it.
        let follows = others.iter().any(|d| {
            d.route
                .windows(2)
                .any(|w| drive.route.windows(2).any(|v| v == w))
        });
        if follows || unique.len() != drive.route.len() || length(&drive.poly) < MIN_ROBOT_ROUTE_M {
            continue;
        }
        let lead = other.time_at(other.cum[k], ctx.sizes) - drive.time_at(drive.cum[at], ctx.sizes)
            + ctx.jitter();
        if lead < 0.0 {
            // The new robot would be late: it cannot start early, so retry.
            continue;
        }
        drive.delay_s = centi(lead);
        return Some(drive);
    }
    None
}

fn robots_meeting(ctx: &mut Ctx<'_>) -> Option<Built> {
    let first = ctx.robot_route(&BTreeSet::new())?;
    let mut drives = vec![first];
    let robots = ctx.rng.random_range(2..=3usize);
    while drives.len() < robots {
        let d = meeting_robot(ctx, &drives)?;
        drives.push(d);
    }
    let mut people = Vec::new();
    for _ in 0..ctx.rng.random_range(0..=2usize) {
        let r = ctx.rng.random_range(0..drives.len());
        let (nodes, x, k) = crossing_path(ctx, &drives[r])?;
        let speed = ctx.uniform(0.8, 1.5);
        let t = drives[r].time_at(drives[r].cum[k], ctx.sizes) + ctx.jitter();
        let p = place(ctx.roads, &nodes, speed, x, t, None)?;
        if !ctx.person_ok(&drives, &p) {
            return None;
        }
        people.push(p);
    }
    let opposing = drives.iter().enumerate().any(|(i, a)| {
        drives[i + 1..].iter().any(|b| {
            a.route
                .windows(2)
                .any(|w| b.route.windows(2).any(|v| v[0] == w[1] && v[1] == w[0]))
        })
    });
    let what = format!(
        "{} robots whose routes {}, {} {}",
        drives.len(),
        if opposing { "run head-on" } else { "cross" },
        people.len(),
        if people.len() == 1 {
            "person"
        } else {
            "people"
        }
    );
    Some(Built {
        drives,
        people,
        groups: BTreeMap::new(),
        what,
    })
}

fn crowd(ctx: &mut Ctx<'_>) -> Option<Built> {
    let drive = ctx.robot_route(&BTreeSet::new())?;
    let count = ctx.rng.random_range(6..=12usize);
    let nodes = ctx.roads.walk.nodes();
    let mut people = Vec::new();
    for _ in 0..count * 10 {
        if people.len() == count {
            break;
        }
        let (a, b) = (ctx.pick(&nodes)?, ctx.pick(&nodes)?);
        let Some(path) = ctx.roads.walk.path(ctx.roads, a, b) else {
            continue;
        };
        let poly = ctx.roads.poly(&path);
        if length(&poly) < 5.0 {
            continue;
        }
        let Some((x, s)) = first_near(&poly, &drive.poly, 1.0, 0.1) else {
            continue;
        };
        let speed = ctx.uniform(0.5, 1.8);
        let t = drive.time_at(s, ctx.sizes) + ctx.jitter();
        if let Some(p) = place(ctx.roads, &path, speed, x, t, None)
            && ctx.person_ok(std::slice::from_ref(&drive), &p)
        {
            people.push(p);
        }
    }
    (people.len() == count).then(|| {
        let what = format!("{count} people walk through the robot's area on graph routes");
        Built::one(drive, people, what)
    })
}
