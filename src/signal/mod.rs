//! Spectra and statistics of sampled signals.
//!
//! - [`welch`]: one-sided power spectral density with its statistical error, band averages;
//! - [`effective_samples`]: how many independent samples a record of a given spectrum holds;
//! - [`stats`], [`nrmse_fit_percent`]: moments and Ljung's fit between two series;
//! - [`free_decay`]: frequency and damping ratio of a free-decay record.

mod decay;
mod spectrum;
mod stats;

pub use decay::{free_decay, DecayFit};
pub use spectrum::{effective_samples, welch, BandAverage, Psd};
pub use stats::{nrmse_fit_percent, stats, Stats};
