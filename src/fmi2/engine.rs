//! The model behind an FMU instance: one trait, [`FmuModel`], over the four physics
//! engines (a section's [`Simulation`], a [`ForceElement`], a strip's [`SectionBatch`] or
//! [`ElementBatch`]), so the instance never asks which one it holds; the outputs cache and
//! the inputs gathered per section.

use super::error::FmuError;
use super::variables::{Fmu, In, Out, Value};
use crate::aero::Motion;
use crate::aero_state::{AeroInputs, AeroModel, AeroOutputs};
use crate::batch::{BatchError, BatchSnapshot, ElementBatch, LaneKernel, SectionBatch};
use crate::config::{Config, IntegratorKind};
use crate::force_element::{ElementInputs, ElementSnapshot, ForceElement};
use crate::section::{SectionModel, SectionOutputs, StateLayout};
use crate::simulation::{rk4_step, SimError, Simulation, Snapshot, StepSettings};
use crate::wind::WindSample;
use serde::{Deserialize, Serialize};

/// A serialisable model snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) enum EngineSnapshot {
    Section(Snapshot),
    Forces(ElementSnapshot),
    /// Either strip's (the GUID tells which).
    Strip(BatchSnapshot),
}

/// What a model was built from (parameters and inputs at initialisation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct BuildKey {
    pub(super) params: Vec<Option<Value>>,
    pub(super) inputs: Vec<f64>,
    pub(super) start_time: f64,
}

/// What an instance needs of its model, whichever FMU it is.
pub(super) trait FmuModel: std::fmt::Debug {
    /// The tunable internal step [s] and divergence angle [rad].
    fn set_tunables(&mut self, max_step: f64, divergence_angle: f64);
    /// Model time [s].
    fn model_time(&self) -> f64;
    /// Internal RK4 step [s] at mean speed `mean_speed` [m/s].
    fn internal_step(&self, mean_speed: f64) -> f64;
    /// Advance by `h` [s] with the inputs held (a force element extrapolates its motion).
    fn advance(&mut self, h: f64, inputs: &ModelInputs) -> Result<(), FmuError>;
    /// The outputs of every section into `cache`. With `right_hand_side` false only the
    /// values read from the state are computed (motion, slow angle, status); the others are
    /// NaN then.
    fn outputs_into(
        &mut self,
        inputs: &ModelInputs,
        right_hand_side: bool,
        cache: &mut OutputCache,
    ) -> Result<(), FmuError>;
    fn snapshot_of(&self) -> EngineSnapshot;
    /// Restore `s`; a snapshot of another kind of model is refused.
    fn restore_from(&mut self, s: &EngineSnapshot) -> Result<(), FmuError>;
    fn boxed_clone(&self) -> Box<dyn FmuModel>;
    /// Threads an advance uses (1 but for a strip split over threads).
    fn threads(&self) -> usize {
        1
    }
}

/// An instance's model and what it was built from.
#[derive(Debug)]
pub(super) struct Engine {
    pub(super) key: BuildKey,
    pub(super) model: Box<dyn FmuModel>,
}

impl Clone for Engine {
    fn clone(&self) -> Self {
        Self {
            key: self.key.clone(),
            model: self.model.boxed_clone(),
        }
    }
}

impl Engine {
    /// The model of `fmu` for configuration `cfg` (from `key`), internal step `max_step` [s];
    /// a strip's batch may advance on up to `threads` threads (its `threads` parameter), its
    /// QSTC-only lane groups with `kernel`.
    pub(super) fn build(
        fmu: Fmu,
        key: BuildKey,
        cfg: &Config,
        max_step: f64,
        threads: usize,
        kernel: LaneKernel,
    ) -> Result<Self, FmuError> {
        let model = crate::section::build_model(cfg)?;
        let settings = StepSettings {
            integrator: IntegratorKind::Rk4,
            max_step,
            ..StepSettings::from_run(&cfg.run)
        };
        let offset = cfg.structure.initial_offset.as_array();
        let model: Box<dyn FmuModel> = match fmu {
            Fmu::Section => Box::new(Simulation::new(
                model,
                settings,
                key.start_time,
                &wind_of(&key.inputs, 0),
                cfg.run.start_at_equilibrium,
                offset,
            )),
            Fmu::Strip(_) => {
                let winds = winds_of(&key.inputs, fmu.sections());
                let mut batch = SectionBatch::new(
                    model,
                    settings,
                    key.start_time,
                    &winds,
                    cfg.run.start_at_equilibrium,
                    &vec![offset; winds.len()],
                )
                .map_err(FmuError::Batch)?;
                batch.set_threads(threads);
                batch.set_lane_kernel(kernel);
                Box::new(batch)
            }
            Fmu::ForcesStrip(n) => {
                let inputs: Vec<ElementInputs> = (0..n as usize)
                    .map(|s| element_inputs_of(&key.inputs, s))
                    .collect();
                let mut batch = ElementBatch::new(
                    model.aero,
                    max_step,
                    cfg.run.divergence_angle,
                    key.start_time,
                    &inputs,
                );
                batch.set_threads(threads);
                Box::new(batch)
            }
            Fmu::Forces => {
                let inputs = element_inputs_of(&key.inputs, 0).aero;
                Box::new(ForceElement::new(
                    model.aero,
                    max_step,
                    cfg.run.divergence_angle,
                    key.start_time,
                    &inputs,
                ))
            }
        };
        Ok(Self { key, model })
    }
}

