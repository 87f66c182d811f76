//! Aerodynamics: static coefficients, QSTC forces, flutter derivatives, admittances and the
//! Theodorsen reference. The state model that adds the RM states is [`crate::aero_state`].

pub mod admittance;
pub mod atan;
mod b1;
pub mod derivatives;
pub mod pchip;
pub mod qstc;
mod static_coeffs;
pub mod theodorsen;

pub use b1::B1Lengths;
pub use qstc::{Motion, Qstc, QstcForces, QstcMatrices, QstcTangent};
pub use static_coeffs::{Coefficients, StaticCoefficients};
