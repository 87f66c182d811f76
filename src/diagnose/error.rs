//! The one error type of the discrepancy workflow. Input problems name the file, the line
//! and the column; the CLI maps every input variant to exit code 2.

use crate::run::RunError;
use crate::section::ModelError;
use crate::simulation::SimError;
use crate::textfile::Location;
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum DiagnoseError {
    #[error("cannot read measured record {path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: missing column `{column}` (a measured record needs time,u,w and at least one response channel of {known})")]
    MissingColumn {
        path: String,
        column: String,
        known: String,
    },
    #[error("{path}: column {index} `{column}` is not a known channel (known: {known})")]
    UnknownColumn {
        path: String,
        index: usize,
        column: String,
        known: String,
    },
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// `at` names the column.
    #[error("{at}: {message}")]
    BadCell { at: Location, message: String },
    /// `at` names the column `time`.
    #[error("{at}: {time} s does not increase")]
    NonMonotonicTime { at: Location, time: f64 },
    /// `at` names the column `time`.
    #[error("{at}: sample interval {interval} s differs from the record's {nominal} s by more than 1 % (resample the record uniformly)")]
    NonUniformTime {
        at: Location,
        interval: f64,
        nominal: f64,
    },
    #[error("{path}: record too short for the statistics: {message}")]
    TooShort { path: String, message: String },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
    #[error("the model cannot be simulated: {0}")]
    Model(String),
    #[error("cannot write {path}: {message}")]
    Output { path: String, message: String },
}

/// Why a model gives no response to a record.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimulationFailure {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Build(#[from] ModelError),
    #[error(transparent)]
    Diverged(SimError),
}

impl DiagnoseError {
    /// Bad input (exit code 2) as opposed to a failure of the model or of writing.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, DiagnoseError::Model(_) | DiagnoseError::Output { .. })
    }
}
