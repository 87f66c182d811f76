//! Aerodynamic datasets: static coefficients, B1 lengths, flutter derivatives and
//! admittances of a deck section, each value labelled with where it comes from.
//!
//! Built-in datasets are embedded in the binary from `data/` and can be exported as files;
//! a dataset TOML on disk with the same schema can be used instead (`aero.dataset = "x.toml"`).

pub mod convert;
mod error;
mod file;

pub use error::DatasetError;
pub use file::{builtin, builtin_names, builtin_rm_parameters, load, parse};

use serde::{Deserialize, Serialize};

/// Where a number comes from (the brief asks every dataset value to carry one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Provenance {
    /// Measured (a real data file).
    Measured,
    /// A number printed in the thesis text or a table.
    FromText,
    /// Reconstructed to honour the printed numbers (interpolated, shaped on other data).
    Reconstructed,
    /// Computed from an analytic theory (Theodorsen, quasi-steady limits).
    Analytic,
}

/// One tabulated aerodynamic dataset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dataset {
    /// Identifier (`bb3t`, `bb3nt`, `flat-plate`).
    pub name: String,
    /// Free text: where the data come from.
    pub source: String,
    /// Reference chord B \[m\].
    pub chord: f64,
    /// Static coefficients against the angle of attack.
    pub static_coefficients: StaticTable,
    /// B1 lengths (eq. 1-52) against the mean angle.
    pub b1: B1Table,
    /// Flutter derivatives (PoliMi notation) against V* at each mean angle; empty when the
    /// dataset has none.
    #[serde(default)]
    pub flutter_derivatives: Vec<DerivativeSet>,
    /// Complex admittances against V* at each mean angle; empty when none.
    #[serde(default)]
    pub admittances: Vec<AdmittanceSet>,
    /// Depth D \[m\] of the section; needed when `drag_reference = "depth"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<f64>,
    /// Length the drag column (and its slope) is referenced to: `chord` (B, the default) or
    /// `depth` (D; converted to B on loading, C_D,B = C_D,D·D/B).
    #[serde(default, skip_serializing_if = "LengthReference::is_chord")]
    pub drag_reference: LengthReference,
    /// Flutter derivatives in Scanlan notation, converted to PoliMi on loading (model-spec §4,
    /// [`convert`]); they join `flutter_derivatives`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scanlan_derivatives: Vec<ScanlanSet>,
    /// Where the buffeting admittances come from: `tabulated` (the `admittances` tables, the
    /// default) or `quasi-steady-davenport` (χ_QS of the static coefficients times
    /// Davenport's amplitude admittance, model-spec §7, on every term).
    #[serde(default, skip_serializing_if = "AdmittanceModel::is_tabulated")]
    pub admittance: AdmittanceModel,
}

/// Reference length of a force coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LengthReference {
    /// The chord B.
    #[default]
    Chord,
    /// The depth D.
    Depth,
}

impl LengthReference {
    fn is_chord(&self) -> bool {
        *self == Self::Chord
    }
}

/// The buffeting admittances of a dataset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AdmittanceModel {
    /// The `admittances` tables (none: quasi-steady buffeting).
    #[default]
    Tabulated,
    /// Quasi-steady admittances times Davenport's function on the force amplitude (the IABSE
    /// TG3.1 convention): χ = χ_QS·χ_D, the time domain through a minimum-phase fit of χ_D
    /// (`aero::admittance`).
    QuasiSteadyDavenport,
}

impl AdmittanceModel {
    fn is_tabulated(&self) -> bool {
        *self == Self::Tabulated
    }
}

/// Reduced velocity of a published table: V/(fB) (PoliMi's V*) or V/(ωB).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum VelocityBasis {
    #[serde(rename = "V/(fB)")]
    Frequency,
    #[serde(rename = "V/(omega B)")]
    Circular,
}

