//! From an instruction and a pointing gesture to a validated plan: the grounding–scene
//! contract, one run end to end, tasks with their true goals, and the four-variant
//! planning benchmark of the paper.

pub mod bench;
pub mod contract;
pub mod errors;
pub mod generate;
pub mod llm;
pub mod run;
pub mod truth;

pub use errors::{E2eError, Result};
