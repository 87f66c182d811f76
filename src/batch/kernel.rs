//! The kernels of a [`super::SectionBatch`]: the RK4 steps of one group of
//! [`crate::section::LANES`] sections, QSTC-only ([`LaneSteps`]) or with RM states
//! ([`RmLaneSteps`]), and the right-hand side of one section that advances alone
//! ([`SectionRhs`]: the N mod [`LANES`] remainder, sections in still air or in groups of
//! different step counts), compiled either for the x86-64 baseline (SSE2, 2 doubles per
//! instruction) or, in [`steps_avx2`], [`rm_steps_avx2`] and [`rhs_avx2`], with AVX2 enabled
//! (4 doubles per instruction). Both builds run the same source, its hot callees
//! `#[inline(always)]` so that they are compiled into each (a function left as a call runs
//! its baseline build). AVX2 only, no FMA: Rust
//! never contracts a multiply and an add, nor reorders a sum, and every vector operation
//! used (add, multiply, divide, square root, compare, select, min/max, conversion of an
//! in-range value) rounds as its scalar and SSE2 forms, so both builds give the same bits.
//! Not AVX-512: the same source built with `avx512f,avx512vl` ran slower on this project's
//! Zen 4 host (`bench_kernels`, 8 lanes: QSTC-only +10 %, full model +11 %).
//!
//! Calling an AVX2 build needs `unsafe` (the CPU must have AVX2), which this crate allows
//! only in its FFI layer: `aerodeck::fmi2::lane_kernel` checks the CPU and hands out
//! [`LaneKernel::Avx2`] with safe wrappers.

use super::{LaneStages, LaneState};
use crate::integrate::{step_lane_slices, step_lanes, LaneRhs, LaneSliceRhs};
use crate::section::{Lane, SectionModel, SectionOutputs, WindLanes, LANES};
use crate::wind::WindSample;

/// `steps(model, winds, h, n, x, stages)`: `n` RK4 steps of `h` \[s\] of the
/// [`crate::section::LANES`] QSTC-only sections of states `x` in winds `winds` (from
/// [`SectionModel::wind_lanes`]), the stages in `stages`.
pub type LaneSteps = fn(&SectionModel, &WindLanes, f64, usize, &mut LaneState, &mut LaneStages);

/// `steps(model, winds, h, n, x, scratch)`: `n` RK4 steps of `h` \[s\] of the
/// [`crate::section::LANES`] sections with RM states of states `x` (lane form, the layout's
/// dim components) in winds `winds`, the stages in `scratch` (5 × dim lanes).
pub type RmLaneSteps = fn(&SectionModel, &WindLanes, f64, usize, &mut [Lane], &mut [Lane]);

/// `rhs(model, wind, x, dx)`: [`SectionModel::rhs_slices`] of one section, dx [1/s × the
/// state's unit] at state `x`.
pub type SectionRhs = fn(&SectionModel, &WindSample, &[f64], &mut [f64]);

/// `outputs(model, samples, winds, x, dx)`: [`SectionModel::outputs_lanes`] of the
/// [`LANES`] sections of states `x` (lane form) in winds `samples` (lane form `winds`), their
/// derivatives into `dx`.
pub type LaneOutputs = fn(
    &SectionModel,
    &[WindSample],
    &WindLanes,
    &[Lane],
    &mut [Lane],
) -> Option<[SectionOutputs; LANES]>;

/// The AVX2 builds of the kernels, behind wrappers that checked the CPU.
#[derive(Debug, Clone, Copy)]
pub struct Avx2Kernels {
    pub steps: LaneSteps,
    pub rm_steps: RmLaneSteps,
    pub rhs: SectionRhs,
    pub outputs: LaneOutputs,
}

/// Which build of the kernels a [`super::SectionBatch`] advances with. The results are the
/// same bit for bit; only the speed differs.
#[derive(Debug, Clone, Copy, Default)]
pub enum LaneKernel {
    /// Compiled for the build's target (the x86-64 baseline: SSE2).
    #[default]
    Baseline,
    /// The AVX2 builds of the lane steps and of the one-section right-hand side, behind
    /// wrappers that checked the CPU (`aerodeck::fmi2::lane_kernel`).
    Avx2(Avx2Kernels),
}

