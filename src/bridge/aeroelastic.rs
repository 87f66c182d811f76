//! Multimode self-excited forces and the p-k solution.
//!
//! The section's linearised self-excited force per metre at a node, for harmonic motion
//! x = (y, z, θ) e^{iωt}, is F_r = ½ρV²B s_r Σ_c T_rc(V*) w_c x_c (model-spec §4, the
//! layout of [`crate::aero::derivatives::motion_transfer`]): s = (1, 1, B),
//! w = (−iω/V, −iω/V, 1), V* = 2πV/(ωB). Lumped on the nodes with the strip lengths L_j and
//! projected on the modes, Q(ω, V)_mn = Σ_rc A_rc G^rc_mn with G^rc_mn = Σ_j L_j φ^m_jr φ^n_jc
//! (the section is the same at every node, so G is computed once).
//!
//! p-k (as [`crate::analysis::pk`] for one section): per branch, iterate ω = Im p on the
//! state matrix of M q̈ + (C − Im Q/ω) q̇ + (K − Re Q) q = 0, p the eigenvalue nearest the
//! previous one. Frequency Im p/2π, damping ratio −Re p/|p|; flutter where a branch's
//! damping ratio changes sign.

use super::{BridgeError, BridgeModel};
use crate::analysis::eigen::eigenvalues;
use crate::analysis::pk::Transfer;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::TAU;

const ITERATIONS: usize = 200;

/// Largest speed step of a continuation [m/s] (branches are followed from still air).
pub const CONTINUATION_STEP: f64 = 0.5;

/// The modal aeroelastic model of a deck.
pub struct Aeroelastic<'a> {
    pub model: &'a BridgeModel,
    transfer: Transfer<'a>,
    /// G^rc [r][c], modes × modes.
    g: [[DMatrix<f64>; 3]; 3],
}

/// A branch's eigenvalue at one speed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BranchPoint {
    /// Mean speed [m/s].
    #[serde(rename = "V")]
    pub speed: f64,
    /// In-wind frequency Im p/2π \[Hz\].
    pub frequency: f64,
    /// Damping ratio −Re p/|p| [-].
    pub damping_ratio: f64,
}

/// The flutter point of the multimode p-k analysis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BridgeFlutter {
    /// Flutter speed [m/s].
    pub speed: f64,
    /// Flutter frequency \[Hz\].
    pub frequency: f64,
    /// The still-air mode (1-based, in the model's order) whose branch loses its damping.
    pub mode: usize,
    /// Final bracket [m/s].
    pub bracket: (f64, f64),
}

