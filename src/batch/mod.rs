//! The batched section engine: N sections of one deck model advanced together by RK4, each
//! with its own inputs (the wind for [`SectionBatch`], the wind and the prescribed motion for
//! [`ElementBatch`]). Plain physics: the strip FMU is one user.
//!
//! Storage is one flat buffer, per section a block of 7 state-length slices (state, backup,
//! k1..k4, stage), so an advance allocates nothing (on several threads only the hand-off's
//! few chunk slots) and a section's work stays in one run of cache lines. Groups of
//! [`LANES`] sections in moving air that take the same RK4 steps advance together in lanes
//! (`x[j][l]`, state j of section l): QSTC-only in a fixed-size array
//! ([`crate::section::SectionModel::rhs_lanes`]), with RM states in a per-thread scratch
//! allocated once ([`crate::section::SectionModel::rhs_lanes_rm`],
//! [`crate::integrate::step_lane_slices`]); the other sections one by one with the single
//! section's right-hand side and [`crate::integrate::step_slices`]. Each lane performs the
//! single run's operations in the same order: a batch of N gives the N single runs' results
//! bit for bit.
//! Large batches split into one chunk of sections per thread on a persistent worker pool
//! (`src/batch/pool.rs`): the calling thread advances the first chunk, each worker always
//! the same other chunk; the results are the one thread's bit for bit.

mod element;
mod kernel;
pub mod pool;
mod section;

pub use element::ElementBatch;
#[cfg(target_arch = "x86_64")]
pub(crate) use kernel::{outputs_avx2, rhs_avx2, rm_steps_avx2, steps_avx2};
pub use kernel::{Avx2Kernels, LaneKernel, LaneOutputs, LaneSteps, RmLaneSteps, SectionRhs};
pub use section::SectionBatch;

use crate::integrate::{step_slices, substeps, Lanes};
use crate::section::{Lane, WindLanes, LANES, QSTC_DIM};
use pool::Pool;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Errors of the batched engine.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BatchError {
    #[error("invalid step: {0}")]
    InvalidStep(String),
    #[error("{what}: {got} values given for a batch of {expected} sections")]
    Count {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("section {section} diverges (flutter or divergence) at t = {time:.4} s: {reason}; every section is kept at that time")]
    Diverged {
        time: f64,
        section: usize,
        reason: String,
    },
    #[error("the batch already diverged at t = {time:.4} s")]
    AlreadyDiverged { time: f64 },
    #[error("the batched engine integrates with RK4 only (run.integrator = \"rk4\")")]
    Integrator,
}

/// A serialisable copy of a batch: time, every section's state (section after section),
/// per-section counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchSnapshot {
    pub time: f64,
    pub states: Vec<f64>,
    pub steps: Vec<u64>,
    pub outside_table: Vec<u64>,
    pub diverged: Option<f64>,
}

/// One section's dynamics as the engine sees it.
pub(crate) trait BatchSystem: Sync {
    /// Per-section input, held over an advance.
    type Input: Copy + Send + Sync;
    /// State dimension of one section.
    fn dim(&self) -> usize;
    /// Largest RK4 step [s] for `input`.
    fn max_step(&self, input: &Self::Input) -> f64;
    /// State derivative at time `t` [s].
    fn rhs(&self, input: &Self::Input, t: f64, x: &[f64], dx: &mut [f64]);
    /// Why the section cannot start an advance from `input`, if it cannot.
    fn refused(&self, _input: &Self::Input) -> Option<String> {
        None
    }
    /// Why state `x` after an advance counts as diverged, if it does.
    fn diverged(&self, x: &[f64]) -> Option<String>;
    /// Whether no lane of the states `x` (lane form, [`Self::dim`] components) counts as
    /// [`Self::diverged`]; false: each section is checked.
    fn lanes_sound(&self, _x: &[Lane]) -> bool {
        false
    }
    /// Which lane steps give the RK4 steps of [`Self::rhs`] of [`LANES`] sections:
    /// [`Self::steps_lanes`] (QSTC-only sections: [`LaneForm::Qstc`]) or
    /// [`Self::steps_lanes_rm`], their winds set in lane form in `winds`; None: they advance
    /// one by one.
    fn lanes(&self, _inputs: &[Self::Input], _winds: &mut WindLanes) -> Option<LaneForm> {
        None
    }
    /// Whether inputs `a` and `b` are known to give the same [`Self::max_step`] without
    /// forming it (false: compare the steps).
    fn same_step(&self, _a: &Self::Input, _b: &Self::Input) -> bool {
        false
    }
    /// `n` RK4 steps of `h` [s] of [`LANES`] QSTC-only sections in the winds
    /// [`Self::lanes`] gave.
    fn steps_lanes(&self, _winds: &WindLanes, _h: f64, _n: usize, _x: &mut LaneState) {}
    /// As [`Self::steps_lanes`] for sections with RM states: states `x` ([`Self::dim`]
    /// components, lane form), stages in `scratch` (5 × dim).
    fn steps_lanes_rm(
        &self,
        _winds: &WindLanes,
        _h: f64,
        _n: usize,
        _x: &mut [Lane],
        _scratch: &mut [Lane],
    ) {
    }
}

