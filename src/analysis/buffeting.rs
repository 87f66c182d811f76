//! Buffeting. Frequency domain: H(ω) = C(iωI − A)⁻¹B from the linearised model (so the
//! RM states, the slow angle and any added mass are included), input PSD of b = (u/V, w/V)
//! (von Kármán, model-spec §7, optionally times Davenport's χ_D², the PSD of the benchmark's
//! amplitude admittance), response
//! PSD integrated adaptively → σ of each DOF, and the statistical bandwidth
//! B_e = (∫G df)²/∫G² df that sets the sampling error of a time-domain estimate:
//! for a Gaussian record of length T ≫ 1/B_e, ε(σ̂²) = 1/√(B_e T), ε(σ̂) = 1/(2√(B_e T))
//! (Bendat & Piersol, Random Data, §8.2).
//!
//! Time domain: the nonlinear model driven by a wind field, σ of each DOF from one record
//! after a transient.

use super::{AnalysisError, LinearModel};
use crate::config::RunConfig;
use crate::section::SectionModel;
use crate::simulation::{Simulation, StepSettings};
use crate::wind::WindField;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::TAU;

/// The von Kármán spectra of the wind layer (model-spec §7), re-exported for the analyses.
pub use crate::wind::turbulence::{von_karman_u, von_karman_w};

/// Frequency-domain response statistics per DOF (y, z, θ); zero on restrained DOFs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralStats {
    /// Standard deviations [m, m, rad].
    pub sigma: [f64; 3],
    /// Statistical bandwidths B_e \[Hz\].
    pub bandwidth: [f64; 3],
}

impl SpectralStats {
    /// Relative standard error of σ̂ of `dof` from a record of `duration` \[s\] [-].
    pub fn sigma_error(&self, dof: usize, duration: f64) -> f64 {
        0.5 / (self.bandwidth[dof] * duration).sqrt()
    }
}

/// Response PSD [unit²/Hz] of the free DOFs at `f` [Hz] for the input PSD `s_b` [1/Hz]
/// of (u/V, w/V), taken uncorrelated. With A = Q H Qᵀ (H upper Hessenberg),
/// (iωI − A)⁻¹B = Q (iωI − H)⁻¹ QᵀB costs O(n²) per frequency instead of an O(n³) LU.
fn response_psd(lin: &LinearModel, hess: &HessenbergForm, f: f64, s_b: [f64; 2]) -> [f64; 3] {
    let y = hess.solve(TAU * f);
    let mut g = [0.0; 3];
    for &d in &lin.dofs {
        if let Some(r) = lin.disp_index(d) {
            let h = |c: usize| -> Complex<f64> {
                match &y {
                    Some(y) => (0..y.nrows()).map(|j| y[(j, c)] * hess.q[(r, j)]).sum(),
                    None => Complex::new(f64::INFINITY, 0.0),
                }
            };
            g[d] = h(0).norm_sqr() * s_b[0] + h(1).norm_sqr() * s_b[1];
        }
    }
    g
}

/// A = Q H Qᵀ with H upper Hessenberg and Q orthogonal, and QᵀB.
struct HessenbergForm {
    q: DMatrix<f64>,
    h: DMatrix<f64>,
    qtb: DMatrix<f64>,
}

impl HessenbergForm {
    fn new(lin: &LinearModel) -> Self {
        let (q, h) = lin.a.clone().hessenberg().unpack();
        let qtb = q.transpose() * &lin.b;
        Self { q, h, qtb }
    }

