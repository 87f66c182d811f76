//! The wind settings of a run (the `[wind]` table of the run configuration, `docs/config.md`).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Wind at the section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindConfig {
    /// Mean wind speed V [m/s].
    pub mean_speed: f64,
    /// Harmonic vertical gust components w(t) = Σ a_k sin(2π f_k t + φ_k). Default none.
    #[serde(default)]
    pub harmonics: Vec<HarmonicConfig>,
    /// Turbulence generation. Default none.
    #[serde(default)]
    pub turbulence: Option<TurbulenceConfig>,
    /// Recorded wind CSV (`time,u,w[,V]`); replaces the synthetic wind. Default none.
    #[serde(default)]
    pub csv: Option<PathBuf>,
    /// How recorded samples are held between sample times. Default `linear`.
    #[serde(default)]
    pub interpolation: Interpolation,
}

/// One harmonic component of the vertical gust.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicConfig {
    /// Frequency f \[Hz\].
    pub frequency: f64,
    /// Amplitude of w [m/s] (not the generator's stroke of Tables 2.6–2.7).
    pub amplitude: f64,
    /// Phase \[deg\]. Default 0.
    #[serde(default)]
    pub phase_deg: f64,
}

/// von Kármán turbulence by the spectral representation method (model-spec §7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TurbulenceConfig {
    /// Turbulence intensity of u, I_u = σ_u/V [-]. Default 0.
    pub intensity_u: f64,
    /// Turbulence intensity of w, I_w = σ_w/V [-]. Default 0.
    pub intensity_w: f64,
    /// Integral length scale of u, L_u \[m\]. Default 20 m.
    pub length_scale_u: f64,
    /// Integral length scale of w, L_w \[m\]. Default 20 m (IABSE 11a).
    pub length_scale_w: f64,
    /// Random seed of the phases. Default 1.
    pub seed: u64,
    /// Highest frequency represented \[Hz\]. Default: half the output sample rate.
    pub max_frequency: Option<f64>,
    /// Number of frequency lines. Default 4096.
    pub frequency_lines: usize,
}

impl Default for TurbulenceConfig {
    fn default() -> Self {
        Self {
            intensity_u: 0.0,
            intensity_w: 0.0,
            length_scale_u: 20.0,
            length_scale_w: 20.0,
            seed: 1,
            max_frequency: None,
            frequency_lines: 4096,
        }
    }
}

/// Interpolation of recorded wind between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Piecewise linear.
    #[default]
    Linear,
    /// Zero-order hold: the sample at or before t (what an FMI master does by default).
    Hold,
}
