//! The RM parameter file (TOML): per transfer-function term, per mean angle, the list of
//! elements with their order and mechanical parameters (k1, r1, k2, r2, m). Written by
//! `aerodeck identify`, read back through the config key `aero.rm.parameters`.

use super::element::{Element, ElementError, Order};
use crate::textfile::Location;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// RM parameters that cannot be used; `term` names a term as `Z/Theta` (force/input).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ParameterError {
    #[error("RM parameters: term {term}: no angle")]
    NoAngle { term: String },
    #[error("RM parameters: term {term}: angles must be strictly increasing")]
    AnglesNotIncreasing { term: String },
    #[error("RM parameters: term {term}: element orders at {angle_deg}° differ from those at the first angle")]
    OrdersDiffer { term: String, angle_deg: f64 },
    #[error("RM parameters: term {term} at {angle_deg}°: {source}")]
    Element {
        term: String,
        angle_deg: f64,
        source: ElementError,
    },
    #[error("RM parameters: term {term}: element at {angle_deg}° has a ψ' feed-through d1 = {rate_gain} on an input that allows none")]
    FeedThrough {
        term: String,
        angle_deg: f64,
        rate_gain: f64,
    },
    #[error("RM parameters: term {term} given twice")]
    Duplicate { term: String },
    #[error(
        "RM parameters: {at}: {message} (not an RM parameter file written by `aerodeck identify`)"
    )]
    Syntax { at: Location, message: String },
    #[error("RM parameters: cannot write TOML: {0}")]
    Serialise(String),
    #[error("RM parameters: {path}: {message}")]
    Io { path: String, message: String },
}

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
    /// Mean angle of attack \[deg\] of the transfer function that was fitted.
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
        let term = format!("{:?}/{:?}", self.force, self.input);
        if self.angles.is_empty() {
            return Err(ParameterError::NoAngle { term });
        }
        if !self
            .angles
            .windows(2)
            .all(|w| w[0].angle_deg < w[1].angle_deg)
        {
            return Err(ParameterError::AnglesNotIncreasing { term });
        }
        let orders = self.orders();
        for a in &self.angles {
            if a.elements.iter().map(|e| e.order).collect::<Vec<_>>() != orders {
                return Err(ParameterError::OrdersDiffer {
                    term,
                    angle_deg: a.angle_deg,
                });
            }
            for e in &a.elements {
                let r = e.realisation().map_err(|source| ParameterError::Element {
                    term: term.clone(),
                    angle_deg: a.angle_deg,
                    source,
                })?;
                if !self.input.allows_rate_feedthrough() && r.rate_gain.abs() > RATE_GAIN_ROUND_OFF
                {
                    return Err(ParameterError::FeedThrough {
                        term,
                        angle_deg: a.angle_deg,
                        rate_gain: r.rate_gain,
                    });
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
                return Err(ParameterError::Duplicate {
                    term: format!("{:?}/{:?}", t.force, t.input),
                });
            }
        }
        Ok(())
    }

    /// The parameters written in `text`, validated; `file` names the text in errors.
    pub fn from_toml_in(file: &str, text: &str) -> Result<Self, ParameterError> {
        let p: Self = toml::from_str(text).map_err(|e| ParameterError::Syntax {
            at: Location::in_toml(file, text, &e),
            message: e.message().trim().to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// [`Self::from_toml_in`] of a text without a file (named `<text>` in errors).
    pub fn from_toml(text: &str) -> Result<Self, ParameterError> {
        Self::from_toml_in("<text>", text)
    }

    pub fn to_toml(&self) -> Result<String, ParameterError> {
        toml::to_string(self).map_err(|e| ParameterError::Serialise(e.to_string()))
    }

    /// The parameter file `path` ([`crate::textfile::read`]: a regular file of bounded size).
    pub fn load(path: &Path) -> Result<Self, ParameterError> {
        let file = path.display().to_string();
        let text = crate::textfile::read(path).map_err(|message| ParameterError::Io {
            path: file.clone(),
            message,
        })?;
        Self::from_toml_in(&file, &text)
    }

    pub fn save(&self, path: &Path) -> Result<(), ParameterError> {
        std::fs::write(path, self.to_toml()?).map_err(|e| ParameterError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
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
        let refusal = |text: &str| RmParameters::from_toml(text).unwrap_err();
        let swapped = SAMPLE.replace("angle_deg = 3.0", "angle_deg = -3.0");
        assert!(matches!(
            refusal(&swapped),
            ParameterError::AnglesNotIncreasing { .. }
        ));
        let other_order = SAMPLE.replacen("order = 1, k1 = 0.4", "order = 0, k1 = 0.4", 1);
        assert!(matches!(
            refusal(&other_order),
            ParameterError::OrdersDiffer { angle_deg, .. } if angle_deg == 3.0
        ));
        let unstable = SAMPLE.replace("r2 = 1.1", "r2 = -1.1");
        assert!(matches!(
            refusal(&unstable),
            ParameterError::Element {
                source: ElementError::Unstable(_),
                ..
            }
        ));
        let buffeting = SAMPLE.replace("input = \"theta\"", "input = \"w\"");
        assert!(matches!(
            refusal(&buffeting),
            ParameterError::FeedThrough { .. }
        ));
        let syntax = SAMPLE.replace("angle_deg = -2.0", "angle_deg = ");
        let e = refusal(&syntax);
        assert!(
            matches!(&e, ParameterError::Syntax { at, .. } if at.line == 7),
            "{e}"
        );
    }
}
