//! The library of candidate effects: stable identifiers, the model switch or the fitted
//! structural parameters that add each one, and whether it is aerodynamic (scales with
//! the wind speed) or structural (does not).

use crate::config::{Config, ConfigError};
use serde::Serialize;

/// A candidate missing effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Effect {
    AoaDependentUnsteadyForces,
    UnsteadySelfExcitedForces,
    AerodynamicAdmittance,
    StaticCoefficientNonlinearity,
    StructuralDamping,
    StructuralFrequency,
    B1RateCorrection,
}

/// Every effect, in the order the library lists them.
pub const EFFECTS: [Effect; 7] = [
    Effect::AoaDependentUnsteadyForces,
    Effect::UnsteadySelfExcitedForces,
    Effect::AerodynamicAdmittance,
    Effect::StaticCoefficientNonlinearity,
    Effect::StructuralDamping,
    Effect::StructuralFrequency,
    Effect::B1RateCorrection,
];

const DOF: [&str; 3] = ["y", "z", "theta"];

impl Effect {
    /// Stable identifier (report.json `name`).
    pub fn name(self) -> &'static str {
        match self {
            Effect::AoaDependentUnsteadyForces => "aoa-dependent-unsteady-forces",
            Effect::UnsteadySelfExcitedForces => "unsteady-self-excited-forces",
            Effect::AerodynamicAdmittance => "aerodynamic-admittance",
            Effect::StaticCoefficientNonlinearity => "static-coefficient-nonlinearity",
            Effect::StructuralDamping => "structural-damping",
            Effect::StructuralFrequency => "structural-frequency",
            Effect::B1RateCorrection => "b1-rate-correction",
        }
    }

    /// The config switch and the value that adds the effect.
    pub fn switch(self) -> Option<(&'static str, bool)> {
        match self {
            Effect::AoaDependentUnsteadyForces => Some(("aero.rm.schedule_on_slow_angle", true)),
            Effect::UnsteadySelfExcitedForces => Some(("aero.rm.self_excited", true)),
            Effect::AerodynamicAdmittance => Some(("aero.rm.buffeting", true)),
            Effect::StaticCoefficientNonlinearity => Some(("aero.static.linearized", false)),
            Effect::B1RateCorrection => Some(("aero.qstc.b1_correction", true)),
            Effect::StructuralDamping | Effect::StructuralFrequency => None,
        }
    }

    /// Aerodynamic effects scale with the wind speed; structural ones do not.
    pub fn is_aerodynamic(self) -> bool {
        !matches!(
            self,
            Effect::StructuralDamping | Effect::StructuralFrequency
        )
    }

    /// Whether the model of `cfg` lacks the effect (a switch effect whose switch is not
    /// set; the structural parameters can always be refitted).
    pub fn is_candidate(self, cfg: &Config) -> bool {
        match self {
            Effect::AoaDependentUnsteadyForces => !cfg.aero.rm.schedule_on_slow_angle,
            Effect::UnsteadySelfExcitedForces => !cfg.aero.rm.self_excited,
            Effect::AerodynamicAdmittance => !cfg.aero.rm.buffeting,
            Effect::StaticCoefficientNonlinearity => cfg.aero.static_coefficients.linearized,
            Effect::B1RateCorrection => !cfg.aero.qstc.b1_correction,
            Effect::StructuralDamping | Effect::StructuralFrequency => true,
        }
    }

    /// Fitted parameters: config key, current value, unit.
    pub fn parameters(self, cfg: &Config) -> Vec<(String, f64, &'static str)> {
        let free: Vec<usize> = (0..3)
            .filter(|&d| !cfg.structure.restrained.as_array()[d])
            .collect();
        match self {
            Effect::StructuralDamping => free
                .iter()
                .map(|&d| {
                    (
                        format!("structure.damping_ratio.{}", DOF[d]),
                        cfg.structure.damping_ratio.as_array()[d],
                        "-",
                    )
                })
                .collect(),
            Effect::StructuralFrequency => free
                .iter()
                .map(|&d| {
                    (
                        format!("structure.frequency.{}", DOF[d]),
                        cfg.structure.frequency.as_array()[d],
                        "Hz",
                    )
                })
                .collect(),
            _ => Vec::new(),
        }
    }

    /// `cfg` with the effect added: the switch set, and the parameters (same order as
    /// [`Effect::parameters`]) at `values`, which must be admissible (a fitted set).
    pub fn apply(self, cfg: &Config, values: &[f64]) -> Config {
        self.try_apply(cfg, values)
            .expect("effect keys and fitted values are valid config")
    }

    /// [`Effect::apply`], refusing parameter values outside the configuration's admissible
    /// ranges (a trial step of a fit, e.g. a damping ratio above 1).
    pub fn try_apply(self, cfg: &Config, values: &[f64]) -> Result<Config, ConfigError> {
        let mut sets = Vec::new();
        if let Some((key, on)) = self.switch() {
            sets.push(format!("{key}={on}"));
        }
        for ((key, _, _), v) in self.parameters(cfg).iter().zip(values) {
            sets.push(format!("{key}={v:?}"));
        }
        cfg.clone().with_overrides(&sets)
    }

    /// `cfg` with the effect taken back to what `base` had.
    pub fn revert(self, cfg: &Config, base: &Config) -> Config {
        let mut sets = Vec::new();
        if let Some((key, on)) = self.switch() {
            sets.push(format!("{key}={}", !on));
        }
        for (key, v, _) in self.parameters(base) {
            sets.push(format!("{key}={v:?}"));
        }
        cfg.clone()
            .with_overrides(&sets)
            .expect("effect keys and values are valid config")
    }
}
