//! One integration-test binary for the workspace (ripgrep's and cargo's pattern).

mod cli;
mod conformance;
mod negative_fixtures;
mod registry_consistency;
