//! The discrepancy workflow (`aerodeck diagnose`): simulate a model with the measured wind,
//! measure the gap to the measured response per channel and per band, test a library of
//! candidate effects by their signature statistics against phase-randomised surrogates,
//! fit every candidate on a training block (significance ranks them), score it on a held-out block with a
//! complexity penalty, add the best, repeat; then drop what no longer earns its place.
//!
//! Files: [`measured`] reads records; [`spectral`] FFT tools and surrogates;
//! [`blocks`] the warm-up / training / held-out split and the gap figures;
//! [`signature`] the statistics; [`effects`] the library; [`fit`] parameter fitting;
//! [`validate`] the channels used; [`floor`] the noise floor; [`lines`] evidence on line
//! spectra; [`peaks`] mode peaks (start of the frequency fit); [`study`] the records and a model's
//! state against them; [`trials`] every candidate fitted and scored; [`pairs`] pairs of
//! them; [`workflow`] the loop,
//! one function per step; [`report`] what it returns;
//! [`output`] report.json, report.md, model.toml and plots;
//! [`synthetic`] truth-model records for validation.

mod blocks;
mod effects;
mod error;
mod fit;
mod floor;
mod lines;
mod measured;
mod output;
mod pairs;
mod peaks;
mod report;
mod signature;
pub mod spectral;
mod study;
pub mod synthetic;
mod trials;
mod validate;
mod workflow;

pub use blocks::{BandGap, ChannelGap, Gap};
pub use effects::{Effect, EFFECTS};
pub use error::{DiagnoseError, SimulationFailure};
pub use floor::{ChannelFloor, NoiseFloor, NoiseModel};
pub use measured::{response_channels, MeasuredRecord, MIN_DURATION, MIN_SAMPLES};
pub use output::write_outputs;
pub use report::{AddedEffect, Divergence, Parameter, RecordInfo, Report, Trial, Verdict};
pub use signature::Evidence;
pub use workflow::{diagnose, noise_floor_of, Options};
