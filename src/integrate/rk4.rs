//! Classical fixed-step fourth-order Runge–Kutta.

use super::OdeSystem;
use nalgebra::DVector;

/// RK4 stepper with preallocated stages.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: DVector<f64>,
    k2: DVector<f64>,
    k3: DVector<f64>,
    k4: DVector<f64>,
    tmp: DVector<f64>,
}

impl Rk4 {
    pub fn new(dim: usize) -> Self {
        let z = DVector::zeros(dim);
        Self {
            k1: z.clone(),
            k2: z.clone(),
            k3: z.clone(),
            k4: z.clone(),
            tmp: z,
        }
    }

    /// Advance `x` from `t` by `h` in place.
    #[inline]
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, x: &mut DVector<f64>, h: f64) {
        sys.rhs(t, x, &mut self.k1);
        stage(
            self.tmp.as_mut_slice(),
            x.as_slice(),
            0.5 * h,
            self.k1.as_slice(),
        );
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k2);
        stage(
            self.tmp.as_mut_slice(),
            x.as_slice(),
            0.5 * h,
            self.k2.as_slice(),
        );
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k3);
        stage(self.tmp.as_mut_slice(), x.as_slice(), h, self.k3.as_slice());
        sys.rhs(t + h, &self.tmp, &mut self.k4);
        combine(
            x.as_mut_slice(),
            h,
            [&self.k1, &self.k2, &self.k3, &self.k4].map(|k| k.as_slice()),
        );
    }

    /// Advance by `n` equal sub-steps covering `span`.
    pub fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        x: &mut DVector<f64>,
        span: f64,
        n: usize,
    ) {
        let h = span / n as f64;
        for k in 0..n {
            self.step(sys, t + k as f64 * h, x, h);
        }
    }
}

/// Number of equal sub-steps of at most `step` \[s\] that cover `span` \[s\] (at least one; a
/// span a rounding error above a multiple of `step` takes no extra sub-step).
pub fn substeps(span: f64, step: f64) -> usize {
    (span / step - 1e-9).ceil().max(1.0) as usize
}

/// One RK4 step of `x` from `t` by `h` on slices, the stages of [`Rk4::step`]:
/// `rhs(t, x, dx)` writes f(t, x); `stages` are 5 buffers of `x.len()` (k1..k4, tmp).
#[inline]
pub fn step_slices<F: FnMut(f64, &[f64], &mut [f64])>(
    mut rhs: F,
    t: f64,
    x: &mut [f64],
    h: f64,
    [k1, k2, k3, k4, tmp]: [&mut [f64]; 5],
) {
    rhs(t, x, k1);
    stage(tmp, x, 0.5 * h, k1);
    rhs(t + 0.5 * h, tmp, k2);
    stage(tmp, x, 0.5 * h, k2);
    rhs(t + 0.5 * h, tmp, k3);
    stage(tmp, x, h, k3);
    rhs(t + h, tmp, k4);
    combine(x, h, [k1, k2, k3, k4]);
}

/// `x += h/6·(k1 + k4) + h/3·(k2 + k3)`.
#[inline]
fn combine(x: &mut [f64], h: f64, [k1, k2, k3, k4]: [&[f64]; 4]) {
    let (a, b) = (h / 6.0, h / 3.0);
    let stages = k1.iter().zip(k2).zip(k3.iter().zip(k4));
    for (xi, ((k1, k2), (k3, k4))) in x.iter_mut().zip(stages) {
        *xi += a * (k1 + k4) + b * (k2 + k3);
    }
}

/// `stage = x + c·k` in one pass.
#[inline]
fn stage(stage: &mut [f64], x: &[f64], c: f64, k: &[f64]) {
    for (s, (x, k)) in stage.iter_mut().zip(x.iter().zip(k)) {
        *s = x + c * k;
    }
}
