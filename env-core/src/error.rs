//! The one error type of the core: every failure a user can cause names what was wrong.

use std::path::PathBuf;

/// Everything that can go wrong in `env-core` because of its input.
///
/// Internal invariants are not errors: they are `debug_assert!`s.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CoreError {
    /// A configuration value is out of range or inconsistent.
    ///
    /// `field` is the dotted TOML path (`leg.l2_m`), `reason` says what is
    /// allowed and what was given.
    #[error("{field}: {reason}")]
    Config { field: String, reason: String },

    /// A TOML document could not be parsed (syntax, wrong type, unknown key).
    #[error("{source_name}: {message}")]
    Parse {
        source_name: String,
        message: String,
    },

    /// An action batch was rejected before anything was stepped.
    #[error("action: {0}")]
    Action(String),

    /// A configuration file could not be read.
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
}

impl CoreError {
    /// Shorthand for [`CoreError::Config`].
    pub fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        CoreError::Config {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// `Result` with [`CoreError`].
pub type Result<T, E = CoreError> = std::result::Result<T, E>;
