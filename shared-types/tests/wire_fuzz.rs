//! Every wire message's validation over arbitrary bytes: it never panics, the receiving
//! conversion refuses exactly what `validate` refuses, an accepted message converts to
//! consistent domain values, and a header of another schema version is always the reason given.
//!
//! Random bytes almost never carry the right schema or plausible counts, so two thirds of the
//! cases are tamed (see [`Level`]): the schema is set to this build's and counts and codes are
//! folded into their valid ranges or into small ranges around their limits, which reaches the
//! checks behind the schema check (`plausible_bytes_mostly_validate` keeps that true).

use fonav_shared_types::wire::{
    CommandMsg, EllipseSet, HISTORY, Header, Heartbeat, MAX_ELLIPSES, MAX_PEOPLE,
    ProbMapStackHeader, RobotState, SCHEMA_VERSION, SLOTS, Tracks, WireError,
};
use fonav_shared_types::{ObstacleForecast, PersonMaps, Plan, wire::PlanMsg};
use proptest::prelude::*;

/// Types for which every bit pattern is a valid value.
///
/// # Safety
/// Implement only for `#[repr(C)]` types whose fields are all `u32`, `u64` or `f64` (or arrays
/// or such structs of them): the wire messages, which have no `bool`s, enums or pointers.
unsafe trait AnyBits: Copy + Default {}
// SAFETY: each is a wire message made only of u32/u64/f64 fields (see `fonav_shared_types::wire`).
unsafe impl AnyBits for Tracks {}
// SAFETY: as above.
unsafe impl AnyBits for EllipseSet {}
// SAFETY: as above.
unsafe impl AnyBits for ProbMapStackHeader {}
// SAFETY: as above.
unsafe impl AnyBits for RobotState {}
// SAFETY: as above.
unsafe impl AnyBits for PlanMsg {}
// SAFETY: as above.
unsafe impl AnyBits for CommandMsg {}
// SAFETY: as above.
unsafe impl AnyBits for Heartbeat {}

/// A `T` whose bytes are `bytes` (exactly `size_of::<T>()` of them).
fn from_bytes<T: AnyBits>(bytes: &[u8]) -> T {
    assert_eq!(bytes.len(), size_of::<T>());
    let mut out = T::default();
    // SAFETY: `out` is a valid, writable T of `size_of::<T>()` bytes, `bytes` has that many,
    // the two do not overlap, and `AnyBits` guarantees any bit pattern is a valid T.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), (&raw mut out).cast::<u8>(), size_of::<T>());
    }
    out
}

/// How far the random bytes are folded towards a valid message.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Level {
    /// As drawn.
    Raw,
    /// This schema; counts, codes and ids in small ranges around their limits (often invalid).
    Near,
    /// This schema; counts, codes and ids valid: only the drawn floats can make it invalid.
    Plausible,
}

/// `(bytes of one T, level)`.
fn raw<T>() -> impl Strategy<Value = (Vec<u8>, Level)> {
    (
        prop::collection::vec(any::<u8>(), size_of::<T>()),
        prop::sample::select(vec![Level::Raw, Level::Near, Level::Plausible]),
    )
}

fn tame_tracks(msg: &mut Tracks, level: Level) {
    for (i, slot) in msg.people.iter_mut().enumerate() {
        if level == Level::Near {
            slot.valid %= 3;
            slot.len %= HISTORY as u32 + 2;
            slot.id %= 24;
        } else {
            slot.valid %= 2;
            slot.len = 1 + slot.len % HISTORY as u32;
            slot.id = i as u32;
        }
    }
}

fn tame_ellipses(msg: &mut EllipseSet, level: Level) {
    let spare = u32::from(level == Level::Near);
    msg.n_slots %= SLOTS as u32 + 1 + spare;
    for (k, count) in msg.counts.iter_mut().enumerate() {
        *count %= MAX_ELLIPSES as u32 + 1 + spare;
        if k >= msg.n_slots as usize && (level == Level::Plausible || *count % 4 != 0) {
            *count = 0;
        }
    }
    for e in msg.ellipses.as_flattened_mut() {
        e.semi_axes = e.semi_axes.map(|a| if a == 0.0 { 1.0 } else { a.abs() });
        e.weight = e.weight.abs();
    }
}

