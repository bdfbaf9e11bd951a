//! Benchmarks behind `proxemic bench`: measurements of a running
//! [`Sim`](crate::sim::Sim) that are no part of simulating it.

pub mod crowd_validation;
pub mod soak;