impl<'a> Aeroelastic<'a> {
    /// The modal model of `model` with the motion-transfer matrix `transfer(V*)`.
    pub fn new(model: &'a BridgeModel, transfer: Transfer<'a>) -> Self {
        let n = model.modes.len();
        let g = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                DMatrix::from_fn(n, n, |m, k| {
                    (0..model.nodes.len())
                        .map(|j| {
                            model.strip[j] * model.modes[m].shape[j][r] * model.modes[k].shape[j][c]
                        })
                        .sum()
                })
            })
        });
        Self { model, transfer, g }
    }

    /// Number of modes.
    pub fn dim(&self) -> usize {
        self.model.modes.len()
    }

    /// Q(ω, V) [N/m per unit modal coordinate]: generalised self-excited forces of harmonic
    /// modal motion at ω [rad/s] (> 0) in a mean wind V [m/s]; zero at V = 0.
    pub fn modal_aero(&self, omega: f64, v: f64) -> DMatrix<Complex<f64>> {
        let n = self.dim();
        let mut q = DMatrix::from_element(n, n, Complex::new(0.0, 0.0));
        if v == 0.0 {
            return q;
        }
        let s = &self.model.section;
        let b = s.chord;
        let t = (self.transfer)(TAU * v / (omega * b));
        let scale = [1.0, 1.0, b].map(|sr| 0.5 * s.air_density * v * v * b * sr);
        let w = [
            Complex::new(0.0, -omega / v),
            Complex::new(0.0, -omega / v),
            Complex::new(1.0, 0.0),
        ];
        for r in 0..3 {
            for c in 0..3 {
                let a = t[r][c] * w[c] * scale[r];
                if a != Complex::new(0.0, 0.0) {
                    q += self.g[r][c].map(|x| a * x);
                }
            }
        }
        q
    }

    /// Diagonal modal mass \[kg\], damping [N s/m] and stiffness [N/m] (C = 2ξ√(km)).
    pub fn structure(&self) -> [Vec<f64>; 3] {
        let modes = &self.model.modes;
        let m: Vec<f64> = modes.iter().map(|x| x.mass).collect();
        let k: Vec<f64> = modes
            .iter()
            .map(|x| x.mass * (TAU * x.frequency).powi(2))
            .collect();
        let c = modes
            .iter()
            .zip(&k)
            .map(|(x, k)| 2.0 * x.damping_ratio * (k * x.mass).sqrt())
            .collect();
        [m, c, k]
    }

    fn state_matrix(&self, omega: f64, v: f64) -> DMatrix<f64> {
        let n = self.dim();
        let [m, c, k] = self.structure();
        let q = self.modal_aero(omega, v);
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        for i in 0..n {
            for j in 0..n {
                let kd = if i == j { k[i] } else { 0.0 };
                let cd = if i == j { c[i] } else { 0.0 };
                a[(n + i, j)] = -(kd - q[(i, j)].re) / m[i];
                a[(n + i, n + j)] = -(cd - q[(i, j)].im / omega) / m[i];
            }
        }
        a
    }

    /// The p-k eigenvalue [1/s] and modal shape of the branch that was `prev` (eigenvalue,
    /// shape) at the previous speed, at speed `v` [m/s]: per iteration, the eigenvalue whose
    /// eigenvector is the most like the previous shape (MAC). Choosing by shape, not by the
    /// nearest eigenvalue, keeps two close modes (9 and 10 of IABSE 2a are 0.3 % apart)
    /// on their own branches.
    pub fn branch(&self, v: f64, prev: &Branch, mode: usize) -> Result<Branch, BridgeError> {
        let mut p = prev.0;
        for _ in 0..ITERATIONS {
            let omega = p.im.abs().max(1e-9);
            let a = self.state_matrix(omega, v);
            let next = eigenvalues(&a)?
                .into_iter()
                .filter(|l| l.im > 0.0)
                .map(|l| {
                    let x = eigenvector(&a, l, self.dim());
                    (mac(&x, &prev.1), l, x)
                })
                .max_by(|x, y| x.0.total_cmp(&y.0))
                .ok_or(BridgeError::NoConvergence { mode, speed: v })?;
            let done = (next.1 - p).norm() < 1e-11 * next.1.norm();
            p = next.1;
            if done {
                return Ok((p, next.2));
            }
        }
        Err(BridgeError::NoConvergence { mode, speed: v })
    }

    /// Still-air eigenvalues iω_n of every mode.
    pub fn still_air(&self) -> Vec<Complex<f64>> {
        self.model
            .modes
            .iter()
            .map(|m| Complex::new(0.0, TAU * m.frequency))
            .collect()
    }

    /// Still-air branches: eigenvalue iω_n and the unit modal shape of every mode.
    fn still_air_branches(&self) -> Vec<Branch> {
        let n = self.dim();
        self.still_air()
            .into_iter()
            .enumerate()
            .map(|(m, l)| {
                let mut e = DVector::from_element(n, Complex::new(0.0, 0.0));
                e[m] = Complex::new(1.0, 0.0);
                (l, e)
            })
            .collect()
    }

    /// Every branch at speed `to` [m/s], followed from `from` (branches `start`) in steps
    /// of at most [`CONTINUATION_STEP`].
    pub fn continue_to(
        &self,
        from: f64,
        start: &[Branch],
        to: f64,
    ) -> Result<Vec<Branch>, BridgeError> {
        let steps = ((to - from).abs() / CONTINUATION_STEP).ceil().max(1.0) as usize;
        let mut p = start.to_vec();
        for s in 1..=steps {
            let v = from + (to - from) * s as f64 / steps as f64;
            p = p
                .iter()
                .enumerate()
                .map(|(m, g)| self.branch(v, g, m + 1))
                .collect::<Result<_, _>>()?;
        }
        Ok(p)
    }

    /// Frequency and damping of every branch at each of the increasing `speeds` [m/s];
    /// `result[speed][mode]`.
    pub fn sweep(&self, speeds: &[f64]) -> Result<Vec<Vec<BranchPoint>>, BridgeError> {
        self.sweep_from(0.0, speeds)
    }

    /// Every branch at speed `from` [m/s], each converged from its still-air eigenvalue at
    /// that speed (from = 0: the still-air eigenvalues). Starting above zero skips the
    /// lowest speeds, where the modes sit at reduced velocities below any measured range.
    pub fn start_at(&self, from: f64) -> Result<Vec<Branch>, BridgeError> {
        let p = self.still_air_branches();
        if from == 0.0 {
            return Ok(p);
        }
        p.iter()
            .enumerate()
            .map(|(m, g)| self.branch(from, g, m + 1))
            .collect()
    }

    /// [`Self::sweep`] with the branches started at `from` [m/s] ([`Self::start_at`]);
    /// every speed must be at least `from`.
    pub fn sweep_from(
        &self,
        from: f64,
        speeds: &[f64],
    ) -> Result<Vec<Vec<BranchPoint>>, BridgeError> {
        check_speeds(speeds)?;
        check_start(from, speeds)?;
        let (mut v0, mut p) = (from, self.start_at(from)?);
        let mut out = Vec::with_capacity(speeds.len());
        for &v in speeds {
            p = self.continue_to(v0, &p, v)?;
            v0 = v;
            out.push(p.iter().map(|l| point(v, l.0)).collect());
        }
        Ok(out)
    }

    /// The lowest speed in `speeds` (increasing, from still air) where a branch's damping
    /// ratio turns negative, bisected to `tol` [m/s].
    pub fn flutter(&self, speeds: &[f64], tol: f64) -> Result<BridgeFlutter, BridgeError> {
        self.flutter_from(0.0, speeds, tol)
    }

    /// [`Self::flutter`] with the branches started at `from` [m/s] ([`Self::start_at`]): the
    /// lowest speed above `from` in `speeds` where a branch's damping turns negative.
    pub fn flutter_from(
        &self,
        from: f64,
        speeds: &[f64],
        tol: f64,
    ) -> Result<BridgeFlutter, BridgeError> {
        check_speeds(speeds)?;
        check_start(from, speeds)?;
        if tol.is_nan() || tol <= 0.0 {
            return Err(BridgeError::BadInput(format!(
                "tolerance {tol} m/s must be positive"
            )));
        }
        let zeta = |l: &Branch| -l.0.re / l.0.norm();
        let (mut v0, mut p0) = (from, self.start_at(from)?);
        for &v in speeds {
            let p = self.continue_to(v0, &p0, v)?;
            if let Some(m) = (0..p.len())
                .filter(|&m| zeta(&p[m]) < 0.0)
                .min_by(|&a, &b| zeta(&p[a]).total_cmp(&zeta(&p[b])))
            {
                let (mut lo, mut hi, mut p_lo, mut p_hi) = (v0, v, p0.clone(), p.clone());
                while hi - lo > tol {
                    let mid = 0.5 * (lo + hi);
                    let pm = self.continue_to(lo, &p_lo, mid)?;
                    if zeta(&pm[m]) < 0.0 {
                        (hi, p_hi) = (mid, pm);
                    } else {
                        (lo, p_lo) = (mid, pm);
                    }
                }
                // damping linear in V across the final bracket
                let (z0, z1) = (zeta(&p_lo[m]), zeta(&p_hi[m]));
                let speed = lo + (hi - lo) * z0 / (z0 - z1);
                return Ok(BridgeFlutter {
                    speed,
                    frequency: 0.5 * (p_lo[m].0.im + p_hi[m].0.im) / TAU,
                    mode: m + 1,
                    bracket: (lo, hi),
                });
            }
            (v0, p0) = (v, p);
        }
        Err(BridgeError::NoFlutter {
            from,
            to: v0,
            min_damping: p0.iter().map(zeta).fold(f64::INFINITY, f64::min),
        })
    }
}

