use crate::textfile::Location;
use thiserror::Error;

/// Errors of the wind layer: CSV problems name the file, line and column.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WindError {
    #[error("cannot read wind file {path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: missing column `{column}` (header must name time,u,w and optionally V)")]
    MissingColumn { path: String, column: String },
    /// `at` names the column.
    #[error("{at}: {message}")]
    BadCell { at: Location, message: String },
    #[error("{at}: time {time} s does not increase")]
    NonMonotonicTime { at: Location, time: f64 },
    #[error(transparent)]
    Table(crate::table::TableError),
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
    #[error("turbulence: {0}")]
    Turbulence(String),
}