/// Flutter derivatives in Scanlan notation at one mean angle, as a paper tabulates them:
/// rows [P1..P6, H1..H6, A1..A6] [-] (Simiu & Scanlan, K = ωB/V; the coupling each one
/// carries is in [`convert`]), against the reduced velocity of `reduced_velocity_basis`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanlanSet {
    /// Mean angle of attack \[deg\].
    pub angle_deg: f64,
    /// Reduced velocities [-], strictly increasing, on `reduced_velocity_basis`.
    pub reduced_velocity: Vec<f64>,
    /// What `reduced_velocity` is: "V/(fB)" or "V/(omega B)" (no default: papers use both).
    pub reduced_velocity_basis: VelocityBasis,
    /// Row per reduced velocity: [P1..P6, H1..H6, A1..A6].
    pub values: Vec<[f64; 18]>,
    pub provenance: Provenance,
}

/// Static coefficients C_D, C_L, C_M [-] at angles \[deg\], referenced to ½ρV²B (moment
/// ½ρV²B²). Angles strictly increasing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticTable {
    pub angle_deg: Vec<f64>,
    pub drag: Vec<f64>,
    pub lift: Vec<f64>,
    pub moment: Vec<f64>,
    /// Provenance per row (same length as `angle_deg`).
    pub provenance: Vec<Provenance>,
}

/// B1 lengths as ratios B1/B [-] of y, z, θ at mean angles \[deg\] (strictly increasing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct B1Table {
    pub angle_deg: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub theta: Vec<f64>,
    pub provenance: Vec<Provenance>,
}

/// The 18 PoliMi flutter derivatives p1..p6, h1..h6, a1..a6 against V* at one mean angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DerivativeSet {
    /// Mean angle of attack \[deg\].
    pub angle_deg: f64,
    /// Reduced velocities V* = V/(fB) [-], strictly increasing.
    pub reduced_velocity: Vec<f64>,
    /// Row per V*: [p1..p6, h1..h6, a1..a6].
    pub values: Vec<[f64; 18]>,
    pub provenance: Provenance,
}

/// Complex admittances χ_yu, χ_yw, χ_zu, χ_zw, χ_θu, χ_θw against V* at one mean angle,
/// as (re, im) pairs, referenced so that F = ½ρV²B L (χ_u u/V + χ_w w/V) (×B for moment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdmittanceSet {
    pub angle_deg: f64,
    pub reduced_velocity: Vec<f64>,
    /// Row per V*: [yu, yw, zu, zw, θu, θw] as [re, im].
    pub values: Vec<[[f64; 2]; 6]>,
    pub provenance: Provenance,
}

