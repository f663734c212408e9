//! Documentation-only modules.

pub mod evolution;
