//! A whole bridge deck in the wind, in modal coordinates: the IABSE TG3.1 step 2a
//! suspension bridge (data/iabse-2a/) or any deck given as nodes, element lengths, mode
//! shapes (y, z, θ per node) and modal masses, frequencies and damping.
//!
//! - [`model`] the deck: nodes, strip lengths, modes, section, wind (read from the data
//!   package's CSV/TOML files);
//! - [`aeroelastic`] the modal projection of the section's self-excited forces (flutter
//!   derivatives, model-spec §4) and the multimode p-k solution: in-wind frequencies and
//!   damping, the flutter speed;
//! - [`buffeting`] the multimode buffeting response with spanwise coherence and Davenport's
//!   admittance on the force amplitude (model-spec §7): σ of y, z, θ·B/2 at any node;
//! - [`section_transfer`] the transfer functions of the section model a force-element FMU
//!   runs (QSTC + RMs, linearised), the alternative to the tabulated derivatives.

pub mod aeroelastic;
pub mod buffeting;
pub mod model;
pub mod section_transfer;

pub use model::BridgeModel;

use crate::textfile::Location;
use thiserror::Error;

/// Errors of the bridge layer.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BridgeError {
    #[error("{at}: {message}")]
    Data { at: Location, message: String },
    #[error("{0}")]
    BadInput(String),
    #[error(transparent)]
    Dataset(#[from] crate::dataset::DatasetError),
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    #[error(transparent)]
    Analysis(#[from] crate::analysis::AnalysisError),
    #[error("no flutter between {from} and {to} m/s (smallest damping ratio {min_damping:.4} at the top of the scan)")]
    NoFlutter {
        from: f64,
        to: f64,
        min_damping: f64,
    },
    #[error("the p-k iteration of mode {mode} at V = {speed} m/s did not converge")]
    NoConvergence { mode: usize, speed: f64 },
}

/// The BB3 (no train, 0°) flutter derivatives of the IABSE 2a deck: the built-in `bb3nt`
/// dataset, whose values are those of data/iabse-2a/flutter-derivatives-polimi-points.csv
/// (README §5 there), PCHIP in V* between points and held outside 1.3–17 (the data
/// package interpolates linearly: the two differ between points only).
pub fn bb3_derivatives() -> Result<crate::aero::derivatives::FlutterDerivatives, BridgeError> {
    let ds = crate::dataset::load("bb3nt")?;
    Ok(crate::aero::derivatives::FlutterDerivatives::new(
        &ds.flutter_derivatives,
    )?)
}
