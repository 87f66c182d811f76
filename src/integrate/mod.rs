//! Time integration of `ẋ = f(t, x)` on nalgebra vectors, with no heap allocation per step:
//! the steppers own their stage buffers.

mod dopri;
mod lanes;
mod rk4;

pub use dopri::{AdaptiveStats, Dopri5};
pub use lanes::{step_lane_slices, step_lanes, LaneRhs, LaneSliceRhs, Lanes};
pub use rk4::{step_slices, substeps, Rk4};

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Classical fixed-step Runge–Kutta 4 with `run.substeps` steps per output interval.
    #[default]
    Rk4,
    /// Dormand–Prince 5(4) with error control (`run.rtol`, `run.atol`).
    Dopri5,
}

/// A first-order system ẋ = f(t, x).
pub trait OdeSystem {
    /// State dimension.
    fn dim(&self) -> usize;
    /// Write f(t, x) into `dx`.
    fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>);
}
