//! Errors of scene input, each with the place it comes from.

use crate::sim::SimError;
use thiserror::Error;

/// What can be wrong with a scene.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SceneError {
    /// The file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// File path.
        path: String,
        /// The system's message.
        message: String,
    },
    /// Malformed JSON, an unknown field or wall type, a wrong type.
    #[error("line {line}, column {column}: {message}")]
    Parse {
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A value that parses but makes no sense; `at` names the element and field.
    #[error("{at}: {message}")]
    Invalid {
        /// Element and field, e.g. `discs[3].radius`.
        at: String,
        /// What is wrong.
        message: String,
    },
    /// The core refused the scene (a time step above the critical one).
    #[error("{0}")]
    Sim(#[from] SimError),
}

impl SceneError {
    /// An invalid value at `at`.
    pub fn invalid(at: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid {
            at: at.into(),
            message: message.into(),
        }
    }
}