/// Which lane steps a group of sections takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LaneForm {
    /// [`BatchSystem::steps_lanes`]: [`QSTC_DIM`] states, a fixed-size array.
    Qstc,
    /// [`BatchSystem::steps_lanes_rm`]: the RM states too.
    Rm,
}

/// The states of [`LANES`] QSTC-only sections, component-major: `x[j][l]` is state
/// component j of lane l.
pub type LaneState = Lanes<QSTC_DIM, LANES>;

/// Slices per section block: state, backup, k1, k2, k3, k4, stage.
const BUFFERS: usize = 7;

/// Lane arrays per thread for a group advancing in lanes: state, k1, k2, k3, k4, stage.
const LANE_BUFFERS: usize = 6;

/// Sections per thread below which a batch does not split. Handing a chunk to the pool's
/// worker and waiting for it costs 0.6 µs per advance with empty chunks (a scoped thread
/// spawned and joined per advance 25–27 µs; `cargo run --release --example bench_handoff`,
/// this 2-core AMD EPYC host, quiet, 2026-12-24); one section-step costs 0.16 µs
/// (QSTC-only) to 0.65 µs (full model), so 256 sections per thread (≥ 41 µs of work) keep
/// the hand-off under 2 % of a chunk. Smaller batches stay on the calling thread and start
/// no worker.
pub const MIN_SECTIONS_PER_THREAD: usize = 256;

/// The storage and RK4 loop shared by both batches.
#[derive(Debug, Clone)]
pub(crate) struct Engine {
    dim: usize,
    sections: usize,
    time: f64,
    blocks: Vec<f64>,
    steps: Vec<u64>,
    diverged: Option<f64>,
    /// Threads an advance may use (1: the calling thread only).
    threads: usize,
    workers: Workers,
    /// Per thread in use, [`LANE_BUFFERS`] × dim lanes for the lane groups.
    lane_scratch: Vec<Lane>,
}

/// The engine's worker pool, if it has one. A clone has none: it starts its own at its
/// first advance, so two batches never share workers (and a clone kept as a snapshot holds
/// no threads).
#[derive(Debug, Default)]
struct Workers {
    pool: Option<Pool>,
    /// Whether this engine has started its pool (or tried to: a failed start is not
    /// repeated at every advance).
    started: bool,
}

impl Clone for Workers {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl Engine {
    /// `states` gives each section's initial state (length `dim` each).
    fn new(dim: usize, t0: f64, states: impl ExactSizeIterator<Item = Vec<f64>>) -> Self {
        let sections = states.len();
        let mut blocks = vec![0.0; sections * BUFFERS * dim];
        for (block, x) in blocks.chunks_exact_mut(BUFFERS * dim).zip(states) {
            block[..dim].copy_from_slice(&x);
        }
        Self {
            dim,
            sections,
            time: t0,
            blocks,
            steps: vec![0; sections],
            diverged: None,
            threads: 1,
            workers: Workers::default(),
            lane_scratch: vec![[0.0; LANES]; LANE_BUFFERS * dim],
        }
    }

    /// Let an advance use up to `threads` threads (at least 1), starting the workers now.
    fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
        self.start_workers();
    }

    /// Threads an advance uses: as set, fewer with under [`MIN_SECTIONS_PER_THREAD`]
    /// sections per thread.
    fn threads(&self) -> usize {
        self.threads
            .min(self.sections / MIN_SECTIONS_PER_THREAD)
            .max(1)
    }

