//! proxemic: a Rapier-based 2D sandbox for human-following robots that respect proxemics.
//!
//! This crate is the command line and a facade over the workspace's crates, so that one
//! dependency brings them all: the simulation core ([`proxemic_core`], re-exported at the top
//! level), frames ([`frame`]), the wgpu renderer ([`render`]) and the interactive viewer
//! ([`app`]). The command line's arguments are [`args`], so that tests parse with the binary's
//! own parser. `docs/design.md` describes how they fit together.

#![warn(missing_docs)]

pub use proxemic_core::*;
pub use proxemic_frame as frame;
pub use proxemic_render as render;
pub use proxemic_viewer as app;

pub mod args;
pub mod suite_report;
