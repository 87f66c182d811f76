//! N deck sections with their structure, each in its own wind.

use super::{
    gather, group_inputs, BatchError, BatchSnapshot, BatchSystem, Engine, GroupKey, LaneForm,
    LaneKernel, LaneStages, LaneState, StateView,
};
use crate::config::IntegratorKind;
use crate::section::{Lane, SectionModel, SectionOutputs, StateLayout, WindLanes, LANES};
use crate::simulation::{divergence_reason, lanes_within, rk4_step, StepSettings};
use crate::wind::WindSample;

/// N sections of one [`SectionModel`], each advanced as a
/// [`crate::simulation::Simulation`] with the wind held over an advance.
#[derive(Debug, Clone)]
pub struct SectionBatch {
    pub model: SectionModel,
    pub settings: StepSettings,
    engine: Engine,
    outside_table: Vec<u64>,
    kernel: LaneKernel,
    /// Per thread an [`OutputScratch`], sized at the first outputs.
    output_scratch: Vec<f64>,
    /// The outputs slot by slot, before they go to their sections.
    slot_outputs: Vec<SectionOutputs>,
}

struct Sections<'a> {
    model: &'a SectionModel,
    settings: &'a StepSettings,
    kernel: LaneKernel,
}

impl BatchSystem for Sections<'_> {
    type Input = WindSample;
    fn dim(&self) -> usize {
        self.model.layout.dim()
    }
    fn max_step(&self, wind: &WindSample) -> f64 {
        rk4_step(self.model, self.settings.max_step, wind.mean_speed)
    }
    #[inline]
    fn rhs(&self, wind: &WindSample, _t: f64, x: &[f64], dx: &mut [f64]) {
        self.kernel.rhs(self.model, wind, x, dx);
    }
    fn diverged(&self, x: &[f64]) -> Option<String> {
        divergence_reason(x, self.settings.divergence_angle)
    }
    fn lanes_sound(&self, x: &[Lane]) -> bool {
        lanes_within(x, self.settings.divergence_angle)
    }
    fn lanes(&self, winds: &[WindSample], lanes: &mut WindLanes) -> Option<LaneForm> {
        let form = if self.model.is_qstc_only() {
            LaneForm::Qstc
        } else {
            LaneForm::Rm
        };
        self.model.wind_lanes(winds, lanes).then_some(form)
    }
    /// The mean speed (a group takes one step count), then the slow angle, by which the RM
    /// bank brackets its tables: lanes of close slow angles share knots, and a group forms
    /// the output sums once per knot that some lane needs.
    fn group_key(&self, wind: &WindSample, x: StateView) -> Option<GroupKey> {
        let scheduled = self.model.aero.schedule_on_slow_angle && !self.model.is_qstc_only();
        scheduled.then(|| [wind.mean_speed, x[StateLayout::SLOW_ANGLE]])
    }
    fn same_step(&self, a: &WindSample, b: &WindSample) -> bool {
        a.mean_speed == b.mean_speed
    }
    #[inline]
    fn steps_lanes(
        &self,
        winds: &WindLanes,
        h: f64,
        n: usize,
        x: &mut LaneState,
        stages: &mut LaneStages,
    ) {
        self.kernel.steps(self.model, winds, h, n, x, stages);
    }
    #[inline]
    fn steps_lanes_rm(
        &self,
        winds: &WindLanes,
        h: f64,
        n: usize,
        x: &mut [Lane],
        scratch: &mut [Lane],
    ) {
        self.kernel.rm_steps(self.model, winds, h, n, x, scratch);
    }
}

impl SectionBatch {
    /// One section per entry of `winds` (the wind at `t0` \[s\]) and `offsets` (initial
    /// displacement offsets [m, m, rad]), started as [`crate::simulation::Simulation::new`].
    pub fn new(
        model: SectionModel,
        settings: StepSettings,
        t0: f64,
        winds: &[WindSample],
        from_equilibrium: bool,
        offsets: &[[f64; 3]],
    ) -> Result<Self, BatchError> {
        if settings.integrator != IntegratorKind::Rk4 {
            return Err(BatchError::Integrator);
        }
        if offsets.len() != winds.len() {
            return Err(BatchError::Count {
                what: "offsets",
                expected: winds.len(),
                got: offsets.len(),
            });
        }
        let states = winds.iter().zip(offsets).map(|(w, o)| {
            let x = model.initial_state(w, from_equilibrium, *o);
            x.as_slice().to_vec()
        });
        let engine = Engine::new(model.layout.dim(), t0, states);
        Ok(Self {
            model,
            settings,
            engine,
            outside_table: vec![0; winds.len()],
            kernel: LaneKernel::Baseline,
            output_scratch: Vec::new(),
            slot_outputs: Vec::new(),
        })
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        self.engine.sections
    }

