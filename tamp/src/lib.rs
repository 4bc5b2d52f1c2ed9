#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod benchmark;
pub mod collision;
pub mod errors;
pub mod geometry;
pub mod manipulation;
pub mod mbm;
pub mod mobile;
pub mod motion;
pub mod recheck;
pub mod scene;
pub mod solver;
pub mod stream;
pub mod tabletop;
pub mod world2d;

pub use collision::{Checker, Contact};
pub use errors::{ReplayError, Result, TampError, UnknownChoice};
pub use scene::Scene;
