//! The pictures' typeface, shared with the benches (`fonav_harness::fonts`).

pub(crate) use fonav_harness::fonts::{SANS, register};
