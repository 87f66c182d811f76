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

/// One RK4 step of every lane of `x` by `h` [s].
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