/// A branch at one speed: eigenvalue p [1/s] and modal shape (the displacement part of
/// its eigenvector, in modal coordinates).
pub type Branch = (Complex<f64>, DVector<Complex<f64>>);

/// The displacement part (first `n` entries) of the eigenvector of `a` for the eigenvalue
/// `l`, by two steps of inverse iteration at a shift 1e-9·|l| off `l`.
fn eigenvector(a: &DMatrix<f64>, l: Complex<f64>, n: usize) -> DVector<Complex<f64>> {
    let dim = a.nrows();
    let shift = l + Complex::new(1e-9, 1e-9) * l.norm().max(1e-12);
    let mut m = a.map(|x| Complex::new(x, 0.0));
    for i in 0..dim {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    let mut x = DVector::from_element(dim, Complex::new(1.0, 0.0));
    for _ in 0..2 {
        x = lu.solve(&x).unwrap_or(x);
        let norm = x.norm();
        if norm > 0.0 && norm.is_finite() {
            x /= Complex::new(norm, 0.0);
        }
    }
    x.rows(0, n).into_owned()
}

/// Modal assurance criterion |aᴴb|²/(|a|²|b|²) [-] (1: the same shape).
fn mac(a: &DVector<Complex<f64>>, b: &DVector<Complex<f64>>) -> f64 {
    let ab = a.dotc(b).norm_sqr();
    let d = a.norm_squared() * b.norm_squared();
    if d > 0.0 {
        ab / d
    } else {
        0.0
    }
}

fn point(v: f64, l: Complex<f64>) -> BranchPoint {
    BranchPoint {
        speed: v,
        frequency: l.im / TAU,
        damping_ratio: -l.re / l.norm(),
    }
}

fn check_start(from: f64, speeds: &[f64]) -> Result<(), BridgeError> {
    if !(from.is_finite() && from >= 0.0) || speeds.first().is_some_and(|&v| v < from) {
        return Err(BridgeError::BadInput(format!(
            "start speed {from} m/s must be finite, >= 0 and at most the first speed"
        )));
    }
    Ok(())
}

fn check_speeds(speeds: &[f64]) -> Result<(), BridgeError> {
    if speeds.is_empty() || speeds.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(BridgeError::BadInput(
            "speeds must be a non-empty list of finite speeds >= 0 m/s".into(),
        ));
    }
    if speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(BridgeError::BadInput("speeds must increase".into()));
    }
    Ok(())
}
