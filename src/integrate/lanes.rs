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

/// One RK4 step of every lane of `x` by `h` \[s\].
#[inline(always)]
pub fn step_lanes<const D: usize, const L: usize>(
    f: &impl LaneRhs<D, L>,
    x: &mut Lanes<D, L>,
    h: f64,
) {
    let zero = [[0.0; L]; D];
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (zero, zero, zero, zero, zero);
    f.rhs(x, &mut k1);
    stage(&mut tmp, x, 0.5 * h, &k1);
    f.rhs(&tmp, &mut k2);
    stage(&mut tmp, x, 0.5 * h, &k2);
    f.rhs(&tmp, &mut k3);
    stage(&mut tmp, x, h, &k3);
    f.rhs(&tmp, &mut k4);
    let (a, b) = (h / 6.0, h / 3.0);
    for j in 0..D {
        for l in 0..L {
            x[j][l] += a * (k1[j][l] + k4[j][l]) + b * (k2[j][l] + k3[j][l]);
        }
    }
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
    f.rhs(x, k1);
    stage_slices(tmp, x, 0.5 * h, k1);
    f.rhs(tmp, k2);
    stage_slices(tmp, x, 0.5 * h, k2);
    f.rhs(tmp, k3);
    stage_slices(tmp, x, h, k3);
    f.rhs(tmp, k4);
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
