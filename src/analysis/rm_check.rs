//! Acceptance check of identified RMs on the ASSEMBLED section: the structure + QSTC + RMs
//! of a configuration, scanned from 0.1 m/s to above its flutter speed. An unstable
//! interval that begins below the reference flutter speed and that the RM-free (QSTC)
//! section does not have is spurious: the RMs made it.
//!
//! Reference flutter speed: the p-k solution straight from the dataset's tabulated flutter
//! derivatives (no RM, no linearisation, `pk`), at the configuration's mounting angle.

use super::flutter::{default_speeds, stability, UnstableInterval};
use super::pk::{FlutterSection, FrequencyDomainFlutter};
use super::{model_at, AnalysisError};
use crate::aero::derivatives::{motion_transfer, FlutterDerivatives};
use crate::config::Config;
use serde::Serialize;

/// Fraction of the reference flutter speed [-] below which an RM-only instability is
/// spurious. The RM flutter speeds of the shipped decks are within 1 % of p-k (tests/
/// analysis.rs); 10 % leaves room for a user's coarser data, and below it the onset is not
/// the measured flutter.
pub const SPURIOUS_BELOW: f64 = 0.9;

/// Speed resolution of the check [m/s].
const TOLERANCE: f64 = 0.01;

/// The result of the check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RmCheck {
    /// p-k flutter speed of the tabulated derivatives [m/s], None when p-k finds none in
    /// the scan (then every RM-only instability of the scan is spurious).
    pub reference_flutter_speed: Option<f64>,
    /// Unstable intervals of the section with its RMs.
    pub with_rm: Vec<UnstableInterval>,
    /// Unstable intervals of the QSTC section without RMs.
    pub without_rm: Vec<UnstableInterval>,
    /// The RM-only intervals that begin below SPURIOUS_BELOW × the reference.
    pub spurious: Vec<UnstableInterval>,
    /// First and last speed scanned [m/s].
    pub scanned: (f64, f64),
}

impl RmCheck {
    pub fn passed(&self) -> bool {
        self.spurious.is_empty()
    }
}

/// The p-k flutter of `cfg`'s structure on the tabulated derivatives over `speeds` [m/s], None
/// when the dataset has no derivatives or p-k finds no flutter in the scan.
pub fn reference_flutter(
    cfg: &Config,
    speeds: &[f64],
) -> Result<Option<FrequencyDomainFlutter>, AnalysisError> {
    let ds = crate::dataset::load(&cfg.aero.dataset)
        .map_err(|e| AnalysisError::BadInput(e.to_string()))?;
    if ds.flutter_derivatives.is_empty() {
        return Ok(None);
    }
    let fd = FlutterDerivatives::new(&ds.flutter_derivatives)
        .map_err(|e| AnalysisError::BadInput(e.to_string()))?;
    let m = model_at(&qstc_only(cfg)?, 0.0)?;
    let section = FlutterSection {
        structure: m.structure,
        chord: m.aero.qstc.chord,
        air_density: m.aero.qstc.air_density,
        length: m.aero.qstc.length,
    };
    let angle = cfg.structure.mounting_angle_deg.to_radians();
    let t = move |vstar: f64| motion_transfer(&fd.at(vstar, angle), vstar);
    match section.pk_flutter(&t, speeds, TOLERANCE) {
        Ok(f) => Ok(Some(f)),
        Err(AnalysisError::NoFlutter { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// `cfg` without RMs (the QSTC section: nothing to identify).
pub fn qstc_only(cfg: &Config) -> Result<Config, AnalysisError> {
    Ok(cfg.clone().with_overrides(&[
        "aero.rm.self_excited=false".to_string(),
        "aero.rm.buffeting=false".to_string(),
    ])?)
}

/// Check the section of `cfg` (with whatever RM parameters it names) over the default scan
/// (0.1 m/s to V* = 40 on the highest structural frequency).
pub fn check(cfg: &Config) -> Result<RmCheck, AnalysisError> {
    let speeds = default_speeds(cfg)?;
    let reference = reference_flutter(cfg, &speeds)?.map(|f| f.speed);
    let with = stability(cfg, &speeds, TOLERANCE)?;
    let qstc_cfg = qstc_only(cfg)?;
    let without = stability(&qstc_cfg, &speeds, TOLERANCE)?;
    let limit = reference.map_or(f64::INFINITY, |v| SPURIOUS_BELOW * v);
    let overlaps_qstc = |i: &UnstableInterval| {
        without.intervals.iter().any(|q| {
            q.onset <= i.end.unwrap_or(f64::INFINITY) && i.onset <= q.end.unwrap_or(f64::INFINITY)
        })
    };
    let spurious = with
        .intervals
        .iter()
        .filter(|i| i.onset < limit && !overlaps_qstc(i))
        .cloned()
        .collect();
    Ok(RmCheck {
        reference_flutter_speed: reference,
        with_rm: with.intervals,
        without_rm: without.intervals,
        spurious,
        scanned: with.scanned,
    })
}
