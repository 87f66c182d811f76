//! Dormand–Prince 5(4) with error control (Hairer, Nørsett & Wanner, Solving ODEs I,
//! §II.4; standard PI-free step controller with safety 0.9).

use super::OdeSystem;
use nalgebra::DVector;

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights (= last row of A, FSAL).
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// Embedded 4th-order weights.
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Counters of one adaptive advance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AdaptiveStats {
    pub accepted: usize,
    pub rejected: usize,
}

/// Adaptive Dormand–Prince stepper with preallocated stages.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    k: [DVector<f64>; 7],
    tmp: DVector<f64>,
    err: DVector<f64>,
    /// Relative tolerance [-].
    pub rtol: f64,
    /// Absolute tolerance [state units].
    pub atol: f64,
    /// Last accepted step size \[s\] (reused as the next first guess).
    pub h: f64,
}

impl Dopri5 {
    pub fn new(dim: usize, rtol: f64, atol: f64) -> Self {
        let z = DVector::zeros(dim);
        Self {
            k: std::array::from_fn(|_| z.clone()),
            tmp: z.clone(),
            err: z,
            rtol,
            atol,
            h: 0.0,
        }
    }

    /// Advance `x` from `t0` to `t1` with error control. Returns `None` if the step size
    /// underflows (the solution is blowing up).
    pub fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t0: f64,
        x: &mut DVector<f64>,
        t1: f64,
    ) -> Option<AdaptiveStats> {
        let mut stats = AdaptiveStats::default();
        let mut t = t0;
        let span = t1 - t0;
        if span <= 0.0 {
            return Some(stats);
        }
        if self.h <= 0.0 || self.h > span {
            self.h = span.min(1e-3 * span.max(1e-3));
        }
        while t < t1 {
            let last = t + self.h >= t1 - 1e-12 * span.abs().max(1.0);
            let h = if last { t1 - t } else { self.h };
            let err = self.try_step(sys, t, x, h);
            if !err.is_finite() {
                self.h = h * 0.1;
                stats.rejected += 1;
                if self.h < 1e-14 * span.max(1.0) {
                    return None;
                }
                continue;
            }
            if err <= 1.0 {
                t = if last { t1 } else { t + h };
                x.copy_from(&self.tmp);
                stats.accepted += 1;
                let factor = if err == 0.0 {
                    5.0
                } else {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                };
                if !last {
                    self.h = h * factor;
                } else {
                    self.h = self.h.max(h * factor);
                }
            } else {
                stats.rejected += 1;
                self.h = h * (0.9 * err.powf(-0.2)).clamp(0.1, 1.0);
                if self.h < 1e-14 * span.max(1.0) {
                    return None;
                }
            }
        }
        Some(stats)
    }

    /// One trial step; the 5th-order result goes to `tmp`; returns the scaled error norm.
    fn try_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        x: &DVector<f64>,
        h: f64,
    ) -> f64 {
        sys.rhs(t, x, &mut self.k[0]);
        for s in 1..7 {
            self.tmp.copy_from(x);
            for (j, &a) in A[s].iter().enumerate().take(s) {
                if a != 0.0 {
                    self.tmp.axpy(h * a, &self.k[j], 1.0);
                }
            }
            let (done, rest) = self.k.split_at_mut(s);
            let _ = done;
            sys.rhs(t + C[s] * h, &self.tmp, &mut rest[0]);
        }
        // tmp holds the stage-7 argument = 5th-order solution (FSAL)
        self.err.fill(0.0);
        for s in 0..7 {
            let d = B5[s] - B4[s];
            if d != 0.0 {
                self.err.axpy(h * d, &self.k[s], 1.0);
            }
        }
        let n = x.len() as f64;
        let mut sum = 0.0;
        for i in 0..x.len() {
            let scale = self.atol + self.rtol * x[i].abs().max(self.tmp[i].abs());
            let e = self.err[i] / scale;
            sum += e * e;
        }
        (sum / n).sqrt()
    }
}
