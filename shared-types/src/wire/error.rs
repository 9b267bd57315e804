//! Why a message was refused.

use thiserror::Error;

/// A message (or a name) that a receiver must refuse. Each variant names the message type and
/// the field, so the log line alone tells which process sent what.
///
/// `index` is the slot the bad value sits in (person, horizon step, pose…); it is 0 for a
/// message-level field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WireError {
    /// The sender was built with another [`SCHEMA_VERSION`](super::SCHEMA_VERSION).
    #[error("{message}: schema version {found}, but this build speaks version {expected}")]
    SchemaMismatch {
        /// Message type.
        message: &'static str,
        /// This build's version.
        expected: u32,
        /// The sender's version.
        found: u32,
    },
    /// A NaN or infinity where a real number is required.
    #[error("{message}: {field} in slot {index} is not finite ({value})")]
    NonFinite {
        /// Message type.
        message: &'static str,
        /// Field name.
        field: &'static str,
        /// Slot index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A count larger than the message's fixed capacity (on the sending side: more items than
    /// fit; on the receiving side: a corrupt count).
    #[error("{message}: {what} is {count}, but the wire holds at most {capacity}")]
    OverCapacity {
        /// Message type.
        message: &'static str,
        /// What was counted.
        what: &'static str,
        /// The count.
        count: usize,
        /// The fixed capacity.
        capacity: usize,
    },
    /// A finite value outside its allowed range (e.g. a semi-axis ≤ 0).
    #[error("{message}: {field} in slot {index} is {value}, expected {expected}")]
    OutOfRange {
        /// Message type.
        message: &'static str,
        /// Field name.
        field: &'static str,
        /// Slot index.
        index: usize,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// A flag or enumeration code this build does not know.
    #[error("{message}: {field} in slot {index} has unknown code {code}")]
    UnknownCode {
        /// Message type.
        message: &'static str,
        /// Field name.
        field: &'static str,
        /// Slot index.
        index: usize,
        /// The code received.
        code: u32,
    },
    /// The same person id in two valid slots.
    #[error("{message}: person id {id} appears in more than one slot")]
    DuplicateId {
        /// Message type.
        message: &'static str,
        /// The repeated id.
        id: u32,
    },
    /// A slice payload whose length does not match what its header describes.
    #[error("{message}: payload holds {found} values, but the header describes {expected}")]
    PayloadLength {
        /// Message type.
        message: &'static str,
        /// Length implied by the header.
        expected: usize,
        /// Length received.
        found: usize,
    },
    /// A service-name prefix that would make an invalid or ambiguous iceoryx2 service name.
    #[error("service prefix {prefix:?}: {reason}")]
    BadPrefix {
        /// The prefix given.
        prefix: String,
        /// What is wrong with it.
        reason: &'static str,
    },
}
