//! Every wire message built from valid domain values validates and converts back exactly; the
//! same message with another schema version, a count beyond its capacity or a NaN in a used
//! field is always refused, naming the message, the field and the slot. A map-stack header
//! written from what became of each track reads back as exactly that.

use fonav_shared_types::raster::Grid;
use fonav_shared_types::wire::{
    CommandMsg, CropGeometry, EllipseSet, HISTORY, Header, Heartbeat, MAX_ELLIPSES, MAX_PEOPLE,
    PlanMsg, ProbMapStackHeader, ProcessKind, RobotState, SCHEMA_VERSION, SLOTS, TRACK_MAPPED,
    Tracks, WireError,
};
use fonav_shared_types::{
    Command, Ellipse, ObstacleForecast, Outcome, PersonMaps, Plan, Pose, Track,
};
use glam::DVec2;
use proptest::prelude::*;

fn header() -> impl Strategy<Value = Header> {
    (any::<u64>(), any::<u64>(), any::<u32>()).prop_map(|(t, s, src)| Header::at(t, s, src))
}

/// Any schema version but this build's.
fn other_schema() -> impl Strategy<Value = u32> {
    any::<u32>().prop_filter("another version", |s| *s != SCHEMA_VERSION)
}

fn coord() -> impl Strategy<Value = f64> {
    -1e4..1e4f64
}

fn point() -> impl Strategy<Value = DVec2> {
    (coord(), coord()).prop_map(|(x, y)| DVec2::new(x, y))
}

fn pose() -> impl Strategy<Value = Pose> {
    (coord(), coord(), -10.0..10.0f64).prop_map(|(x, y, t)| Pose::new(x, y, t))
}

/// Up to `MAX_PEOPLE` tracks with distinct ids and 1..12 positions each.
fn tracks() -> impl Strategy<Value = Vec<Track>> {
    prop::collection::vec(prop::collection::vec(point(), 1..12), 0..=MAX_PEOPLE).prop_map(|hs| {
        hs.into_iter()
            .enumerate()
            .map(|(i, history)| Track {
                id: 7 * i as u32 + 3,
                history,
            })
            .collect()
    })
}

fn ellipse() -> impl Strategy<Value = Ellipse> {
    (
        point(),
        1e-3..10.0f64,
        1e-3..10.0f64,
        -10.0..10.0f64,
        0.0..=1.0f64,
    )
        .prop_map(|(centre, a, b, angle, weight)| Ellipse {
            centre,
            semi_axes: DVec2::new(a, b),
            angle,
            weight,
        })
}

fn forecast() -> impl Strategy<Value = ObstacleForecast> {
    prop::collection::vec(
        prop::collection::vec(ellipse(), 0..=MAX_ELLIPSES),
        0..=SLOTS,
    )
    .prop_map(|slots| ObstacleForecast { slots })
}

fn outcome() -> impl Strategy<Value = Outcome> {
    prop::sample::select(vec![
        Outcome::Solved,
        Outcome::IterationLimit,
        Outcome::DeadlineBestIterate,
        Outcome::ShiftedPlan,
        Outcome::Brake,
        Outcome::TurnInPlace,
    ])
}

/// A valid stack header: up to 16 tracks with random statuses, one crop per mapped track, all
/// of one shape.
fn stack() -> impl Strategy<Value = ProbMapStackHeader> {
    (
        header(),
        prop::collection::vec(0u32..=3, 0..=MAX_PEOPLE),
        prop::collection::vec((coord(), coord(), 0.01..1.0f64), MAX_PEOPLE),
        (1u32..=128, 1u32..=128, 1u32..=20),
    )
        .prop_map(|(header, statuses, corners, (height, width, maps))| {
            let mut h = ProbMapStackHeader {
                header,
                maps_per_person: maps,
                n_tracks: statuses.len() as u32,
                ..Default::default()
            };
            h.track_status[..statuses.len()].copy_from_slice(&statuses);
            let mapped = statuses.iter().filter(|s| **s == TRACK_MAPPED).count();
            h.n_people = mapped as u32;
            for (k, (min_x, min_y, resolution)) in corners.into_iter().take(mapped).enumerate() {
                h.people[k] = CropGeometry {
                    id: 100 + k as u32,
                    width,
                    height,
                    _pad: 0,
                    min_x,
                    min_y,
                    resolution,
                };
            }
            h
        })
}

