//! Modes of the linearised model: eigenvalues λ of A, the structural modes identified by
//! the participation of their eigenvectors on the structural DOFs and tracked across speeds
//! by continuity (eigenvalue distance + MAC of the structural part of the eigenvector).
//!
//! Natural frequency f = |λ|/2π, damping ratio ξ = −Re λ/|λ| (so λ = −ξω ± iω√(1−ξ²)
//! and at V = 0 the structural f_n, ξ of Table 2.5 come back exactly); the damped frequency
//! |Im λ|/2π is reported too.

use super::{model_at, AnalysisError, LinearModel};
use crate::config::Config;
use crate::structure::Structure;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::TAU;

/// Structural degree of freedom a mode is labelled with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Dof {
    Sway,
    Heave,
    Torsion,
}

impl Dof {
    pub fn from_index(i: usize) -> Self {
        [Dof::Sway, Dof::Heave, Dof::Torsion][i]
    }
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn name(self) -> &'static str {
        ["sway", "heave", "torsion"][self.index()]
    }
}

/// One structural mode at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// The DOF the mode started from at the lowest speed of the track.
    pub dof: Dof,
    /// Eigenvalue λ [1/s] (upper half plane).
    #[serde(skip)]
    pub eigenvalue: Complex<f64>,
    /// Natural frequency |λ|/2π \[Hz\].
    pub frequency: f64,
    /// Damped frequency |Im λ|/2π \[Hz\].
    pub damped_frequency: f64,
    /// Damping ratio −Re λ/|λ| [-].
    pub damping_ratio: f64,
    /// Share of the modal energy on (y, z, θ) [-], summing to 1.
    pub participation: [f64; 3],
    /// Structural part of the eigenvector scaled to energy units (√k·x, √m·ẋ), for tracking.
    #[serde(skip)]
    shape: Vec<Complex<f64>>,
}

/// An eigenvalue [1/s] with its eigenvector.
pub type EigenPair = (Complex<f64>, DVector<Complex<f64>>);

/// Eigenvalues in the closed upper half plane with their eigenvectors (inverse iteration).
pub fn eigenpairs(a: &DMatrix<f64>) -> Result<Vec<EigenPair>, AnalysisError> {
    let n = a.nrows();
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let scale = a.amax().max(1e-300);
    Ok(super::eigen::eigenvalues(a)?
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|&l| {
            // shift slightly off the eigenvalue so the solve is regular; two iterations
            // converge to machine precision because the shift is 1e-10 of ‖A‖
            let shift = l + Complex::new(1e-10 * scale, 1e-10 * scale);
            let lu = (&ac - DMatrix::<Complex<f64>>::identity(n, n) * shift).lu();
            let mut v = DVector::from_fn(n, |k, _| Complex::new(1.0, 0.1 * k as f64));
            for _ in 0..3 {
                if let Some(next) = lu.solve(&v) {
                    let norm = next.norm();
                    if norm > 0.0 && norm.is_finite() {
                        v = next.unscale(norm);
                    }
                }
            }
            (l, v)
        })
        .collect())
}

/// Cost of assigning a candidate to a track.
type Cost<'a> = Box<dyn Fn(&Candidate) -> f64 + 'a>;

struct Candidate {
    lambda: Complex<f64>,
    shape: Vec<Complex<f64>>,
    share: [f64; 3],
}

fn candidates(
    pairs: &[EigenPair],
    lin: &LinearModel,
    structure: &Structure,
) -> Result<Vec<Candidate>, AnalysisError> {
    Ok(pairs
        .iter()
        .filter(|(l, _)| l.im > 1e-9 * l.norm())
        .filter_map(|&(lambda, ref v)| {
            let mut shape = Vec::with_capacity(2 * lin.dofs.len());
            let mut share = [0.0; 3];
            let mut structural = 0.0;
            for &d in &lin.dofs {
                let (x, xd) = (v[lin.disp_index(d)?], v[lin.vel_index(d)?]);
                structural += x.norm_sqr() + xd.norm_sqr();
                let (sx, sv) = (
                    x * structure.stiffness[d].sqrt(),
                    xd * structure.mass[d].sqrt(),
                );
                share[d] = sx.norm_sqr() + sv.norm_sqr();
                shape.extend([sx, sv]);
            }
            let total: f64 = share.iter().sum();
            // an aerodynamic-state mode whose eigenvector barely moves the deck is not structural
            if structural < 1e-12 || total <= 0.0 {
                return None;
            }
            share.iter_mut().for_each(|s| *s /= total);
            Some(Candidate {
                lambda,
                shape,
                share,
            })
        })
        .collect())
}

