//! Errors of scenes, collision checking and planning.

use thiserror::Error;

/// The result type of this crate.
pub type Result<T, E = TampError> = std::result::Result<T, E>;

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
    /// A planning query is malformed (unknown joint, start in collision, ...).
    #[error("{0}")]
    Query(String),
}
