#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod ast;
pub mod check;
pub mod errors;
pub mod examples;
pub mod ground;
pub mod heuristic;
pub mod plan;
pub mod planner;
pub mod reader;
pub mod search;
pub mod sexpr;
pub mod source;
pub mod stream;
pub mod task;
pub mod validate;

pub use errors::{PddlError, Result};
pub use planner::{Solution, Statistics, solve, solve_ground};
pub use reader::{PddlFile, parse_domain, parse_file, parse_problem, parse_stream_file, read_file};
pub use search::{Algorithm, SearchConfig, SearchOutcome};
pub use task::GroundTask;
