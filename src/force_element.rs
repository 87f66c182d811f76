//! A forces-only element: the [`AeroModel`] auxiliary states (slow angle + RM states)
//! integrated with the wind and the section motion given from outside (held constant over
//! each advance), for coupling to a structure simulated elsewhere. Plain physics: the FMI
//! force-element FMU is one user.

use crate::aero_state::{AeroInputs, AeroModel, AeroOutputs};
use crate::integrate::{substeps, OdeSystem, Rk4};
use crate::simulation::SimError;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Inputs of the element at one instant: wind, motion and accelerations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElementInputs {
    pub aero: AeroInputs,
    /// Accelerations (ÿ [m/s²], z̈ [m/s²], θ̈ [rad/s²]); they extrapolate the motion over
    /// an advance ([`ForceElement::advance_extrapolated`]).
    pub acc: [f64; 3],
}

/// A serialisable copy of the element state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElementSnapshot {
    pub time: f64,
    pub aux: Vec<f64>,
    pub steps: u64,
    pub diverged: Option<f64>,
}

/// The aerodynamic states of one section driven by prescribed motion.
#[derive(Debug, Clone)]
pub struct ForceElement {
    pub model: AeroModel,
    /// Largest RK4 step \[s\].
    pub max_step: f64,
    /// |θ| of the prescribed motion above which the run is declared diverging \[rad\].
    pub divergence_angle: f64,
    aux: DVector<f64>,
    backup: DVector<f64>,
    scratch: Vec<f64>,
    rk4: Rk4,
    time: f64,
    steps: u64,
    diverged: Option<f64>,
}

struct Held<'a> {
    model: &'a AeroModel,
    inputs: AeroInputs,
    /// Start of the advance: the motion is extrapolated from it.
    t0: f64,
    /// Accelerations the velocities move with over the advance.
    acc: [f64; 3],
}

impl OdeSystem for Held<'_> {
    fn dim(&self) -> usize {
        self.model.n_states()
    }
    #[inline]
    fn rhs(&self, t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        let inputs = extrapolated(&self.inputs, self.acc, t - self.t0);
        self.model
            .evaluate(&inputs, x.as_slice(), dx.as_mut_slice());
    }
}

/// `inputs` with the motion moved on by `s` \[s\] at the accelerations `acc`
/// (vel + acc·s, disp + (vel + ½acc·s)·s); the wind held.
#[inline]
pub fn extrapolated(inputs: &AeroInputs, acc: [f64; 3], s: f64) -> AeroInputs {
    let mut inputs = *inputs;
    let m = &mut inputs.motion;
    for ((disp, vel), a) in m.disp.iter_mut().zip(&mut m.vel).zip(acc) {
        *disp += (*vel + 0.5 * a * s) * s;
        *vel += a * s;
    }
    inputs
}

/// Why the element cannot advance from the prescribed rotation `theta` \[rad\]: |θ| above
/// `divergence_angle` \[rad\].
pub fn motion_divergence(theta: f64, divergence_angle: f64) -> Option<String> {
    (theta.abs() > divergence_angle).then(|| {
        format!(
            "|θ| = {:.3} rad exceeds the divergence angle {} rad",
            theta.abs(),
            divergence_angle
        )
    })
}

