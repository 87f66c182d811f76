use crate::textfile::Location;
use thiserror::Error;

/// Errors of the dataset layer; each names the file and the field.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DatasetError {
    #[error("unknown dataset `{0}` (built-in: bb3t, bb3nt, flat-plate, flat-plate-davenport, greatbelt, or a path to a .toml)")]
    Unknown(String),
    #[error("cannot read dataset {path}: {message}")]
    Io { path: String, message: String },
    #[error("{at}: {message}")]
    Parse { at: Location, message: String },
    /// `at.line` is 0 when the field is not written in the file.
    #[error("{at}: field `{field}` {reason}")]
    InvalidAt {
        at: Location,
        field: String,
        reason: String,
    },
    #[error("{file}: field `{field}` {reason}")]
    Invalid {
        file: String,
        field: String,
        reason: String,
    },
}
