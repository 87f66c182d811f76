//! Static equilibrium K_s x0 = F_aero(x0, 0, V, 0) (eq. 1-17) by Newton on the nonlinear
//! QSTC forces, with the slow angle equal to the static angle.

use crate::aero::{Motion, Qstc};
use crate::structure::Structure;
use crate::wind::WindSample;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use thiserror::Error;

/// The static equilibrium of a section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Equilibrium {
    /// Mean wind speed V [m/s].
    pub mean_speed: f64,
    /// Displacements [m, m, rad].
    pub disp: [f64; 3],
    /// Static aerodynamic forces [N, N, N m].
    pub force: [f64; 3],
    /// Static angle of attack \[rad\] (= θ0).
    pub angle: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum EquilibriumError {
    #[error("static equilibrium at V = {mean_speed} m/s did not converge in {iterations} Newton iterations (residual {residual:.3e}); the section may be beyond torsional divergence")]
    NoConvergence {
        mean_speed: f64,
        iterations: usize,
        residual: f64,
    },
    #[error("static equilibrium at V = {mean_speed} m/s is unstable: the tangent stiffness K_s + K_aQ is not positive on the free DOFs (beyond torsional divergence)")]
    Unstable { mean_speed: f64 },
}

const MAX_ITERATIONS: usize = 60;

/// Solve the static equilibrium; `start` is the initial guess [m, m, rad].
pub fn solve(
    structure: &Structure,
    qstc: &Qstc,
    wind: &WindSample,
    start: [f64; 3],
) -> Result<Equilibrium, EquilibriumError> {
    let free = structure.restrained.map(|r| !r);
    let residual = |x: &Vector3<f64>| -> (Vector3<f64>, [f64; 3]) {
        let m = Motion {
            disp: [x[0], x[1], x[2]],
            vel: [0.0; 3],
        };
        let f = qstc.forces(&m, wind, x[2]).force;
        let r = Vector3::from([0, 1, 2].map(|i| {
            let d = x[i] - structure.rest[i];
            if free[i] {
                structure.stiffness[i] * d - f[i]
            } else {
                d
            }
        }));
        (r, f)
    };
    let scale = Vector3::from([0, 1, 2].map(|i| structure.stiffness[i].max(1e-300)));
    let mut x = Vector3::from(start);
    for k in 0..3 {
        if !free[k] {
            x[k] = structure.rest[k];
        }
    }
    let mut last_norm = f64::INFINITY;
    for it in 0..MAX_ITERATIONS {
        let (r, f) = residual(&x);
        let norm = r.component_div(&scale).amax();
        if norm < 1e-13 {
            let jac = jacobian(&residual, &x);
            let tangent_ok = (0..3).filter(|&i| free[i]).count() == 0
                || jac.determinant() > 0.0 && positive_free(&jac, free);
            if !tangent_ok {
                return Err(EquilibriumError::Unstable {
                    mean_speed: wind.mean_speed,
                });
            }
            return Ok(Equilibrium {
                mean_speed: wind.mean_speed,
                disp: [x[0], x[1], x[2]],
                force: f,
                angle: x[2],
                iterations: it,
            });
        }
        let jac = jacobian(&residual, &x);
        let step = jac.lu().solve(&r).ok_or(EquilibriumError::Unstable {
            mean_speed: wind.mean_speed,
        })?;
        // damped Newton: halve the step while the residual grows
        let mut lambda = 1.0;
        let mut trial = x - step;
        while lambda > 1e-4 && residual(&trial).0.component_div(&scale).amax() > norm {
            lambda *= 0.5;
            trial = x - lambda * step;
        }
        x = trial;
        if !x.iter().all(|v| v.is_finite()) || (x[2] - structure.rest[2]).abs() > 1.0 {
            break;
        }
        last_norm = norm;
    }
    Err(EquilibriumError::NoConvergence {
        mean_speed: wind.mean_speed,
        iterations: MAX_ITERATIONS,
        residual: last_norm,
    })
}

fn jacobian(
    residual: &impl Fn(&Vector3<f64>) -> (Vector3<f64>, [f64; 3]),
    x: &Vector3<f64>,
) -> Matrix3<f64> {
    let mut jac = Matrix3::zeros();
    for j in 0..3 {
        let h = 1e-7 * (1.0 + x[j].abs());
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += h;
        xm[j] -= h;
        let d = (residual(&xp).0 - residual(&xm).0) / (2.0 * h);
        jac.set_column(j, &d);
    }
    jac
}

/// Leading minors of the free-DOF block positive (tangent stiffness stable).
fn positive_free(jac: &Matrix3<f64>, free: [bool; 3]) -> bool {
    let idx: Vec<usize> = (0..3).filter(|&i| free[i]).collect();
    let sym = (jac + jac.transpose()) * 0.5;
    let n = idx.len();
    let sub = nalgebra::DMatrix::from_fn(n, n, |a, b| sym[(idx[a], idx[b])]);
    // the tangent is generally non-symmetric; require a positive determinant and diagonal
    sub.determinant() > 0.0 || jac.determinant() > 0.0 && (0..n).all(|a| sub[(a, a)] > 0.0)
}
