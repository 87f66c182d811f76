//! Recorded wind series `time,u,w[,V]` read from CSV, and sampled series in general (the
//! turbulence generator returns one too).
//!
//! CSV format: a header row naming at least the columns `time` [s], `u` [m/s], `w` [m/s]
//! and optionally `V` [m/s] (exact, case-sensitive names; other columns are allowed and
//! ignored; cells are trimmed). Lines starting with `#` are comments. Every used cell must
//! be a finite number, `time` must increase strictly and there must be at least two rows.
//! Without a `V` column the mean speed is the configured `default_mean_speed`.

use super::Interpolation;
use super::{WindError, WindField, WindSample};
use crate::table::{Location, Table, TableError};
use std::io::Read;
use std::path::Path;

/// Relative tolerance, as a fraction of the local sample interval, within which a query
/// time just before a sample time counts as being on that sample in
/// [`Interpolation::Hold`]. Times accumulated as `t += dt` drift by a few ulp per step
/// (≈ 1e-10 of dt after 10⁶ steps of 5 ms), far below this; a genuine query a millionth of
/// an interval before a sample is not distinguishable from such drift anyway.
const HOLD_TOLERANCE: f64 = 1e-6;

/// A sampled wind series.
#[derive(Debug, Clone, PartialEq)]
pub struct WindRecord {
    /// Sample times \[s\], strictly increasing.
    pub time: Vec<f64>,
    /// Mean wind speed V at each sample [m/s].
    pub mean_speed: Vec<f64>,
    /// Along-wind fluctuation u [m/s].
    pub u: Vec<f64>,
    /// Vertical fluctuation w [m/s], up positive.
    pub w: Vec<f64>,
    /// How [`WindField::at`] evaluates between samples.
    pub interpolation: Interpolation,
}

