//! The wire: fixed-size `#[repr(C)]` messages that fonav's processes exchange over iceoryx2
//! shared memory, the names of the services that carry them, and the checks a receiver runs
//! before it trusts one.
//!
//! Why the messages look the way they do:
//! - **Fixed size, no pointers.** iceoryx2 hands the receiver a reference into shared memory, so
//!   a payload may hold no heap data. Every variable-length list is a fixed array plus a count
//!   (or per-slot valid flags), sized by the capacities below.
//! - **No `bool` or Rust `enum` fields.** The bytes come from another process; a `bool` holding 2
//!   or an enum with an unknown discriminant would be undefined behaviour the moment a reference
//!   to it exists. Flags and codes are therefore `u32`s that [`validate`](Tracks::validate)
//!   checks and the typed accessors decode.
//! - **Explicit padding** (`_pad` fields, always zero) so the layout is the same for every
//!   compiler and the `size_of` asserts in the tests pin it.
//! - **A stable `#[type_name]`** on each type, because iceoryx2 otherwise uses the Rust path,
//!   which differs between crates and makes `open` fail with `IncompatibleTypes`. The name carries
//!   no version: a schema change is caught by [`Header::schema`], which gives a readable error,
//!   rather than by a refused connection.
//! - **Every message starts with a [`Header`]** (tick, monotonic publish time, schema version,
//!   source) so that age and provenance are checked the same way everywhere.
//!
//! Sending never allocates: the `fill_from_*` methods write into a loaned sample in place
//! (`publisher.loan()?` gives a zeroed `Default` payload) and the `from_*` constructors build a
//! value for `send_copy`. Receiving converts into caller-owned buffers (`to_*(&mut out)`) that
//! keep their allocations from tick to tick, and refuses the message (a [`WireError`], never a
//! panic) when [`validate`](Tracks::validate) fails.

mod clock;
mod ellipses;
mod error;
mod heartbeat;
mod probmaps;
mod robot;
mod route;
pub mod services;
mod tracks;

pub use clock::monotonic_ns;
pub use ellipses::{EllipseSet, WireEllipse};
pub use error::WireError;
pub use heartbeat::{Heartbeat, ProcessKind};
pub use probmaps::{
    CropGeometry, ProbMapStackHeader, TRACK_CONSTANT_VELOCITY, TRACK_DROPPED, TRACK_MAPPED,
    TRACK_STANDING,
};
pub use robot::{
    CommandMsg, PlanMsg, RobotState, WirePose, intervention_code, intervention_from_code,
    outcome_code, outcome_from_code, solver_code, solver_from_code,
};
pub use route::{MAX_ROUTE_NODES, RouteMsg};
pub use services::ServicePrefix;
pub use tracks::{TrackSlot, Tracks};

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// Version of the wire layout. Bump it whenever any message's fields, meaning or capacities
/// change; receivers refuse messages whose [`Header::schema`] differs.
pub const SCHEMA_VERSION: u32 = 6;

/// Most people carried in one message (tracks, map stacks).
pub const MAX_PEOPLE: usize = 16;

/// Past positions carried per person, oldest first; the predictor uses the last 5 of them.
pub const HISTORY: usize = 8;

/// MPC horizon N (steps of one tick).
pub const HORIZON: usize = 20;

/// Slots of a horizon message: state 0 (now) plus N predicted steps.
pub const SLOTS: usize = HORIZON + 1;

/// Most ellipses in one horizon slot. Slot 0 holds one per person, so it must be ≥ `MAX_PEOPLE`.
pub const MAX_ELLIPSES: usize = 16;

const _: () = assert!(
    MAX_ELLIPSES >= MAX_PEOPLE,
    "slot 0 must fit one ellipse per person"
);

/// The common prefix of every message.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Header")]
pub struct Header {
    /// Tick the message belongs to (0.2 s ticks since the start of the run).
    pub tick: u64,
    /// `CLOCK_MONOTONIC` time of publication in nanoseconds (see [`monotonic_ns`]); the same
    /// clock in every process on the machine, so a receiver can compute the message's age.
    pub stamp_ns: u64,
    /// [`SCHEMA_VERSION`] of the sender.
    pub schema: u32,
    /// Who published it: see [`ProcessKind::source_id`].
    pub source: u32,
}

