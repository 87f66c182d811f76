//! Run configuration: one TOML file holding the section, structure, aerodynamic model,
//! wind and run settings. Every key is documented (unit, default, source) in
//! `docs/config.md`; unknown keys are rejected with the key's path.

mod error;
mod overrides;

pub use error::ConfigError;
pub use overrides::apply_override;
// the integrator and wind settings belong to their layers; a run configuration holds them
pub use crate::integrate::IntegratorKind;
pub use crate::wind::config::{HarmonicConfig, Interpolation, TurbulenceConfig, WindConfig};

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The complete configuration of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Free-text name of the case (shown in summaries).
    #[serde(default = "default_name")]
    pub name: String,
    pub section: SectionConfig,
    pub structure: StructureConfig,
    pub aero: AeroConfig,
    pub wind: WindConfig,
    #[serde(default)]
    pub run: RunConfig,
}

fn default_name() -> String {
    "unnamed".into()
}

/// Geometry of the deck section and the air.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionConfig {
    /// Deck chord B \[m\]. Default: the dataset's chord (bb3t: 1.17 m, read from Table 2.6
    /// through V* = V/(f B)).
    #[serde(default)]
    pub chord: Option<f64>,
    /// Section length L \[m\] over which forces and masses are integrated. Default 1 m
    /// (forces per metre).
    #[serde(default = "one")]
    pub length: f64,
    /// Air density ρ [kg/m³]. Default 1.225 (ISA sea level; the thesis gives no value).
    #[serde(default = "air_density")]
    pub air_density: f64,
}

fn one() -> f64 {
    1.0
}
fn air_density() -> f64 {
    1.225
}

/// Modal parameters of the elastically suspended section (thesis Table 2.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureConfig {
    /// Mass per unit length for y and z, m [kg/m] (Table 2.5: 17.42).
    pub mass: f64,
    /// Mass moment of inertia per unit length I_θ [kg m²/m] (Table 2.5: 2.59).
    pub inertia: f64,
    /// Natural frequencies \[Hz\] of y, z, θ at V = 0.
    pub frequency: Dofs,
    /// Structural damping ratios [-] (as ratios, 0.0037 = 0.37 %) of y, z, θ.
    pub damping_ratio: Dofs,
    /// Restrained DOFs (held at zero displacement and velocity). Default: y restrained, as
    /// in the wind-tunnel model (thesis §2.4.3).
    #[serde(default = "default_restrained")]
    pub restrained: Restraints,
    /// Initial offset [m, m, rad] added to the starting position (used by free-decay cases).
    #[serde(default)]
    pub initial_offset: Dofs,
    /// Rotation of the deck at rest in still air \[deg\] (the springs' neutral position).
    /// Default 0; the BB3T tests mount the deck at 3°, where C_M = 0 (thesis §2.4.3).
    #[serde(default)]
    pub mounting_angle_deg: f64,
}

/// A value per structural degree of freedom (y, z, θ).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dofs {
    #[serde(default)]
    pub y: f64,
    #[serde(default)]
    pub z: f64,
    #[serde(default)]
    pub theta: f64,
}

impl Dofs {
    pub fn as_array(&self) -> [f64; 3] {
        [self.y, self.z, self.theta]
    }
}

/// Which DOFs are restrained.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Restraints {
    #[serde(default)]
    pub y: bool,
    #[serde(default)]
    pub z: bool,
    #[serde(default)]
    pub theta: bool,
}

impl Restraints {
    pub fn as_array(&self) -> [bool; 3] {
        [self.y, self.z, self.theta]
    }
}

fn default_restrained() -> Restraints {
    Restraints {
        y: true,
        z: false,
        theta: false,
    }
}

/// The aerodynamic model: dataset and the model switches the discrepancy workflow toggles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroConfig {
    /// Built-in dataset name (`bb3t`, `bb3nt`, `flat-plate`, `flat-plate-davenport`,
    /// `greatbelt`) or a path to a dataset TOML.
    pub dataset: String,
    /// Dataset variant (e.g. bb3t has none; reserved for future datasets). Default none.
    #[serde(default)]
    pub variant: Option<String>,
    #[serde(default)]
    pub qstc: QstcConfig,
    #[serde(default, rename = "static")]
    pub static_coefficients: StaticConfig,
    #[serde(default)]
    pub rm: RmConfig,
    /// The section linearised about the mean wind and its static equilibrium: the QSTC by
    /// its tangent at the static angle (eq. 1-43..1-45; no V_r², flow-angle or coefficient
    /// nonlinearity, dynamic pressure of the mean speed), the RMs and B1 frozen at the
    /// static angle. The model of linear buffeting theory. Default false (nonlinear).
    #[serde(default)]
    pub linearized: bool,
}

