//! The RM parameter file (TOML): per transfer-function term, per mean angle, the list of
//! elements with their order and mechanical parameters (k1, r1, k2, r2, m). Written by
//! `aerodeck identify`, read back through the config key `aero.rm.parameters`.

use super::element::{Element, Order};
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// A parameter file that cannot be used.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("RM parameters: {0}")]
pub struct ParameterError(pub String);

/// Force component of a term (row of the transfer matrices).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ForceComponent {
    /// F_y (drag direction), referred to ½ρV²BL.
    Y,
    /// F_z (lift), referred to ½ρV²BL.
    Z,
    /// F_θ (moment), referred to ½ρV²B²L.
    Theta,
}

impl ForceComponent {
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Input of a term (column): the RM inputs ψ = [−ẏ/V, −ż/V, θ, u/V, w/V], named by the
/// quantity they come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InputComponent {
    /// −ẏ/V
    Y,
    /// −ż/V
    Z,
    /// θ
    Theta,
    /// u/V
    U,
    /// w/V
    W,
}

impl InputComponent {
    /// Index in ψ.
    pub fn index(self) -> usize {
        self as usize
    }
    /// A turbulence input (buffeting term): its derivative is not available, so its elements
    /// must have no ψ' feed-through.
    pub fn is_turbulence(self) -> bool {
        matches!(self, InputComponent::U | InputComponent::W)
    }

    /// Whether elements on this input may have a ψ' feed-through d1. Only θ may: its rate θ̇
    /// is a state. For −ẏ/V and −ż/V, ψ' is an acceleration: a feed-through would be an
    /// aerodynamic added mass, an algebraic loop through the accelerations that a light
    /// section model cannot afford (with the reconstructed BB3T h4* it made M_s − M_a
    /// nearly singular) and that a force element coupled to another tool cannot evaluate
    /// (accelerations are not its inputs). For u/V, w/V the wind's derivative is unknown.
    pub fn allows_rate_feedthrough(self) -> bool {
        matches!(self, InputComponent::Theta)
    }
}

/// Elements of one term at one mean angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AngleParameters {
    /// Mean angle of attack [deg] of the transfer function that was fitted.
    pub angle_deg: f64,
    /// Fit error of eq. 4-34 normalised by the mean modulus of the full transfer function
    /// [-] (informative; not used by the model).
    #[serde(default)]
    pub fit_error: Option<f64>,
    /// Elements in parallel (empty: QSTC alone is good enough for this term).
    #[serde(default)]
    pub elements: Vec<Element>,
}

/// One transfer-function term: force × input, tabulated against the mean angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermParameters {
    pub force: ForceComponent,
    pub input: InputComponent,
    /// Strictly increasing angles, every one with the same element orders in the same
    /// sequence (parameters are interpolated element by element).
    #[serde(rename = "angle")]
    pub angles: Vec<AngleParameters>,
}

impl TermParameters {
    /// Orders of the elements (the same at every angle once validated).
    pub fn orders(&self) -> Vec<Order> {
        self.angles
            .first()
            .map(|a| a.elements.iter().map(|e| e.order).collect())
            .unwrap_or_default()
    }

    fn validate(&self) -> Result<(), ParameterError> {
        let name = format!("term {:?}/{:?}", self.force, self.input);
        let err = |m: String| Err(ParameterError(format!("{name}: {m}")));
        if self.angles.is_empty() {
            return err("no angle".into());
        }
        if !self
            .angles
            .windows(2)
            .all(|w| w[0].angle_deg < w[1].angle_deg)
        {
            return err("angles must be strictly increasing".into());
        }
        let orders = self.orders();
        for a in &self.angles {
            if a.elements.iter().map(|e| e.order).collect::<Vec<_>>() != orders {
                return err(format!(
                    "element orders at {}° differ from those at the first angle",
                    a.angle_deg
                ));
            }
            for e in &a.elements {
                let r = e
                    .realisation()
                    .map_err(|m| ParameterError(format!("{name} at {}°: {m}", a.angle_deg)))?;
                if !self.input.allows_rate_feedthrough() && r.rate_gain.abs() > RATE_GAIN_ROUND_OFF
                {
                    return err(format!(
                        "element at {}° has a ψ' feed-through d1 = {} on an input that allows none",
                        a.angle_deg, r.rate_gain
                    ));
                }
            }
        }
        Ok(())
    }
}

