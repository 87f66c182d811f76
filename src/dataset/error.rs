use thiserror::Error;

/// Errors of the dataset layer; each names the file and the field.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DatasetError {
    #[error("unknown dataset `{0}` (built-in: bb3t, bb3nt, flat-plate, flat-plate-davenport, greatbelt, or a path to a .toml)")]
    Unknown(String),
    #[error("cannot read dataset {path}: {message}")]
    Io { path: String, message: String },
    #[error("{file}:{line}: {message}")]
    Parse {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{file}:{line}: field `{field}` {reason}")]
    InvalidAt {
        file: String,
        /// 1-based; 0 when the field is not written in the file.
        line: usize,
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
