//! The split of a record into warm-up, training and held-out blocks, the frequency bands
//! (low-frequency band and one band around each in-wind structural mode), and the gap
//! figures: Ljung's NRMSE fit 100(1 − ‖y − ŷ‖/‖y − ȳ‖) [%] and the gap 100 − fit [%].

use super::spectral::band_pass;
use crate::config::Config;
use crate::run::CHANNELS;
use crate::section::{build_model, ModelError};
use crate::signal::nrmse_fit_percent;
use serde::Serialize;
use std::ops::Range;

/// Sample ranges of the three blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocks {
    pub train: Range<usize>,
    pub held: Range<usize>,
}

impl Blocks {
    /// Warm-up `warmup` and training end `train_end` as fractions of `n` samples.
    pub fn new(n: usize, warmup: f64, train_end: f64) -> Self {
        let a = (n as f64 * warmup) as usize;
        let b = (n as f64 * train_end) as usize;
        Self {
            train: a..b,
            held: b..n,
        }
    }
}

/// A frequency band [f_lo, f_hi) [Hz].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Band {
    /// `low-frequency` or `mode-z` / `mode-theta` / `mode-y`.
    pub name: String,
    pub f_lo_hz: f64,
    pub f_hi_hz: f64,
    /// In-wind frequency of the mode [Hz] (mode bands only).
    pub mode_frequency_hz: Option<f64>,
    /// DOF index of the mode (mode bands only).
    #[serde(skip)]
    pub dof: Option<usize>,
}

/// Half-width of a mode band as a fraction of the mode frequency.
pub const MODE_BAND_HALF_WIDTH: f64 = 0.2;
/// Upper edge of the low-frequency band as a fraction of the lowest mode frequency.
pub const LOW_BAND_FRACTION: f64 = 0.25;

/// In-wind frequencies [Hz] of the unrestrained DOFs (diagonal of the structural plus
/// QSTC stiffness at the static equilibrium in mean wind `v` [m/s]) and the bands.
pub fn bands(cfg: &Config, v: f64) -> Result<Vec<Band>, ModelError> {
    let mut c = cfg.clone();
    c.wind.mean_speed = v;
    let model = build_model(&c)?;
    let lin = model.aero.qstc.linearization(model.equilibrium.angle, v);
    let s = &model.structure;
    let mut modes = Vec::new();
    for d in 0..3 {
        if s.restrained[d] {
            continue;
        }
        let k = s.stiffness[d] + lin.stiffness[(d, d)];
        let f = (k.max(1e-12) / s.mass[d]).sqrt() / std::f64::consts::TAU;
        modes.push((d, f));
    }
    let f_min = modes.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
    let mut out = vec![Band {
        name: "low-frequency".into(),
        f_lo_hz: 0.0,
        f_hi_hz: LOW_BAND_FRACTION * f_min,
        mode_frequency_hz: None,
        dof: None,
    }];
    for (d, f) in modes {
        out.push(Band {
            name: format!("mode-{}", ["y", "z", "theta"][d]),
            f_lo_hz: f * (1.0 - MODE_BAND_HALF_WIDTH),
            f_hi_hz: f * (1.0 + MODE_BAND_HALF_WIDTH),
            mode_frequency_hz: Some(f),
            dof: Some(d),
        });
    }
    Ok(out)
}

/// Fit and gap in one band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandGap {
    pub band: String,
    pub f_lo_hz: f64,
    pub f_hi_hz: f64,
    pub fit_percent: f64,
    pub gap_percent: f64,
}

/// Fit and gap of one channel of one record on the held-out block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelGap {
    pub record: String,
    pub channel: String,
    pub unit: String,
    pub fit_percent: f64,
    pub gap_percent: f64,
    pub bands: Vec<BandGap>,
}

/// The gap of a model: every channel, plus the RMS over channels of the normalised
/// residual ‖y − ŷ‖/‖y − ȳ‖ expressed in % (`overall_gap_percent`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    pub overall_gap_percent: f64,
    pub channels: Vec<ChannelGap>,
}

/// Unit of a channel.
pub fn unit(channel: &str) -> &'static str {
    CHANNELS
        .iter()
        .find(|c| c.0 == channel)
        .map(|c| c.1)
        .unwrap_or("")
}

/// Gap of one channel: measured `y`, simulated `s` over the held-out block.
pub fn channel_gap(
    record: &str,
    channel: &str,
    y: &[f64],
    s: &[f64],
    dt: f64,
    bands: &[Band],
) -> ChannelGap {
    let fit = nrmse_fit_percent(y, s);
    let bands = bands
        .iter()
        .map(|b| {
            let f = nrmse_fit_percent(
                &band_pass(y, dt, b.f_lo_hz, b.f_hi_hz),
                &band_pass(s, dt, b.f_lo_hz, b.f_hi_hz),
            );
            BandGap {
                band: b.name.clone(),
                f_lo_hz: b.f_lo_hz,
                f_hi_hz: b.f_hi_hz,
                fit_percent: f,
                gap_percent: 100.0 - f,
            }
        })
        .collect();
    ChannelGap {
        record: record.into(),
        channel: channel.into(),
        unit: unit(channel).into(),
        fit_percent: fit,
        gap_percent: 100.0 - fit,
        bands,
    }
}

/// Overall gap [%] from channel gaps.
pub fn overall(channels: &[ChannelGap]) -> f64 {
    let m = channels
        .iter()
        .map(|c| (c.gap_percent / 100.0).powi(2))
        .sum::<f64>()
        / channels.len().max(1) as f64;
    100.0 * m.sqrt()
}