    /// Threads an advance uses: [`Self::threads`], or 1 if the workers could not be started.
    fn threads_in_use(&self) -> usize {
        match &self.workers.pool {
            Some(pool) => pool.workers() + 1,
            None if self.workers.started => 1,
            None => self.threads(),
        }
    }

    /// Have a pool of [`Self::threads`] − 1 workers, or none for 1 thread. If the threads
    /// cannot be started the batch advances on the calling thread (the same results).
    fn start_workers(&mut self) {
        let workers = self.threads() - 1;
        self.workers.started = true;
        if self.workers.pool.as_ref().map_or(0, Pool::workers) != workers {
            // the old pool's threads are joined before new ones start
            self.workers.pool = None;
            if workers > 0 {
                self.workers.pool = Pool::new(workers).ok();
            }
        }
        let threads = self.workers.pool.as_ref().map_or(0, Pool::workers) + 1;
        let scratch = LANE_BUFFERS * self.dim;
        self.lane_scratch.resize(threads * scratch, [0.0; LANES]);
    }

    /// The states of sections `first`..`first` + [`LANES`] in lane form into `x`.
    fn lane_states(&self, first: usize, x: &mut [Lane]) {
        gather_lanes(&self.blocks[first * BUFFERS * self.dim..], self.dim, x);
    }

    fn state(&self, section: usize) -> &[f64] {
        let start = section * BUFFERS * self.dim;
        &self.blocks[start..start + self.dim]
    }

    /// Each section's state and a scratch slice of the same length.
    fn states_and_scratch(&mut self) -> impl Iterator<Item = (&[f64], &mut [f64])> {
        let dim = self.dim;
        self.blocks.chunks_exact_mut(BUFFERS * dim).map(move |b| {
            let (x, rest) = b.split_at_mut(dim);
            (&*x, &mut rest[..dim])
        })
    }

    fn check_count(&self, what: &'static str, got: usize) -> Result<(), BatchError> {
        if got == self.sections {
            Ok(())
        } else {
            Err(BatchError::Count {
                what,
                expected: self.sections,
                got,
            })
        }
    }

    /// Advance every section by `span` [s] with its input held. If a section diverges every
    /// section returns to its state before the advance and the batch stops there (an FMU
    /// then discards the step), the first diverging section named.
    fn advance<S: BatchSystem>(
        &mut self,
        sys: &S,
        span: f64,
        inputs: &[S::Input],
    ) -> Result<(), BatchError> {
        if !(span.is_finite() && span > 0.0) {
            return Err(BatchError::InvalidStep(format!(
                "step size {span} s must be finite and > 0"
            )));
        }
        self.check_count("inputs", inputs.len())?;
        if let Some(time) = self.diverged {
            return Err(BatchError::AlreadyDiverged { time });
        }
        let (t, dim) = (self.time, self.dim);
        if !self.workers.started {
            self.start_workers();
        }
        let scratch = LANE_BUFFERS * dim;
        let found = match &self.workers.pool {
            None => {
                let chunk = Chunk {
                    blocks: &mut self.blocks,
                    steps: &mut self.steps,
                    inputs,
                    scratch: &mut self.lane_scratch[..scratch],
                    first: 0,
                };
                advance_sections(sys, t, span, chunk)
            }
            Some(pool) => {
                // equal chunks of whole lane groups, one per thread (each with its scratch:
                // `start_workers` sized it for the threads)
                let threads = pool.workers() + 1;
                let per = self.sections.div_ceil(threads).next_multiple_of(LANES);
                let chunks: Vec<_> = self
                    .blocks
                    .chunks_mut(per * BUFFERS * dim)
                    .zip(self.steps.chunks_mut(per))
                    .zip(inputs.chunks(per))
                    .zip(self.lane_scratch.chunks_mut(scratch))
                    .enumerate()
                    .map(|(c, (((blocks, steps), inputs), scratch))| Chunk {
                        blocks,
                        steps,
                        inputs,
                        scratch,
                        first: c * per,
                    })
                    .collect();
                debug_assert_eq!(chunks.len(), self.sections.div_ceil(per));
                let found = pool.run(chunks, |_, chunk| advance_sections(sys, t, span, chunk));
                // the first diverging section in index order, as on one thread
                found.into_iter().flatten().next()
            }
        };
        if let Some((section, reason)) = found {
            for block in self.blocks.chunks_exact_mut(BUFFERS * dim) {
                let (x, rest) = block.split_at_mut(dim);
                x.copy_from_slice(&rest[..dim]);
            }
            self.diverged = Some(t);
            return Err(BatchError::Diverged {
                time: t,
                section,
                reason,
            });
        }
        self.time += span;
        Ok(())
    }

