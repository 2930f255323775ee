//! Helpers shared by the integration tests.
pub mod mat_writer;