/// All identified RM parameters of a section.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RmParameters {
    /// Where the parameters come from (dataset, fit settings).
    #[serde(default)]
    pub source: String,
    /// Terms with elements; a term not listed has none.
    #[serde(default, rename = "term")]
    pub terms: Vec<TermParameters>,
}

impl RmParameters {
    /// Every term usable: strictly increasing angles, the same orders at every angle,
    /// stable elements, no ψ' feed-through on buffeting terms, no term twice.
    pub fn validate(&self) -> Result<(), ParameterError> {
        for (i, t) in self.terms.iter().enumerate() {
            t.validate()?;
            if self.terms[..i]
                .iter()
                .any(|o| o.force == t.force && o.input == t.input)
            {
                return Err(ParameterError(format!(
                    "term {:?}/{:?} given twice",
                    t.force, t.input
                )));
            }
        }
        Ok(())
    }

    pub fn from_toml(text: &str) -> Result<Self, ParameterError> {
        let p: Self = toml::from_str(text).map_err(|e| ParameterError(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    pub fn to_toml(&self) -> Result<String, ParameterError> {
        toml::to_string(self).map_err(|e| ParameterError(e.to_string()))
    }

    pub fn load(path: &Path) -> Result<Self, ParameterError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ParameterError(format!("{}: {e}", path.display())))?;
        Self::from_toml(&text).map_err(|e| ParameterError(format!("{}: {}", path.display(), e.0)))
    }

    pub fn save(&self, path: &Path) -> Result<(), ParameterError> {
        std::fs::write(path, self.to_toml()?)
            .map_err(|e| ParameterError(format!("{}: {e}", path.display())))
    }
}

/// Largest |d1| [-] of an element on an input without feed-through taken as round-off of the mechanical-parameter
/// conversion (the identification fixes d1 = 0 for turbulence terms; going through
/// (k1, r1, k2, r2, m) and back leaves ~1e-17). The bank then uses d1 = 0 exactly.
pub const RATE_GAIN_ROUND_OFF: f64 = 1e-12;

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"
source = "hand-written"
[[term]]
force = "z"
input = "theta"
[[term.angle]]
angle_deg = -2.0
elements = [{ order = 1, k1 = 0.3, r1 = 0.5, r2 = 1.0 }]
[[term.angle]]
angle_deg = 3.0
fit_error = 0.01
elements = [{ order = 1, k1 = 0.4, r1 = 0.6, r2 = 1.1 }]
"#;

    #[test]
    fn round_trip_through_toml() {
        let p = RmParameters::from_toml(SAMPLE).unwrap();
        assert_eq!(p.terms[0].orders(), vec![Order::One]);
        assert_eq!(RmParameters::from_toml(&p.to_toml().unwrap()).unwrap(), p);
    }

    #[test]
    fn inconsistent_files_are_refused() {
        let swapped = SAMPLE.replace("angle_deg = 3.0", "angle_deg = -3.0");
        assert!(RmParameters::from_toml(&swapped)
            .unwrap_err()
            .0
            .contains("increasing"));
        let other_order = SAMPLE.replacen("order = 1, k1 = 0.4", "order = 0, k1 = 0.4", 1);
        assert!(RmParameters::from_toml(&other_order)
            .unwrap_err()
            .0
            .contains("orders"));
        let unstable = SAMPLE.replace("r2 = 1.1", "r2 = -1.1");
        assert!(RmParameters::from_toml(&unstable)
            .unwrap_err()
            .0
            .contains("unstable"));
        let buffeting = SAMPLE.replace("input = \"theta\"", "input = \"w\"");
        assert!(RmParameters::from_toml(&buffeting)
            .unwrap_err()
            .0
            .contains("feed-through"));
    }
}