    pub fn is_empty(&self) -> bool {
        self.engine.sections == 0
    }

    /// Threads an advance may use; batches under
    /// [`super::MIN_SECTIONS_PER_THREAD`] sections per thread use fewer. The worker threads
    /// (all but the calling one) start now and live until the batch is dropped or set to
    /// other threads, which joins them; a clone starts its own at its first advance. The
    /// results do not depend on the threads, bit for bit.
    pub fn set_threads(&mut self, threads: usize) {
        self.engine.set_threads(threads);
    }

    /// Threads an advance uses (the calling one and the workers).
    pub fn threads(&self) -> usize {
        self.engine.threads_in_use()
    }

    /// The code that advances the groups of QSTC-only sections in lanes
    /// ([`LaneKernel::Baseline`] until set); the results do not depend on it, bit for bit.
    pub fn set_lane_kernel(&mut self, kernel: LaneKernel) {
        self.kernel = kernel;
    }

    pub fn lane_kernel(&self) -> LaneKernel {
        self.kernel
    }

    pub fn time(&self) -> f64 {
        self.engine.time
    }

    /// State of section `section` (the [`crate::section::StateLayout`]).
    pub fn state(&self, section: usize) -> StateView<'_> {
        self.engine.state(section)
    }

    /// RK4 steps taken by section `section`.
    pub fn steps(&self, section: usize) -> u64 {
        self.engine.steps(section)
    }

    /// Time at which the batch diverged, if it did.
    pub fn diverged_at(&self) -> Option<f64> {
        self.engine.diverged
    }

    /// Advance by `span` \[s\], section i in wind `winds[i]` held over the span.
    pub fn advance_held(&mut self, span: f64, winds: &[WindSample]) -> Result<(), BatchError> {
        let sys = Sections {
            model: &self.model,
            settings: &self.settings,
            kernel: self.kernel,
        };
        self.engine.advance(&sys, span, winds)
    }

    /// Outputs of every section now, section i in wind `winds[i]`, into `out`; on the
    /// threads an advance uses, the same values on any.
    pub fn outputs(
        &mut self,
        winds: &[WindSample],
        out: &mut [SectionOutputs],
    ) -> Result<(), BatchError> {
        self.engine.check_count("winds", winds.len())?;
        self.engine.check_count("outputs", out.len())?;
        let (model, kernel, engine) = (&self.model, self.kernel, &self.engine);
        let per = engine.chunk_sections();
        // per thread: a lane group's derivatives, one section's state and derivatives
        let scratch = OutputScratch::len(model.layout.dim());
        let threads = self.len().div_ceil(per).max(1);
        self.output_scratch.resize(threads * scratch, 0.0);
        self.slot_outputs
            .resize(self.len(), SectionOutputs::default());
        let chunks = self
            .slot_outputs
            .chunks_mut(per)
            .zip(self.output_scratch.chunks_mut(scratch));
        engine.run_chunks(chunks, |c, (out, scratch)| {
            let first_group = c * per / LANES;
            let scratch = OutputScratch::new(scratch, model.layout.dim());
            chunk_outputs(model, kernel, engine, first_group, winds, out, scratch);
        });
        for (o, &section) in self.slot_outputs.iter().zip(engine.sections_at()) {
            out[section] = *o;
        }
        for (o, outside) in out.iter().zip(&mut self.outside_table) {
            *outside += u64::from(o.outside_table);
        }
        Ok(())
    }

    pub fn snapshot(&self) -> BatchSnapshot {
        self.engine.snapshot(&self.outside_table)
    }

    /// Restore a snapshot of a batch of the same model and size.
    pub fn restore(&mut self, s: &BatchSnapshot) -> Result<(), BatchError> {
        self.engine.restore(s)?;
        self.outside_table.copy_from_slice(&s.outside_table);
        Ok(())
    }
}

/// One thread's buffers for [`SectionBatch::outputs`].
struct OutputScratch<'a> {
    /// A lane group's derivatives.
    dx: &'a mut [Lane],
    /// One section's state.
    x: &'a mut [f64],
    /// Its derivatives.
    dx_one: &'a mut [f64],
}

impl<'a> OutputScratch<'a> {
    /// Values it takes for states of `dim` components.
    fn len(dim: usize) -> usize {
        dim * LANES + 2 * dim
    }