impl Dataset {
    /// Check table shapes and monotonicity; the error names the table and row.
    pub fn validate(&self, origin: &str) -> Result<(), DatasetError> {
        let s = &self.static_coefficients;
        check_axis(origin, "static_coefficients.angle_deg", &s.angle_deg)?;
        for (name, col) in [("drag", &s.drag), ("lift", &s.lift), ("moment", &s.moment)] {
            check_column(
                origin,
                &format!("static_coefficients.{name}"),
                col,
                s.angle_deg.len(),
            )?;
        }
        check_len(
            origin,
            "static_coefficients.provenance",
            s.provenance.len(),
            s.angle_deg.len(),
        )?;
        let b = &self.b1;
        check_axis(origin, "b1.angle_deg", &b.angle_deg)?;
        for (name, col) in [("y", &b.y), ("z", &b.z), ("theta", &b.theta)] {
            check_column(origin, &format!("b1.{name}"), col, b.angle_deg.len())?;
        }
        check_len(
            origin,
            "b1.provenance",
            b.provenance.len(),
            b.angle_deg.len(),
        )?;
        if !(self.chord.is_finite() && self.chord > 0.0) {
            return Err(DatasetError::Invalid {
                file: origin.into(),
                field: "chord".into(),
                reason: format!("{} is not > 0", self.chord),
            });
        }
        for (k, d) in self.flutter_derivatives.iter().enumerate() {
            let field = format!("flutter_derivatives[{k}].reduced_velocity");
            check_axis(origin, &field, &d.reduced_velocity)?;
            check_len(
                origin,
                &format!("flutter_derivatives[{k}].values"),
                d.values.len(),
                d.reduced_velocity.len(),
            )?;
        }
        for (k, d) in self.scanlan_derivatives.iter().enumerate() {
            let field = format!("scanlan_derivatives[{k}].reduced_velocity");
            check_axis(origin, &field, &d.reduced_velocity)?;
            check_len(
                origin,
                &format!("scanlan_derivatives[{k}].values"),
                d.values.len(),
                d.reduced_velocity.len(),
            )?;
            if d.reduced_velocity[0] <= 0.0 {
                return Err(DatasetError::Invalid {
                    file: origin.into(),
                    field,
                    reason: format!("starts at {}, not > 0", d.reduced_velocity[0]),
                });
            }
        }
        if self.drag_reference == LengthReference::Depth
            && !self.depth.is_some_and(|d| d.is_finite() && d > 0.0)
        {
            return Err(DatasetError::Invalid {
                file: origin.into(),
                field: "depth".into(),
                reason: "must be given (> 0 m) when drag_reference = \"depth\"".into(),
            });
        }
        if self.admittance == AdmittanceModel::QuasiSteadyDavenport && !self.admittances.is_empty()
        {
            return Err(DatasetError::Invalid {
                file: origin.into(),
                field: "admittance".into(),
                reason: "is \"quasi-steady-davenport\" and [[admittances]] tables are given too: keep one".into(),
            });
        }
        for (k, a) in self.admittances.iter().enumerate() {
            let field = format!("admittances[{k}].reduced_velocity");
            check_axis(origin, &field, &a.reduced_velocity)?;
            check_len(
                origin,
                &format!("admittances[{k}].values"),
                a.values.len(),
                a.reduced_velocity.len(),
            )?;
        }
        Ok(())
    }
}

impl Dataset {
    /// The dataset in the crate's own convention: drag on the chord, Scanlan sets converted
    /// to PoliMi (V* = V/(fB)) and appended to `flutter_derivatives`. Call after
    /// [`Dataset::validate`].
    pub fn normalised(mut self) -> Self {
        if self.drag_reference == LengthReference::Depth {
            let ratio = self.depth.unwrap_or(self.chord) / self.chord;
            for c in &mut self.static_coefficients.drag {
                *c *= ratio;
            }
            self.drag_reference = LengthReference::Chord;
        }
        for set in std::mem::take(&mut self.scanlan_derivatives) {
            self.flutter_derivatives
                .push(convert::scanlan_set_to_polimi(&set));
        }
        self
    }
}

fn check_axis(file: &str, field: &str, axis: &[f64]) -> Result<(), DatasetError> {
    if axis.len() < 2 {
        return Err(DatasetError::Invalid {
            file: file.into(),
            field: field.into(),
            reason: "needs at least 2 points".into(),
        });
    }
    for (i, w) in axis.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(DatasetError::Invalid {
                file: file.into(),
                field: field.into(),
                reason: format!(
                    "not strictly increasing at entry {} ({} then {})",
                    i + 1,
                    w[0],
                    w[1]
                ),
            });
        }
    }
    Ok(())
}

fn check_column(file: &str, field: &str, col: &[f64], n: usize) -> Result<(), DatasetError> {
    check_len(file, field, col.len(), n)?;
    if let Some(i) = col.iter().position(|v| !v.is_finite()) {
        return Err(DatasetError::Invalid {
            file: file.into(),
            field: field.into(),
            reason: format!("entry {i} is not finite"),
        });
    }
    Ok(())
}

fn check_len(file: &str, field: &str, got: usize, want: usize) -> Result<(), DatasetError> {
    if got != want {
        return Err(DatasetError::Invalid {
            file: file.into(),
            field: field.into(),
            reason: format!("has {got} entries, expected {want}"),
        });
    }
    Ok(())
}