impl ForceElement {
    /// Start at `t0` \[s\] with the auxiliary states in steady state for `inputs`.
    pub fn new(
        model: AeroModel,
        max_step: f64,
        divergence_angle: f64,
        t0: f64,
        inputs: &AeroInputs,
    ) -> Self {
        let n = model.n_states();
        let mut aux = DVector::zeros(n);
        model.steady_states(inputs, aux.as_mut_slice());
        Self {
            model,
            max_step,
            divergence_angle,
            backup: aux.clone(),
            aux,
            scratch: vec![0.0; n],
            rk4: Rk4::new(n),
            time: t0,
            steps: 0,
            diverged: None,
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Auxiliary states `[α_s, rm…]`.
    pub fn aux(&self) -> &[f64] {
        self.aux.as_slice()
    }

    /// Advance by `span` \[s\] from the motion and wind `inputs`, in n = ⌈span / max_step⌉
    /// equal RK4 steps (the rule of [`crate::simulation::Simulation`]). The wind and the
    /// velocities are held; the displacements move with the velocities,
    /// disp(t) = disp + vel·(t − t0), so the RM input θ and its rate θ̇ stay consistent: with
    /// θ held while θ̇ ≠ 0 the large, nearly cancelling d1·θ̇ feed-through and fast θ-state
    /// parts of the fitted RMs no longer cancel, and an explicit coupling to a structure
    /// turns unstable at any practical step.
    pub fn advance_held(&mut self, span: f64, inputs: &AeroInputs) -> Result<(), SimError> {
        self.advance(span, inputs, [0.0; 3])
    }

    /// [`Self::advance_held`] with the motion extrapolated to second order with the
    /// accelerations `inputs.acc` (vel(t) = vel + acc·(t − t0), disp(t) = disp + vel·(t − t0)
    /// \+ ½acc·(t − t0)²); the wind is held. The FMU uses this: a master that gives the
    /// accelerations gets the RM inputs −ż/V, −ẏ/V ramped instead of stepped (the fitted
    /// bb3t RMs have fast poles, with a step they need communication steps ≪ 1 ms).
    pub fn advance_extrapolated(
        &mut self,
        span: f64,
        inputs: &ElementInputs,
    ) -> Result<(), SimError> {
        self.advance(span, &inputs.aero, inputs.acc)
    }

    fn advance(&mut self, span: f64, inputs: &AeroInputs, acc: [f64; 3]) -> Result<(), SimError> {
        if !(span.is_finite() && span > 0.0) {
            return Err(SimError::InvalidStep(format!(
                "step size {span} s must be finite and > 0"
            )));
        }
        if let Some(t) = self.diverged {
            return Err(SimError::Diverged {
                time: t,
                reason: "the run already diverged".into(),
            });
        }
        let reason =
            if let Some(r) = motion_divergence(inputs.motion.disp[2], self.divergence_angle) {
                Some(r)
            } else {
                self.backup.copy_from(&self.aux);
                let n = substeps(span, self.max_step);
                let sys = Held {
                    model: &self.model,
                    inputs: *inputs,
                    t0: self.time,
                    acc,
                };
                self.rk4.advance(&sys, self.time, &mut self.aux, span, n);
                self.steps += n as u64;
                self.aux
                    .iter()
                    .position(|v| !v.is_finite())
                    .map(|i| format!("auxiliary state {i} is not finite"))
            };
        if let Some(reason) = reason {
            self.aux.copy_from(&self.backup);
            self.diverged = Some(self.time);
            return Err(SimError::Diverged {
                time: self.time,
                reason,
            });
        }
        self.time += span;
        Ok(())
    }

    /// Forces, angle of attack and slow angle at the current state (the accelerations only
    /// extrapolate the motion over an advance: the RMs have no added mass).
    pub fn outputs(&mut self, inputs: &ElementInputs) -> AeroOutputs {
        self.model
            .evaluate(&inputs.aero, self.aux.as_slice(), &mut self.scratch)
    }

    /// Time at which divergence was detected, if it was.
    pub fn diverged_at(&self) -> Option<f64> {
        self.diverged
    }

    pub fn snapshot(&self) -> ElementSnapshot {
        ElementSnapshot {
            time: self.time,
            aux: self.aux.as_slice().to_vec(),
            steps: self.steps,
            diverged: self.diverged,
        }
    }

    /// Restore a snapshot taken from an element of the same model.
    pub fn restore(&mut self, s: &ElementSnapshot) -> Result<(), SimError> {
        if s.aux.len() != self.aux.len() {
            return Err(SimError::InvalidStep(format!(
                "snapshot has {} states, the model {}",
                s.aux.len(),
                self.aux.len()
            )));
        }
        self.aux.copy_from_slice(&s.aux);
        self.time = s.time;
        self.steps = s.steps;
        self.diverged = s.diverged;
        Ok(())
    }
}
