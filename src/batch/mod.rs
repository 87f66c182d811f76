//! The batched section engine: N sections of one deck model advanced together by RK4, each
//! with its own inputs (the wind for [`SectionBatch`], the wind and the prescribed motion for
//! [`ElementBatch`]). Plain physics: the strip FMU is one user.
//!
//! Storage is lane form, group after group of [`LANES`] sections (`x[j][l]`, state j of
//! section l), twice: an advance reads one copy and writes the other, which becomes the
//! state when no section diverged, so an advance allocates nothing (on several threads only
//! the hand-off's few chunk slots), copies no backup and transposes nothing. Groups in
//! moving air that take the same RK4 steps advance together in lanes, in place in the
//! written copy: QSTC-only as a fixed-size array
//! ([`crate::section::SectionModel::rhs_lanes`]), with RM states their stages in a
//! per-thread scratch allocated once ([`crate::section::SectionModel::rhs_lanes_rm`],
//! [`crate::integrate::step_lane_slices`]); the other sections one by one with the single
//! section's right-hand side and [`crate::integrate::step_slices`]. Each lane performs the
//! single run's operations in the same order: a batch of N gives the N single runs' results
//! bit for bit, whichever sections share a group. Every [`REGROUP_EVERY`] advances the
//! sections are sorted into the groups by [`BatchSystem::group_key`] (for RM states
//! scheduled on the slow angle: mean speed, then slow angle), so that a group's lanes
//! bracket the same RM table knots.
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
    /// The key by which sections are grouped into lanes (sections of close keys share a
    /// group), from a section's input and state; None: they stay in index order.
    fn group_key(&self, _input: &Self::Input, _x: StateView) -> Option<GroupKey> {
        None
    }
    /// Whether inputs `a` and `b` are known to give the same [`Self::max_step`] without
    /// forming it (false: compare the steps).
    fn same_step(&self, _a: &Self::Input, _b: &Self::Input) -> bool {
        false
    }
    /// `n` RK4 steps of `h` [s] of [`LANES`] QSTC-only sections in the winds
    /// [`Self::lanes`] gave, the stages in `stages`.
    fn steps_lanes(
        &self,
        _winds: &WindLanes,
        _h: f64,
        _n: usize,
        _x: &mut LaneState,
        _stages: &mut LaneStages,
    ) {
    }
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

/// The four RK4 stages' derivatives of a QSTC-only lane group: scratch, its values on entry
/// unused.
pub type LaneStages = [LaneState; 4];

/// Lane arrays per thread: the RK4 stages of a lane group (k1, k2, k3, k4, stage), which
/// also hold one section's state and stages when it advances alone (6 × dim values).
const LANE_BUFFERS: usize = 5;
const _: () = assert!(LANE_BUFFERS * LANES >= 6);

/// Advances between two groupings of the sections by [`BatchSystem::group_key`]: the key
/// (the slow angle) changes over many steps, and a grouping moves every state once (at
/// N = 1024 under 1 % of 64 advances).
const REGROUP_EVERY: usize = 64;

/// A section's lane-grouping key, compared in order (see [`BatchSystem::group_key`]).
pub(crate) type GroupKey = [f64; 2];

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
    /// Every section's state in lane form, group after group of [`LANES`] slots: state j of
    /// the section at slot `g·LANES + l` in `states[g·dim + j][l]` (the last group padded).
    states: Vec<Lane>,
    /// The states an advance writes, swapped with `states` when it succeeds: a diverging
    /// advance leaves `states` as they were, with no copy to restore.
    next: Vec<Lane>,
    /// RK4 steps taken, per slot.
    steps: Vec<u64>,
    /// The slot of each section; sections `0..N` fill slots `0..N`.
    slot_of: Vec<usize>,
    /// The section at each slot (the inverse of `slot_of`).
    section_at: Vec<usize>,
    /// Advances until the lane groups are formed again by [`BatchSystem::group_key`].
    regroup_in: usize,
    /// The keys of the last grouping and a copy of the step counts, kept between groupings.
    regroup_scratch: (Vec<(GroupKey, usize)>, Vec<u64>),
    diverged: Option<f64>,
    /// Threads an advance may use (1: the calling thread only).
    threads: usize,
    workers: Workers,
    /// Per thread in use, [`LANE_BUFFERS`] × dim lanes.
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

/// One section's state in a batch's lane storage: component j is `view[j]`.
#[derive(Debug, Clone, Copy)]
pub struct StateView<'a> {
    group: &'a [Lane],
    lane: usize,
}

impl StateView<'_> {
    /// Number of state components.
    pub fn len(&self) -> usize {
        self.group.len()
    }

    pub fn is_empty(&self) -> bool {
        self.group.is_empty()
    }

    /// The components in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.group.iter().map(|c| c[self.lane])
    }

    pub fn to_vec(&self) -> Vec<f64> {
        self.iter().collect()
    }
}

