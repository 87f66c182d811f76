//! Mono-, bi- and tri-harmonic vertical gusts of the active turbulence generator
//! (thesis Tables 2.6–2.7): w(t) = Σ a_k sin(2π f_k t + φ_k).

use super::HarmonicConfig;

/// One component: amplitude [m/s], frequency [Hz], phase [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicComponent {
    pub amplitude: f64,
    pub frequency: f64,
    pub phase: f64,
}

/// A sum of harmonic components of w.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HarmonicGust {
    pub components: Vec<HarmonicComponent>,
}

impl HarmonicGust {
    pub fn from_config(cfg: &[HarmonicConfig]) -> Self {
        let components = cfg
            .iter()
            .map(|h| HarmonicComponent {
                amplitude: h.amplitude,
                frequency: h.frequency,
                phase: h.phase_deg.to_radians(),
            })
            .collect();
        Self { components }
    }

    /// Vertical gust w(t) [m/s].
    pub fn w(&self, t: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * (std::f64::consts::TAU * c.frequency * t + c.phase).sin())
            .sum()
    }
}
