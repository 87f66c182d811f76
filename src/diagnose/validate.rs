//! The first step of the workflow: check the records against the model and leave out the
//! channels the statistics cannot use (a constant channel, or the displacement of a DOF the
//! model restrains), with a note each; then the blocks and bands of every record.

use super::blocks::{bands, Band, Blocks};
use super::workflow::Options;
use super::{DiagnoseError, MeasuredRecord};
use crate::config::Config;

/// Records as the workflow uses them, with their blocks and bands.
pub struct Validated {
    pub records: Vec<MeasuredRecord>,
    /// Per record: "channel: reason" of each channel left out.
    pub left_out: Vec<Vec<String>>,
    pub blocks: Vec<Blocks>,
    pub bands: Vec<Vec<Band>>,
}

/// Why a channel cannot be used, if it cannot.
fn unusable(cfg: &Config, name: &str, y: &[f64], b: &Blocks) -> Option<String> {
    let dof = ["y", "z", "theta"].iter().position(|d| *d == name);
    if let Some(d) = dof {
        if cfg.structure.restrained.as_array()[d] {
            return Some(format!(
                "the model restrains DOF `{name}` (structure.restrained.{name} = true)"
            ));
        }
    }
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (block, r) in [("training", &b.train), ("held-out", &b.held)] {
        let s = crate::signal::stats(&y[r.clone()]).std;
        // constant up to the last digits a CSV keeps (relative 1e-12 of its magnitude)
        if s.is_nan() || s <= 1e-12 * scale {
            return Some(format!(
                "constant over the {block} block ({:.6e}): it carries no response",
                y[r.start]
            ));
        }
    }
    None
}

pub fn validate(
    base: &Config,
    records: &[MeasuredRecord],
    opts: &Options,
    notes: &mut Vec<String>,
) -> Result<Validated, DiagnoseError> {
    if records.is_empty() {
        return Err(DiagnoseError::Invalid {
            path: "<arguments>".into(),
            message: "no measured record given".into(),
        });
    }
    let mut out = Validated {
        records: Vec::new(),
        left_out: Vec::new(),
        blocks: Vec::new(),
        bands: Vec::new(),
    };
    for rec in records {
        let blocks = Blocks::new(rec.len(), opts.warmup, opts.train_end);
        let mut used = rec.clone();
        let mut left = Vec::new();
        used.channels
            .retain(|(name, y)| match unusable(base, name, y, &blocks) {
                Some(why) => {
                    notes.push(format!("{}: channel `{name}` left out: {why}", rec.origin));
                    left.push(format!("{name}: {why}"));
                    false
                }
                None => true,
            });
        if used.channels.is_empty() {
            return Err(DiagnoseError::Invalid {
                path: rec.origin.clone(),
                message: format!("no usable response channel ({})", left.join("; ")),
            });
        }
        let b = bands(base, rec.mean_speed()).map_err(|e| DiagnoseError::Model(e.to_string()))?;
        let f_min = b
            .iter()
            .filter_map(|b| b.mode_frequency_hz)
            .fold(f64::INFINITY, f64::min);
        let train_s = (opts.train_end - opts.warmup) * rec.duration();
        if f_min.is_finite() && train_s * b[0].f_hi_hz < 4.0 {
            return Err(DiagnoseError::TooShort {
                path: rec.origin.clone(),
                message: format!(
                    "the training block ({train_s:.1} s) holds fewer than 4 periods of the low band's upper edge {:.3} Hz",
                    b[0].f_hi_hz
                ),
            });
        }
        let f_top = b.iter().map(|b| b.f_hi_hz).fold(0.0, f64::max);
        if 0.5 / rec.dt < 1.5 * f_top {
            return Err(DiagnoseError::Invalid {
                path: rec.origin.clone(),
                message: format!(
                    "sample rate {:.1} Hz is too low for the structural modes (bands up to {f_top:.2} Hz need a Nyquist frequency of at least 1.5 times that)",
                    1.0 / rec.dt,
                ),
            });
        }
        out.records.push(used);
        out.left_out.push(left);
        out.blocks.push(blocks);
        out.bands.push(b);
    }
    Ok(out)
}
