//! The discrepancy workflow (`aerodeck diagnose`): simulate a model with the measured wind,
//! measure the gap to the measured response per channel and per band, test a library of
//! candidate effects by their signature statistics against phase-randomised surrogates,
//! fit the significant ones on a training block, score them on a held-out block with a
//! complexity penalty, add the best, repeat; then drop what no longer earns its place.
//!
//! Files: [`measured`] reads records; [`spectral`] FFT tools and surrogates;
//! [`blocks`] the warm-up / training / held-out split and the gap figures;
//! [`signature`] the statistics; [`effects`] the library; [`fit`] parameter fitting;
//! [`workflow`] the loop; [`output`] report.json, report.md, model.toml and plots;
//! [`synthetic`] truth-model records for validation.

mod blocks;
mod effects;
mod error;
mod fit;
mod measured;
mod output;
mod signature;
pub mod spectral;
pub mod synthetic;
mod workflow;

pub use blocks::{BandGap, ChannelGap, Gap};
pub use effects::{Effect, EFFECTS};
pub use error::DiagnoseError;
pub use measured::{response_channels, MeasuredRecord, MIN_DURATION, MIN_SAMPLES};
pub use output::write_outputs;
pub use signature::Evidence;
pub use workflow::{diagnose, AddedEffect, Options, Parameter, Report, Verdict};