/// The snapshot, restore and clone methods of an engine whose snapshot is
/// `EngineSnapshot::$variant`.
macro_rules! snapshot_methods {
    ($variant:ident) => {
        fn snapshot_of(&self) -> EngineSnapshot {
            EngineSnapshot::$variant(self.snapshot())
        }
        fn restore_from(&mut self, s: &EngineSnapshot) -> Result<(), FmuError> {
            match s {
                EngineSnapshot::$variant(x) => self
                    .restore(x)
                    .map_err(|e| FmuError::FmuState(e.to_string())),
                _ => Err(FmuError::FmuState("snapshot of another FMU".into())),
            }
        }
        fn boxed_clone(&self) -> Box<dyn FmuModel> {
            Box::new(self.clone())
        }
    };
}

impl FmuModel for Simulation {
    fn set_tunables(&mut self, max_step: f64, divergence_angle: f64) {
        self.settings.max_step = max_step;
        self.settings.divergence_angle = divergence_angle;
    }
    fn model_time(&self) -> f64 {
        self.time()
    }
    fn internal_step(&self, mean_speed: f64) -> f64 {
        self.rk4_step(mean_speed)
    }
    fn advance(&mut self, h: f64, inputs: &ModelInputs) -> Result<(), FmuError> {
        self.advance_held(h, inputs.winds[0]).map_err(step_error)
    }
    fn outputs_into(
        &mut self,
        inputs: &ModelInputs,
        right_hand_side: bool,
        cache: &mut OutputCache,
    ) -> Result<(), FmuError> {
        let status = self.diverged_at().is_some() as i32;
        let (disp, vel, force, alpha, slow_angle) = if right_hand_side {
            let o = self.outputs(&inputs.winds[0]);
            (o.disp, o.vel, o.force, o.alpha, o.slow_angle)
        } else {
            let m = SectionModel::motion(self.state());
            let slow_angle = self.state()[StateLayout::SLOW_ANGLE];
            (m.disp, m.vel, [f64::NAN; 3], f64::NAN, slow_angle)
        };
        cache.put(0, Outputs::new(disp, vel, force, alpha, slow_angle, status));
        Ok(())
    }
    snapshot_methods!(Section);
}

impl FmuModel for ForceElement {
    fn set_tunables(&mut self, max_step: f64, divergence_angle: f64) {
        self.max_step = max_step;
        self.divergence_angle = divergence_angle;
    }
    fn model_time(&self) -> f64 {
        self.time()
    }
    fn internal_step(&self, _mean_speed: f64) -> f64 {
        self.max_step
    }
    fn advance(&mut self, h: f64, inputs: &ModelInputs) -> Result<(), FmuError> {
        self.advance_extrapolated(h, &inputs.elements[0])
            .map_err(step_error)
    }
    fn outputs_into(
        &mut self,
        inputs: &ModelInputs,
        right_hand_side: bool,
        cache: &mut OutputCache,
    ) -> Result<(), FmuError> {
        let status = self.diverged_at().is_some() as i32;
        let m = inputs.elements[0].aero.motion;
        let (force, alpha, slow_angle) = if right_hand_side {
            let o = self.outputs(&inputs.elements[0]);
            (o.force, o.alpha, o.slow_angle)
        } else {
            ([f64::NAN; 3], f64::NAN, self.aux()[AeroModel::SLOW_ANGLE])
        };
        cache.put(
            0,
            Outputs::new(m.disp, m.vel, force, alpha, slow_angle, status),
        );
        Ok(())
    }
    snapshot_methods!(Forces);
}