    /// (iωI − H)⁻¹ QᵀB by Gaussian elimination with partial pivoting between adjacent rows
    /// (the only ones with a sub-diagonal entry); None when singular.
    fn solve(&self, omega: f64) -> Option<DMatrix<Complex<f64>>> {
        let n = self.h.nrows();
        let mut m = self.h.map(|x| Complex::new(-x, 0.0));
        for i in 0..n {
            m[(i, i)] += Complex::new(0.0, omega);
        }
        let mut r = self.qtb.map(|x| Complex::new(x, 0.0));
        for k in 0..n.saturating_sub(1) {
            if m[(k + 1, k)].norm() > m[(k, k)].norm() {
                m.swap_rows(k, k + 1);
                r.swap_rows(k, k + 1);
            }
            let p = m[(k, k)];
            if p.norm() == 0.0 {
                return None;
            }
            let l = m[(k + 1, k)] / p;
            for j in k..n {
                let x = m[(k, j)];
                m[(k + 1, j)] -= l * x;
            }
            for c in 0..r.ncols() {
                let x = r[(k, c)];
                r[(k + 1, c)] -= l * x;
            }
        }
        for i in (0..n).rev() {
            if m[(i, i)].norm() == 0.0 {
                return None;
            }
            for c in 0..r.ncols() {
                let mut s = r[(i, c)];
                for j in i + 1..n {
                    s -= m[(i, j)] * r[(j, c)];
                }
                r[(i, c)] = s / m[(i, i)];
            }
        }
        Some(r)
    }
}

/// σ and B_e of the response of `lin` to the input PSD `s_b(f)` [1/Hz], integrated over
/// (0, `f_max`] \[Hz\] by adaptive Simpson with break points around every lightly damped
/// pole (relative accuracy ≈ 1e-8).
pub fn spectral_response(
    lin: &LinearModel,
    s_b: &dyn Fn(f64) -> [f64; 2],
    f_max: f64,
) -> SpectralStats {
    let hess = HessenbergForm::new(lin);
    // modal peaks as integration breakpoints (none if the eigenvalues fail: plain quadrature)
    let poles: Vec<(f64, f64)> = super::eigen::eigenvalues(&lin.a)
        .unwrap_or_default()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| (l.norm() / TAU, (-l.re / l.norm()).abs().max(1e-4)))
        .collect();
    integrate_response(&|f| response_psd(lin, &hess, f, s_b(f)), &poles, f_max)
}

