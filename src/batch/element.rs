//! N force elements: each section's aerodynamic states driven by its own prescribed motion.

use super::{BatchError, BatchSnapshot, BatchSystem, Engine, StateView};
use crate::aero_state::{AeroModel, AeroOutputs};
use crate::force_element::{extrapolated, motion_divergence, ElementInputs};

/// N sections of one [`AeroModel`], each advanced as a
/// [`crate::force_element::ForceElement::advance_extrapolated`] (the motion moved on with
/// its accelerations, the wind held).
#[derive(Debug, Clone)]
pub struct ElementBatch {
    pub model: AeroModel,
    /// Largest RK4 step \[s\].
    pub max_step: f64,
    /// |θ| of the prescribed motion above which the batch is declared diverging \[rad\].
    pub divergence_angle: f64,
    engine: Engine,
    /// Per thread one section's state and derivatives, sized at the first outputs.
    output_scratch: Vec<f64>,
}

struct Elements<'a> {
    model: &'a AeroModel,
    max_step: f64,
    divergence_angle: f64,
    /// Start of the advance [s]: the motion is extrapolated from it.
    t0: f64,
}

impl BatchSystem for Elements<'_> {
    type Input = ElementInputs;
    fn dim(&self) -> usize {
        self.model.n_states()
    }
    fn max_step(&self, _input: &ElementInputs) -> f64 {
        self.max_step
    }
    #[inline]
    fn rhs(&self, input: &ElementInputs, t: f64, x: &[f64], dx: &mut [f64]) {
        let inputs = extrapolated(&input.aero, input.acc, t - self.t0);
        self.model.evaluate(&inputs, x, dx);
    }
    fn refused(&self, input: &ElementInputs) -> Option<String> {
        motion_divergence(input.aero.motion.disp[2], self.divergence_angle)
    }
    fn diverged(&self, x: &[f64]) -> Option<String> {
        x.iter()
            .position(|v| !v.is_finite())
            .map(|i| format!("auxiliary state {i} is not finite"))
    }
}

impl ElementBatch {
    /// One element per entry of `inputs` (its motion and wind at `t0` \[s\]), the auxiliary
    /// states in steady state as [`crate::force_element::ForceElement::new`].
    pub fn new(
        model: AeroModel,
        max_step: f64,
        divergence_angle: f64,
        t0: f64,
        inputs: &[ElementInputs],
    ) -> Self {
        let n = model.n_states();
        let states = inputs.iter().map(|i| {
            let mut aux = vec![0.0; n];
            model.steady_states(&i.aero, &mut aux);
            aux
        });
        let engine = Engine::new(n, t0, states);
        Self {
            model,
            max_step,
            divergence_angle,
            engine,
            output_scratch: Vec::new(),
        }
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        self.engine.sections
    }

    pub fn is_empty(&self) -> bool {
        self.engine.sections == 0
    }

    /// Threads an advance may use (see [`super::SectionBatch::set_threads`]).
    pub fn set_threads(&mut self, threads: usize) {
        self.engine.set_threads(threads);
    }

    /// Threads an advance uses (the calling one and the workers).
    pub fn threads(&self) -> usize {
        self.engine.threads_in_use()
    }

    pub fn time(&self) -> f64 {
        self.engine.time
    }

    /// Auxiliary states `[α_s, rm…]` of section `section`.
    pub fn aux(&self, section: usize) -> StateView<'_> {
        self.engine.state(section)
    }

    /// Time at which the batch diverged, if it did.
    pub fn diverged_at(&self) -> Option<f64> {
        self.engine.diverged
    }

    /// Advance by `span` \[s\], element i driven by `inputs[i]`.
    pub fn advance_extrapolated(
        &mut self,
        span: f64,
        inputs: &[ElementInputs],
    ) -> Result<(), BatchError> {
        let sys = Elements {
            model: &self.model,
            max_step: self.max_step,
            divergence_angle: self.divergence_angle,
            t0: self.engine.time,
        };
        self.engine.advance(&sys, span, inputs)
    }

    /// Forces, angle of attack and slow angle of every element now, into `out`; on the
    /// threads an advance uses, the same values on any.
    pub fn outputs(
        &mut self,
        inputs: &[ElementInputs],
        out: &mut [AeroOutputs],
    ) -> Result<(), BatchError> {
        self.engine.check_count("inputs", inputs.len())?;
        self.engine.check_count("outputs", out.len())?;
        let (model, engine) = (&self.model, &self.engine);
        let (dim, per) = (engine.dim, engine.chunk_sections());
        // per thread one section's state and derivatives
        let threads = self.len().div_ceil(per).max(1);
        self.output_scratch.resize(threads * 2 * dim, 0.0);
        let chunks = inputs
            .chunks(per)
            .zip(out.chunks_mut(per))
            .zip(self.output_scratch.chunks_mut(2 * dim));
        engine.run_chunks(chunks, |c, ((inputs, out), scratch)| {
            let (x, dx) = scratch.split_at_mut(dim);
            for (i, (input, o)) in inputs.iter().zip(out).enumerate() {
                let s = c * per + i;
                engine.gather_state(s, x);
                *o = model.evaluate(&input.aero, x, dx);
            }
        });
        Ok(())
    }

    pub fn snapshot(&self) -> BatchSnapshot {
        self.engine.snapshot(&vec![0; self.len()])
    }

    /// Restore a snapshot of a batch of the same model and size.
    pub fn restore(&mut self, s: &BatchSnapshot) -> Result<(), BatchError> {
        self.engine.restore(s)
    }
}
