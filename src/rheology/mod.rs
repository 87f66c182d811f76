//! Rheological models (RM): auxiliary states that add the difference between the measured
//! transfer functions and the QSTC (model-spec §5, thesis chapter 4 and Appendix A).
//!
//! (Interface stub: the bank holds no elements until the rheology work lands.)

use nalgebra::Matrix3;

/// Inputs of the RMs: ψ = [−ẏ/V, −ż/V, θ, u/V, w/V] and the parts of their rates that do
/// not involve accelerations (θ̇ for the θ input; zero for the others — the acceleration
/// parts enter through [`RmBank::added_mass`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RmInputs {
    pub psi: [f64; 5],
    pub psi_rate: [f64; 5],
}

/// All RM elements of a section, with parameters scheduled on the slow angle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RmBank {}

impl RmBank {
    /// A bank with no elements (QSTC only).
    pub fn empty() -> Self {
        Self {}
    }

    /// Number of auxiliary states.
    pub fn n_states(&self) -> usize {
        0
    }

    /// RM forces [N, N, N m] (without the acceleration feed-through) and state rates.
    #[inline]
    pub fn forces(
        &self,
        _v: f64,
        _slow_angle: f64,
        _inputs: &RmInputs,
        _states: &[f64],
        _rates: &mut [f64],
    ) -> [f64; 3] {
        [0.0; 3]
    }

    /// Force per unit acceleration dF/dẍ [kg, kg m, kg m²] at wind speed `v`.
    pub fn added_mass(&self, _v: f64, _slow_angle: f64) -> Matrix3<f64> {
        Matrix3::zeros()
    }

    /// States in steady state for constant inputs.
    pub fn steady_states(
        &self,
        _v: f64,
        _slow_angle: f64,
        _inputs: &RmInputs,
        _states: &mut [f64],
    ) {
    }
}
