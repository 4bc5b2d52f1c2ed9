//! Errors of the command-line program and their exit codes (see [`super::contract`]).

use super::contract::{BAD_INPUT, NO_RESULT, OUTPUT_FAILED};
use migu::e2e::E2eError;
use migu_grounding::GroundingError;
use migu_robots::RobotError;
use thiserror::Error;

/// A failure the program reports on stderr.
#[derive(Debug, Error)]
pub enum CliError {
    /// A PDDL or stream file that is malformed or inconsistent.
    #[error(transparent)]
    Pddl(#[from] migu_pddl::PddlError),
    /// A robot model, configuration or map that cannot be used (or written).
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A scene, benchmark file or planning query that cannot be used.
    #[error(transparent)]
    Tamp(#[from] migu_tamp::TampError),
    /// A TAMP task (domain, problem, streams) the solver cannot take.
    #[error(transparent)]
    Solver(#[from] migu_tamp::solver::SolverError),
    /// An observation or grounding benchmark that cannot be used (or written).
    #[error(transparent)]
    Grounding(#[from] GroundingError),
    /// An end-to-end task, observation-scene pair or render that cannot be used.
    #[error(transparent)]
    E2e(#[from] E2eError),
    /// A file or folder that cannot be read.
    #[error("{path}: {message}")]
    Read {
        /// The path.
        path: String,
        /// Why.
        message: String,
    },
    /// An input whose content is wrong: the file (or flag) and what was expected.
    #[error("{path}: {message}")]
    Invalid {
        /// The file, or the flag, such as `--goal`.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Writing an output failed.
    #[error("{path}: cannot write: {message}")]
    Output {
        /// The file that could not be written.
        path: String,
        /// Why.
        message: String,
    },
    /// A result could not be serialised as JSON.
    #[error("cannot serialise the output as JSON: {0}")]
    Serialize(#[from] serde_json::Error),
    /// The worker threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
}

impl CliError {
    /// A file or folder that could not be read.
    pub fn read(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        CliError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    /// An input (a file, or a flag's value) whose content is wrong.
    pub fn invalid(path: impl std::fmt::Display, message: impl std::fmt::Display) -> Self {
        CliError::Invalid {
            path: path.to_string(),
            message: message.to_string(),
        }
    }

    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Output { .. }
            | CliError::Serialize(_)
            | CliError::Robot(RobotError::Write { .. })
            | CliError::Grounding(GroundingError::Write { .. })
            | CliError::E2e(E2eError::Write { .. })
            | CliError::E2e(E2eError::Grounding(GroundingError::Write { .. })) => OUTPUT_FAILED,
            CliError::Threads(_) => NO_RESULT,
            _ => BAD_INPUT,
        }
    }
}
