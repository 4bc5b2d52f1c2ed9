//! Errors of the PDDL engine. Every input error carries file, line and column.

use thiserror::Error;

/// The result type of this crate.
pub type Result<T, E = PddlError> = std::result::Result<T, E>;

/// What went wrong while reading, checking, grounding or validating PDDL.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum PddlError {
    /// Malformed or inconsistent input, located in its file.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file (or `<memory>`).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was expected or what is inconsistent.
        message: String,
    },
    /// A feature that is valid PDDL but outside what this planner handles.
    #[error("{file}:{line}:{column}: unsupported: {message}")]
    Unsupported {
        /// The file (or `<memory>`).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Which feature.
        message: String,
    },
    /// The task grew beyond a configured size while grounding.
    #[error("grounding limit exceeded: {0}")]
    TooLarge(String),
    /// Reading a file failed.
    #[error("{path}: {message}")]
    Io {
        /// The path that could not be read.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

impl PddlError {
    /// Turns a syntax error into an `Unsupported` one at the same place.
    pub fn unsupported(self) -> Self {
        match self {
            PddlError::Syntax {
                file,
                line,
                column,
                message,
            } => PddlError::Unsupported {
                file,
                line,
                column,
                message,
            },
            other => other,
        }
    }
}