/// σ and B_e of the one-sided response PSD `g(f)` of (y, z, θ) [unit²/Hz], integrated over
/// (0, `f_max`] \[Hz\] by adaptive Simpson with break points around every lightly damped pole
/// (`poles`: natural frequency \[Hz\], damping ratio [-]; relative accuracy ≈ 1e-8).
pub fn integrate_response(
    g: &dyn Fn(f64) -> [f64; 3],
    poles: &[(f64, f64)],
    f_max: f64,
) -> SpectralStats {
    // integrand: [G_y, G_z, G_θ, G_y², G_z², G_θ²]
    let integrand = |f: f64| -> [f64; 6] {
        let g = g(f);
        [g[0], g[1], g[2], g[0] * g[0], g[1] * g[1], g[2] * g[2]]
    };
    let mut breaks = vec![0.0, f_max];
    for &(fk, xi) in poles {
        for m in [-20.0, -5.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 5.0, 20.0] {
            let b = fk * (1.0 + m * xi);
            if b > 0.0 && b < f_max {
                breaks.push(b);
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * f_max);
    let coarse: Vec<[f64; 6]> = breaks
        .windows(2)
        .map(|w| simpson(&integrand, w[0], w[1]).0)
        .collect();
    let mut floor = [0.0; 6];
    for c in &coarse {
        for i in 0..6 {
            floor[i] = f64::max(floor[i], 1e-10 * c[i].abs());
        }
    }
    let mut total = [0.0; 6];
    for w in breaks.windows(2) {
        let (s, mid) = simpson(&integrand, w[0], w[1]);
        let part = adaptive(&integrand, w[0], w[1], s, mid, &floor, 40);
        for i in 0..6 {
            total[i] += part[i];
        }
    }
    let sigma = [0, 1, 2].map(|d| total[d].max(0.0).sqrt());
    let bandwidth = [0, 1, 2].map(|d| {
        if total[d + 3] > 0.0 {
            total[d] * total[d] / total[d + 3]
        } else {
            0.0
        }
    });
    SpectralStats { sigma, bandwidth }
}

type Sample6 = ([f64; 6], [f64; 6], [f64; 6]);

fn simpson(f: &dyn Fn(f64) -> [f64; 6], a: f64, b: f64) -> ([f64; 6], Sample6) {
    let m = 0.5 * (a + b);
    let (fa, fm, fb) = (f(a.max(1e-9 * b)), f(m), f(b));
    let s = std::array::from_fn(|i| (b - a) / 6.0 * (fa[i] + 4.0 * fm[i] + fb[i]));
    (s, (fa, fm, fb))
}

fn adaptive(
    f: &dyn Fn(f64) -> [f64; 6],
    a: f64,
    b: f64,
    whole: [f64; 6],
    (fa, fm, fb): Sample6,
    floor: &[f64; 6],
    depth: u32,
) -> [f64; 6] {
    let m = 0.5 * (a + b);
    let (fl, fr) = (f(0.5 * (a + m)), f(0.5 * (m + b)));
    let left: [f64; 6] = std::array::from_fn(|i| (m - a) / 6.0 * (fa[i] + 4.0 * fl[i] + fm[i]));
    let right: [f64; 6] = std::array::from_fn(|i| (b - m) / 6.0 * (fm[i] + 4.0 * fr[i] + fb[i]));
    let converged = (0..6).all(|i| {
        (left[i] + right[i] - whole[i]).abs()
            <= 15.0 * (1e-9 * (left[i] + right[i]).abs() + floor[i])
    });
    if depth == 0 || converged {
        return std::array::from_fn(|i| {
            left[i] + right[i] + (left[i] + right[i] - whole[i]) / 15.0
        });
    }
    let l = adaptive(f, a, m, left, (fa, fl, fm), floor, depth - 1);
    let r = adaptive(f, m, b, right, (fm, fr, fb), floor, depth - 1);
    std::array::from_fn(|i| l[i] + r[i])
}

/// Time-domain response statistics of one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordStats {
    /// Standard deviations of y, z, θ [m, m, rad] after the transient.
    pub sigma: [f64; 3],
    /// Analysed duration \[s\] (after the transient).
    pub duration: f64,
}

/// Steps between two progress reports of [`simulate_std_reporting`].
pub const PROGRESS_STEPS: usize = 4096;

/// Simulate `model` from its static equilibrium in `wind` for `transient + duration` \[s\]
/// with the step settings of `run`, and return σ of y, z, θ over the last `duration` \[s\].
pub fn simulate_std(
    model: SectionModel,
    run: &RunConfig,
    wind: &dyn WindField,
    transient: f64,
    duration: f64,
) -> Result<RecordStats, AnalysisError> {
    simulate_std_reporting(model, run, wind, transient, duration, &|_| {})
}

/// [`simulate_std`], calling `progress` with the simulated fraction [-] every
/// [`PROGRESS_STEPS`] steps.
pub fn simulate_std_reporting(
    model: SectionModel,
    run: &RunConfig,
    wind: &dyn WindField,
    transient: f64,
    duration: f64,
    progress: &dyn Fn(f64),
) -> Result<RecordStats, AnalysisError> {
    let w0 = wind.at(0.0);
    let mut sim = Simulation::new(model, StepSettings::from_run(run), 0.0, &w0, true, [0.0; 3]);
    let n_skip = (transient / run.dt).round() as usize;
    let n = (duration / run.dt).round() as usize;
    // Welford's running mean and variance
    let (mut mean, mut m2) = ([0.0; 3], [0.0; 3]);
    for k in 0..n_skip + n {
        sim.advance(run.dt, wind)
            .map_err(|e| AnalysisError::Simulation(e.to_string()))?;
        if k % PROGRESS_STEPS == 0 {
            progress(k as f64 / (n_skip + n) as f64);
        }
        if k >= n_skip {
            let c = (k - n_skip + 1) as f64;
            for d in 0..3 {
                let x = sim.state()[d];
                let delta = x - mean[d];
                mean[d] += delta / c;
                m2[d] += delta * (x - mean[d]);
            }
        }
    }
    Ok(RecordStats {
        sigma: m2.map(|s| (s / n.max(1) as f64).sqrt()),
        duration: n as f64 * run.dt,
    })
}
