//! Time integration of `ẋ = f(t, x)` on nalgebra vectors, with no heap allocation per step:
//! the steppers own their stage buffers.

mod dopri;
mod rk4;

pub use dopri::{AdaptiveStats, Dopri5};
pub use rk4::{step_slices, substeps, Rk4};

use nalgebra::DVector;

/// A first-order system ẋ = f(t, x).
pub trait OdeSystem {
    /// State dimension.
    fn dim(&self) -> usize;
    /// Write f(t, x) into `dx`.
    fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>);
}
