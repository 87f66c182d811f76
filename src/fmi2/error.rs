//! The FMI layer's errors, the fmi2Status each maps to, and the log categories.

use super::state_machine::Function;
use super::variables::Type;
use crate::batch::BatchError;
use crate::config::ConfigError;
use crate::section::ModelError;
use crate::simulation::SimError;
use thiserror::Error;

/// fmi2Status values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Log categories declared in modelDescription.xml: (name, description).
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logStatusWarning", "Warnings"),
    (
        "logStatusDiscard",
        "Discarded steps (the response diverged)",
    ),
    (
        "logStatusError",
        "Errors: illegal calls, invalid arguments, failed model set-up",
    ),
    (
        "logAll",
        "Debug messages of every call that changes the instance",
    ),
];

/// The logger: (status, category, message); the ffi layer adds the component environment
/// and the instance name.
pub type LogFn = Box<dyn Fn(Status, &str, &str)>;

/// Errors of the FMI layer; [`FmuError::status`] maps each to an fmi2Status.
#[derive(Debug, Error)]
pub enum FmuError {
    #[error("fmi2{function:?} is not allowed in state {state}")]
    IllegalCall {
        function: Function,
        state: &'static str,
    },
    #[error("argument `{0}` is a NULL pointer")]
    NullPointer(&'static str),
    #[error("unknown value reference {0}")]
    UnknownValueReference(u32),
    #[error("`{name}` is of type {actual:?}, not {requested:?}")]
    WrongType {
        name: &'static str,
        actual: Type,
        requested: Type,
    },
    #[error("`{name}` = {value}: {rule}")]
    OutOfRange {
        name: &'static str,
        value: String,
        rule: String,
    },
    #[error("`{name}` cannot be set now: {reason}")]
    NotSettable {
        name: &'static str,
        reason: &'static str,
    },
    #[error("fmi2Instantiate: {0}")]
    Instantiate(String),
    #[error("configuration: {0}")]
    Config(#[from] ConfigError),
    #[error("model: {0}")]
    Model(#[from] ModelError),
    #[error("fmi2DoStep: {0}")]
    Step(String),
    #[error("fmi2DoStep: {0}")]
    Diverged(SimError),
    /// A section or element of a strip diverged (every section kept at the last successful time).
    #[error("fmi2DoStep: {0}")]
    StripDiverged(BatchError),
    #[error("strip: {0}")]
    Batch(BatchError),
    #[error("{0} is not supported by this FMU")]
    Unsupported(&'static str),
    #[error("FMU state: {0}")]
    FmuState(String),
    #[error("string value {index} of the call contains a NUL byte, which a C string cannot carry")]
    NulInString { index: usize },
    #[error("output `{name}` = {value} is not finite: the inputs or parameters are outside what the model can represent")]
    NotFinite { name: &'static str, value: f64 },
    #[error("internal error (panic): {0}")]
    Panic(String),
}

impl FmuError {
    /// The fmi2Status an entry point returns for this error.
    pub fn status(&self) -> Status {
        match self {
            FmuError::Diverged(_) | FmuError::StripDiverged(_) => Status::Discard,
            FmuError::Panic(_) => Status::Fatal,
            _ => Status::Error,
        }
    }

    /// The log category of this error.
    pub fn category(&self) -> &'static str {
        match self.status() {
            Status::Discard => "logStatusDiscard",
            _ => "logStatusError",
        }
    }
}