impl FmuModel for SectionBatch {
    fn set_tunables(&mut self, max_step: f64, divergence_angle: f64) {
        self.settings.max_step = max_step;
        self.settings.divergence_angle = divergence_angle;
    }
    fn model_time(&self) -> f64 {
        self.time()
    }
    fn internal_step(&self, mean_speed: f64) -> f64 {
        rk4_step(&self.model, self.settings.max_step, mean_speed)
    }
    fn advance(&mut self, h: f64, inputs: &ModelInputs) -> Result<(), FmuError> {
        self.advance_held(h, &inputs.winds)
            .map_err(strip_step_error)
    }
    fn outputs_into(
        &mut self,
        inputs: &ModelInputs,
        right_hand_side: bool,
        cache: &mut OutputCache,
    ) -> Result<(), FmuError> {
        strip_outputs(self, &inputs.winds, right_hand_side, cache)
    }
    snapshot_methods!(Strip);
    fn threads(&self) -> usize {
        Self::threads(self)
    }
}

impl FmuModel for ElementBatch {
    fn set_tunables(&mut self, max_step: f64, divergence_angle: f64) {
        self.max_step = max_step;
        self.divergence_angle = divergence_angle;
    }
    fn model_time(&self) -> f64 {
        self.time()
    }
    fn internal_step(&self, _mean_speed: f64) -> f64 {
        self.max_step
    }
    fn advance(&mut self, h: f64, inputs: &ModelInputs) -> Result<(), FmuError> {
        self.advance_extrapolated(h, &inputs.elements)
            .map_err(strip_step_error)
    }
    fn outputs_into(
        &mut self,
        inputs: &ModelInputs,
        right_hand_side: bool,
        cache: &mut OutputCache,
    ) -> Result<(), FmuError> {
        forces_strip_outputs(self, &inputs.elements, right_hand_side, cache)
    }
    snapshot_methods!(Strip);
    fn threads(&self) -> usize {
        Self::threads(self)
    }
}

/// Values of the outputs of one section at one instant.
struct Outputs {
    /// In the order of [`Out`]: y, z, θ, their rates, F_y, F_z, F_θ, α, α_s.
    real: [f64; 11],
    status: i32,
}

impl Outputs {
    fn new(
        disp: [f64; 3],
        vel: [f64; 3],
        force: [f64; 3],
        alpha: f64,
        slow_angle: f64,
        status: i32,
    ) -> Self {
        let ([y, z, th], [yd, zd, thd], [fy, fz, ft]) = (disp, vel, force);
        Self {
            real: [y, z, th, yd, zd, thd, fy, fz, ft, alpha, slow_angle],
            status,
        }
    }
}

/// The outputs of every section at the model's current time and inputs, evaluated at the
/// first get after a change and kept until the next change (a step, a set, a restored
/// state): a master getting whole channels pays one evaluation per step, not one per call.
#[derive(Debug, Default)]
pub(super) struct OutputCache {
    /// Whether `values` belong to the current model, inputs and parameters.
    pub(super) current: bool,
    /// Whether the forces and α of `values` were evaluated (otherwise they are NaN).
    pub(super) right_hand_side: bool,
    /// The Real outputs, channel after channel in the order of [`Out`] (N values each), so
    /// a channel's block of value references reads one run of memory.
    pub(super) real: Vec<f64>,
    /// The status of each section.
    pub(super) status: Vec<i32>,
    /// Scratch of a section strip's evaluation.
    sections: Vec<SectionOutputs>,
    /// Scratch of a force-element strip's evaluation.
    elements: Vec<AeroOutputs>,
}

impl OutputCache {
    pub(super) fn new(sections: usize) -> Self {
        Self {
            current: false,
            right_hand_side: false,
            real: vec![f64::NAN; Out::Status as usize * sections],
            status: vec![0; sections],
            sections: vec![SectionOutputs::default(); sections],
            elements: vec![AeroOutputs::default(); sections],
        }
    }

    /// Store the outputs `o` of section `section`.
    fn put(&mut self, section: usize, o: Outputs) {
        let n = self.status.len();
        for (which, x) in o.real.into_iter().enumerate() {
            self.real[which * n + section] = x;
        }
        self.status[section] = o.status;
    }

