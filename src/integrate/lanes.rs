//! RK4 on structure-of-arrays lanes: `D` state components of `L` independent systems
//! (`x[j][l]`, component j of system l) stepped together with one step size, so each
//! stage is a fixed-width loop that vectorises. Per lane the operations are those of
//! [`super::step_slices`], in the same order: a lane's result equals the single run's bit
//! for bit.

/// `D` state components of `L` systems.
pub type Lanes<const D: usize, const L: usize> = [[f64; L]; D];

/// The right-hand side f of lanes of systems.
pub trait LaneRhs<const D: usize, const L: usize> {
    /// `dx` = f(x) of every lane. Implement it `#[inline(always)]`: then a caller compiled
    /// with more target features (an AVX2 build) compiles it with them too.
    fn rhs(&self, x: &Lanes<D, L>, dx: &mut Lanes<D, L>);
}

/// One RK4 step of every lane of `x` by `h` \[s\], the stages' derivatives in `k` (its
/// values on entry unused: the caller's buffer, so a step does not clear 4 × D × L doubles).
#[inline(always)]
pub fn step_lanes<const D: usize, const L: usize>(
    f: &impl LaneRhs<D, L>,
    x: &mut Lanes<D, L>,
    h: f64,
    k: &mut [Lanes<D, L>; 4],
) {
    let mut at = *x;
    let shift = stage_shifts(h);
    // the stages as a loop: one call site, so the right-hand side is compiled once, not
    // four times (its inlined code would outgrow the instruction cache)
    for (s, k_s) in k.iter_mut().enumerate() {
        f.rhs(&at, k_s);
        if let Some(&c) = shift.get(s) {
            stage(&mut at, x, c, k_s);
        }
    }
    let [k1, k2, k3, k4] = &*k;
    let (a, b) = (h / 6.0, h / 3.0);
    for j in 0..D {
        for l in 0..L {
            x[j][l] += a * (k1[j][l] + k4[j][l]) + b * (k2[j][l] + k3[j][l]);
        }
    }
}

/// RK4's stage shifts: stage s + 1 is evaluated at x + c_s·k_s, c = (h/2, h/2, h).
#[inline(always)]
fn stage_shifts(h: f64) -> [f64; 3] {
    [0.5 * h, 0.5 * h, h]
}

/// `stage = x + c·k`.
#[inline(always)]
fn stage<const D: usize, const L: usize>(
    stage: &mut Lanes<D, L>,
    x: &Lanes<D, L>,
    c: f64,
    k: &Lanes<D, L>,
) {
    for j in 0..D {
        for l in 0..L {
            stage[j][l] = x[j][l] + c * k[j][l];
        }
    }
}

/// The right-hand side f of lanes of systems whose dimension is known at run time: `x[j][l]`
/// is component j of system l, as in [`Lanes`].
pub trait LaneSliceRhs<const L: usize> {
    /// `dx` = f(x) of every lane (`x` and `dx` of the same length). Implement it
    /// `#[inline(always)]`, as [`LaneRhs::rhs`].
    fn rhs(&self, x: &[[f64; L]], dx: &mut [[f64; L]]);
}

/// One RK4 step of every lane of `x` by `h` \[s\], the stages in `k1..k4` and `tmp` (each of
/// `x`'s length): [`step_lanes`] for a run-time dimension, the same operations per lane.
#[inline(always)]
pub fn step_lane_slices<const L: usize>(
    f: &impl LaneSliceRhs<L>,
    x: &mut [[f64; L]],
    h: f64,
    [k1, k2, k3, k4, tmp]: [&mut [[f64; L]]; 5],
) {
    // one call site of the right-hand side, as in [`step_lanes`]; the first stage reads `x`
    let shift = stage_shifts(h);
    for (s, k_s) in [&mut *k1, &mut *k2, &mut *k3, &mut *k4]
        .into_iter()
        .enumerate()
    {
        f.rhs(if s == 0 { x } else { tmp }, k_s);
        if let Some(&c) = shift.get(s) {
            stage_slices(tmp, x, c, k_s);
        }
    }
    let (a, b) = (h / 6.0, h / 3.0);
    // element-wise over the flat slices: a loop over components with the lanes unrolled
    // inside is vectorised across components, with a shuffle per element
    let (k1, k2) = (k1.as_flattened(), k2.as_flattened());
    let (k3, k4) = (k3.as_flattened(), k4.as_flattened());
    let stages = k1.iter().zip(k2).zip(k3.iter().zip(k4));
    for (x, ((k1, k2), (k3, k4))) in x.as_flattened_mut().iter_mut().zip(stages) {
        *x += a * (k1 + k4) + b * (k2 + k3);
    }
}

/// `stage = x + c·k` on lane slices, element-wise over the flat slices (as the last stage
/// of [`step_lane_slices`]).
#[inline(always)]
fn stage_slices<const L: usize>(stage: &mut [[f64; L]], x: &[[f64; L]], c: f64, k: &[[f64; L]]) {
    let (x, k) = (x.as_flattened(), k.as_flattened());
    for (s, (x, k)) in stage.as_flattened_mut().iter_mut().zip(x.iter().zip(k)) {
        *s = x + c * k;
    }
}
