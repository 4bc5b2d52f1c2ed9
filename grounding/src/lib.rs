#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod baselines;
pub mod bench;
pub mod bias;
pub mod boxes;
pub mod decision;
pub mod errors;
pub mod fusion;
pub mod generate;
pub mod goal;
pub mod images;
pub mod instruction;
pub mod keyframes;
pub mod likelihood;
pub mod observation;
pub mod pipeline;
pub mod pointing;
pub mod summary;
pub mod synthetic;

pub use baselines::GestureModel;
pub use bias::PointingBias;
pub use decision::{Decision, DecisionParams, Query, decide};
pub use errors::{GroundingError, Result};
pub use fusion::{Belief, Candidate, Semantics, fuse};
pub use goal::{GoalError, GoalRef, GroundedGoal};
pub use instruction::{Instruction, Reference, Relation, Role};
pub use likelihood::{GestureNoise, Pointing};
pub use pipeline::{Answerer, Grounding, ScriptedAnswers, ground, ground_with};
