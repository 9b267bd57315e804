//! `Heartbeat`: each process's "still alive" message for the supervisor, and the process kinds
//! that also make up a header's source id.

use super::{Header, WireError};
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

const MESSAGE: &str = "Heartbeat";

/// The kinds of fonav process. The codes are part of the schema: append, never renumber
/// (0 is kept free so that a zeroed message is recognisably invalid).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ProcessKind {
    /// The simulated world (or the tracker on a real robot).
    World,
    /// The probability-map predictor.
    Predictor,
    /// The ellipse grouper.
    Grouper,
    /// One robot's MPC.
    Mpc,
    /// The supervisor.
    Supervisor,
    /// A CLI tool or a test.
    Tool,
    /// A link between robot hosts (`fonav-link`).
    Link,
}

impl ProcessKind {
    /// All kinds, in code order.
    pub const ALL: [Self; 7] = [
        Self::World,
        Self::Predictor,
        Self::Grouper,
        Self::Mpc,
        Self::Supervisor,
        Self::Tool,
        Self::Link,
    ];

    /// The wire code (1-based).
    pub const fn code(self) -> u32 {
        match self {
            Self::World => 1,
            Self::Predictor => 2,
            Self::Grouper => 3,
            Self::Mpc => 4,
            Self::Supervisor => 5,
            Self::Tool => 6,
            Self::Link => 7,
        }
    }

    /// The kind of a wire code, or `None` for a code this build does not know.
    pub const fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            1 => Self::World,
            2 => Self::Predictor,
            3 => Self::Grouper,
            4 => Self::Mpc,
            5 => Self::Supervisor,
            6 => Self::Tool,
            7 => Self::Link,
            _ => return None,
        })
    }

    /// The [`Header::source`] of instance `instance` of this kind (e.g. the robot id for an
    /// MPC): kind code in the upper 16 bits, instance in the lower 16.
    pub const fn source_id(self, instance: u16) -> u32 {
        (self.code() << 16) | instance as u32
    }

    /// Splits a source id back into kind and instance (`None` for an unknown kind).
    pub const fn split_source_id(source: u32) -> Option<(Self, u16)> {
        match Self::from_code(source >> 16) {
            Some(kind) => Some((kind, (source & 0xffff) as u16)),
            None => None,
        }
    }
}

/// A liveness beat (every process → supervisor), once per tick or faster.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Heartbeat")]
pub struct Heartbeat {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// [`ProcessKind::code`] of the sender.
    pub kind: u32,
    /// The sender's OS process id, so the supervisor can match a beat to a child it started.
    pub pid: u32,
    /// Increments by one per beat; a jump means missed beats, a reset means a restart.
    pub counter: u64,
}

impl Heartbeat {
    /// A beat from this process.
    pub fn new(header: Header, kind: ProcessKind, counter: u64) -> Self {
        Self {
            header,
            kind: kind.code(),
            pid: std::process::id(),
            counter,
        }
    }

    /// Checks schema, the kind code and a non-zero pid.
    pub fn validate(&self) -> Result<(), WireError> {
        self.process_kind().map(|_| ())
    }

    /// Validates, then returns the sender's kind.
    pub fn process_kind(&self) -> Result<ProcessKind, WireError> {
        self.header.validate(MESSAGE)?;
        if self.pid == 0 {
            return Err(WireError::OutOfRange {
                message: MESSAGE,
                field: "pid",
                index: 0,
                value: 0.0,
                expected: "a process id > 0",
            });
        }
        ProcessKind::from_code(self.kind).ok_or(WireError::UnknownCode {
            message: MESSAGE,
            field: "kind",
            index: 0,
            code: self.kind,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_stable() {
        // Header 24 + 2 u32 + u64.
        assert_eq!(size_of::<Heartbeat>(), 40);
        assert_eq!(align_of::<Heartbeat>(), 8);
    }

    #[test]
    fn codes_round_trip() {
        for (i, kind) in ProcessKind::ALL.into_iter().enumerate() {
            assert_eq!(kind.code(), i as u32 + 1);
            assert_eq!(ProcessKind::from_code(kind.code()), Some(kind));
        }
        assert_eq!(ProcessKind::from_code(0), None);
        assert_eq!(ProcessKind::from_code(8), None);
    }

    #[test]
    fn source_ids_pack_kind_and_instance() {
        let id = ProcessKind::Mpc.source_id(3);
        assert_eq!(id, 0x0004_0003);
        assert_eq!(
            ProcessKind::split_source_id(id),
            Some((ProcessKind::Mpc, 3))
        );
        assert_eq!(ProcessKind::split_source_id(0x0009_0001), None);
    }

    #[test]
    fn beat_round_trip_and_refusals() {
        let src = ProcessKind::Grouper.source_id(0);
        let beat = Heartbeat::new(Header::at(9, 0, src), ProcessKind::Grouper, 17);
        assert_eq!(beat.pid, std::process::id());
        assert_eq!(beat.process_kind(), Ok(ProcessKind::Grouper));

        let mut bad = beat;
        bad.kind = 0;
        assert!(matches!(
            bad.validate(),
            Err(WireError::UnknownCode { code: 0, .. })
        ));
        let mut bad = beat;
        bad.pid = 0;
        assert!(matches!(bad.validate(), Err(WireError::OutOfRange { .. })));
        let mut bad = beat;
        bad.header.schema = super::super::SCHEMA_VERSION + 1;
        assert!(matches!(
            bad.validate(),
            Err(WireError::SchemaMismatch { .. })
        ));
    }
}
