//! Errors of the configuration layer. Every variant names the key, and the file and line
//! where one is known.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{file}:{line}: {message}")]
    Parse {
        file: String,
        line: usize,
        message: String,
    },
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
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
            .unwrap_or(0);
        ConfigError::Parse {
            file: file.into(),
            line,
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
