//! Linear analysis of the assembled section: numerical linearisation of the full model
//! (structure + QSTC + slow angle + RM states) about the static equilibrium, modal
//! frequencies and damping against the wind speed, the flutter speed, an independent
//! frequency-domain (p-k / k-method) flutter solution from flutter derivatives, buffeting
//! in the frequency domain and its time-domain counterpart, and the IABSE 11a benchmark.

pub mod benchmark;
pub mod buffeting;
pub mod derivative_fd;
pub mod eigen;
pub mod flutter;
pub mod linearize;
pub mod modal;
pub mod pk;
pub mod rm_check;

pub use linearize::{linearize, LinearModel};
pub use modal::{structural_modes, Dof, Mode};

use crate::config::{Config, ConfigError};
use crate::section::{build_model, ModelError, SectionModel};
use thiserror::Error;

/// Errors of the analysis layer.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalysisError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Run(#[from] crate::run::RunError),
    #[error("bad input: {0}")]
    BadInput(String),
    #[error("no flutter between {from} and {to} m/s (smallest damping ratio {min_damping:.4} at the top of the scan)")]
    NoFlutter {
        from: f64,
        to: f64,
        min_damping: f64,
    },
    #[error("the static equilibrium is lost (torsional divergence) between {below} and {at} m/s before any flutter: {reason}")]
    Divergence { below: f64, at: f64, reason: String },
    #[error("time-domain run: {0}")]
    Simulation(String),
    #[error("no structural mode could be identified at V = {0} m/s")]
    NoModes(f64),
    #[error("the frequency-domain flutter iteration did not converge: {0}")]
    NoConvergence(String),
}

/// `cfg` at mean wind speed `v` [m/s] (a new static equilibrium).
pub fn config_at(cfg: &Config, v: f64) -> Result<Config, AnalysisError> {
    Ok(cfg
        .clone()
        .with_overrides(&[format!("wind.mean_speed={v:?}")])?)
}

/// The model of `cfg` built at mean speed `v` [m/s].
pub fn model_at(cfg: &Config, v: f64) -> Result<SectionModel, AnalysisError> {
    Ok(build_model(&config_at(cfg, v)?)?)
}
