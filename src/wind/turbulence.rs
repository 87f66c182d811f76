//! von Kármán turbulence (stub: replaced by the wind-module work).
use super::{WindError, WindRecord};
use crate::config::TurbulenceConfig;

pub fn generate(
    _cfg: &TurbulenceConfig,
    _mean_speed: f64,
    _duration: f64,
    _dt: f64,
) -> Result<WindRecord, WindError> {
    Err(WindError::Turbulence("not implemented yet".into()))
}
