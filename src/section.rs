//! The assembled deck-section model: structure + aerodynamic state model.
//!
//! State layout `x = [y, z, θ, ẏ, ż, θ̇, α_s, rm…]` (see [`StateLayout`]); the structure,
//! the QSTC and every RM state enter one right-hand side (the one-shot integration). The
//! RMs carry no added mass, so the accelerations are explicit.

mod build;
mod equilibrium;
mod lanes;

pub use build::{build_model, build_with_dataset};
pub use equilibrium::{Equilibrium, EquilibriumError};
pub use lanes::{Lane, WindLanes, LANES, QSTC_DIM};

use crate::aero::Motion;
use crate::aero_state::{AeroInputs, AeroModel, AeroOutputs};
use crate::integrate::OdeSystem;
use crate::structure::Structure;
use crate::wind::{WindField, WindSample};
use nalgebra::DVector;
use thiserror::Error;

/// Errors of the model layer.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    #[error(transparent)]
    Dataset(#[from] crate::dataset::DatasetError),
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    #[error(transparent)]
    RmParameters(#[from] crate::rheology::ParameterError),
    #[error("identifying the RMs of the dataset: {0}")]
    RmIdentification(#[from] crate::rheology::identify::IdentifyError),
}

/// Where each quantity lives in the state vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of auxiliary (aerodynamic) states after the 6 structural ones.
    pub aero: usize,
}

impl StateLayout {
    pub const DISP: usize = 0;
    pub const VEL: usize = 3;
    pub const AERO: usize = 6;
    pub const SLOW_ANGLE: usize = 6;
    pub fn dim(&self) -> usize {
        6 + self.aero
    }
}

/// Everything a caller reads at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SectionOutputs {
    pub wind: WindSample,
    pub disp: [f64; 3],
    pub vel: [f64; 3],
    /// Accelerations [m/s², m/s², rad/s²].
    pub acc: [f64; 3],
    /// Aerodynamic forces, QSTC + RM [N, N, N m].
    pub force: [f64; 3],
    pub alpha: f64,
    pub slow_angle: f64,
    pub outside_table: bool,
}

/// The deck section.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionModel {
    pub structure: Structure,
    pub aero: AeroModel,
    pub layout: StateLayout,
    /// Static equilibrium at the configured mean wind.
    pub equilibrium: Equilibrium,
}

impl SectionModel {
    /// The model's state at the static equilibrium (plus `offset` [m, m, rad]).
    pub fn initial_state(
        &self,
        wind: &WindSample,
        from_equilibrium: bool,
        offset: [f64; 3],
    ) -> DVector<f64> {
        let mut x = DVector::zeros(self.layout.dim());
        for i in 0..3 {
            let start = if from_equilibrium {
                self.equilibrium.disp[i]
            } else {
                self.structure.rest[i]
            };
            x[i] = if self.structure.restrained[i] {
                self.structure.rest[i]
            } else {
                start + offset[i]
            };
        }
        let inp = AeroInputs {
            wind: *wind,
            motion: Self::motion(&x),
        };
        let (_, aux) = x.as_mut_slice().split_at_mut(StateLayout::AERO);
        self.aero.steady_states(&inp, aux);
        x
    }

    /// The displacements and velocities in state `x`.
    #[inline]
    pub fn motion(x: &DVector<f64>) -> Motion {
        Motion {
            disp: [x[0], x[1], x[2]],
            vel: [x[3], x[4], x[5]],
        }
    }

    /// Right-hand side with the wind sample `wind`; returns the outputs at this point.
    #[inline]
    pub fn evaluate(
        &self,
        x: &DVector<f64>,
        wind: &WindSample,
        dx: &mut DVector<f64>,
    ) -> SectionOutputs {
        self.evaluate_slices(x.as_slice(), wind, dx.as_mut_slice())
    }

    /// The state derivative alone, the integrators' right-hand side: [`Self::evaluate_slices`]
    /// inlined, so that the outputs it does not need are never assembled.
    #[inline]
    pub fn rhs_slices(&self, x: &[f64], wind: &WindSample, dx: &mut [f64]) {
        self.evaluate_slices(x, wind, dx);
    }

    /// [`Self::evaluate`] on slices of the state layout (the batched engine's storage).
    #[inline(always)]
    pub fn evaluate_slices(&self, x: &[f64], wind: &WindSample, dx: &mut [f64]) -> SectionOutputs {
        let motion = Motion {
            disp: [x[0], x[1], x[2]],
            vel: [x[3], x[4], x[5]],
        };
        let inp = AeroInputs {
            wind: *wind,
            motion,
        };
        let (_, aux) = x.split_at(StateLayout::AERO);
        let (_, rates) = dx.split_at_mut(StateLayout::AERO);
        let aero: AeroOutputs = self.aero.evaluate(&inp, aux, rates);
        let restoring = self.structure.restoring(&motion.disp, &motion.vel);
        let acc = [0, 1, 2].map(|i| {
            if self.structure.restrained[i] {
                0.0
            } else {
                (aero.force[i] - restoring[i]) / self.structure.mass[i]
            }
        });
        for i in 0..3 {
            dx[StateLayout::DISP + i] = if self.structure.restrained[i] {
                0.0
            } else {
                motion.vel[i]
            };
            dx[StateLayout::VEL + i] = acc[i];
        }
        SectionOutputs {
            wind: *wind,
            disp: motion.disp,
            vel: motion.vel,
            acc,
            force: aero.force,
            alpha: aero.alpha,
            slow_angle: aero.slow_angle,
            outside_table: aero.outside,
        }
    }

    /// Outputs at state `x` (evaluates the right-hand side into a scratch vector).
    pub fn outputs(
        &self,
        x: &DVector<f64>,
        wind: &WindSample,
        scratch: &mut DVector<f64>,
    ) -> SectionOutputs {
        self.evaluate(x, wind, scratch)
    }
}

/// The section driven by a wind field: an ODE system for the integrators.
pub struct Driven<'a, W: WindField + ?Sized> {
    pub model: &'a SectionModel,
    pub wind: &'a W,
}

impl<W: WindField + ?Sized> OdeSystem for Driven<'_, W> {
    fn dim(&self) -> usize {
        self.model.layout.dim()
    }
    #[inline]
    fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        self.model
            .rhs_slices(x.as_slice(), &self.wind.at(t), dx.as_mut_slice());
    }
}
