//! Eigenvalues of the linearised state matrix with a bounded iteration.
//!
//! nalgebra's `complex_eigenvalues` iterates the real Schur decomposition without limit at
//! machine precision; state matrices of identified RM banks (poles from 10⁻⁵ to 10⁵ in the
//! same matrix) can stall it forever. Here the tolerance is relaxed step by step, each try
//! bounded, and a matrix that still fails is an error, not a hang.

use super::AnalysisError;
use nalgebra::{Complex, DMatrix};

/// Schur deflation tolerances tried in turn [-] (relative to neighbouring diagonal entries).
const TOLERANCES: [f64; 5] = [f64::EPSILON, 1e-13, 1e-12, 1e-11, 1e-10];
/// QR sweeps allowed per eigenvalue at each tolerance.
const SWEEPS_PER_EIGENVALUE: usize = 30;

/// All eigenvalues of `a` [same unit as a's entries, 1/s for a state matrix].
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, AnalysisError> {
    let max_niter = SWEEPS_PER_EIGENVALUE * a.nrows().max(1);
    TOLERANCES
        .iter()
        .find_map(|&eps| nalgebra::linalg::Schur::try_new(a.clone(), eps, max_niter))
        .map(|schur| schur.complex_eigenvalues().iter().copied().collect())
        .ok_or_else(|| {
            AnalysisError::NoConvergence(format!(
                "eigenvalues of the {0}×{0} state matrix (Schur iteration)",
                a.nrows()
            ))
        })
}
