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

/// Parse a speed range `A:STEP:B` [m/s] into the speeds A, A+STEP, …, ≤ B.
pub fn parse_speeds(spec: &str) -> Result<Vec<f64>, AnalysisError> {
    let bad = |why: &str| {
        AnalysisError::BadInput(format!(
            "speed range `{spec}`: {why} (expected A:STEP:B in m/s, e.g. 0:0.5:20)"
        ))
    };
    let parts: Vec<f64> = spec
        .split(':')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("`{p}` is not a number")))
        })
        .collect::<Result<_, _>>()?;
    let [a, step, b] = parts[..] else {
        return Err(bad("three fields needed"));
    };
    if !(a.is_finite() && b.is_finite() && step.is_finite()) || a < 0.0 || step <= 0.0 || b < a {
        return Err(bad("need 0 <= A <= B and STEP > 0"));
    }
    let n = ((b - a) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        return Err(bad("more than 100000 speeds"));
    }
    Ok((0..=n).map(|k| a + k as f64 * step).collect())
}
