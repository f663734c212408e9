//! LENS (Locational Encoding with Neuromorphic Systems; Hines, Milford & Fischer, Science
//! Robotics 2025) natively in Rust.
pub mod torch;