impl LaneKernel {
    /// "baseline" or "avx2".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Baseline => "baseline",
            Self::Avx2(..) => "avx2",
        }
    }

    /// `n` RK4 steps of `h` [s] of the lanes `x`, the stages in `stages` (see [`LaneSteps`]).
    #[inline]
    pub(crate) fn steps(
        self,
        model: &SectionModel,
        winds: &WindLanes,
        h: f64,
        n: usize,
        x: &mut LaneState,
        stages: &mut LaneStages,
    ) {
        match self {
            Self::Baseline => steps(model, winds, h, n, x, stages),
            Self::Avx2(k) => (k.steps)(model, winds, h, n, x, stages),
        }
    }

    /// `n` RK4 steps of `h` [s] of lanes with RM states (see [`RmLaneSteps`]).
    #[inline]
    pub(crate) fn rm_steps(
        self,
        model: &SectionModel,
        winds: &WindLanes,
        h: f64,
        n: usize,
        x: &mut [Lane],
        scratch: &mut [Lane],
    ) {
        match self {
            Self::Baseline => rm_steps(model, winds, h, n, x, scratch),
            Self::Avx2(k) => (k.rm_steps)(model, winds, h, n, x, scratch),
        }
    }

    /// The outputs of a lane group (see [`LaneOutputs`]).
    #[inline]
    pub(crate) fn outputs(
        self,
        model: &SectionModel,
        samples: &[WindSample],
        winds: &WindLanes,
        x: &[Lane],
        dx: &mut [Lane],
    ) -> Option<[SectionOutputs; LANES]> {
        match self {
            Self::Baseline => model.outputs_lanes(samples, winds, x, dx),
            Self::Avx2(k) => (k.outputs)(model, samples, winds, x, dx),
        }
    }

    /// The right-hand side of one section (see [`SectionRhs`]).
    #[inline(always)]
    pub(crate) fn rhs(self, model: &SectionModel, wind: &WindSample, x: &[f64], dx: &mut [f64]) {
        match self {
            Self::Baseline => model.rhs_slices(x, wind, dx),
            Self::Avx2(k) => (k.rhs)(model, wind, x, dx),
        }
    }
}

/// The QSTC-only right-hand side of a lane group in its winds.
struct Qstc<'a> {
    model: &'a SectionModel,
    winds: &'a WindLanes,
}

impl LaneRhs<{ crate::section::QSTC_DIM }, { crate::section::LANES }> for Qstc<'_> {
    #[inline(always)]
    fn rhs(&self, x: &LaneState, dx: &mut LaneState) {
        self.model.rhs_lanes(self.winds, x, dx);
    }
}

/// The right-hand side of a lane group with RM states in its winds.
struct WithRm<'a> {
    model: &'a SectionModel,
    winds: &'a WindLanes,
}

impl LaneSliceRhs<LANES> for WithRm<'_> {
    #[inline(always)]
    fn rhs(&self, x: &[Lane], dx: &mut [Lane]) {
        self.model.rhs_lanes_rm(self.winds, x, dx);
    }
}

/// The steps of [`RmLaneSteps`], inlined into each kernel.
#[inline(always)]
fn rm_steps(
    model: &SectionModel,
    winds: &WindLanes,
    h: f64,
    n: usize,
    x: &mut [Lane],
    scratch: &mut [Lane],
) {
    let f = WithRm { model, winds };
    let dim = x.len();
    let (k1, rest) = scratch.split_at_mut(dim);
    let (k2, rest) = rest.split_at_mut(dim);
    let (k3, rest) = rest.split_at_mut(dim);
    let (k4, rest) = rest.split_at_mut(dim);
    let tmp = &mut rest[..dim];
    for _ in 0..n {
        step_lane_slices(
            &f,
            x,
            h,
            [&mut *k1, &mut *k2, &mut *k3, &mut *k4, &mut *tmp],
        );
    }
}

/// The steps of [`LaneSteps`], inlined into each kernel (a trait, not a closure: a closure
/// left as a call runs its baseline build).
#[inline(always)]
fn steps(
    model: &SectionModel,
    winds: &WindLanes,
    h: f64,
    n: usize,
    x: &mut LaneState,
    stages: &mut LaneStages,
) {
    let f = Qstc { model, winds };
    for _ in 0..n {
        step_lanes(&f, x, h, stages);
    }
}

/// [`LaneSteps`] compiled with AVX2 (no FMA): the same bits as the baseline kernel.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn steps_avx2(
    model: &SectionModel,
    winds: &WindLanes,
    h: f64,
    n: usize,
    x: &mut LaneState,
    stages: &mut LaneStages,
) {
    steps(model, winds, h, n, x, stages);
}

/// [`RmLaneSteps`] compiled with AVX2 (no FMA).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn rm_steps_avx2(
    model: &SectionModel,
    winds: &WindLanes,
    h: f64,
    n: usize,
    x: &mut [Lane],
    scratch: &mut [Lane],
) {
    rm_steps(model, winds, h, n, x, scratch);
}

/// [`SectionRhs`] compiled with AVX2 (no FMA).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn rhs_avx2(model: &SectionModel, wind: &WindSample, x: &[f64], dx: &mut [f64]) {
    model.rhs_slices(x, wind, dx);
}

/// [`LaneOutputs`] compiled with AVX2 (no FMA).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn outputs_avx2(
    model: &SectionModel,
    samples: &[WindSample],
    winds: &WindLanes,
    x: &[Lane],
    dx: &mut [Lane],
) -> Option<[SectionOutputs; LANES]> {
    model.outputs_lanes(samples, winds, x, dx)
}
