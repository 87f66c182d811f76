//! Rheological models (RM): auxiliary states that add the difference between the measured
//! transfer functions and the QSTC (model-spec §5, thesis chapter 4 and Appendix A).
//!
//! - [`element`]: elements of order 0, 1, 2 in reduced time and their ψ-driven realisation;
//! - [`bank`]: the section's bank of elements, scheduled on the slow angle ([`RmBank`]);
//! - [`parameters`]: the parameter file ([`RmParameters`]);
//! - [`identify`]: least-squares identification of the elements from difference transfer
//!   functions;
//! - [`cache`]: identified parameters of user datasets, reused by content hash;
//! - [`fixtures`]: the Theodorsen flat plate, an analytic identification target.
//!
//! See `docs/rheology.md`.

pub mod bank;
pub mod cache;
pub mod element;
pub mod fixtures;
pub mod from_dataset;
pub mod identify;
pub mod parameters;

pub use bank::RmBank;
pub use element::{Element, Order, Realisation};
pub use parameters::{ForceComponent, InputComponent, ParameterError, RmParameters};

/// Inputs of the RMs: ψ = [−ẏ/V, −ż/V, θ, u/V, w/V] and the one rate the RMs use, θ̇ for
/// the θ input's ψ' feed-through (a damping). The other inputs' elements carry no ψ'
/// feed-through: it would be an added mass, and the parameters are validated against it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RmInputs {
    pub psi: [f64; 5],
    /// θ̇ [rad/s] (d/dt; the bank converts to d/ds = (B/V) d/dt).
    pub rotation_rate: f64,
}

/// Identified parameters shipped for the built-in datasets (the list is
/// [`crate::dataset::builtin_rm_parameters`]).
pub fn builtin_parameters(dataset: &str) -> Option<&'static str> {
    crate::dataset::builtin_rm_parameters(dataset)
}
