//! Aerodynamics: static coefficients, QSTC forces, and the aerodynamic state model that
//! adds the slow angle of attack and the rheological-model states.

pub mod admittance;
mod b1;
pub mod derivatives;
pub mod model;
pub mod pchip;
pub mod qstc;
mod static_coeffs;
pub mod theodorsen;

pub use b1::B1Lengths;
pub use model::{AeroInputs, AeroModel, AeroOutputs};
pub use qstc::{Motion, Qstc, QstcForces, QstcMatrices};
pub use static_coeffs::{Coefficients, StaticCoefficients};
