//! One integration-test binary for eventlab-metrics (one link step instead of several).

mod command;
mod hand_computed;
mod naive;
mod numpy_golden;
mod reference;
