//! Errors of the end-to-end path.

use thiserror::Error;

/// The result type of the end-to-end path.
pub type Result<T, E = E2eError> = std::result::Result<T, E>;

/// What went wrong between an observation, a scene and a plan.
#[derive(Debug, Error)]
pub enum E2eError {
    /// The observation does not fit the scene: the field and why.
    #[error("{file}: {path}: {message}")]
    Contract {
        /// The observation file.
        file: String,
        /// The field.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The grounded goal cannot be a goal of the scene's domain.
    #[error("the grounded goal cannot be planned: {0}")]
    Refused(String),
    /// An input of the grounding front end is bad.
    #[error(transparent)]
    Grounding(#[from] migu_grounding::GroundingError),
    /// A scene or planning input is bad.
    #[error(transparent)]
    Tamp(#[from] migu_tamp::TampError),
    /// A task file (truth, folder) is bad or missing.
    #[error("{path}: {message}")]
    Task {
        /// The file or folder.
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
    /// The language-model endpoint failed or answered out of shape.
    #[error("language model: {0}")]
    Llm(String),
    /// A rendered observation could not be made.
    #[error("render: {0}")]
    Render(String),
}