fn tame_stack(msg: &mut ProbMapStackHeader, level: Level) {
    msg.n_tracks %= MAX_PEOPLE as u32 + 1;
    msg.maps_per_person %= 22;
    for s in &mut msg.track_status {
        *s %= 5;
    }
    for (k, p) in msg.people.iter_mut().enumerate() {
        p.width %= 3;
        p.height %= 3;
        p.id %= 24;
        if level == Level::Plausible {
            (p.width, p.height, p.id) = (2, 3, k as u32);
            p.resolution = if p.resolution == 0.0 {
                0.1
            } else {
                p.resolution.abs()
            };
        }
    }
    if level == Level::Near {
        msg.n_people %= MAX_PEOPLE as u32 + 2;
    } else {
        msg.maps_per_person = 1 + msg.maps_per_person % 20;
        let n = msg.n_tracks as usize;
        for s in &mut msg.track_status[..n] {
            *s %= 4;
        }
        msg.n_people = msg.track_status[..n]
            .iter()
            .filter(|s| **s == fonav_shared_types::wire::TRACK_MAPPED)
            .count() as u32;
    }
}

/// Asserts two verdicts are the same, NaN values included (`NaN != NaN` under `PartialEq`).
fn same<T: std::fmt::Debug>(
    a: &Result<(), WireError>,
    b: &Result<T, WireError>,
) -> Result<(), TestCaseError> {
    let b = b.as_ref().map(|_| ()).map_err(Clone::clone);
    prop_assert_eq!(format!("{a:?}"), format!("{b:?}"));
    Ok(())
}

/// Checks what every message shares: a wrong schema is the error reported, and the error's
/// message renders.
fn check_common(
    header: &Header,
    name: &'static str,
    verdict: &Result<(), WireError>,
) -> Result<(), TestCaseError> {
    if header.schema != SCHEMA_VERSION {
        let expected = Err(WireError::SchemaMismatch {
            message: name,
            expected: SCHEMA_VERSION,
            found: header.schema,
        });
        prop_assert_eq!(verdict, &expected);
    }
    if let Err(e) = verdict {
        prop_assert!(!e.to_string().is_empty());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn tracks_from_any_bytes((bytes, level) in raw::<Tracks>()) {
        let mut msg: Tracks = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            tame_tracks(&mut msg, level);
        }
        let verdict = msg.validate();
        check_common(&msg.header, "Tracks", &verdict)?;
        let mut out = Vec::new();
        let read = msg.to_tracks(&mut out);
        same(&verdict, &read)?;
        if verdict.is_ok() {
            let usable = || msg.valid_people().filter(|s| s.is_finite());
            prop_assert_eq!(read, Ok(msg.valid_people().count() - usable().count()));
            prop_assert_eq!(out.len(), usable().count());
            for (track, slot) in out.iter().zip(usable()) {
                prop_assert_eq!(track.id, slot.id);
                prop_assert_eq!(track.history.len(), slot.len as usize);
                prop_assert!(track.history.iter().all(|p| p.is_finite()));
            }
        } else {
            prop_assert!(out.is_empty(), "untouched on error");
        }
    }

    #[test]
    fn ellipse_sets_from_any_bytes((bytes, level) in raw::<EllipseSet>()) {
        let mut msg: EllipseSet = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            tame_ellipses(&mut msg, level);
        }
        let verdict = msg.validate();
        check_common(&msg.header, "EllipseSet", &verdict)?;
        let mut out = ObstacleForecast::default();
        same(&verdict, &msg.to_forecast(&mut out))?;
        if verdict.is_ok() {
            prop_assert_eq!(out.slots.len(), msg.n_slots as usize);
            for (k, slot) in out.slots.iter().enumerate() {
                prop_assert_eq!(slot.len(), msg.counts[k] as usize);
                prop_assert!(slot.iter().all(|e| e.semi_axes.min_element() > 0.0 && e.weight >= 0.0));
            }
        }
    }

    #[test]
    fn prob_map_headers_from_any_bytes(
        (bytes, level) in raw::<ProbMapStackHeader>(),
        payload in any::<usize>(),
    ) {
        let mut msg: ProbMapStackHeader = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            tame_stack(&mut msg, level);
        }
        let verdict = msg.validate();
        check_common(&msg.header, "ProbMapStack", &verdict)?;
        let with_payload = msg.validate_with_payload(payload);
        let mut people = Vec::new();
        same(&verdict, &msg.to_people(&mut people))?;
        if verdict.is_ok() {
            prop_assert_eq!(people.len(), msg.n_tracks as usize);
            let crops: Vec<_> = msg.used_people().iter().map(|c| c.grid()).collect();
            let mapped: Vec<_> = people
                .iter()
                .filter_map(|p| match p {
                    PersonMaps::Mapped(g) => Some(*g),
                    _ => None,
                })
                .collect();
            prop_assert_eq!(mapped, crops);
            let len = msg.slice_len();
            let (h, w) = msg.map_shape();
            prop_assert_eq!(len, msg.n_people as usize * msg.maps_per_person as usize * h * w);
            prop_assert_eq!(msg.person_stride() * msg.n_people as usize, len);
            prop_assert!(msg.validate_with_payload(len).is_ok());
            prop_assert_eq!(with_payload.is_ok(), payload == len);
        } else {
            same(&with_payload, &verdict)?;
        }
    }

    #[test]
    fn robot_states_from_any_bytes((bytes, level) in raw::<RobotState>()) {
        let mut msg: RobotState = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            if level == Level::Near {
                msg.done %= 3;
            } else {
                msg.done %= 2;
            }
        }
        let verdict = msg.validate();
        check_common(&msg.header, "RobotState", &verdict)?;
        let parts = msg.to_parts();
        same(&verdict, &parts)?;
        if let Ok((pose, velocity, done)) = parts {
            prop_assert!(pose.x.is_finite() && pose.y.is_finite() && pose.theta.is_finite());
            prop_assert!(velocity.v.is_finite() && velocity.omega.is_finite());
            prop_assert_eq!(done, msg.done == 1);
        }
    }

    #[test]
    fn plans_from_any_bytes((bytes, level) in raw::<PlanMsg>()) {
        let mut msg: PlanMsg = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            if level == Level::Near {
                msg.n_states %= SLOTS as u32 + 3;
            } else {
                msg.n_states %= SLOTS as u32 + 1;
            }
        }
        let verdict = msg.validate();
        check_common(&msg.header, "Plan", &verdict)?;
        let mut out = Plan::default();
        same(&verdict, &msg.to_plan(&mut out))?;
        if verdict.is_ok() {
            prop_assert_eq!(out.states.len(), msg.n_states as usize);
            prop_assert_eq!(out.robot_id, msg.robot_id);
        }
    }

    #[test]
    fn commands_from_any_bytes((bytes, level) in raw::<CommandMsg>()) {
        let mut msg: CommandMsg = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            if level == Level::Near {
                msg.outcome %= 7;
            } else {
                msg.outcome %= 5;
            }
        }
        let verdict = msg.validate();
        check_common(&msg.header, "Command", &verdict)?;
        let parts = msg.to_parts();
        same(&verdict, &parts)?;
        if let Ok((command, _, _)) = parts {
            prop_assert_eq!((command.v, command.omega), (msg.v, msg.omega));
            prop_assert!(msg.outcome <= 4);
        }
    }

    #[test]
    fn heartbeats_from_any_bytes((bytes, level) in raw::<Heartbeat>()) {
        let mut msg: Heartbeat = from_bytes(&bytes);
        if level != Level::Raw {
            msg.header.schema = SCHEMA_VERSION;
            if level == Level::Near {
                msg.kind %= 8;
                msg.pid %= 3;
            } else {
                msg.kind = 1 + msg.kind % 6;
                msg.pid = msg.pid.max(1);
            }
        }
        let verdict = msg.validate();
        check_common(&msg.header, "Heartbeat", &verdict)?;
        let kind = msg.process_kind();
        same(&verdict, &kind)?;
        if let Ok(kind) = kind {
            prop_assert_eq!(kind.code(), msg.kind);
            prop_assert!(msg.pid > 0);
        }
    }
}