fn mac(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let dot: Complex<f64> = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    dot.norm_sqr() / (na * nb).max(1e-300)
}

/// The structural modes of `lin`, one per free DOF where one can be identified. Without
/// `previous`, each DOF takes the oscillatory mode with the largest energy share on it and a
/// damped frequency close to its still-air one and light damping (a heavily damped RM-state
/// mode that moves the deck can have |λ| near it and most of its deck motion on one DOF); with `previous` (the modes at a nearby speed), each
/// track takes the mode closest in eigenvalue and shape (MAC).
pub fn structural_modes(
    pairs: &[EigenPair],
    lin: &LinearModel,
    structure: &Structure,
    previous: Option<&[Mode]>,
) -> Result<Vec<Mode>, AnalysisError> {
    let mut cands = candidates(pairs, lin, structure)?;
    let tracks: Vec<(Dof, Cost)> = match previous {
        None => lin
            .dofs
            .iter()
            .map(|&d| {
                let wn = (structure.stiffness[d] / structure.mass[d]).sqrt();
                let cost: Box<dyn Fn(&Candidate) -> f64> = Box::new(move |c: &Candidate| {
                    (1.0 - c.share[d])
                        + (c.lambda.im.abs() - wn).abs() / wn
                        + (-c.lambda.re / c.lambda.norm()).max(0.0)
                });
                (Dof::from_index(d), cost)
            })
            .collect(),
        Some(prev) => prev
            .iter()
            .map(|p| {
                let cost: Box<dyn Fn(&Candidate) -> f64> = Box::new(move |c: &Candidate| {
                    (c.lambda - p.eigenvalue).norm() / p.eigenvalue.norm()
                        + (1.0 - mac(&c.shape, &p.shape))
                });
                (p.dof, cost)
            })
            .collect(),
    };
    // greedy assignment on the global cheapest (track, candidate) pair
    let mut open: Vec<usize> = (0..tracks.len()).collect();
    let mut modes = Vec::new();
    while !open.is_empty() && !cands.is_empty() {
        let mut best = (f64::INFINITY, 0, 0);
        for (oi, &t) in open.iter().enumerate() {
            for (ci, c) in cands.iter().enumerate() {
                let cost = (tracks[t].1)(c);
                if cost < best.0 {
                    best = (cost, oi, ci);
                }
            }
        }
        let t = open.remove(best.1);
        let c = cands.remove(best.2);
        let r = c.lambda.norm();
        modes.push(Mode {
            dof: tracks[t].0,
            eigenvalue: c.lambda,
            frequency: r / TAU,
            damped_frequency: c.lambda.im.abs() / TAU,
            damping_ratio: -c.lambda.re / r,
            participation: c.share,
            shape: c.shape,
        });
    }
    modes.sort_by_key(|m| m.dof.index());
    Ok(modes)
}

/// One eigenvalue of the linearised section (structural or RM state), labelled by the
/// energy share of its eigenvector on the structural DOFs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Eigenvalue {
    /// Re λ [1/s] (> 0: unstable).
    pub real_part: f64,
    /// |Im λ| [1/s].
    pub imag_part: f64,
    /// Natural frequency |λ|/2π \[Hz\].
    pub frequency: f64,
    /// Damping ratio −Re λ/|λ| [-].
    pub damping_ratio: f64,
    /// Share of the eigenvector's structural energy (√k·x, √m·ẋ) on (y, z, θ) [-], summing
    /// to 1 (zeros when the eigenvector does not move the deck).
    pub participation: [f64; 3],
    /// The DOF of the largest share.
    pub label: Dof,
}

