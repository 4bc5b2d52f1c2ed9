//! Errors of the command-line program and their exit codes.

use thiserror::Error;

/// A failure the program reports on stderr.
#[derive(Debug, Error)]
pub enum CliError {
    /// Bad input: a file that is malformed or inconsistent (exit 2).
    #[error(transparent)]
    Pddl(#[from] migu_pddl::PddlError),
    /// A robot model or configuration that cannot be used (exit 2).
    #[error(transparent)]
    Robot(#[from] migu_robots::RobotError),
    /// A scene or planning input that cannot be used (exit 2).
    #[error(transparent)]
    Tamp(#[from] migu_tamp::TampError),
    /// Bad input not tied to a PDDL file (exit 2).
    #[error("{0}")]
    Input(String),
    /// Writing an output failed (exit 2).
    #[error("{path}: {message}")]
    Output {
        /// The file that could not be written.
        path: String,
        /// Why.
        message: String,
    },
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        2
    }
}
