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
    #[error("line {line}, column {column}{}: {message}", at_suffix(at))]
    Parse {
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// The element and field the error is in (`discs[3].pos`); empty at the top level.
        at: String,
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
    #[error("{}", sim_message(.0))]
    Sim(#[from] SimError),
}

/// The core's refusal, named by the field it is about, as every refusal of a scene is.
fn sim_message(e: &SimError) -> String {
    match e {
        SimError::StepAboveCritical { .. } => format!("settings.dt: {e}"),
        e => e.to_string(),
    }
}

fn at_suffix(at: &str) -> String {
    if at.is_empty() {
        String::new()
    } else {
        format!(" ({at})")
    }
}

/// A number for a message: as Rust prints it when of moderate size, in scientific notation
/// (`1.0e300`, `1.1e-311`) when very large or small, so that a message stays one line.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 || (1e-4..1e6).contains(&a) {
        return format!("{x}");
    }
    let s = format!("{x:e}");
    match s.split_once('e') {
        Some((m, e)) if !m.contains('.') => format!("{m}.0e{e}"),
        _ => s,
    }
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