/// Switches of the quasi-steady part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QstcConfig {
    /// Include the B1 rate terms (θ̇ in the angle of attack, eq. 1-13..1-15). Default true.
    pub b1_correction: bool,
}

impl Default for QstcConfig {
    fn default() -> Self {
        Self {
            b1_correction: true,
        }
    }
}

/// Static-coefficient handling.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticConfig {
    /// Use coefficients linearised at the static angle instead of the full nonlinear
    /// curves. Default false (the full nonlinear model).
    #[serde(default)]
    pub linearized: bool,
}

/// Rheological-model (RM) switches and parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RmConfig {
    /// Include the RM correction of the self-excited forces. Default true.
    pub self_excited: bool,
    /// Include the buffeting RMs (aerodynamic admittance). Default true.
    pub buffeting: bool,
    /// Schedule the RM parameters on the slow angle of attack (false = frozen at the
    /// static angle). Default true.
    pub schedule_on_slow_angle: bool,
    /// Reduced-velocity threshold V*_LF [-] of the slow-angle low-pass filter, cut-off
    /// f_c = V/(B V*_LF). Default 20 (the BB3 derivatives are flat above V* ≈ 15–25,
    /// model-spec §5).
    pub slow_angle_vstar: f64,
    /// Identified RM parameters (file written by `aerodeck identify`). Default: identify
    /// from the dataset at start-up (cached per dataset).
    pub parameters: Option<PathBuf>,
}

impl Default for RmConfig {
    fn default() -> Self {
        Self {
            self_excited: true,
            buffeting: true,
            schedule_on_slow_angle: true,
            slow_angle_vstar: 20.0,
            parameters: None,
        }
    }
}

/// Integration and output settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Simulated duration \[s\]. Default 60 s.
    pub duration: f64,
    /// Output sample interval \[s\]. Default 0.005 s (200 Hz).
    pub dt: f64,
    /// RK4 sub-steps per output interval. Default 1.
    pub substeps: usize,
    /// Integrator. Default `rk4`.
    pub integrator: IntegratorKind,
    /// Relative tolerance of the adaptive integrator [-]. Default 1e-8.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive integrator [state units]. Default 1e-10.
    pub atol: f64,
    /// Start from the static equilibrium (Newton). Default true.
    pub start_at_equilibrium: bool,
    /// A run is declared diverging when |θ| exceeds this \[rad\]. Default 0.5 rad.
    pub divergence_angle: f64,
    /// Hold the wind over each output interval `run.dt` at its value at the interval start
    /// (zero-order hold, as an FMI master sets inputs once per communication step). With
    /// `run.dt` = the communication step H and `run.substeps` = H / internal_step, a run
    /// reproduces the AeroDeckSection FMU. Default false (the wind varies within the step).
    pub input_hold: bool,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            duration: 60.0,
            dt: 0.005,
            substeps: 1,
            integrator: IntegratorKind::default(),
            rtol: 1e-8,
            atol: 1e-10,
            start_at_equilibrium: true,
            divergence_angle: 0.5,
            input_hold: false,
        }
    }
}

