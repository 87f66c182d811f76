//! Wind at the section: mean speed V and fluctuations u, w [m/s] as functions of time.
//!
//! Sources: steady, harmonic vertical gusts (Tables 2.6–2.7), von Kármán turbulence by the
//! spectral representation method (model-spec §7) and recorded CSV series. They add up:
//! a config with harmonics and turbulence gives their sum on top of the mean.

pub mod config;
mod error;
pub mod field;
mod harmonic;
mod record;
pub mod turbulence;

pub use error::WindError;
pub use harmonic::HarmonicGust;
pub use record::WindRecord;

pub use config::{HarmonicConfig, Interpolation, TurbulenceConfig, WindConfig};

/// Wind seen by the section at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindSample {
    /// Mean (slowly varying) wind speed V [m/s].
    pub mean_speed: f64,
    /// Along-wind fluctuation u [m/s].
    pub u: f64,
    /// Vertical fluctuation w [m/s], up positive.
    pub w: f64,
}

/// Anything that gives the wind at time t \[s\].
pub trait WindField: Send + Sync {
    fn at(&self, t: f64) -> WindSample;
}

/// Constant wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steady(pub WindSample);

impl WindField for Steady {
    fn at(&self, _t: f64) -> WindSample {
        self.0
    }
}

/// The wind of a configuration: mean speed plus harmonic gusts plus turbulence, or a
/// recorded series.
#[derive(Debug, Clone)]
pub enum Wind {
    Synthetic {
        mean_speed: f64,
        gust: HarmonicGust,
        turbulence: Option<WindRecord>,
    },
    Recorded(WindRecord),
}

impl Wind {
    /// Build the wind of `cfg` covering `duration` \[s\]; turbulence is generated at `dt` \[s\].
    pub fn from_config(cfg: &WindConfig, duration: f64, dt: f64) -> Result<Self, WindError> {
        if let Some(path) = &cfg.csv {
            return Ok(Wind::Recorded(WindRecord::from_csv(
                path,
                cfg.mean_speed,
                cfg.interpolation,
            )?));
        }
        let gust = HarmonicGust::from_config(&cfg.harmonics);
        let turbulence = match &cfg.turbulence {
            Some(t) => Some(turbulence::generate(t, cfg.mean_speed, duration, dt)?),
            None => None,
        };
        Ok(Wind::Synthetic {
            mean_speed: cfg.mean_speed,
            gust,
            turbulence,
        })
    }
}

impl WindField for Wind {
    fn at(&self, t: f64) -> WindSample {
        match self {
            Wind::Recorded(r) => r.at(t),
            Wind::Synthetic {
                mean_speed,
                gust,
                turbulence,
            } => {
                let mut s = WindSample {
                    mean_speed: *mean_speed,
                    u: 0.0,
                    w: gust.w(t),
                };
                if let Some(turb) = turbulence {
                    let f = turb.at(t);
                    s.u += f.u;
                    s.w += f.w;
                }
                s
            }
        }
    }
}