/// Up to `MAX_PEOPLE` tracks and what became of each: any mix of the four outcomes, every
/// mapped person's crop of one shape (as the network writes them) anywhere in the world.
fn people() -> impl Strategy<Value = (usize, Vec<PersonMaps>, Vec<Track>)> {
    (
        1usize..=20,
        (1usize..=128, 1usize..=128),
        prop::collection::vec((0u32..=3, point(), 0.01..1.0f64), 0..=MAX_PEOPLE),
    )
        .prop_map(|(maps, (height, width), persons)| {
            let people = persons
                .iter()
                .map(|&(code, min, resolution)| match code {
                    0 => PersonMaps::Dropped,
                    1 => PersonMaps::Standing,
                    2 => PersonMaps::Mapped(Grid::new(min, resolution, width, height)),
                    _ => PersonMaps::ConstantVelocity,
                })
                .collect();
            let tracks = (0..persons.len() as u32)
                .map(|i| Track {
                    id: 5 * i + 2,
                    history: vec![DVec2::new(f64::from(i), 1.0)],
                })
                .collect();
            (maps, people, tracks)
        })
}

fn schema_refused(verdict: Result<(), WireError>, message: &str, found: u32) -> bool {
    matches!(verdict, Err(WireError::SchemaMismatch { message: m, expected, found: f })
        if m == message && expected == SCHEMA_VERSION && f == found)
}

fn over_capacity(verdict: Result<(), WireError>, count: u32, capacity: usize) -> bool {
    matches!(verdict, Err(WireError::OverCapacity { count: c, capacity: cap, .. })
        if c == count as usize && cap == capacity)
}

