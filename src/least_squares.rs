//! Levenberg–Marquardt with Marquardt's diagonal scaling and a finite-difference Jacobian:
//! the crate's one nonlinear least-squares solver (the RM identification and the
//! discrepancy workflow's fits configure it through [`Options`]).

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// How the Jacobian is differenced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Differences {
    /// Central differences with step `relative`·(1 + |p_j|).
    Central { relative: f64 },
    /// Forward differences with the absolute step `step` (on parameters that are already
    /// logarithms, a relative step in the physical value).
    Forward { step: f64 },
}

/// Settings of [`minimise`]; the damping μ multiplies diag(JᵀJ) (Marquardt's scaling).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Iterations (Jacobian evaluations) at most.
    pub max_iterations: usize,
    pub differences: Differences,
    /// Jacobian columns evaluated on scoped threads, one per parameter (for residuals that
    /// each run a simulation).
    pub parallel_jacobian: bool,
    /// μ at the start.
    pub initial_damping: f64,
    /// μ is multiplied by this after a rejected trial step.
    pub damping_growth: f64,
    /// μ is divided by this after an accepted step, down to `min_damping`.
    pub damping_decrease: f64,
    pub min_damping: f64,
    /// No trial with μ at or above this: the iteration ends without a step.
    pub max_damping: f64,
    /// Trial steps per iteration at most.
    pub max_trials: usize,
    /// Each component of a step is clamped to ±`max_step`.
    pub max_step: f64,
    /// The iteration stops after a step that lowers the cost by less than this fraction.
    pub min_relative_decrease: f64,
}

/// Why [`minimise`] could not start.
#[derive(Debug, Error, Clone, Copy, PartialEq, Eq)]
pub enum SolveError {
    #[error("the residuals are not defined at the starting parameters")]
    InadmissibleStart,
    #[error("the residuals are not defined at a finite-difference step from the start")]
    InadmissibleJacobian,
}

/// The result of [`minimise`].
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub params: Vec<f64>,
    /// Σr² at `params`.
    pub cost: f64,
    /// The last Jacobian evaluated (at the start of the last iteration).
    pub jacobian: DMatrix<f64>,
}

/// Residuals: write the m residuals of parameters `p` into `out`; `false` when `p` is
/// outside the admissible set (a trial there counts as rejected).
pub trait Residuals: Sync {
    fn eval(&self, p: &[f64], out: &mut DVector<f64>) -> bool;
}

impl<F: Fn(&[f64], &mut DVector<f64>) -> bool + Sync> Residuals for F {
    fn eval(&self, p: &[f64], out: &mut DVector<f64>) -> bool {
        self(p, out)
    }
}

/// Minimise Σr² over the `m` residuals from `p0`.
pub fn minimise(
    p0: &[f64],
    m: usize,
    residuals: &dyn Residuals,
    options: &Options,
) -> Result<Solution, SolveError> {
    let mut r = DVector::zeros(m);
    if !residuals.eval(p0, &mut r) {
        return Err(SolveError::InadmissibleStart);
    }
    minimise_from(p0, r, residuals, options)
}

/// [`minimise`] from `p0` whose residuals `r0` are already known (their length is m).
pub fn minimise_from(
    p0: &[f64],
    r0: DVector<f64>,
    residuals: &dyn Residuals,
    options: &Options,
) -> Result<Solution, SolveError> {
    let (n, m) = (p0.len(), r0.len());
    let mut p = DVector::from_column_slice(p0);
    let mut r = r0;
    let mut cost = r.norm_squared();
    let mut mu = options.initial_damping;
    let mut trial_r = DVector::zeros(m);
    let mut jac = DMatrix::zeros(m, n);
    for iteration in 0..options.max_iterations {
        if !jacobian(&p, &r, residuals, options, &mut jac) {
            if iteration == 0 {
                return Err(SolveError::InadmissibleJacobian);
            }
            break;
        }
        let jtj = jac.transpose() * &jac;
        let grad = jac.transpose() * &r;
        let mut improved = false;
        for _ in 0..options.max_trials {
            if mu >= options.max_damping {
                break;
            }
            let mut lhs = jtj.clone();
            for j in 0..n {
                lhs[(j, j)] += mu * jtj[(j, j)].max(1e-12);
            }
            let Some(step) = lhs.cholesky().map(|c| c.solve(&(-&grad))) else {
                mu *= options.damping_growth;
                continue;
            };
            let trial = &p + step.map(|d| d.clamp(-options.max_step, options.max_step));
            let trial_cost = if residuals.eval(trial.as_slice(), &mut trial_r) {
                trial_r.norm_squared()
            } else {
                f64::INFINITY
            };
            if trial_cost.is_finite() && trial_cost < cost {
                let relative = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
                p = trial;
                std::mem::swap(&mut r, &mut trial_r);
                cost = trial_cost;
                mu = (mu / options.damping_decrease).max(options.min_damping);
                improved = relative > options.min_relative_decrease;
                break;
            }
            mu *= options.damping_growth;
        }
        if !improved {
            break;
        }
    }
    Ok(Solution {
        params: p.as_slice().to_vec(),
        cost,
        jacobian: jac,
    })
}

