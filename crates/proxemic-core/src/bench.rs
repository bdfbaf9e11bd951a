//! Benchmarks behind `proxemic bench`: measurements of a running
//! [`Sim`](crate::sim::Sim) that are no part of simulating it, the worlds they run
//! ([`worlds`]: `bench crowd`'s, `bench render`'s and the soak's, built in one place), and the
//! benchmark suites of `bench suite` ([`suite`]).

pub mod crowd_validation;
pub mod soak;
pub mod suite;
pub mod worlds;
