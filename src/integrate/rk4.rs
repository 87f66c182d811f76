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
        self.tmp.copy_from(x);
        self.tmp.axpy(0.5 * h, &self.k1, 1.0);
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k2);
        self.tmp.copy_from(x);
        self.tmp.axpy(0.5 * h, &self.k2, 1.0);
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k3);
        self.tmp.copy_from(x);
        self.tmp.axpy(h, &self.k3, 1.0);
        sys.rhs(t + h, &self.tmp, &mut self.k4);
        x.axpy(h / 6.0, &self.k1, 1.0);
        x.axpy(h / 3.0, &self.k2, 1.0);
        x.axpy(h / 3.0, &self.k3, 1.0);
        x.axpy(h / 6.0, &self.k4, 1.0);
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