impl std::ops::Index<usize> for StateView<'_> {
    type Output = f64;
    fn index(&self, j: usize) -> &f64 {
        &self.group[j][self.lane]
    }
}

impl Engine {
    /// `states` gives each section's initial state (length `dim` each).
    fn new(dim: usize, t0: f64, states: impl ExactSizeIterator<Item = Vec<f64>>) -> Self {
        let sections = states.len();
        let mut lanes = vec![[0.0; LANES]; sections.div_ceil(LANES) * dim];
        for (s, x) in states.enumerate() {
            scatter(&x, s % LANES, group_mut(&mut lanes, dim, s / LANES));
        }
        Self {
            dim,
            sections,
            time: t0,
            next: lanes.clone(),
            states: lanes,
            steps: vec![0; sections],
            slot_of: (0..sections).collect(),
            section_at: (0..sections).collect(),
            regroup_in: 0,
            regroup_scratch: (Vec::new(), Vec::new()),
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

    /// Sections per chunk when the batch splits over its threads: equal chunks of whole
    /// lane groups, one per thread in use.
    fn chunk_sections(&self) -> usize {
        let threads = self.workers.pool.as_ref().map_or(1, |p| p.workers() + 1);
        self.sections
            .div_ceil(threads)
            .next_multiple_of(LANES)
            .max(LANES)
    }

    /// `job(chunk, item)` for each item (at most one per thread in use): item 0 on the
    /// calling thread, the others on the pool's workers. Without a pool the items are not
    /// collected (no allocation).
    fn run_chunks<T: Send>(&self, items: impl Iterator<Item = T>, job: impl Fn(usize, T) + Sync) {
        match &self.workers.pool {
            Some(pool) => {
                pool.run(items.collect(), job);
            }
            None => items.enumerate().for_each(|(c, i)| job(c, i)),
        }
    }

    /// The states of lane group `g` (sections `g·LANES`.., padded), component-major.
    fn group(&self, g: usize) -> &[Lane] {
        &self.states[g * self.dim..(g + 1) * self.dim]
    }

    fn state(&self, section: usize) -> StateView<'_> {
        let slot = self.slot_of[section];
        StateView {
            group: self.group(slot / LANES),
            lane: slot % LANES,
        }
    }

    /// Section `section`'s state into `x`.
    fn gather_state(&self, section: usize, x: &mut [f64]) {
        let slot = self.slot_of[section];
        gather(self.group(slot / LANES), slot % LANES, x);
    }

    /// The section at each slot.
    fn sections_at(&self) -> &[usize] {
        &self.section_at
    }

    /// RK4 steps taken by section `section`.
    fn steps(&self, section: usize) -> u64 {
        self.steps[self.slot_of[section]]
    }

    /// The sections at the slots of lane group `g`.
    pub(crate) fn group_sections(&self, g: usize) -> &[usize] {
        let end = ((g + 1) * LANES).min(self.sections);
        &self.section_at[(g * LANES).min(end)..end]
    }

    /// The lane groups formed again, if due: the sections sorted by
    /// [`BatchSystem::group_key`] (ties in index order) and moved to their new slots. The
    /// results do not depend on the grouping, bit for bit: each lane is its section's run.
    fn regroup<S: BatchSystem>(&mut self, sys: &S, inputs: &[S::Input]) {
        if self.regroup_in > 0 {
            self.regroup_in -= 1;
            return;
        }
        self.regroup_in = REGROUP_EVERY - 1;
        let (mut keys, mut steps) = std::mem::take(&mut self.regroup_scratch);
        keys.clear();
        for (s, input) in inputs.iter().enumerate() {
            match sys.group_key(input, self.state(s)) {
                Some(key) => keys.push((key, s)),
                None => {
                    self.regroup_scratch = (keys, steps);
                    return;
                }
            }
        }
        keys.sort_unstable_by(|(a, s), (b, t)| {
            let key = a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]));
            key.then(s.cmp(t))
        });
        steps.resize(self.sections, 0);
        let dim = self.dim;
        for (slot, &(_, s)) in keys.iter().enumerate() {
            let old = self.slot_of[s];
            let (from, to) = (
                &self.states[old / LANES * dim..],
                &mut self.next[slot / LANES * dim..],
            );
            for (to, from) in to[..dim].iter_mut().zip(&from[..dim]) {
                to[slot % LANES] = from[old % LANES];
            }
            steps[slot] = self.steps[old];
            self.section_at[slot] = s;
        }
        for (slot, &s) in self.section_at.iter().enumerate() {
            self.slot_of[s] = slot;
        }
        std::mem::swap(&mut self.states, &mut self.next);
        std::mem::swap(&mut self.steps, &mut steps);
        self.regroup_scratch = (keys, steps);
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
    /// section keeps its state before the advance and the batch stops there (an FMU then
    /// discards the step), the first diverging section named.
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
        if !self.workers.started {
            self.start_workers();
        }
        self.regroup(sys, inputs);
        let (t, dim) = (self.time, self.dim);
        let scratch = LANE_BUFFERS * dim;
        let found = match &self.workers.pool {
            None => {
                let chunk = Chunk {
                    states: &self.states,
                    next: &mut self.next,
                    steps: &mut self.steps,
                    sections: &self.section_at,
                    inputs,
                    scratch: &mut self.lane_scratch[..scratch],
                };
                advance_sections(sys, t, span, chunk)
            }
            Some(pool) => {
                // one chunk per thread, each with its scratch (`start_workers` sized it)
                let per = self.chunk_sections();
                let lanes = per / LANES * dim;
                let chunks: Vec<_> = self
                    .states
                    .chunks(lanes)
                    .zip(self.next.chunks_mut(lanes))
                    .zip(self.steps.chunks_mut(per))
                    .zip(self.section_at.chunks(per))
                    .zip(self.lane_scratch.chunks_mut(scratch))
                    .map(|((((states, next), steps), sections), scratch)| Chunk {
                        states,
                        next,
                        steps,
                        sections,
                        inputs,
                        scratch,
                    })
                    .collect();
                debug_assert_eq!(chunks.len(), self.sections.div_ceil(per));
                let found = pool.run(chunks, |_, chunk| advance_sections(sys, t, span, chunk));
                // the first diverging section in index order, as on one thread
                found
                    .into_iter()
                    .flatten()
                    .min_by_key(|(section, _)| *section)
            }
        };
        if let Some((section, reason)) = found {
            self.diverged = Some(t);
            return Err(BatchError::Diverged {
                time: t,
                section,
                reason,
            });
        }
        std::mem::swap(&mut self.states, &mut self.next);
        self.time += span;
        Ok(())
    }

    fn snapshot(&self, outside_table: &[u64]) -> BatchSnapshot {
        BatchSnapshot {
            time: self.time,
            states: (0..self.sections)
                .flat_map(|s| self.state(s).to_vec())
                .collect(),
            steps: (0..self.sections).map(|s| self.steps(s)).collect(),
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
        for (section, x) in s.states.chunks_exact(dim).enumerate() {
            let slot = self.slot_of[section];
            scatter(
                x,
                slot % LANES,
                group_mut(&mut self.states, dim, slot / LANES),
            );
            self.steps[slot] = s.steps[section];
        }
        self.time = s.time;
        self.diverged = s.diverged;
        Ok(())
    }
}

