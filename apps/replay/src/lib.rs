//! Replay of the self-localizer over a recorded or rendered set of frames, and
//! the generator of rendered test sets.
//!
//! The set format (calibration, manifest, frames) and its loading live in
//! `frameset`, re-exported here as [`dataset`] and [`manifest`].

pub use frameset::{dataset, manifest};
pub mod calibration;
pub mod classes;
pub mod debug;
pub mod region;
pub mod report;
pub mod testset;
pub mod trial;
pub mod venue;
