//! Support code for the workspace integration tests.
