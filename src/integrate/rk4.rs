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
        stage(&mut self.tmp, x, 0.5 * h, &self.k1);
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k2);
        stage(&mut self.tmp, x, 0.5 * h, &self.k2);
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k3);
        stage(&mut self.tmp, x, h, &self.k3);
        sys.rhs(t + h, &self.tmp, &mut self.k4);
        let (a, b) = (h / 6.0, h / 3.0);
        let (k1, k2, k3, k4) = (
            self.k1.as_slice(),
            self.k2.as_slice(),
            self.k3.as_slice(),
            self.k4.as_slice(),
        );
        let stages = k1.iter().zip(k2).zip(k3.iter().zip(k4));
        for (xi, ((k1, k2), (k3, k4))) in x.as_mut_slice().iter_mut().zip(stages) {
            *xi += a * (k1 + k4) + b * (k2 + k3);
        }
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

/// `stage = x + c·k` in one pass.
#[inline]
fn stage(stage: &mut DVector<f64>, x: &DVector<f64>, c: f64, k: &DVector<f64>) {
    for (s, (x, k)) in stage
        .as_mut_slice()
        .iter_mut()
        .zip(x.as_slice().iter().zip(k.as_slice()))
    {
        *s = x + c * k;
    }
}