    fn snapshot(&self, outside_table: &[u64]) -> BatchSnapshot {
        BatchSnapshot {
            time: self.time,
            states: (0..self.sections)
                .flat_map(|s| self.state(s).iter().copied())
                .collect(),
            steps: self.steps.clone(),
            outside_table: outside_table.to_vec(),
            diverged: self.diverged,
        }
    }

    fn restore(&mut self, s: &BatchSnapshot) -> Result<(), BatchError> {
        let counters = [s.steps.len(), s.outside_table.len()];
        if s.states.len() != self.sections * self.dim || counters != [self.sections; 2] {
            return Err(BatchError::InvalidStep(format!(
                "snapshot has {} state values and {:?} counters, the batch {} sections × {} states",
                s.states.len(),
                counters,
                self.sections,
                self.dim
            )));
        }
        let dim = self.dim;
        for (block, x) in self
            .blocks
            .chunks_exact_mut(BUFFERS * dim)
            .zip(s.states.chunks_exact(dim))
        {
            block[..dim].copy_from_slice(x);
        }
        self.steps.copy_from_slice(&s.steps);
        self.time = s.time;
        self.diverged = s.diverged;
        Ok(())
    }
}

/// Consecutive sections of a batch, the part one thread advances.
struct Chunk<'a, I> {
    blocks: &'a mut [f64],
    steps: &'a mut [u64],
    inputs: &'a [I],
    /// [`LANE_BUFFERS`] × dim lanes.
    scratch: &'a mut [Lane],
    /// Index of the first section in the batch.
    first: usize,
}

/// The RK4 advance of a chunk of consecutive sections: each takes ⌈span / max_step⌉ equal
/// steps, as a single run does; groups of [`LANES`] sections that [`BatchSystem::lanes`]
/// accepts and that take the same steps advance together in lanes. Returns the first
/// divergence.
fn advance_sections<S: BatchSystem>(
    sys: &S,
    t: f64,
    span: f64,
    chunk: Chunk<S::Input>,
) -> Option<(usize, String)> {
    let Chunk {
        blocks,
        steps,
        inputs,
        scratch,
        first,
    } = chunk;
    let block = BUFFERS * sys.dim();
    let mut found = None;
    let mut winds = WindLanes::default();
    let groups = blocks
        .chunks_mut(LANES * block)
        .zip(inputs.chunks(LANES))
        .zip(steps.chunks_mut(LANES));
    for (g, ((blocks, inputs), steps)) in groups.enumerate() {
        // a lane plan has checked that no section of the group is refused
        let sound = match lane_plan(sys, span, inputs, &mut winds) {
            Some((LaneForm::Qstc, n)) => advance_lanes(sys, &winds, span, n, blocks, steps),
            Some((LaneForm::Rm, n)) => {
                advance_lanes_rm(sys, &winds, span, n, blocks, steps, scratch)
            }
            None => {
                let sections = blocks.chunks_exact_mut(block).zip(inputs).zip(&mut *steps);
                for ((block, input), steps) in sections {
                    advance_one(sys, t, span, input, block, steps);
                }
                false
            }
        };
        if sound {
            continue;
        }
        for (i, block) in blocks.chunks_exact(block).enumerate() {
            if found.is_some() {
                break;
            }
            let (input, x) = (&inputs[i], &block[..sys.dim()]);
            found = sys
                .refused(input)
                .or_else(|| sys.diverged(x))
                .map(|r| (first + g * LANES + i, r));
        }
    }
    found
}

/// The lane steps and the common number of RK4 steps of a group of sections, if they can
/// advance in lanes (their lane winds set in `winds`).
fn lane_plan<S: BatchSystem>(
    sys: &S,
    span: f64,
    inputs: &[S::Input],
    winds: &mut WindLanes,
) -> Option<(LaneForm, usize)> {
    let form = sys.lanes(inputs, winds)?;
    let first = &inputs[0];
    let step = sys.max_step(first);
    let n = substeps(span, step);
    let same = inputs.iter().all(|i| {
        let same_step = sys.same_step(first, i) || {
            let other = sys.max_step(i);
            other == step || substeps(span, other) == n
        };
        sys.refused(i).is_none() && same_step
    });
    same.then_some((form, n))
}