/// The plausible level must mostly give valid messages, or the fuzz tests above would only
/// ever see refusals: over 200 deterministic draws per type, at least half validate.
#[test]
fn plausible_bytes_mostly_validate() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    fn share<T: AnyBits>(
        tame: impl Fn(&mut T),
        validate: impl Fn(&T) -> Result<(), WireError>,
    ) -> f64 {
        let mut runner = TestRunner::deterministic();
        let bytes = prop::collection::vec(any::<u8>(), size_of::<T>());
        let ok = (0..200)
            .filter(|_| {
                let mut msg: T = from_bytes(&bytes.new_tree(&mut runner).unwrap().current());
                tame(&mut msg);
                validate(&msg).is_ok()
            })
            .count();
        ok as f64 / 200.0
    }
    let shares = [
        share::<Tracks>(
            |m| {
                m.header.schema = SCHEMA_VERSION;
                tame_tracks(m, Level::Plausible)
            },
            Tracks::validate,
        ),
        share::<EllipseSet>(
            |m| {
                m.header.schema = SCHEMA_VERSION;
                tame_ellipses(m, Level::Plausible)
            },
            EllipseSet::validate,
        ),
        share::<ProbMapStackHeader>(
            |m| {
                m.header.schema = SCHEMA_VERSION;
                tame_stack(m, Level::Plausible)
            },
            ProbMapStackHeader::validate,
        ),
    ];
    for s in shares {
        assert!(s >= 0.5, "{shares:?}");
    }
}
