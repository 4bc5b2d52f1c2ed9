//! Errors of the grounding front end.

use thiserror::Error;

/// The result type of this crate.
pub type Result<T, E = GroundingError> = std::result::Result<T, E>;

/// What went wrong.
#[derive(Debug, Error)]
pub enum GroundingError {
    /// An input file is malformed: the field and why.
    #[error("{file}: {path}: {message}")]
    Input {
        /// The file.
        file: String,
        /// The field.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// Why.
        message: String,
    },
    /// An output file or folder could not be written.
    #[error("{path}: cannot write: {message}")]
    Write {
        /// The path.
        path: String,
        /// Why.
        message: String,
    },
    /// The observation holds no usable pointing gesture.
    #[error("no pointing keyframe: {0}")]
    NoGesture(String),
}
