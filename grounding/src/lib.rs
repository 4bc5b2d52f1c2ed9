#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod baselines;
pub mod decision;
pub mod fusion;
pub mod likelihood;

pub use baselines::GestureModel;
pub use decision::{Decision, DecisionParams, Query, decide};
pub use fusion::{Belief, Candidate, Semantics, fuse};
pub use likelihood::{GestureNoise, Pointing};
