//! Identification targets from a dataset: the difference transfer functions of eq. 4-5,
//! measured (tabulated) minus the QSTC linearisation at the same mean angle, for the 9
//! motion-induced and 6 turbulence-induced terms the dataset provides.

use super::identify::{self, Anchor, FitOptions, FitTarget, IdentifyError, TermFit, TermTargets};
use super::{ForceComponent, InputComponent, RmParameters};
use crate::aero::admittance::admittance_sets;
use crate::aero::derivatives::{
    motion_transfer, qstc_admittance, qstc_motion_transfer, FlutterDerivatives,
};
use crate::aero::{B1Lengths, StaticCoefficients};
use crate::dataset::Dataset;
use nalgebra::Complex;

const FORCES: [ForceComponent; 3] = [ForceComponent::Y, ForceComponent::Z, ForceComponent::Theta];
const MOTION_INPUTS: [InputComponent; 3] =
    [InputComponent::Y, InputComponent::Z, InputComponent::Theta];

/// The 15 terms' targets at every tabulated mean angle (terms without data are left out);
/// the motion terms anchored at `anchor_vstar` [-] (PCHIP of the table, as p-k reads it) at
/// every angle whose measured range holds it strictly inside. Errors when the anchor is asked
/// for and the table cannot be interpolated.
pub fn targets(ds: &Dataset, anchor_vstar: Option<f64>) -> Result<Vec<TermTargets>, IdentifyError> {
    let coefficients = StaticCoefficients::from_table(&ds.static_coefficients);
    let b1 = B1Lengths::from_table(&ds.b1, 1.0); // chord 1: lengths are B1/B ratios
    let table = match anchor_vstar {
        Some(_) => {
            Some(FlutterDerivatives::new(&ds.flutter_derivatives).map_err(IdentifyError::Anchor)?)
        }
        None => None,
    };
    let mut out = Vec::new();
    for (i, force) in FORCES.iter().enumerate() {
        for (j, input) in MOTION_INPUTS.iter().enumerate() {
            let mut term = TermTargets {
                force: *force,
                input: *input,
                angles_deg: vec![],
                targets: vec![],
            };
            for set in &ds.flutter_derivatives {
                let angle = set.angle_deg.to_radians();
                let c = coefficients.at(angle);
                let ratios = b1.at(angle);
                let mut target = FitTarget {
                    vstar: set.reduced_velocity.clone(),
                    difference: vec![],
                    measured: vec![],
                    anchors: vec![],
                };
                for (vstar, d) in set.reduced_velocity.iter().zip(&set.values) {
                    let measured = motion_transfer(d, *vstar)[i][j];
                    let qstc = qstc_motion_transfer(&c, ratios, *vstar)[i][j];
                    target.measured.push(measured);
                    target.difference.push(measured - qstc);
                }
                let (lo, hi) = set
                    .reduced_velocity
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                        (lo.min(*v), hi.max(*v))
                    });
                if let (Some(v), Some(table)) = (anchor_vstar, &table) {
                    if v > lo && v < hi {
                        let d = table.at(v, angle);
                        target.anchors.push(Anchor {
                            vstar: v,
                            difference: motion_transfer(&d, v)[i][j]
                                - qstc_motion_transfer(&c, ratios, v)[i][j],
                        });
                    }
                }
                term.angles_deg.push(set.angle_deg);
                term.targets.push(target);
            }
            if !term.targets.is_empty() {
                out.push(term);
            }
        }
        for (j, input) in [InputComponent::U, InputComponent::W].iter().enumerate() {
            let mut term = TermTargets {
                force: *force,
                input: *input,
                angles_deg: vec![],
                targets: vec![],
            };
            for set in &admittance_sets(ds) {
                let c = coefficients.at(set.angle_deg.to_radians());
                let qstc = qstc_admittance(&c)[2 * i + j];
                let mut target = FitTarget {
                    vstar: set.reduced_velocity.clone(),
                    difference: vec![],
                    measured: vec![],
                    anchors: vec![],
                };
                for row in &set.values {
                    let measured = Complex::new(row[2 * i + j][0], row[2 * i + j][1]);
                    target.measured.push(measured);
                    target.difference.push(measured - qstc);
                }
                term.angles_deg.push(set.angle_deg);
                term.targets.push(target);
            }
            if !term.targets.is_empty() {
                out.push(term);
            }
        }
    }
    Ok(out)
}

/// Identify the RM parameters of a dataset; `done(k, n)` after the k-th of n terms.
pub fn identify_dataset(
    ds: &Dataset,
    options: &FitOptions,
    done: &mut dyn FnMut(usize, usize),
) -> Result<(RmParameters, Vec<TermTargets>, Vec<TermFit>), IdentifyError> {
    let terms = targets(ds, options.anchor_vstar)?;
    let source = format!("identified from dataset {} ({})", ds.name, ds.source);
    let (params, fits) =
        identify::identify_reporting(&terms, options, &source, &mut |k| done(k, terms.len()))?;
    Ok((params, terms, fits))
}
