//! Stability of the linearised model over the wind speed: every eigenvalue of the state
//! matrix (structural and RM states) is watched, not only the structural modes. The scan (a
//! new static equilibrium at each speed) brackets every change of sign of the largest real
//! part, each refined by bisection; the flutter speed is the onset of the first unstable
//! interval.

use super::modal::{all_eigenvalues, eigenpairs, Dof, Eigenvalue};
use super::{model_at, AnalysisError};
use crate::config::Config;
use serde::Serialize;

/// Real part [1/s] above which an eigenvalue counts as unstable: a growth time of 11 days,
/// irrelevant physically and 100× above the linearisation's round-off on these matrices
/// (entries up to ~10³ 1/s, central differences accurate to ~10⁻¹⁰ relative).
pub const UNSTABLE_REAL_PART: f64 = 1e-6;

/// One speed interval where the section is unstable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnstableInterval {
    /// Onset speed [m/s] (bisected to the tolerance).
    pub onset: f64,
    /// Bracket of the onset [m/s]: stable at the first, unstable at the second (both the
    /// first scanned speed when unstable from there).
    pub onset_bracket: (f64, f64),
    /// Speed where it is stable again [m/s], None if unstable to the top of the scan.
    pub end: Option<f64>,
    /// The least stable eigenvalue just above the onset.
    pub eigenvalue: Eigenvalue,
}

/// The located flutter point and every unstable interval of the scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flutter {
    /// Flutter speed [m/s]: onset of the first unstable interval.
    pub flutter_speed: f64,
    /// Natural frequency |λ|/2π of the unstable eigenvalue at the onset \[Hz\].
    pub flutter_frequency: f64,
    /// Its label: the DOF of its largest structural energy share.
    pub mode: Dof,
    /// Final bracket of the onset [m/s]: stable at the first, unstable at the second.
    pub bracket: (f64, f64),
    /// Every unstable interval of the scan, in increasing speed.
    pub intervals: Vec<UnstableInterval>,
}

/// Stability over a scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    pub intervals: Vec<UnstableInterval>,
    /// First and last speed scanned [m/s].
    pub scanned: (f64, f64),
    /// Where the scan stopped early (speed [m/s], the lost static equilibrium), if it did.
    pub stopped: Option<(f64, String)>,
}

/// Lowest speed of the default scan [m/s]: the RMs must hold from still air up.
pub const SCAN_START: f64 = 0.1;

/// Default scan for `cfg`: from 0.1 m/s to V* = 40 on the highest still-air frequency, 400
/// speeds.
pub fn default_speeds(cfg: &Config) -> Result<Vec<f64>, AnalysisError> {
    let model = model_at(cfg, 0.0)?;
    let f_max = (0..3)
        .filter(|&d| !model.structure.restrained[d])
        .map(|d| {
            (model.structure.stiffness[d] / model.structure.mass[d]).sqrt() / std::f64::consts::TAU
        })
        .fold(0.0, f64::max);
    let v_max = 40.0 * f_max * model.aero.qstc.chord;
    let step = (v_max - SCAN_START) / 399.0;
    Ok((0..400).map(|k| SCAN_START + k as f64 * step).collect())
}

/// Every eigenvalue of the section of `cfg` at `v` [m/s], the least stable first.
pub fn eigenvalues_at(cfg: &Config, v: f64) -> Result<Vec<Eigenvalue>, AnalysisError> {
    let model = model_at(cfg, v)?;
    let lin = super::linearize(&model);
    let pairs = eigenpairs(&lin.a)?;
    Ok(all_eigenvalues(&pairs, &lin, &model.structure))
}

/// Largest real part of any eigenvalue at `v` [1/s] (eigenvalues only, no eigenvectors).
fn max_real_part(cfg: &Config, v: f64) -> Result<f64, AnalysisError> {
    let model = model_at(cfg, v)?;
    let lin = super::linearize(&model);
    Ok(super::eigen::eigenvalues(&lin.a)?
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max))
}

fn unstable(re: f64) -> bool {
    re > UNSTABLE_REAL_PART
}

/// Bisect between `a` (stability `state_a`) and `b` (the other state) to `tolerance` [m/s].
fn bisect(
    cfg: &Config,
    mut a: f64,
    mut b: f64,
    state_a: bool,
    tolerance: f64,
) -> Result<(f64, f64), AnalysisError> {
    while b - a > 0.5 * tolerance {
        let mid = 0.5 * (a + b);
        if unstable(max_real_part(cfg, mid)?) == state_a {
            a = mid;
        } else {
            b = mid;
        }
    }
    Ok((a, b))
}

/// Every speed interval of the increasing `speeds` [m/s] where any eigenvalue is unstable,
/// onsets and ends refined to `tolerance` [m/s].
pub fn stability(cfg: &Config, speeds: &[f64], tolerance: f64) -> Result<Stability, AnalysisError> {
    stability_reporting(cfg, speeds, tolerance, &mut |_, _| {})
}