    /// Whether `values` answer a get that needs the right-hand side or not.
    pub(super) fn answers(&self, right_hand_side: bool) -> bool {
        self.current && (self.right_hand_side || !right_hand_side)
    }
}

/// Every section's model inputs gathered from the instance's inputs (the winds for a section
/// FMU, the element inputs for a force FMU), buffers kept so a step allocates nothing.
#[derive(Debug, Default)]
pub(super) struct ModelInputs {
    pub(super) winds: Vec<WindSample>,
    pub(super) elements: Vec<ElementInputs>,
}

/// The wind of section `section`: its gusts and the deck's mean speed (section 0's slot).
pub(super) fn wind_of(x: &[f64], section: usize) -> WindSample {
    let at = section * In::COUNT;
    WindSample {
        mean_speed: x[In::V as usize],
        u: x[at + In::U as usize],
        w: x[at + In::W as usize],
    }
}

fn winds_of(x: &[f64], sections: usize) -> Vec<WindSample> {
    (0..sections).map(|s| wind_of(x, s)).collect()
}

/// fmi2DoStep's error for a failed single-section advance.
fn step_error(e: SimError) -> FmuError {
    match e {
        SimError::Diverged { .. } => FmuError::Diverged(e),
        e => FmuError::Step(e.to_string()),
    }
}

/// fmi2DoStep's error for a failed strip advance.
fn strip_step_error(e: BatchError) -> FmuError {
    match e {
        BatchError::Diverged { .. } => FmuError::StripDiverged(e),
        e => FmuError::Step(e.to_string()),
    }
}

/// The outputs of every section of a strip into `cache` (see [`FmuModel::outputs_into`]).
fn strip_outputs(
    batch: &mut SectionBatch,
    winds: &[WindSample],
    right_hand_side: bool,
    cache: &mut OutputCache,
) -> Result<(), FmuError> {
    let status = batch.diverged_at().is_some() as i32;
    if right_hand_side {
        batch
            .outputs(winds, &mut cache.sections)
            .map_err(FmuError::Batch)?;
        for s in 0..batch.len() {
            let o = &cache.sections[s];
            let value = Outputs::new(o.disp, o.vel, o.force, o.alpha, o.slow_angle, status);
            cache.put(s, value);
        }
        return Ok(());
    }
    for s in 0..batch.len() {
        let x = batch.state(s);
        let (disp, vel) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
        let slow_angle = x[StateLayout::SLOW_ANGLE];
        let value = Outputs::new(disp, vel, [f64::NAN; 3], f64::NAN, slow_angle, status);
        cache.put(s, value);
    }
    Ok(())
}

/// The outputs of every element of a force-element strip into `cache` (see
/// [`FmuModel::outputs_into`]).
fn forces_strip_outputs(
    batch: &mut ElementBatch,
    inputs: &[ElementInputs],
    right_hand_side: bool,
    cache: &mut OutputCache,
) -> Result<(), FmuError> {
    let status = batch.diverged_at().is_some() as i32;
    if right_hand_side {
        batch
            .outputs(inputs, &mut cache.elements)
            .map_err(FmuError::Batch)?;
    }
    for (s, input) in inputs.iter().enumerate() {
        let (m, o) = (input.aero.motion, &cache.elements[s]);
        let (force, alpha, slow_angle) = if right_hand_side {
            (o.force, o.alpha, o.slow_angle)
        } else {
            ([f64::NAN; 3], f64::NAN, batch.aux(s)[AeroModel::SLOW_ANGLE])
        };
        cache.put(
            s,
            Outputs::new(m.disp, m.vel, force, alpha, slow_angle, status),
        );
    }
    Ok(())
}

/// The inputs of element `section` (the mean speed is the deck's, section 0's slot).
pub(super) fn element_inputs_of(x: &[f64], section: usize) -> ElementInputs {
    let at = |i: In| x[section * In::COUNT + i as usize];
    ElementInputs {
        aero: AeroInputs {
            wind: wind_of(x, section),
            motion: Motion {
                disp: [at(In::Y), at(In::Z), at(In::Theta)],
                vel: [at(In::Ydot), at(In::Zdot), at(In::Thetadot)],
            },
        },
        acc: [at(In::Ydd), at(In::Zdd), at(In::Thetadd)],
    }
}