/// `n` RK4 steps of [`LANES`] QSTC-only sections together (their blocks in `blocks`);
/// whether they are [`BatchSystem::lanes_sound`] after.
fn advance_lanes<S: BatchSystem>(
    sys: &S,
    winds: &WindLanes,
    span: f64,
    n: usize,
    blocks: &mut [f64],
    steps: &mut [u64],
) -> bool {
    let mut x: LaneState = [[0.0; LANES]; QSTC_DIM];
    to_lanes(blocks, QSTC_DIM, &mut x);
    sys.steps_lanes(winds, span / n as f64, n, &mut x);
    from_lanes(&x, n, blocks, steps);
    sys.lanes_sound(&x)
}

/// `n` RK4 steps of [`LANES`] sections with RM states together (their blocks in
/// `blocks`), in lane form in `scratch` ([`LANE_BUFFERS`] × dim lanes); whether they are
/// [`BatchSystem::lanes_sound`] after.
fn advance_lanes_rm<S: BatchSystem>(
    sys: &S,
    winds: &WindLanes,
    span: f64,
    n: usize,
    blocks: &mut [f64],
    steps: &mut [u64],
    scratch: &mut [Lane],
) -> bool {
    let dim = sys.dim();
    let (x, stages) = scratch.split_at_mut(dim);
    to_lanes(blocks, dim, x);
    sys.steps_lanes_rm(winds, span / n as f64, n, x, stages);
    from_lanes(x, n, blocks, steps);
    sys.lanes_sound(x)
}

/// Each of the [`LANES`] sections' state in `blocks` (of `dim` states) backed up and copied
/// into lane `l` of `x` (`x[j][l]`: state j of section l).
#[inline(always)]
fn to_lanes(blocks: &mut [f64], dim: usize, x: &mut [Lane]) {
    let block = BUFFERS * dim;
    for b in blocks.chunks_exact_mut(block) {
        let (state, backup) = b.split_at_mut(dim);
        backup[..dim].copy_from_slice(state);
    }
    gather_lanes(blocks, dim, x);
}

/// The states (`dim` each) of the [`LANES`] section blocks at the start of `blocks` into
/// lane form: `x[j][l]` state j of section l.
#[inline(always)]
fn gather_lanes(blocks: &[f64], dim: usize, x: &mut [Lane]) {
    let block = BUFFERS * dim;
    let blocks = &blocks[..LANES * block];
    for (j, x) in x[..dim].iter_mut().enumerate() {
        for (l, v) in x.iter_mut().enumerate() {
            *v = blocks[l * block + j];
        }
    }
}

/// The lanes `x` back into the [`LANES`] sections' states after `n` RK4 steps.
#[inline(always)]
fn from_lanes(x: &[Lane], n: usize, blocks: &mut [f64], steps: &mut [u64]) {
    let block = BUFFERS * x.len();
    let blocks = &mut blocks[..LANES * block];
    for (j, x) in x.iter().enumerate() {
        for (l, v) in x.iter().enumerate() {
            blocks[l * block + j] = *v;
        }
    }
    for steps in steps {
        *steps += n as u64;
    }
}

/// One section's RK4 advance, its state backed up first; a refused section stays.
fn advance_one<S: BatchSystem>(
    sys: &S,
    t: f64,
    span: f64,
    input: &S::Input,
    block: &mut [f64],
    steps: &mut u64,
) {
    let dim = sys.dim();
    let (x, rest) = block.split_at_mut(dim);
    let (backup, rest) = rest.split_at_mut(dim);
    backup.copy_from_slice(x);
    if sys.refused(input).is_some() {
        return;
    }
    let (k1, rest) = rest.split_at_mut(dim);
    let (k2, rest) = rest.split_at_mut(dim);
    let (k3, rest) = rest.split_at_mut(dim);
    let (k4, tmp) = rest.split_at_mut(dim);
    let n = substeps(span, sys.max_step(input));
    let h = span / n as f64;
    for k in 0..n {
        let rhs = |t, x: &[f64], dx: &mut [f64]| sys.rhs(input, t, x, dx);
        step_slices(
            rhs,
            t + k as f64 * h,
            x,
            h,
            [&mut *k1, &mut *k2, &mut *k3, &mut *k4, &mut *tmp],
        );
    }
    *steps += n as u64;
}