    fn new(buffer: &'a mut [f64], dim: usize) -> Self {
        let (dx, one) = buffer.split_at_mut(dim * LANES);
        let (x, dx_one) = one.split_at_mut(dim);
        Self {
            dx: dx.as_chunks_mut::<LANES>().0,
            x,
            dx_one: &mut dx_one[..dim],
        }
    }
}

/// The outputs of the slots of lane group `first_group` on into `out` (slot by slot), the
/// sections in winds `winds` (by section): a lane group's through the lane kernel when the
/// lanes fit, else one by one.
fn chunk_outputs(
    model: &SectionModel,
    kernel: LaneKernel,
    engine: &Engine,
    first_group: usize,
    winds: &[WindSample],
    out: &mut [SectionOutputs],
    scratch: OutputScratch,
) {
    let OutputScratch { dx, x, dx_one } = scratch;
    let mut held = WindLanes::default();
    for (g, out) in out.chunks_mut(LANES).enumerate() {
        let (states, ids) = (
            engine.group(first_group + g),
            engine.group_sections(first_group + g),
        );
        let mut group = None;
        let winds = group_inputs(winds, ids, &mut group);
        let lanes = model
            .wind_lanes(winds, &mut held)
            .then(|| kernel.outputs(model, winds, &held, states, dx));
        match lanes.flatten() {
            Some(lanes) => out.copy_from_slice(&lanes),
            None => {
                for (l, (wind, o)) in winds.iter().zip(out).enumerate() {
                    gather(states, l, x);
                    *o = model.evaluate_slices(x, wind, dx_one);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::build_model;

    /// A batch of the default case with `sets`, per-section gusts and offsets, advanced
    /// [`super::super::REGROUP_EVERY`] times, its winds, and each section's (mean speed,
    /// slow angle) before one more advance, which groups the lanes again.
    fn regrouped(sets: &[&str], n: usize) -> (SectionBatch, Vec<(f64, f64)>) {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let cfg = crate::cases::get(crate::cases::DEFAULT_CASE)
            .unwrap()
            .with_overrides(&sets)
            .unwrap();
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let winds: Vec<WindSample> = (0..n)
            .map(|i| WindSample {
                mean_speed: [cfg.wind.mean_speed, 9.0][i % 5 / 4],
                u: 0.5 * (i as f64).sin(),
                w: 1.5 * (2.0 * i as f64).cos(),
            })
            .collect();
        let offsets: Vec<[f64; 3]> = (0..n).map(|i| [0.0, 0.0, 0.01 * (i % 7) as f64]).collect();
        let mut batch = SectionBatch::new(model, settings, 0.0, &winds, true, &offsets).unwrap();
        for _ in 0..super::super::REGROUP_EVERY {
            batch.advance_held(1e-3, &winds).unwrap();
        }
        let keys = (0..n)
            .map(|s| (winds[s].mean_speed, batch.state(s)[StateLayout::SLOW_ANGLE]))
            .collect();
        batch.advance_held(1e-3, &winds).unwrap();
        (batch, keys)
    }

    /// With the full model the sections are grouped by mean speed, then slow angle: the
    /// slots hold a permutation of the sections in that order. QSTC-only sections stay in
    /// index order.
    #[test]
    fn full_model_groups_lanes_by_speed_then_slow_angle() {
        let n = 4 * LANES + 3;
        let (batch, keys) = regrouped(&[], n);
        let engine = &batch.engine;
        let mut seen = engine.sections_at().to_vec();
        seen.sort_unstable();
        assert_eq!(seen, (0..n).collect::<Vec<_>>(), "a permutation");
        assert_ne!(engine.sections_at(), &seen[..], "not index order");
        let in_slots: Vec<(f64, f64)> = engine.sections_at().iter().map(|&s| keys[s]).collect();
        assert!(in_slots.windows(2).all(|k| k[0] <= k[1]), "{in_slots:?}");
        for s in 0..n {
            assert_eq!(engine.sections_at()[engine.slot_of[s]], s);
        }
        let spread = |k: &[(f64, f64)]| {
            k.iter().map(|k| k.1).fold(f64::NAN, f64::max)
                - k.iter().map(|k| k.1).fold(f64::NAN, f64::min)
        };
        assert!(spread(&keys) > 0.0, "the slow angles differ: {keys:?}");
        let (qstc, _) = regrouped(
            &["aero.rm.self_excited=false", "aero.rm.buffeting=false"],
            n,
        );
        assert_eq!(qstc.engine.sections_at(), &seen[..]);
    }
}
