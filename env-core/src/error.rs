//! The one error type of the core: every failure a user can cause names what was wrong.

use std::path::PathBuf;

/// Everything that can go wrong in `env-core` because of its input.
///
/// Internal invariants are not errors: they are `debug_assert!`s.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CoreError {
    /// A configuration value is out of range or inconsistent.
    #[error("{field}: {reason}")]
    Config {
        /// The dotted TOML path, e.g. `leg.l2_m`.
        field: String,
        /// What is allowed and what was given.
        reason: String,
    },

    /// A TOML document could not be parsed (syntax, wrong type, unknown key).
    #[error("{source_name}: {message}")]
    Parse {
        /// The file (or other source) the document came from.
        source_name: String,
        /// The parser's message, with line and column.
        message: String,
    },

    /// An error in the values of a named file.
    #[error("{source_name}: {error}")]
    File {
        /// The file the values came from.
        source_name: String,
        /// What was wrong with them.
        error: Box<CoreError>,
    },

    /// An override named a key that is not in the configuration (or more than one).
    #[error("{key:?} {reason}; valid keys: {}", valid.join(", "))]
    UnknownKey {
        /// The key as given.
        key: String,
        /// Why it could not be used.
        reason: String,
        /// Every valid key, as full dotted paths.
        valid: Vec<String>,
    },

    /// An action batch was rejected before anything was stepped.
    #[error("action: {0}")]
    Action(String),

    /// A Rust panic inside one environment's step or reset, caught at that
    /// environment: it has been reset; the other environments are unaffected.
    #[error(
        "environment {env}: the simulation panicked ({message}); that environment was reset \
         to a new episode, the others took the step as usual"
    )]
    Panic {
        /// Index of the environment in its vector env.
        env: usize,
        /// The panic's message.
        message: String,
    },

    /// A saved state ([`crate::env::Env::snapshot`]) was refused before anything
    /// changed: the environment is as it was.
    #[error("{detail}")]
    State {
        /// What was wrong with it.
        problem: StateProblem,
        /// The message: what the state says against what this environment is.
        detail: String,
    },

    /// A configuration file could not be read.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

impl CoreError {
    /// The dotted config field at fault, if the error is about one.
    pub fn field(&self) -> Option<&str> {
        match self {
            CoreError::Config { field, .. } => Some(field),
            CoreError::File { error, .. } => error.field(),
            _ => None,
        }
    }

    /// This error, said to be about the values of `source_name`.
    pub fn in_file(self, source_name: &str) -> Self {
        CoreError::File {
            source_name: source_name.to_owned(),
            error: Box::new(self),
        }
    }

    /// Shorthand for [`CoreError::Config`].
    pub fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        CoreError::Config {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Why a saved state was refused ([`CoreError::State`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateProblem {
    /// Fewer bytes than its header says (or than a header takes).
    Truncated,
    /// The bytes do not start as a state does.
    NotAState,
    /// Written in another format version of the state.
    FormatVersion,
    /// Written by another version of the package (whose physics may differ).
    PackageVersion,
    /// The checksum does not match the bytes, the payload does not decode, or it
    /// does not fit this environment.
    Corrupted,
    /// Saved under another configuration (robot or task).
    Config,
    /// A vector env's request named an environment it does not have, named one
    /// twice, or gave a number of states other than of indices.
    Indices,
}

/// `Result` with [`CoreError`].
pub type Result<T, E = CoreError> = std::result::Result<T, E>;