impl Config {
    /// Parse a TOML text; `origin` names the file in error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let cfg: Config = toml::from_str(text).map_err(|e| ConfigError::parse(origin, text, e))?;
        cfg.validate().map_err(|e| e.in_file(origin))?;
        Ok(cfg)
    }

    /// Read and parse a TOML file. Relative paths inside it are resolved against its folder.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = crate::textfile::read(path).map_err(|message| ConfigError::Io {
            path: path.display().to_string(),
            message,
        })?;
        let mut cfg = Self::from_toml_str(&text, &path.display().to_string())?;
        let base = path.parent().unwrap_or(Path::new("."));
        cfg.resolve_paths(base);
        Ok(cfg)
    }

    fn resolve_paths(&mut self, base: &Path) {
        let fix = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        if let Some(p) = self.wind.csv.as_mut() {
            fix(p)
        }
        if let Some(p) = self.aero.rm.parameters.as_mut() {
            fix(p)
        }
        if self.aero.dataset.ends_with(".toml") {
            let mut p = PathBuf::from(&self.aero.dataset);
            fix(&mut p);
            self.aero.dataset = p.display().to_string();
        }
    }

    /// Serialise back to TOML (used by `cases --export` and the diagnose workflow).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("config is always serialisable")
    }

    /// The override error of `sets` in the user's terms: the one `--set` that fails alone.
    fn culprit(&self, sets: &[String], all: toml::de::Error) -> ConfigError {
        let base = toml::Value::try_from(self).expect("config is always serialisable");
        let (assignment, e) = sets
            .iter()
            .find_map(|s| {
                let mut value = base.clone();
                apply_override(&mut value, s).ok()?;
                value.try_into::<Config>().err().map(|e| (s.clone(), e))
            })
            .unwrap_or_else(|| (sets.join(" "), all));
        let message = e.message().trim();
        let message = match message.strip_prefix("invalid type: string ") {
            Some(rest) if rest.contains("expected f64") || rest.contains("expected u") => {
                let text = rest.split(", expected").next().unwrap_or(rest);
                format!("{text} is not a number")
            }
            _ => message.to_string(),
        };
        ConfigError::Override {
            assignment,
            message,
        }
    }

    /// Apply `key=value` overrides (the CLI's `--set`).
    pub fn with_overrides(self, sets: &[String]) -> Result<Self, ConfigError> {
        let mut value = toml::Value::try_from(&self).expect("config is always serialisable");
        for s in sets {
            apply_override(&mut value, s)?;
        }
        let cfg: Config = value
            .try_into()
            .map_err(|e: toml::de::Error| self.culprit(sets, e))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Check every physical value; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::invalid(key, v, "must be a finite number > 0"))
            }
        };
        let non_negative = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::invalid(key, v, "must be a finite number >= 0"))
            }
        };
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::invalid(key, v, "must be finite"))
            }
        };
        if let Some(b) = self.section.chord {
            positive("section.chord", b)?;
        }
        positive("section.length", self.section.length)?;
        positive("section.air_density", self.section.air_density)?;
        positive("structure.mass", self.structure.mass)?;
        positive("structure.inertia", self.structure.inertia)?;
        let restrained = self.structure.restrained.as_array();
        for (i, dof) in ["y", "z", "theta"].iter().enumerate() {
            let f = self.structure.frequency.as_array()[i];
            if !restrained[i] {
                positive(&format!("structure.frequency.{dof}"), f)?;
            } else {
                non_negative(&format!("structure.frequency.{dof}"), f)?;
            }
            let zeta = self.structure.damping_ratio.as_array()[i];
            let key = format!("structure.damping_ratio.{dof}");
            non_negative(&key, zeta)?;
            if zeta > 1.0 {
                return Err(ConfigError::invalid(
                    &key,
                    zeta,
                    "is a ratio to critical damping (0.0037 = 0.37 %) and must be <= 1; \
                     a percentage typed as a ratio?",
                ));
            }
            finite(
                &format!("structure.initial_offset.{dof}"),
                self.structure.initial_offset.as_array()[i],
            )?;
        }
        finite(
            "structure.mounting_angle_deg",
            self.structure.mounting_angle_deg,
        )?;
        if self.structure.mounting_angle_deg.abs() >= 45.0 {
            return Err(ConfigError::invalid(
                "structure.mounting_angle_deg",
                self.structure.mounting_angle_deg,
                "must be within ±45°",
            ));
        }
        non_negative("wind.mean_speed", self.wind.mean_speed)?;
        for (k, h) in self.wind.harmonics.iter().enumerate() {
            positive(&format!("wind.harmonics[{k}].frequency"), h.frequency)?;
            finite(&format!("wind.harmonics[{k}].amplitude"), h.amplitude)?;
            finite(&format!("wind.harmonics[{k}].phase_deg"), h.phase_deg)?;
        }
        if let Some(t) = &self.wind.turbulence {
            non_negative("wind.turbulence.intensity_u", t.intensity_u)?;
            non_negative("wind.turbulence.intensity_w", t.intensity_w)?;
            positive("wind.turbulence.length_scale_u", t.length_scale_u)?;
            positive("wind.turbulence.length_scale_w", t.length_scale_w)?;
            if let Some(f) = t.max_frequency {
                positive("wind.turbulence.max_frequency", f)?;
            }
            if t.frequency_lines < 2 {
                return Err(ConfigError::invalid(
                    "wind.turbulence.frequency_lines",
                    t.frequency_lines as f64,
                    "must be >= 2",
                ));
            }
        }
        positive("aero.rm.slow_angle_vstar", self.aero.rm.slow_angle_vstar)?;
        positive("run.duration", self.run.duration)?;
        positive("run.dt", self.run.dt)?;
        if self.run.dt > self.run.duration {
            return Err(ConfigError::invalid(
                "run.dt",
                self.run.dt,
                &format!(
                    "the output step in s is longer than run.duration = {} s",
                    self.run.duration
                ),
            ));
        }
        if self.run.substeps == 0 {
            return Err(ConfigError::invalid("run.substeps", 0.0, "must be >= 1"));
        }
        positive("run.rtol", self.run.rtol)?;
        positive("run.atol", self.run.atol)?;
        positive("run.divergence_angle", self.run.divergence_angle)?;
        Ok(())
    }
}
