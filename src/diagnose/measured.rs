//! Measured records: `time,u,w[,V]` plus the response channels the experiment has
//! (any of the simulation's output channels, e.g. `z,theta`, `y`, `Fz`, `Ftheta`),
//! uniformly sampled at any rate. Lines starting with `#` are comments.

use super::DiagnoseError;
use crate::config::Interpolation;
use crate::run::CHANNELS;
use crate::table::{Location, Table};
use crate::wind::WindRecord;
use std::path::Path;

/// Shortest record the statistics accept \[s\]: warm-up, training and held-out blocks must
/// each hold many periods of the slowest structural mode and several of the low band.
pub const MIN_DURATION: f64 = 60.0;
/// Fewest samples accepted (the spectra of the blocks need a few hundred bins).
pub const MIN_SAMPLES: usize = 2000;
/// Largest relative deviation of one sample interval from the median interval.
pub const UNIFORM_TOLERANCE: f64 = 0.01;

/// Response channels a record may carry (the simulation outputs other than the wind).
pub fn response_channels() -> Vec<&'static str> {
    CHANNELS
        .iter()
        .map(|c| c.0)
        .filter(|n| !matches!(*n, "time" | "u" | "w" | "V"))
        .collect()
}

/// One measured record, times shifted to start at 0 s.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredRecord {
    /// Where it came from (file name), for messages and reports.
    pub origin: String,
    /// Sample interval \[s\].
    pub dt: f64,
    /// Wind at the section [m/s], time from 0 s.
    pub wind: WindRecord,
    /// Response channels (name, samples in the units of [`CHANNELS`]).
    pub channels: Vec<(String, Vec<f64>)>,
}

impl MeasuredRecord {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.wind.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Duration \[s\].
    pub fn duration(&self) -> f64 {
        self.dt * (self.len() - 1) as f64
    }

    /// Mean of the mean-speed column [m/s].
    pub fn mean_speed(&self) -> f64 {
        self.wind.mean_speed.iter().sum::<f64>() / self.len() as f64
    }

    /// Whether the model sees still air over the whole record: every mean-speed sample at
    /// or below [`STILL_AIR_SPEED`](crate::aero_state::STILL_AIR_SPEED), where the
    /// aerodynamic forces are zero.
    pub fn is_still_air(&self) -> bool {
        self.wind
            .mean_speed
            .iter()
            .all(|v| *v <= crate::aero_state::STILL_AIR_SPEED)
    }

    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// Read a CSV file; without a `V` column the mean speed is `default_mean_speed` [m/s].
    pub fn from_csv(path: &Path, default_mean_speed: f64) -> Result<Self, DiagnoseError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| DiagnoseError::Io {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        Self::from_text(&text, &origin, default_mean_speed)
    }

    /// Parse CSV text; `origin` names it in errors (lines are 1-based, comments counted).
    pub fn from_text(
        text: &str,
        origin: &str,
        default_mean_speed: f64,
    ) -> Result<Self, DiagnoseError> {
        let known = response_channels();
        let known_list = || format!("time, u, w, V, {}", known.join(", "));
        let table = Table::parse(text, origin)?;
        let names = &table.header;
        for (i, n) in names.iter().enumerate() {
            if !matches!(n.as_str(), "time" | "u" | "w" | "V") && !known.contains(&n.as_str()) {
                return Err(DiagnoseError::UnknownColumn {
                    path: origin.into(),
                    index: i + 1,
                    column: n.clone(),
                    known: known_list(),
                });
            }
        }
        for required in ["time", "u", "w"] {
            if !names.iter().any(|n| n == required) {
                return Err(DiagnoseError::MissingColumn {
                    path: origin.into(),
                    column: required.into(),
                    known: known.join(", "),
                });
            }
        }
        if !names.iter().any(|n| known.contains(&n.as_str())) {
            return Err(DiagnoseError::MissingColumn {
                path: origin.into(),
                column: "a response channel".into(),
                known: known.join(", "),
            });
        }
        let cols: Vec<Vec<f64>> = (0..names.len())
            .map(|k| table.numbers(k))
            .collect::<Result<_, _>>()?;
        let line_of_row: Vec<usize> = table.rows.iter().map(|r| r.line).collect();
        let t = &cols[table.require("time")?];
        if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
            return Err(DiagnoseError::NonMonotonicTime {
                at: Location::cell(origin, line_of_row[k], "time"),
                time: t[k],
            });
        }
        let col = |n: &str| names.iter().position(|x| x == n).map(|i| cols[i].clone());
        let time = col("time").expect("checked");
        let n = time.len();
        if n < MIN_SAMPLES || time[n - 1] - time[0] < MIN_DURATION {
            return Err(DiagnoseError::TooShort {
                path: origin.into(),
                message: format!(
                    "{n} samples over {:.3} s; the warm-up, training and held-out blocks need at least {MIN_SAMPLES} samples and {MIN_DURATION} s",
                    if n > 1 { time[n - 1] - time[0] } else { 0.0 }
                ),
            });
        }
        let mut intervals: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
        let raw = intervals.clone();
        intervals.sort_by(f64::total_cmp);
        let dt = intervals[intervals.len() / 2];
        if let Some(k) = raw
            .iter()
            .position(|d| ((d - dt) / dt).abs() > UNIFORM_TOLERANCE)
        {
            return Err(DiagnoseError::NonUniformTime {
                at: Location::cell(origin, line_of_row[k + 1], "time"),
                interval: raw[k],
                nominal: dt,
            });
        }
        let v = col("V").unwrap_or_else(|| vec![default_mean_speed; n]);
        if let Some(k) = v.iter().position(|x| *x <= 0.0) {
            return Err(DiagnoseError::BadCell {
                at: Location::cell(origin, line_of_row[k], "V"),
                message: format!(
                    "mean speed {} m/s must be > 0 (without a V column, set wind.mean_speed)",
                    v[k]
                ),
            });
        }
        let shifted: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let wind = WindRecord::from_samples(
            shifted,
            v,
            col("u").expect("checked"),
            col("w").expect("checked"),
            Interpolation::Linear,
        )
        .map_err(|e| DiagnoseError::Invalid {
            path: origin.into(),
            message: e.to_string(),
        })?;
        let channels = names
            .iter()
            .zip(cols)
            .filter(|(name, _)| known.contains(&name.as_str()))
            .map(|(name, c)| (name.clone(), c))
            .collect();
        Ok(Self {
            origin: origin.into(),
            dt,
            wind,
            channels,
        })
    }

    /// Write as CSV `time,u,w,V,<channels>` (the format [`MeasuredRecord::from_csv`] reads).
    pub fn write_csv(&self, path: &Path) -> Result<(), DiagnoseError> {
        use std::fmt::Write;
        let mut s = String::from("time,u,w,V");
        for (n, _) in &self.channels {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for k in 0..self.len() {
            let w = &self.wind;
            let _ = write!(s, "{},{},{},{}", w.time[k], w.u[k], w.w[k], w.mean_speed[k]);
            for (_, c) in &self.channels {
                let _ = write!(s, ",{}", c[k]);
            }
            s.push('\n');
        }
        std::fs::write(path, s).map_err(|e| DiagnoseError::Output {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}