/// The Jacobian at `p` (residuals `r` there) into `jac`; `false` if a differenced point
/// is inadmissible.
fn jacobian(
    p: &DVector<f64>,
    r: &DVector<f64>,
    residuals: &dyn Residuals,
    options: &Options,
    jac: &mut DMatrix<f64>,
) -> bool {
    let m = r.len();
    let column = |j: usize| -> Option<DVector<f64>> {
        let mut q = p.clone();
        let mut plus = DVector::zeros(m);
        match options.differences {
            Differences::Central { relative } => {
                let h = relative * (1.0 + p[j].abs());
                let mut minus = DVector::zeros(m);
                q[j] += h;
                let ok = residuals.eval(q.as_slice(), &mut plus);
                q[j] -= 2.0 * h;
                (ok && residuals.eval(q.as_slice(), &mut minus)).then(|| (plus - minus) / (2.0 * h))
            }
            Differences::Forward { step } => {
                q[j] += step;
                residuals
                    .eval(q.as_slice(), &mut plus)
                    .then(|| (plus - r) / step)
            }
        }
    };
    let columns: Vec<Option<DVector<f64>>> = if options.parallel_jacobian {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..p.len())
                .map(|j| {
                    let column = &column;
                    s.spawn(move || column(j))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("Jacobian column thread"))
                .collect()
        })
    } else {
        (0..p.len()).map(column).collect()
    };
    for (j, c) in columns.into_iter().enumerate() {
        let Some(c) = c else { return false };
        jac.set_column(j, &c);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(differences: Differences, parallel: bool) -> Options {
        Options {
            max_iterations: 200,
            differences,
            parallel_jacobian: parallel,
            initial_damping: 1e-3,
            damping_growth: 4.0,
            damping_decrease: 3.0,
            min_damping: 1e-12,
            max_damping: 1e12,
            max_trials: usize::MAX,
            max_step: f64::INFINITY,
            min_relative_decrease: 1e-12,
        }
    }

    /// Rosenbrock's valley as residuals (10(p1 − p0²), 1 − p0): minimum 0 at (1, 1).
    fn rosenbrock(p: &[f64], out: &mut DVector<f64>) -> bool {
        out[0] = 10.0 * (p[1] - p[0] * p[0]);
        out[1] = 1.0 - p[0];
        true
    }

    #[test]
    fn finds_the_rosenbrock_minimum_with_either_jacobian() {
        for differences in [
            Differences::Central { relative: 1e-6 },
            Differences::Forward { step: 1e-7 },
        ] {
            for parallel in [false, true] {
                let s = minimise(
                    &[-1.2, 1.0],
                    2,
                    &rosenbrock,
                    &options(differences, parallel),
                )
                .expect("admissible");
                assert!((s.params[0] - 1.0).abs() < 1e-6, "{differences:?}: {s:?}");
                assert!((s.params[1] - 1.0).abs() < 1e-6, "{differences:?}: {s:?}");
                assert!(s.cost < 1e-12);
            }
        }
    }

    #[test]
    fn a_refused_region_is_never_entered() {
        // minimum of (p − 3)² at 3, residuals undefined above 2: the fit stops at the edge
        let bounded = |p: &[f64], out: &mut DVector<f64>| {
            out[0] = p[0] - 3.0;
            p[0] <= 2.0
        };
        let s = minimise(
            &[0.0],
            1,
            &bounded,
            &options(Differences::Forward { step: 1e-6 }, false),
        )
        .expect("admissible");
        assert!(s.params[0] <= 2.0 && s.params[0] > 1.9, "{s:?}");
        let refused = |_: &[f64], _: &mut DVector<f64>| false;
        assert_eq!(
            minimise(
                &[0.0],
                1,
                &refused,
                &options(Differences::Forward { step: 1e-6 }, false)
            ),
            Err(SolveError::InadmissibleStart)
        );
    }
}