fn non_finite(verdict: Result<(), WireError>, slot: usize) -> bool {
    matches!(verdict, Err(WireError::NonFinite { index, value, .. }) if index == slot && !value.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn tracks_round_trip_and_refusals(
        h in header(), tracks in tracks(), schema in other_schema(),
        len in HISTORY as u32 + 1.., pick in any::<prop::sample::Index>(), bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    ) {
        let msg = Tracks::from_tracks(h, &tracks).unwrap();
        let mut out = Vec::new();
        prop_assert_eq!(msg.to_tracks(&mut out), Ok(0));
        let kept: Vec<Track> = tracks
            .iter()
            .map(|t| Track { id: t.id, history: t.history[t.history.len().saturating_sub(HISTORY)..].to_vec() })
            .collect();
        prop_assert_eq!(&out, &kept);

        let mut m = msg;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "Tracks", schema));
        if !tracks.is_empty() {
            let i = pick.index(tracks.len());
            let mut m = msg;
            m.people[i].len = len;
            prop_assert!(over_capacity(m.validate(), len, HISTORY));
            let mut m = msg;
            let last = m.people[i].len as usize - 1;
            m.people[i].history[last][1] = bad;
            // One person's bad position drops that person, not the message.
            prop_assert_eq!(m.validate(), Ok(()));
            let mut out = Vec::new();
            prop_assert_eq!(m.to_tracks(&mut out), Ok(1));
            prop_assert_eq!(m.non_finite_ids().collect::<Vec<_>>(), vec![tracks[i].id]);
            let others: Vec<u32> = tracks.iter().map(|t| t.id).filter(|&id| id != tracks[i].id).collect();
            prop_assert_eq!(out.iter().map(|t| t.id).collect::<Vec<_>>(), others);
        }
    }

    #[test]
    fn ellipse_sets_round_trip_and_refusals(
        h in header(), f in forecast(), schema in other_schema(),
        count in MAX_ELLIPSES as u32 + 1.., slots in SLOTS as u32 + 1..,
    ) {
        let msg = EllipseSet::from_forecast(h, &f).unwrap();
        let mut out = ObstacleForecast::default();
        prop_assert_eq!(msg.to_forecast(&mut out), Ok(()));
        prop_assert_eq!(&out, &f);

        let mut m = msg;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "EllipseSet", schema));
        let mut m = msg;
        m.n_slots = slots;
        prop_assert!(over_capacity(m.validate(), slots, SLOTS));
        let mut m = msg;
        m.counts[0] = count;
        prop_assert!(over_capacity(m.validate(), count, MAX_ELLIPSES));
        if let Some(k) = f.slots.iter().position(|s| !s.is_empty()) {
            let mut m = msg;
            m.ellipses[k][0].weight = f64::NAN;
            prop_assert!(non_finite(m.validate(), k));
            let mut m = msg;
            m.ellipses[k][0].semi_axes[0] = -0.5;
            let refused = matches!(m.validate(), Err(WireError::OutOfRange { field: "semi_axes", index, .. }) if index == k);
            prop_assert!(refused);
        }
    }

    #[test]
    fn prob_map_headers_validate_and_refuse(
        h in stack(), schema in other_schema(), people in MAX_PEOPLE as u32 + 1..,
    ) {
        prop_assert_eq!(h.validate(), Ok(()));
        let (rows, cols) = h.map_shape();
        let len = h.n_people as usize * h.maps_per_person as usize * rows * cols;
        prop_assert_eq!(h.slice_len(), len);
        prop_assert_eq!(h.validate_with_payload(len), Ok(()));
        let wrong = h.validate_with_payload(len + 1);
        let refused = matches!(wrong, Err(WireError::PayloadLength { expected, found, .. }) if expected == len && found == len + 1);
        prop_assert!(refused);

        let mut m = h;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "ProbMapStack", schema));
        let mut m = h;
        m.n_people = people;
        prop_assert!(over_capacity(m.validate(), people, MAX_PEOPLE));
        let mut m = h;
        m.n_tracks = people;
        m.n_people = 0;
        prop_assert!(over_capacity(m.validate(), people, MAX_PEOPLE));
        if h.n_people > 0 {
            let mut m = h;
            m.people[0].min_x = f64::NAN;
            prop_assert!(non_finite(m.validate(), 0));
        }
    }

    #[test]
    fn prob_map_headers_round_trip_people(
        h in header(), (maps, people, tracks) in people(), schema in other_schema(),
    ) {
        let msg = ProbMapStackHeader::from_people(h, maps, &people, &tracks).unwrap();
        let mapped: Vec<(Grid, u32)> = people
            .iter()
            .zip(&tracks)
            .filter_map(|(p, t)| match p {
                PersonMaps::Mapped(g) => Some((*g, t.id)),
                _ => None,
            })
            .collect();
        let len = mapped.first().map_or(0, |(g, _)| mapped.len() * maps * g.width * g.height);
        prop_assert_eq!(msg.validate_with_payload(len), Ok(()));
        let crops: Vec<(Grid, u32)> = msg.used_people().iter().map(|c| (c.grid(), c.id)).collect();
        prop_assert_eq!(&crops, &mapped);
        let mut out = vec![PersonMaps::Standing; 3];
        prop_assert_eq!(msg.to_people(&mut out), Ok(()));
        prop_assert_eq!(&out, &people);
        let stack = msg.map_stack(&[]);
        prop_assert_eq!(stack.maps_per_person * stack.map_len * mapped.len(), len);

        // The failure downgrade: everyone still predicted, no maps at all.
        let mut m = msg;
        m.drop_maps();
        prop_assert_eq!(m.validate_with_payload(0), Ok(()));
        prop_assert_eq!(m.to_people(&mut out), Ok(()));
        let downgraded: Vec<PersonMaps> = people.iter().map(|p| p.without_maps()).collect();
        prop_assert_eq!(&out, &downgraded);

        let mut m = msg;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.to_people(&mut out), "ProbMapStack", schema));
        if !people.is_empty() {
            let mut m = msg;
            let refused = m.fill_from_people(h, maps, &people, &tracks[1..]);
            let expected = matches!(refused, Err(WireError::OutOfRange { field: "n_tracks", .. }));
            prop_assert!(expected);
            prop_assert_eq!(m, msg);
        }
    }

    #[test]
    fn robot_states_round_trip_and_refusals(
        h in header(), id in any::<u32>(), p in pose(), v in -5.0..5.0f64, w in -5.0..5.0f64,
        done in any::<bool>(), schema in other_schema(), code in 2u32..,
    ) {
        let msg = RobotState::new(h, id, p, Command::new(v, w), done);
        prop_assert_eq!(msg.to_parts(), Ok((p, Command::new(v, w), done)));
        let mut m = msg;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "RobotState", schema));
        let mut m = msg;
        m.done = code;
        let refused = matches!(m.validate(), Err(WireError::UnknownCode { field: "done", code: c, .. }) if c == code);
        prop_assert!(refused);
        let mut m = msg;
        m.omega = f64::NAN;
        prop_assert!(non_finite(m.validate(), 0));
    }

    #[test]
    fn plans_round_trip_and_refusals(
        h in header(), id in any::<u32>(), states in prop::collection::vec(pose(), 0..=SLOTS),
        schema in other_schema(), n in SLOTS as u32 + 1..,
    ) {
        let plan = Plan { robot_id: id, states, margin_m: 0.0 };
        let msg = PlanMsg::from_plan(h, &plan).unwrap();
        let mut out = Plan::default();
        prop_assert_eq!(msg.to_plan(&mut out), Ok(()));
        prop_assert_eq!(&out, &plan);
        let mut m = msg;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "Plan", schema));
        let mut m = msg;
        m.n_states = n;
        prop_assert!(over_capacity(m.validate(), n, SLOTS));
        if let Some(last) = plan.states.len().checked_sub(1) {
            let mut m = msg;
            m.states[last].theta = f64::INFINITY;
            prop_assert!(non_finite(m.validate(), last));
        }
    }

    #[test]
    fn commands_round_trip_and_refusals(
        h in header(), id in any::<u32>(), v in -5.0..5.0f64, w in -5.0..5.0f64, o in outcome(),
        schema in other_schema(), code in 5u32..,
    ) {
        let msg = CommandMsg::new(h, id, Command::new(v, w), o);
        prop_assert_eq!(
            msg.to_parts(),
            Ok((Command::new(v, w), o, fonav_shared_types::Intervention::None))
        );
        let mut m = msg;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "Command", schema));
        let mut m = msg;
        m.outcome = code;
        let refused = matches!(m.validate(), Err(WireError::UnknownCode { field: "outcome", .. }));
        prop_assert!(refused);
        let mut m = msg;
        m.v = f64::NAN;
        prop_assert!(non_finite(m.validate(), 0));
    }

    #[test]
    fn heartbeats_round_trip_and_refusals(
        h in header(), kind in prop::sample::select(ProcessKind::ALL.to_vec()),
        counter in any::<u64>(), schema in other_schema(), code in 7u32..,
    ) {
        let beat = Heartbeat::new(h, kind, counter);
        prop_assert_eq!(beat.process_kind(), Ok(kind));
        let mut m = beat;
        m.header.schema = schema;
        prop_assert!(schema_refused(m.validate(), "Heartbeat", schema));
        let mut m = beat;
        m.kind = code;
        let refused = matches!(m.validate(), Err(WireError::UnknownCode { field: "kind", .. }));
        prop_assert!(refused);
    }
}