/// Lane group `g` of lane storage of `dim` components.
fn group_mut(lanes: &mut [Lane], dim: usize, g: usize) -> &mut [Lane] {
    &mut lanes[g * dim..(g + 1) * dim]
}

/// Lane `l` of a group's states (lane form) into `x`.
#[inline(always)]
fn gather(group: &[Lane], l: usize, x: &mut [f64]) {
    for (v, c) in x.iter_mut().zip(group) {
        *v = c[l];
    }
}

/// `x` into lane `l` of a group's states (lane form).
#[inline(always)]
fn scatter(x: &[f64], l: usize, group: &mut [Lane]) {
    for (v, c) in x.iter().zip(group) {
        c[l] = *v;
    }
}

/// Consecutive lane groups of a batch, the part one thread advances.
struct Chunk<'a, I> {
    /// The groups' states before the advance.
    states: &'a [Lane],
    /// Their states after it.
    next: &'a mut [Lane],
    /// Their step counts, per slot.
    steps: &'a mut [u64],
    /// The section at each of their slots.
    sections: &'a [usize],
    /// Every section's input, by section.
    inputs: &'a [I],
    /// [`LANE_BUFFERS`] × dim lanes.
    scratch: &'a mut [Lane],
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
        states,
        next,
        steps,
        sections,
        inputs,
        scratch,
    } = chunk;
    let dim = sys.dim();
    let mut found = None;
    let mut winds = WindLanes::default();
    let groups = states
        .chunks(dim)
        .zip(next.chunks_mut(dim))
        .zip(sections.chunks(LANES))
        .zip(steps.chunks_mut(LANES));
    for (((before, x), ids), steps) in groups {
        let mut group = None;
        let inputs = group_inputs(inputs, ids, &mut group);
        let reason = match lane_plan(sys, span, inputs, &mut winds) {
            Some(plan) => {
                x.copy_from_slice(before);
                advance_lanes(sys, &winds, span, plan, x, scratch, steps);
                // a lane plan has checked that no section of the group is refused
                if sys.lanes_sound(x) {
                    None
                } else {
                    first_unsound(sys, inputs, ids, x, scratch)
                }
            }
            None => advance_each(sys, t, span, (inputs, ids), (before, x), scratch, steps),
        };
        found = earliest(found, reason);
    }
    found
}

