//! The lane kernel: the RK4 steps of one group of [`crate::section::LANES`] QSTC-only sections, compiled
//! either for the x86-64 baseline (SSE2, 2 doubles per instruction) or, in [`steps_avx2`],
//! with AVX2 enabled (4 doubles per instruction). Both run the same source: the lane loops
//! of [`SectionModel::rhs_lanes`] and [`step_lanes`], inlined into each. AVX2 only, no FMA:
//! Rust never contracts a multiply and an add, and every vector operation used (add,
//! multiply, divide, square root, compare, select, min/max, conversion of an in-range value)
//! rounds as its scalar and SSE2 forms, so both kernels give the same bits.
//!
//! Calling [`steps_avx2`] needs `unsafe` (the CPU must have AVX2), which this crate allows
//! only in its FFI layer: `aerodeck::fmi2::lane_kernel` checks the CPU and hands out
//! [`LaneKernel::Avx2`] with a safe wrapper.

use super::LaneState;
use crate::integrate::{step_lanes, LaneRhs};
use crate::section::{SectionModel, WindLanes};

/// `steps(model, winds, h, n, x)`: `n` RK4 steps of `h` [s] of the [`crate::section::LANES`] QSTC-only
/// sections of states `x` in winds `winds` (from [`SectionModel::wind_lanes`]).
pub type LaneSteps = fn(&SectionModel, &WindLanes, f64, usize, &mut LaneState);

/// Which code advances the lane groups of a [`super::SectionBatch`]. The results are the
/// same bit for bit; only the speed differs.
#[derive(Debug, Clone, Copy, Default)]
pub enum LaneKernel {
    /// Compiled for the build's target (the x86-64 baseline: SSE2).
    #[default]
    Baseline,
    /// The AVX2 build of the same steps, behind a wrapper that checked the CPU
    /// (`aerodeck::fmi2::lane_kernel`).
    Avx2(LaneSteps),
}

impl LaneKernel {
    /// "baseline" or "avx2".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Baseline => "baseline",
            Self::Avx2(_) => "avx2",
        }
    }

    /// `n` RK4 steps of `h` [s] of the lanes `x` (see [`LaneSteps`]).
    #[inline]
    pub(crate) fn steps(
        self,
        model: &SectionModel,
        winds: &WindLanes,
        h: f64,
        n: usize,
        x: &mut LaneState,
    ) {
        match self {
            Self::Baseline => steps(model, winds, h, n, x),
            Self::Avx2(f) => f(model, winds, h, n, x),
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

/// The steps of [`LaneSteps`], inlined into each kernel (no closure: a closure's body is
/// compiled once, without the caller's target features).
#[inline(always)]
fn steps(model: &SectionModel, winds: &WindLanes, h: f64, n: usize, x: &mut LaneState) {
    let f = Qstc { model, winds };
    for _ in 0..n {
        step_lanes(&f, x, h);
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
) {
    steps(model, winds, h, n, x);
}