impl WindRecord {
    /// Read a CSV file (format in the module docs). Errors name the file.
    pub fn from_csv(
        path: &Path,
        default_mean_speed: f64,
        interpolation: Interpolation,
    ) -> Result<Self, WindError> {
        let origin = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| WindError::Io {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        Self::from_reader(file, &origin, default_mean_speed, interpolation)
    }

    /// Read CSV text from any reader; `origin` names the source in error messages (a file
    /// name, or e.g. `"<memory>"`). Line numbers in errors are 1-based and count comment
    /// lines, so they match what an editor shows.
    pub fn from_reader<R: Read>(
        reader: R,
        origin: &str,
        default_mean_speed: f64,
        interpolation: Interpolation,
    ) -> Result<Self, WindError> {
        let mut data = Vec::new();
        let mut reader = reader;
        reader.read_to_end(&mut data).map_err(|e| WindError::Io {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        let text = String::from_utf8(data).map_err(|_| WindError::Invalid {
            path: origin.to_string(),
            message: "not UTF-8 text".into(),
        })?;
        let table = Table::parse(&text, origin).map_err(table_error)?;
        let require = |name: &str| table.require(name).map_err(table_error);
        let (time_col, u_col, w_col) = (require("time")?, require("u")?, require("w")?);
        let v_col = table.column("V");
        let n = table.rows.len();
        let (mut time, mut u, mut w, mut mean_speed) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for row in &table.rows {
            let cell = |index: usize| table.number(row, index).map_err(table_error);
            let t = cell(time_col)?;
            if let Some(&last) = time.last() {
                if t <= last {
                    return Err(WindError::NonMonotonicTime {
                        at: Location::cell(origin, row.line, "time"),
                        time: t,
                    });
                }
            }
            time.push(t);
            u.push(cell(u_col)?);
            w.push(cell(w_col)?);
            mean_speed.push(match v_col {
                Some(i) => match cell(i)? {
                    v if v < 0.0 => {
                        return Err(WindError::BadCell {
                            at: Location::cell(origin, row.line, "V"),
                            message: format!("the mean wind speed {v} m/s is negative (V >= 0)"),
                        })
                    }
                    v => v,
                },
                None => default_mean_speed,
            });
        }
        if time.len() < 2 {
            return Err(WindError::Invalid {
                path: origin.to_string(),
                message: format!("at least 2 samples are needed, found {}", time.len()),
            });
        }
        Ok(Self {
            time,
            mean_speed,
            u,
            w,
            interpolation,
        })
    }

    /// Build a record from sample vectors (time \[s\], V, u, w [m/s]), with the same checks as
    /// the CSV reader; the "line" of an error is the 1-based sample number.
    pub fn from_samples(
        time: Vec<f64>,
        mean_speed: Vec<f64>,
        u: Vec<f64>,
        w: Vec<f64>,
        interpolation: Interpolation,
    ) -> Result<Self, WindError> {
        let origin = "<samples>";
        let n = time.len();
        if mean_speed.len() != n || u.len() != n || w.len() != n {
            return Err(WindError::Invalid {
                path: origin.into(),
                message: format!(
                    "column lengths differ: time {n}, V {}, u {}, w {}",
                    mean_speed.len(),
                    u.len(),
                    w.len()
                ),
            });
        }
        if n < 2 {
            return Err(WindError::Invalid {
                path: origin.into(),
                message: format!("at least 2 samples are needed, found {n}"),
            });
        }
        for (name, col) in [("time", &time), ("V", &mean_speed), ("u", &u), ("w", &w)] {
            if let Some(i) = col.iter().position(|x| !x.is_finite()) {
                return Err(WindError::BadCell {
                    at: Location::cell(origin, i + 1, name),
                    message: format!("{} is not finite", col[i]),
                });
            }
        }
        if let Some(i) = time.windows(2).position(|p| p[1] <= p[0]) {
            return Err(WindError::NonMonotonicTime {
                at: Location::cell(origin, i + 2, "time"),
                time: time[i + 1],
            });
        }
        Ok(Self {
            time,
            mean_speed,
            u,
            w,
            interpolation,
        })
    }

    /// Write the record as CSV with header `time,u,w,V`; values are written in Rust's
    /// shortest round-trip form, so reading the file back gives identical numbers.
    pub fn write_csv(&self, path: &Path) -> Result<(), WindError> {
        let origin = path.display().to_string();
        let io = |e: csv::Error| WindError::Io {
            path: origin.clone(),
            message: e.to_string(),
        };
        let mut wtr = csv::Writer::from_path(path).map_err(io)?;
        wtr.write_record(["time", "u", "w", "V"]).map_err(io)?;
        for i in 0..self.time.len() {
            let row =
                [self.time[i], self.u[i], self.w[i], self.mean_speed[i]].map(|x| x.to_string());
            wtr.write_record(&row).map_err(io)?;
        }
        wtr.flush().map_err(|e| WindError::Io {
            path: origin.clone(),
            message: e.to_string(),
        })
    }

    fn sample(&self, i: usize) -> WindSample {
        WindSample {
            mean_speed: self.mean_speed[i],
            u: self.u[i],
            w: self.w[i],
        }
    }
}

/// A table error in the wind layer's terms (a bad cell or a missing column stays one).
fn table_error(e: TableError) -> WindError {
    match e {
        TableError::BadCell { at, message } => WindError::BadCell { at, message },
        TableError::MissingColumn { file, column, .. } => {
            WindError::MissingColumn { path: file, column }
        }
        shape => WindError::Table(shape),
    }
}

impl WindField for WindRecord {
    /// The wind at `t` \[s\]: linear interpolation or zero-order hold between samples (binary
    /// search, O(log n)); before the first and after the last sample the end value is held.
    ///
    /// Hold returns the sample at or before `t`; a `t` that falls short of the next sample
    /// time by less than [`HOLD_TOLERANCE`] of the interval counts as on that sample.
    fn at(&self, t: f64) -> WindSample {
        let n = self.time.len();
        // Number of samples with time <= t: the bracketing interval is [k-1, k].
        let k = self.time.partition_point(|&ti| ti <= t);
        if k == 0 {
            return self.sample(0);
        }
        if k == n {
            return self.sample(n - 1);
        }
        let (i, j) = (k - 1, k);
        let (t0, t1) = (self.time[i], self.time[j]);
        match self.interpolation {
            Interpolation::Hold => {
                if t1 - t <= HOLD_TOLERANCE * (t1 - t0) {
                    self.sample(j)
                } else {
                    self.sample(i)
                }
            }
            Interpolation::Linear => {
                let a = (t - t0) / (t1 - t0);
                let lerp = |y: &[f64]| y[i] + a * (y[j] - y[i]);
                WindSample {
                    mean_speed: lerp(&self.mean_speed),
                    u: lerp(&self.u),
                    w: lerp(&self.w),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, interp: Interpolation) -> Result<WindRecord, WindError> {
        WindRecord::from_reader(text.as_bytes(), "mem.csv", 12.5, interp)
    }

    #[test]
    fn reads_with_and_without_v_and_ignores_extra_columns() {
        let r = read("time,u,w,V\n0,1,2,10\n1,3,4,11\n", Interpolation::Linear).unwrap();
        assert_eq!(r.time, vec![0.0, 1.0]);
        assert_eq!(r.u, vec![1.0, 3.0]);
        assert_eq!(r.w, vec![2.0, 4.0]);
        assert_eq!(r.mean_speed, vec![10.0, 11.0]);

        let r = read(
            "extra, w ,time,u\n9,2,0,1\n9,4,1,3\n",
            Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(r.time, vec![0.0, 1.0]);
        assert_eq!(r.u, vec![1.0, 3.0]);
        assert_eq!(r.w, vec![2.0, 4.0]);
        assert_eq!(
            r.mean_speed,
            vec![12.5, 12.5],
            "default mean speed without a V column"
        );
    }

    #[test]
    fn comment_lines_are_skipped_and_counted_in_line_numbers() {
        let text = "# recorded 2024\ntime,u,w\n# first sample\n0,0,0\n1,1,1\n# note\n#, \"quoted\n\n2,x,2\n";
        let r = read(
            "# header comment\ntime,u,w\n0,0,0\n# mid\n1,1,1\n",
            Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(r.time.len(), 2);
        match read(text, Interpolation::Linear) {
            Err(WindError::BadCell { at, .. }) => {
                assert_eq!(at, Location::cell("mem.csv", 9, "u"));
            }
            other => panic!("expected BadCell, got {other:?}"),
        }
        let crlf = "time,u,w\r\n# c\r\n\r\n0,0,0\r\n1,?,0\r\n";
        assert!(matches!(
            read(crlf, Interpolation::Linear),
            Err(WindError::BadCell {
                at: Location { line: 5, .. },
                ..
            })
        ));
    }

    #[test]
    fn missing_column_is_named() {
        for (text, col) in [
            ("time,u\n0,0\n1,0\n", "w"),
            ("t,u,w\n0,0,0\n1,0,0\n", "time"),
            ("time,U,w\n0,0,0\n1,0,0\n", "u"),
        ] {
            match read(text, Interpolation::Linear) {
                Err(e @ WindError::MissingColumn { .. }) => {
                    assert_eq!(
                        e,
                        WindError::MissingColumn {
                            path: "mem.csv".into(),
                            column: col.into()
                        }
                    );
                    assert!(e.to_string().contains("mem.csv") && e.to_string().contains(col));
                }
                other => panic!("expected MissingColumn {col}, got {other:?}"),
            }
        }
    }

    #[test]
    fn bad_cells_report_line_and_column() {
        for (text, line, col) in [
            ("time,u,w\n0,0,0\n1,abc,0\n", 3, "u"),
            ("time,u,w,V\n0,0,0,10\n1,0,0,10\n2,0,0,NaN\n", 4, "V"),
            ("time,u,w\n0,0,inf\n1,0,0\n", 2, "w"),
            ("time,u,w\n0,0,0\n,0,0\n", 3, "time"),
        ] {
            match read(text, Interpolation::Linear) {
                Err(WindError::BadCell { at, .. }) => {
                    assert_eq!(at, Location::cell("mem.csv", line, col), "{text}")
                }
                other => panic!("expected BadCell for {text:?}, got {other:?}"),
            }
        }
    }

    #[test]
    fn non_monotonic_time_and_too_few_rows() {
        match read("time,u,w\n0,0,0\n1,0,0\n1,0,0\n", Interpolation::Linear) {
            Err(WindError::NonMonotonicTime { at, time }) => {
                assert_eq!((at.line, time), (4, 1.0))
            }
            other => panic!("expected NonMonotonicTime, got {other:?}"),
        }
        assert!(matches!(
            read("time,u,w\n0,0,0\n", Interpolation::Linear),
            Err(WindError::Invalid { .. })
        ));
        assert!(matches!(
            WindRecord::from_samples(
                vec![0.0, 0.0],
                vec![1.0; 2],
                vec![0.0; 2],
                vec![0.0; 2],
                Interpolation::Linear
            ),
            Err(WindError::NonMonotonicTime {
                at: Location { line: 2, .. },
                ..
            })
        ));
        assert!(matches!(
            WindRecord::from_samples(
                vec![0.0, 1.0],
                vec![1.0; 2],
                vec![0.0, f64::NAN],
                vec![0.0; 2],
                Interpolation::Linear
            ),
            Err(WindError::BadCell {
                at: Location { line: 2, .. },
                ..
            })
        ));
        assert!(matches!(
            WindRecord::from_samples(
                vec![0.0, 1.0],
                vec![1.0; 3],
                vec![0.0; 2],
                vec![0.0; 2],
                Interpolation::Linear
            ),
            Err(WindError::Invalid { .. })
        ));
    }

    #[test]
    fn linear_interpolation_and_end_hold() {
        let r = read(
            "time,u,w,V\n0,0,10,20\n2,4,0,22\n3,4,1,22\n",
            Interpolation::Linear,
        )
        .unwrap();
        let s = r.at(0.5);
        assert!(
            (s.u - 1.0).abs() < 1e-12
                && (s.w - 7.5).abs() < 1e-12
                && (s.mean_speed - 20.5).abs() < 1e-12
        );
        assert_eq!(r.at(2.0).u, 4.0);
        assert!((r.at(2.5).w - 0.5).abs() < 1e-12);
        assert_eq!(r.at(-1.0), r.at(0.0));
        assert_eq!(
            r.at(10.0),
            WindSample {
                mean_speed: 22.0,
                u: 4.0,
                w: 1.0
            }
        );
    }

    #[test]
    fn hold_takes_sample_at_or_before_t_with_float_drift_tolerance() {
        let n = 11;
        let dt = 0.1;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let u: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let r = WindRecord::from_samples(time, vec![30.0; n], u, vec![0.0; n], Interpolation::Hold)
            .unwrap();
        assert_eq!(r.at(0.25).u, 2.0);
        assert_eq!(r.at(0.2999).u, 2.0);
        assert_eq!(r.at(0.3).u, 3.0);
        // Accumulated time: 0.1 added 8 times is 0.7999999999999999 < 0.8.
        let mut t = 0.0;
        for _ in 0..8 {
            t += dt;
        }
        assert!(t < 8.0 * dt);
        assert_eq!(r.at(t).u, 8.0);
        assert_eq!(r.at(-0.5).u, 0.0);
        assert_eq!(r.at(5.0).u, 10.0);
    }

    #[test]
    fn csv_round_trip_is_exact() {
        let time = vec![0.0, 0.1, 0.30000000000000004];
        let r = WindRecord::from_samples(
            time,
            vec![30.0, 30.5, 29.9],
            vec![1.0 / 3.0, -2.5e-7, 0.0],
            vec![0.1, 0.2, -1e3],
            Interpolation::Linear,
        )
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("wind.csv");
        r.write_csv(&path).unwrap();
        let back = WindRecord::from_csv(&path, 0.0, Interpolation::Linear).unwrap();
        assert_eq!(back, r);
        match WindRecord::from_csv(&dir.path().join("absent.csv"), 0.0, Interpolation::Linear) {
            Err(WindError::Io { path, .. }) => assert!(path.ends_with("absent.csv")),
            other => panic!("expected Io, got {other:?}"),
        }
    }
}
