//! Errors of robot loading and kinematics.

use thiserror::Error;

/// The result type of this crate.
pub type Result<T, E = RobotError> = std::result::Result<T, E>;

/// What went wrong loading or using a robot model.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum RobotError {
    /// The URDF is not valid XML or not a URDF.
    #[error("{file}: {message}")]
    Urdf {
        /// The file (or a name for text given in memory).
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The kinematic tree is malformed.
    #[error("{file}: {message}")]
    Tree {
        /// The file.
        file: String,
        /// The missing link, cycle or second root.
        message: String,
    },
    /// A mesh could not be found or read.
    #[error("{file}: link `{link}`: mesh `{mesh}`: {message}")]
    Mesh {
        /// The URDF file.
        file: String,
        /// The link whose geometry it is.
        link: String,
        /// The mesh path as written.
        mesh: String,
        /// Why it could not be used.
        message: String,
    },
    /// The robot configuration is invalid.
    #[error("{file}: {message}")]
    Config {
        /// The configuration file.
        file: String,
        /// The field and what is wrong with it.
        message: String,
    },
    /// A name that the model does not have.
    #[error("unknown {kind} `{name}`{hint}")]
    Unknown {
        /// `joint`, `link`, `group` or `robot`.
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// What is available.
        hint: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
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
    /// A data file (such as an inverse-reachability map) is malformed.
    #[error("{path}: {message}")]
    Data {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

impl RobotError {
    /// An `Unknown` error listing the available names.
    pub fn unknown<'a>(
        kind: &'static str,
        name: &str,
        available: impl Iterator<Item = &'a str>,
    ) -> Self {
        let list: Vec<&str> = available.collect();
        let hint = if list.is_empty() {
            String::new()
        } else {
            format!(" (expected one of: {})", list.join(", "))
        };
        RobotError::Unknown {
            kind,
            name: name.to_string(),
            hint,
        }
    }
}
