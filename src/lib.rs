//! proxemic: a Rapier-based 2D sandbox for human-following robots that respect proxemics.
//!
//! Data flows one way (see `../shared/design.md`): a world file becomes a [`world::World`],
//! [`scene`] turns it into Rapier bodies, [`sim::Sim`] steps people, the wheel-driven robot and
//! physics at a fixed step, the [`control`] law runs every control period on an
//! [`control::Observation`], and [`metrics`] and [`record`] read the simulation after each step.

#![warn(missing_docs)]

pub mod app;
pub mod control;
pub mod experiment;
pub mod math;
pub mod metrics;
pub mod plant;
pub mod record;
pub mod render;
pub mod scene;
pub mod sim;
pub mod world;
