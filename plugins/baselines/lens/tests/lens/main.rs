//! Integration tests of the LENS crate (one test binary; see the modules).

mod support;

mod cache;
mod determinism;
mod plugin;
mod recall;
mod training;
mod upstream_weights;
