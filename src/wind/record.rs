//! Recorded wind series `time,u,w[,V]`. (Stub: replaced by the wind-module work.)

use super::{WindError, WindField, WindSample};
use crate::config::Interpolation;
use std::path::Path;

/// A sampled wind series.
#[derive(Debug, Clone, PartialEq)]
pub struct WindRecord {
    pub time: Vec<f64>,
    pub mean_speed: Vec<f64>,
    pub u: Vec<f64>,
    pub w: Vec<f64>,
    pub interpolation: Interpolation,
}

impl WindRecord {
    pub fn from_csv(path: &Path, _default_mean_speed: f64, _interp: Interpolation) -> Result<Self, WindError> {
        Err(WindError::Io { path: path.display().to_string(), message: "not implemented yet".into() })
    }
}

impl WindField for WindRecord {
    fn at(&self, _t: f64) -> WindSample {
        WindSample::default()
    }
}
