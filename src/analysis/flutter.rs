//! Flutter speed of the linearised model: scan the speeds (a new static equilibrium at
//! each), bracket the first sign change of the smallest structural damping ratio, refine by
//! bisection to the requested tolerance.

use super::modal::{modes_at, sweep_reporting, Dof, ModalPoint};
use super::{model_at, AnalysisError};
use crate::config::Config;
use serde::Serialize;

/// The located flutter point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flutter {
    /// Flutter speed [m/s].
    pub flutter_speed: f64,
    /// Natural frequency |λ|/2π of the unstable mode at the flutter speed [Hz].
    pub flutter_frequency: f64,
    /// The mode that loses its damping (its label from the lowest scanned speed).
    pub mode: Dof,
    /// Final bracket [m/s]: damping ratio ≥ 0 at the first, < 0 at the second.
    pub bracket: (f64, f64),
}

/// Smallest damping ratio among the structural modes and the mode that has it.
pub fn least_damped(p: &ModalPoint) -> Option<(f64, Dof, f64)> {
    p.modes
        .iter()
        .map(|m| (m.damping_ratio, m.dof, m.frequency))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Reduced velocity [-] on the highest still-air frequency where the default scan starts:
/// below it the RMs extrapolate far outside any measured band (bridge derivatives start at
/// V* ≈ 1.3–2), and the identified bb3t RMs destabilise the section there (V ≈ 0.25 m/s).
const SCAN_START_VSTAR: f64 = 1.0;

/// Default scan for `cfg`: from V* = 1 to V* = 40 on the highest still-air frequency, 400
/// steps.
pub fn default_speeds(cfg: &Config) -> Result<Vec<f64>, AnalysisError> {
    let model = model_at(cfg, 0.0)?;
    let f_max = (0..3)
        .filter(|&d| !model.structure.restrained[d])
        .map(|d| {
            (model.structure.stiffness[d] / model.structure.mass[d]).sqrt() / std::f64::consts::TAU
        })
        .fold(0.0, f64::max);
    let (v_min, v_max) = (
        SCAN_START_VSTAR * f_max * model.aero.qstc.chord,
        40.0 * f_max * model.aero.qstc.chord,
    );
    let step = (v_max - v_min) / 399.0;
    Ok((0..400).map(|k| v_min + k as f64 * step).collect())
}

/// Locate the flutter speed within `tolerance` [m/s] over the increasing `speeds` [m/s].
pub fn find(cfg: &Config, speeds: &[f64], tolerance: f64) -> Result<Flutter, AnalysisError> {
    find_reporting(cfg, speeds, tolerance, &mut |_, _| {})
}

/// [`find`], calling `done(k, n)` after each of the n modal solutions it expects (the scan's
/// speeds, then the bisection's, counted from the widest scan interval).
pub fn find_reporting(
    cfg: &Config,
    speeds: &[f64],
    tolerance: f64,
    done: &mut dyn FnMut(usize, usize),
) -> Result<Flutter, AnalysisError> {
    if speeds.len() < 2 || tolerance.is_nan() || tolerance <= 0.0 {
        return Err(AnalysisError::BadInput(
            "the flutter scan needs at least two speeds and a tolerance > 0 m/s".into(),
        ));
    }
    let widest = speeds.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    // halvings of the widest interval down to tolerance / 2, and the final solution
    let bisections = (widest / (0.5 * tolerance)).log2().ceil().max(0.0) as usize + 1;
    let total = speeds.len() + bisections;
    let scan = sweep_reporting(cfg, speeds, &mut |k, _| done(k, total))?;
    let mut solved = speeds.len();
    let damping = |p: &ModalPoint| least_damped(p).map(|m| m.0).unwrap_or(f64::INFINITY);
    let Some(i) = scan.points.iter().position(|p| damping(p) < 0.0) else {
        if let Some((v, reason)) = scan.stopped {
            let below = scan.points.last().map(|p| p.speed).unwrap_or(0.0);
            return Err(AnalysisError::Divergence {
                below,
                at: v,
                reason,
            });
        }
        let last = scan.points.last().map(damping).unwrap_or(f64::NAN);
        return Err(AnalysisError::NoFlutter {
            from: speeds[0],
            to: speeds[speeds.len() - 1],
            min_damping: last,
        });
    };
    if i == 0 {
        return Err(AnalysisError::BadInput(format!(
            "the section is already unstable at the first scanned speed {} m/s",
            speeds[0]
        )));
    }
    let mut lo = scan.points[i - 1].clone();
    let mut hi = scan.points[i].clone();
    while hi.speed - lo.speed > 0.5 * tolerance {
        let mid = modes_at(cfg, 0.5 * (lo.speed + hi.speed), Some(&lo.modes))?;
        solved += 1;
        done(solved, total.max(solved + 1));
        if damping(&mid) < 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let v = 0.5 * (lo.speed + hi.speed);
    let at = modes_at(cfg, v, Some(&lo.modes))?;
    done(total, total);
    let (_, mode, freq) = least_damped(&hi).ok_or(AnalysisError::NoModes(hi.speed))?;
    let flutter_frequency = at
        .modes
        .iter()
        .find(|m| m.dof == mode)
        .map(|m| m.frequency)
        .unwrap_or(freq);
    Ok(Flutter {
        flutter_speed: v,
        flutter_frequency,
        mode,
        bracket: (lo.speed, hi.speed),
    })
}