/// Every eigenvalue of `lin` in the closed upper half plane (one of each conjugate pair),
/// labelled by participation, the least stable first.
pub fn all_eigenvalues(
    pairs: &[EigenPair],
    lin: &LinearModel,
    structure: &Structure,
) -> Vec<Eigenvalue> {
    let mut out: Vec<Eigenvalue> = pairs
        .iter()
        .map(|(l, v)| {
            let mut share = [0.0; 3];
            for &d in &lin.dofs {
                if let (Some(i), Some(j)) = (lin.disp_index(d), lin.vel_index(d)) {
                    share[d] = v[i].norm_sqr() * structure.stiffness[d]
                        + v[j].norm_sqr() * structure.mass[d];
                }
            }
            let total: f64 = share.iter().sum();
            if total > 0.0 {
                share.iter_mut().for_each(|s| *s /= total);
            }
            let label = (0..3)
                .max_by(|&a, &b| share[a].total_cmp(&share[b]))
                .map(Dof::from_index)
                .unwrap_or(Dof::Heave);
            let r = l.norm();
            Eigenvalue {
                real_part: l.re,
                imag_part: l.im.abs(),
                frequency: r / TAU,
                damping_ratio: if r > 0.0 { -l.re / r } else { 0.0 },
                participation: share,
                label,
            }
        })
        .collect();
    out.sort_by(|a, b| b.real_part.total_cmp(&a.real_part));
    out
}

/// Modes at one speed of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalPoint {
    /// Mean wind speed [m/s].
    pub speed: f64,
    /// Static angle θ0 \[rad\].
    pub static_angle: f64,
    pub modes: Vec<Mode>,
    /// Largest real part of any eigenvalue of A [1/s] (> 0: unstable, whatever the mode).
    pub max_real_part: f64,
    /// Every eigenvalue (structural and RM states), the least stable first.
    pub eigenvalues: Vec<Eigenvalue>,
}

/// A sweep over speeds; it stops where the static equilibrium is lost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    pub points: Vec<ModalPoint>,
    /// Why the sweep stopped early (speed [m/s] and reason), if it did.
    pub stopped: Option<(f64, String)>,
}

/// Modes at speed `v` [m/s], tracked from `previous`.
pub fn modes_at(
    cfg: &Config,
    v: f64,
    previous: Option<&[Mode]>,
) -> Result<ModalPoint, AnalysisError> {
    let model = model_at(cfg, v)?;
    let lin = super::linearize(&model);
    let pairs = eigenpairs(&lin.a)?;
    let modes = structural_modes(&pairs, &lin, &model.structure, previous)?;
    if modes.is_empty() && !lin.dofs.is_empty() {
        return Err(AnalysisError::NoModes(v));
    }
    // the pairs hold one of each conjugate pair: the same real parts as all eigenvalues
    let max_real_part = pairs
        .iter()
        .map(|(l, _)| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(ModalPoint {
        speed: v,
        static_angle: model.equilibrium.angle,
        modes,
        max_real_part,
        eigenvalues: all_eigenvalues(&pairs, &lin, &model.structure),
    })
}

/// Modes at each of `speeds` [m/s] (increasing), each speed's modes labelled by their
/// participation in the structural DOFs (not tracked by continuity: an RM-state mode whose
/// frequency crosses a structural one must not take over its label).
pub fn sweep(cfg: &Config, speeds: &[f64]) -> Result<Sweep, AnalysisError> {
    sweep_reporting(cfg, speeds, &mut |_, _| {})
}

/// [`sweep`], calling `done(k, speeds.len())` after the k-th speed.
pub fn sweep_reporting(
    cfg: &Config,
    speeds: &[f64],
    done: &mut dyn FnMut(usize, usize),
) -> Result<Sweep, AnalysisError> {
    let mut points: Vec<ModalPoint> = Vec::new();
    for (k, &v) in speeds.iter().enumerate() {
        match modes_at(cfg, v, None) {
            Ok(p) => {
                points.push(p);
                done(k + 1, speeds.len());
            }
            Err(AnalysisError::Model(e)) if !points.is_empty() => {
                return Ok(Sweep {
                    points,
                    stopped: Some((v, e.to_string())),
                })
            }
            Err(e) => return Err(e),
        }
    }
    Ok(Sweep {
        points,
        stopped: None,
    })
}
