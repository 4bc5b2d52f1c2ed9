//! Heuristics over the delete relaxation: h_add, h_max, FF with preferred operators,
//! and the landmark-count heuristic.

pub mod landmarks;
pub mod relaxed;

pub use landmarks::LandmarkGraph;
pub use relaxed::{CostType, RelaxedTask};

/// The value of a dead end.
pub const INFINITY: u32 = u32::MAX;
