//! Errors of scenes, collision checking and planning.

use thiserror::Error;

/// The result type of this crate.
pub type Result<T, E = TampError> = std::result::Result<T, E>;

/// A name given for one of a fixed set of choices (an algorithm, a sampler) that is none of
/// them.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {kind} `{given}`: expected {expected}")]
pub struct UnknownChoice {
    /// What was chosen (`algorithm`, `base sampler`).
    pub kind: &'static str,
    /// The name given.
    pub given: String,
    /// The names accepted, for the message.
    pub expected: &'static str,
}

/// A plan the independent replay rejected: the step and what is wrong there.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{0}")]
pub struct ReplayError(pub String);

/// A goal literal the final state of a plan cannot be tested against.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "cannot evaluate the goal literal {0}: expected (holding o), (on o s) or (near o r), or and/or/not of them"
)]
pub struct UnsupportedLiteral(pub String);

/// What went wrong.
#[derive(Debug, Error)]
pub enum TampError {
    /// A scene (or benchmark) file is malformed: the path of the bad field and why.
    #[error("{file}: {path}: {message}")]
    Scene {
        /// The file.
        file: String,
        /// The field, such as `obstacles[2].shape.half_extents`.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The robot model could not be used.
    #[error(transparent)]
    Robot(#[from] migu_robots::RobotError),
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// Why.
        message: String,
    },
    /// The task built from a scene is one the solver cannot take.
    #[error(transparent)]
    Solver(#[from] crate::solver::SolverError),
    /// A goal literal of the scene that is not one of its domain's: `goal[index]`, the
    /// column within the literal where it goes wrong, and why.
    #[error("goal[{index}]: `{literal}`{}: {message}", .column.map_or(String::new(), |c| format!(" (column {c})")))]
    Goal {
        /// Which literal of the scene's `goal`.
        index: usize,
        /// The literal as written.
        literal: String,
        /// The column within it, when the error has one.
        column: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A planning query is malformed (unknown joint, start in collision, ...).
    #[error("{0}")]
    Query(String),
    /// A problem of the published TAMP benchmark that cannot be read or planned as given.
    #[error(transparent)]
    Benchmark(#[from] crate::benchmark::BenchmarkError),
}
