//! Errors of the viewer and the report pages.

use thiserror::Error;

/// The result type of the viewer.
pub type Result<T, E = ViewError> = std::result::Result<T, E>;

/// Why a page could not be made.
#[derive(Debug, Error)]
pub enum ViewError {
    /// The document to view is not what the viewer reads: the field and why.
    #[error("{file}: {path}: {message}")]
    Document {
        /// The file.
        file: String,
        /// The field (a JSON path).
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The scene or the plan cannot be used.
    #[error(transparent)]
    Tamp(#[from] migu_tamp::TampError),
    /// The robot model cannot be used.
    #[error(transparent)]
    Robot(#[from] migu_robots::RobotError),
    /// The page's data could not be serialised.
    #[error("cannot serialise the page's data: {0}")]
    Serialize(#[from] serde_json::Error),
}

impl ViewError {
    /// A document field that is wrong.
    pub fn document(
        file: impl Into<String>,
        path: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        ViewError::Document {
            file: file.into(),
            path: path.into(),
            message: message.into(),
        }
    }
}
