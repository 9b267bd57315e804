//! fonav's cross-crate tests live in `tests/tests/`; they wire their episodes with
//! `fonav-harness`, as the command line does.

#![deny(missing_docs)]