/// The inputs of the sections `ids` (at most [`LANES`], at least one): a slice of `inputs`
/// if they are consecutive, else gathered into `group`.
#[inline(always)]
pub(crate) fn group_inputs<'a, I: Copy>(
    inputs: &'a [I],
    ids: &[usize],
    group: &'a mut Option<[I; LANES]>,
) -> &'a [I] {
    let (first, len) = (ids[0], ids.len());
    if ids.iter().enumerate().all(|(l, &s)| s == first + l) {
        return &inputs[first..first + len];
    }
    let gathered = group.insert(std::array::from_fn(|l| inputs[ids[l.min(len - 1)]]));
    &gathered[..len]
}

/// Of two divergences (section, reason), the one of the lower section index.
fn earliest(a: Option<(usize, String)>, b: Option<(usize, String)>) -> Option<(usize, String)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// `n` RK4 steps of a lane group together, in place in `x` (lane form), the stages of
/// sections with RM states in `scratch`.
fn advance_lanes<S: BatchSystem>(
    sys: &S,
    winds: &WindLanes,
    span: f64,
    (form, n): (LaneForm, usize),
    x: &mut [Lane],
    scratch: &mut [Lane],
    steps: &mut [u64],
) {
    let h = span / n as f64;
    match form {
        LaneForm::Qstc => {
            let x = <&mut LaneState>::try_from(x).expect("a QSTC-only group has QSTC_DIM states");
            let (stages, _) = scratch.as_chunks_mut::<QSTC_DIM>();
            let stages = stages
                .first_chunk_mut::<4>()
                .expect("the scratch holds 5 states of a group");
            sys.steps_lanes(winds, h, n, x, stages);
        }
        LaneForm::Rm => sys.steps_lanes_rm(winds, h, n, x, scratch),
    }
    for steps in steps {
        *steps += n as u64;
    }
}

/// Of the sections `ids` of a group (states `x`, lane form), the lowest that is refused or
/// diverged, and why.
fn first_unsound<S: BatchSystem>(
    sys: &S,
    inputs: &[S::Input],
    ids: &[usize],
    x: &[Lane],
    scratch: &mut [Lane],
) -> Option<(usize, String)> {
    let state = &mut scratch.as_flattened_mut()[..sys.dim()];
    let mut found = None;
    for (l, (input, &s)) in inputs.iter().zip(ids).enumerate() {
        gather(x, l, state);
        let reason = sys.refused(input).or_else(|| sys.diverged(state));
        found = earliest(found, reason.map(|r| (s, r)));
    }
    found
}

/// The sections `ids` of a group one by one from the states `before` into `after` (lane
/// form); the lowest that is refused or diverged, and why.
fn advance_each<S: BatchSystem>(
    sys: &S,
    t: f64,
    span: f64,
    (inputs, ids): (&[S::Input], &[usize]),
    (before, after): (&[Lane], &mut [Lane]),
    scratch: &mut [Lane],
    steps: &mut [u64],
) -> Option<(usize, String)> {
    let mut found = None;
    for (l, ((input, &s), steps)) in inputs.iter().zip(ids).zip(steps).enumerate() {
        let reason = advance_one(
            sys,
            t,
            span,
            input,
            (before, &mut *after, l),
            scratch,
            steps,
        );
        found = earliest(found, reason.map(|r| (s, r)));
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

/// One section's RK4 advance from lane `l` of the group states `before` into lane `l` of
/// `after` (lane form), its state and stages in `scratch`; a refused section stays. Returns
/// why the section is refused or diverged, if it is.
fn advance_one<S: BatchSystem>(
    sys: &S,
    t: f64,
    span: f64,
    input: &S::Input,
    (before, after, l): (&[Lane], &mut [Lane], usize),
    scratch: &mut [Lane],
    steps: &mut u64,
) -> Option<String> {
    let dim = sys.dim();
    let (x, rest) = scratch.as_flattened_mut().split_at_mut(dim);
    let (k1, rest) = rest.split_at_mut(dim);
    let (k2, rest) = rest.split_at_mut(dim);
    let (k3, rest) = rest.split_at_mut(dim);
    let (k4, rest) = rest.split_at_mut(dim);
    let tmp = &mut rest[..dim];
    gather(before, l, x);
    if let Some(reason) = sys.refused(input) {
        scatter(x, l, after);
        return Some(reason);
    }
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
    scatter(x, l, after);
    *steps += n as u64;
    sys.diverged(x)
}
