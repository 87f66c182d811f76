//! Errors of the configuration layer. Every variant names the key, and the file and line
//! where one is known.

use crate::textfile::Location;
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{at}: {message}")]
    Parse { at: Location, message: String },
    #[error("{}invalid value {value} for key `{key}`: {reason}", file.as_ref().map(|f| format!("{f}: ")).unwrap_or_default())]
    Invalid {
        file: Option<String>,
        key: String,
        value: String,
        reason: String,
    },
    #[error("bad --set `{assignment}`: {message}")]
    Override { assignment: String, message: String },
    #[error("unknown case `{0}` (see `aerodeck cases`)")]
    UnknownCase(String),
}

impl ConfigError {
    pub(crate) fn parse(file: &str, text: &str, e: toml::de::Error) -> Self {
        ConfigError::Parse {
            at: Location::in_toml(file, text, &e),
            message: e.message().trim().to_string(),
        }
    }

    pub(crate) fn invalid(key: &str, value: f64, reason: &str) -> Self {
        ConfigError::Invalid {
            file: None,
            key: key.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Attach the file name to a validation error.
    pub(crate) fn in_file(self, origin: &str) -> Self {
        match self {
            ConfigError::Invalid {
                key, value, reason, ..
            } => ConfigError::Invalid {
                file: Some(origin.into()),
                key,
                value,
                reason,
            },
            other => other,
        }
    }
}