impl Header {
    /// A header for `tick` from `source`, stamped now with this build's schema version.
    pub fn now(tick: u64, source: u32) -> Self {
        Self::at(tick, monotonic_ns(), source)
    }

    /// A header with an explicit stamp (lockstep runs and tests, where time is simulated).
    pub const fn at(tick: u64, stamp_ns: u64, source: u32) -> Self {
        Self {
            tick,
            stamp_ns,
            schema: SCHEMA_VERSION,
            source,
        }
    }

    /// Nanoseconds between publication and `now_ns` (0 if the stamp lies in the future, which
    /// only a wrong clock can cause).
    pub fn age_ns(&self, now_ns: u64) -> u64 {
        now_ns.saturating_sub(self.stamp_ns)
    }

    /// Checks the schema version; `message` names the message in the error.
    pub fn validate(&self, message: &'static str) -> Result<(), WireError> {
        if self.schema == SCHEMA_VERSION {
            Ok(())
        } else {
            Err(WireError::SchemaMismatch {
                message,
                expected: SCHEMA_VERSION,
                found: self.schema,
            })
        }
    }
}

/// Fails with [`WireError::NonFinite`] unless every value is finite.
fn check_finite(
    message: &'static str,
    field: &'static str,
    index: usize,
    values: &[f64],
) -> Result<(), WireError> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(WireError::NonFinite {
            message,
            field,
            index,
            value,
        }),
    }
}

/// Fails with [`WireError::OverCapacity`] when `count > capacity`.
fn check_capacity(
    message: &'static str,
    what: &'static str,
    count: usize,
    capacity: usize,
) -> Result<(), WireError> {
    if count <= capacity {
        Ok(())
    } else {
        Err(WireError::OverCapacity {
            message,
            what,
            count,
            capacity,
        })
    }
}

/// Decodes a 0/1 flag, refusing anything else (see the module docs on why flags are `u32`).
fn decode_flag(
    message: &'static str,
    field: &'static str,
    index: usize,
    code: u32,
) -> Result<bool, WireError> {
    match code {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(WireError::UnknownCode {
            message,
            field,
            index,
            code,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_layout_is_stable() {
        assert_eq!(size_of::<Header>(), 24);
        assert_eq!(align_of::<Header>(), 8);
    }

    #[test]
    fn header_carries_this_schema_and_refuses_another() {
        let h = Header::at(7, 1_000, 42);
        assert_eq!(h.schema, SCHEMA_VERSION);
        assert!(h.validate("Header").is_ok());
        let old = Header { schema: 0, ..h };
        assert_eq!(
            old.validate("Tracks"),
            Err(WireError::SchemaMismatch {
                message: "Tracks",
                expected: SCHEMA_VERSION,
                found: 0
            })
        );
    }

    #[test]
    fn age_is_saturating() {
        let h = Header::at(0, 1_000, 0);
        assert_eq!(h.age_ns(1_500), 500);
        assert_eq!(h.age_ns(900), 0);
    }

    #[test]
    fn now_uses_the_monotonic_clock() {
        let a = monotonic_ns();
        let h = Header::now(3, 1);
        assert!(h.stamp_ns >= a);
        assert_eq!(h.tick, 3);
    }

    #[test]
    fn type_names_are_stable() {
        // These strings are the cross-process contract; changing one breaks `open` for peers.
        // SAFETY: `type_name` is an unsafe trait fn only because implementors must keep it
        // stable; calling it has no preconditions.
        let names = unsafe {
            [
                <Header as ZeroCopySend>::type_name(),
                <Tracks as ZeroCopySend>::type_name(),
                <ProbMapStackHeader as ZeroCopySend>::type_name(),
                <EllipseSet as ZeroCopySend>::type_name(),
                <RobotState as ZeroCopySend>::type_name(),
                <PlanMsg as ZeroCopySend>::type_name(),
                <CommandMsg as ZeroCopySend>::type_name(),
                <Heartbeat as ZeroCopySend>::type_name(),
                <RouteMsg as ZeroCopySend>::type_name(),
            ]
        };
        assert_eq!(
            names,
            [
                "fonav::wire::Header",
                "fonav::wire::Tracks",
                "fonav::wire::ProbMapStackHeader",
                "fonav::wire::EllipseSet",
                "fonav::wire::RobotState",
                "fonav::wire::Plan",
                "fonav::wire::Command",
                "fonav::wire::Heartbeat",
                "fonav::wire::Route",
            ]
        );
    }
}
