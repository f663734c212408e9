//! Operations behind the subcommands (cargo's `ops` layer): each takes typed inputs and
//! returns typed results; the CLI only parses arguments and prints.

pub mod data;
pub mod datasets;
pub mod plugins;