/// [`stability`], calling `done(k, speeds.len())` after the k-th scanned speed.
pub fn stability_reporting(
    cfg: &Config,
    speeds: &[f64],
    tolerance: f64,
    done: &mut dyn FnMut(usize, usize),
) -> Result<Stability, AnalysisError> {
    if speeds.len() < 2 || tolerance.is_nan() || tolerance <= 0.0 {
        return Err(AnalysisError::BadInput(
            "the stability scan needs at least two speeds and a tolerance > 0 m/s".into(),
        ));
    }
    let mut scanned: Vec<(f64, bool)> = Vec::with_capacity(speeds.len());
    let mut stopped = None;
    for (k, &v) in speeds.iter().enumerate() {
        match max_real_part(cfg, v) {
            Ok(re) => {
                scanned.push((v, unstable(re)));
                done(k + 1, speeds.len());
            }
            Err(AnalysisError::Model(e)) if !scanned.is_empty() => {
                stopped = Some((v, e.to_string()));
                break;
            }
            Err(e) => return Err(e),
        }
    }
    let mut intervals = Vec::new();
    let mut onset: Option<(f64, f64)> = scanned.first().filter(|s| s.1).map(|s| (s.0, s.0));
    for w in scanned.windows(2) {
        let ((va, ua), (vb, ub)) = (w[0], w[1]);
        if !ua && ub {
            onset = Some(bisect(cfg, va, vb, false, tolerance)?);
        } else if ua && !ub {
            let (lo, hi) = bisect(cfg, va, vb, true, tolerance)?;
            let start = onset.take().unwrap_or((va, va));
            intervals.push(interval(cfg, start, Some(0.5 * (lo + hi)), hi)?);
        }
    }
    if let Some(start) = onset {
        let top = scanned.last().map(|s| s.0).unwrap_or(start.1);
        intervals.push(interval(cfg, start, None, top)?);
    }
    Ok(Stability {
        intervals,
        scanned: (
            scanned[0].0,
            scanned.last().map(|s| s.0).unwrap_or(scanned[0].0),
        ),
        stopped,
    })
}

/// The interval from `onset` to `end`, with the least stable eigenvalue just above the onset
/// (within the interval, at most `limit`).
fn interval(
    cfg: &Config,
    onset_bracket: (f64, f64),
    end: Option<f64>,
    limit: f64,
) -> Result<UnstableInterval, AnalysisError> {
    let onset = 0.5 * (onset_bracket.0 + onset_bracket.1);
    let probe = match end {
        Some(e) => onset + 0.1 * (e - onset),
        None => (onset * 1.001).min(limit).max(onset),
    };
    let eigenvalue = eigenvalues_at(cfg, probe)?
        .into_iter()
        .next()
        .ok_or(AnalysisError::NoModes(probe))?;
    Ok(UnstableInterval {
        onset,
        onset_bracket,
        end,
        eigenvalue,
    })
}

/// Locate the flutter speed within `tolerance` [m/s] over the increasing `speeds` [m/s]:
/// the onset of the first unstable interval of any eigenvalue.
pub fn find(cfg: &Config, speeds: &[f64], tolerance: f64) -> Result<Flutter, AnalysisError> {
    find_reporting(cfg, speeds, tolerance, &mut |_, _| {})
}

/// [`find`], calling `done(k, speeds.len())` after the k-th scanned speed (the bisections
/// that follow are a few percent of the scan).
pub fn find_reporting(
    cfg: &Config,
    speeds: &[f64],
    tolerance: f64,
    done: &mut dyn FnMut(usize, usize),
) -> Result<Flutter, AnalysisError> {
    let s = stability_reporting(cfg, speeds, tolerance, done)?;
    let Some(first) = s.intervals.first() else {
        if let Some((v, reason)) = s.stopped {
            return Err(AnalysisError::Divergence {
                below: s.scanned.1,
                at: v,
                reason,
            });
        }
        let top = eigenvalues_at(cfg, s.scanned.1)?;
        return Err(AnalysisError::NoFlutter {
            from: speeds[0],
            to: speeds[speeds.len() - 1],
            min_damping: top
                .iter()
                .map(|e| e.damping_ratio)
                .fold(f64::INFINITY, f64::min),
        });
    };
    if first.onset_bracket.1 <= speeds[0] {
        return Err(AnalysisError::BadInput(format!(
            "the section is already unstable at the first scanned speed {} m/s (eigenvalue {:+.4} ± {:.4}i 1/s, {} participation {:.2?})",
            speeds[0], first.eigenvalue.real_part, first.eigenvalue.imag_part,
            first.eigenvalue.label.name(), first.eigenvalue.participation
        )));
    }
    Ok(Flutter {
        flutter_speed: first.onset,
        flutter_frequency: first.eigenvalue.frequency,
        mode: first.eigenvalue.label,
        bracket: first.onset_bracket,
        intervals: s.intervals,
    })
}
