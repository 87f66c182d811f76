//! Frequency-domain flutter straight from motion-induced transfer functions (flutter
//! derivatives), independent of the time-domain model: no RM, no linearisation.
//!
//! The aerodynamics enter as a closure giving, at reduced velocity V* = V/(fB), the 3×3
//! complex matrix T of model-spec §4 (rows F_y, F_z, F_θ normalised by ½ρV²B, ×B for the
//! moment; columns the inputs −ẏ/V, −ż/V, θ), e.g. `motion_transfer(d, V*)`. For harmonic
//! motion x = X e^{iωt} the force on length L is F = ½ρV²BL·S·T·W·X, S = diag(1, 1, B),
//! W = diag(−iω/V, −iω/V, 1) = Q(ω, V) X.
//!
//! Two solutions of det(−ω²M + iωC + K − Q(ω, V)) = 0:
//! - p-k: at each V iterate ω = Im p of each branch of the state matrix built with
//!   K − Re Q and C − Im Q/ω; the flutter speed is where −Re p/|p| changes sign;
//! - k: at each V* (so Q = ω²Â(V*)), with an artificial structural damping g on K,
//!   K⁻¹(M + Â − iC/ω) X = (1 + ig)/ω² X, iterated on ω per branch; flutter where g = 0,
//!   V = V* ω B/2π.
//!
//! At the flutter point both solve the same equation, so they agree to their tolerances;
//! away from it the p-k damping is an approximation (exact only at Re p = 0).

use super::AnalysisError;
use crate::structure::Structure;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::{PI, TAU};

/// Motion-induced transfer matrix at reduced velocity V* [-].
pub type Transfer<'a> = &'a dyn Fn(f64) -> [[Complex<f64>; 3]; 3];

/// The structural and geometric data the frequency-domain solution needs.
#[derive(Debug, Clone, PartialEq)]
pub struct FlutterSection {
    pub structure: Structure,
    /// Chord B \[m\].
    pub chord: f64,
    /// Air density ρ [kg/m³].
    pub air_density: f64,
    /// Section length L \[m\].
    pub length: f64,
}

/// A flutter point of a frequency-domain method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyDomainFlutter {
    /// Flutter speed [m/s].
    pub speed: f64,
    /// Flutter frequency ω/2π \[Hz\].
    pub frequency: f64,
    /// Reduced velocity V* = V/(fB) at flutter [-].
    pub vstar: f64,
}

const ITERATIONS: usize = 200;

impl FlutterSection {
    fn free(&self) -> Vec<usize> {
        (0..3).filter(|&d| !self.structure.restrained[d]).collect()
    }

    fn diag(&self, v: [f64; 3]) -> DMatrix<Complex<f64>> {
        let free = self.free();
        DMatrix::from_fn(free.len(), free.len(), |i, j| {
            if i == j {
                Complex::new(v[free[i]], 0.0)
            } else {
                Complex::new(0.0, 0.0)
            }
        })
    }

    /// Q/ω² at reduced velocity V* on the free DOFs [kg, kg m, kg m²]: with V = V*ωB/2π,
    /// ½ρV²BL·s_r·T_rc·w_c = ω²·½ρBL(V*B/2π)²·s_r·T_rc·ŵ_c, ŵ = (−i2π/(V*B), −i2π/(V*B), 1).
    pub(crate) fn reduced_aero(&self, t: Transfer, vstar: f64) -> DMatrix<Complex<f64>> {
        let b = self.chord;
        let tm = t(vstar);
        let scale = 0.5 * self.air_density * b * self.length * (vstar * b / TAU).powi(2);
        let s = [1.0, 1.0, b];
        let w = [
            Complex::new(0.0, -TAU / (vstar * b)),
            Complex::new(0.0, -TAU / (vstar * b)),
            Complex::new(1.0, 0.0),
        ];
        let free = self.free();
        DMatrix::from_fn(free.len(), free.len(), |i, j| {
            tm[free[i]][free[j]] * w[free[j]] * (scale * s[free[i]])
        })
    }

    fn natural_omegas(&self) -> Vec<f64> {
        self.free()
            .iter()
            .map(|&d| (self.structure.stiffness[d] / self.structure.mass[d]).sqrt())
            .collect()
    }

    /// p-k eigenvalue of each branch at speed `v` [m/s], starting from `guess` [1/s]; a
    /// branch that stops oscillating (heave at high speed is overdamped) or whose ω
    /// iteration does not converge is dropped (None): it cannot flutter there.
    pub fn pk_eigenvalues(
        &self,
        t: Transfer,
        v: f64,
        guess: &[Option<Complex<f64>>],
    ) -> Result<Vec<Option<Complex<f64>>>, AnalysisError> {
        let n = self.free().len();
        let m = self.diag(self.structure.mass).map(|c| c.re);
        let minv = m
            .try_inverse()
            .ok_or_else(|| AnalysisError::BadInput("singular mass matrix".into()))?;
        let (c, k) = (
            self.diag(self.structure.damping).map(|c| c.re),
            self.diag(self.structure.stiffness).map(|c| c.re),
        );
        let branch = |g0: Complex<f64>| -> Option<Complex<f64>> {
            let mut p = g0;
            for _ in 0..ITERATIONS {
                let omega = p.im.abs().max(1e-9);
                let q = self.reduced_aero(t, TAU * v / (omega * self.chord))
                    * Complex::new(omega * omega, 0.0);
                let (qr, qi) = (q.map(|z| z.re), q.map(|z| z.im));
                let mut a = DMatrix::zeros(2 * n, 2 * n);
                a.view_mut((0, n), (n, n)).fill_with_identity();
                a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * (&k - qr)));
                a.view_mut((n, n), (n, n))
                    .copy_from(&(-&minv * (&c - qi / omega)));
                let next = a
                    .complex_eigenvalues()
                    .iter()
                    .filter(|l| l.im > 0.0)
                    .min_by(|x, y| (**x - p).norm().total_cmp(&(**y - p).norm()))
                    .copied()?;
                let done = (next - p).norm() < 1e-12 * next.norm();
                p = next;
                if done {
                    return Some(p);
                }
            }
            None
        };
        Ok(guess.iter().map(|g| g.and_then(branch)).collect())
    }

    /// p-k flutter speed: scan `speeds` [m/s] (increasing), then bisect to `tol` [m/s].
    pub fn pk_flutter(
        &self,
        t: Transfer,
        speeds: &[f64],
        tol: f64,
    ) -> Result<FrequencyDomainFlutter, AnalysisError> {
        let zeta = |p: &Option<Complex<f64>>| p.map(|p| -p.re / p.norm()).unwrap_or(f64::INFINITY);
        let mut lambdas: Vec<Option<Complex<f64>>> = self
            .natural_omegas()
            .iter()
            .map(|&w| Some(Complex::new(0.0, w)))
            .collect();
        let mut prev = (speeds[0], lambdas.clone());
        for &v in speeds {
            let now = self.pk_eigenvalues(t, v, &lambdas)?;
            if let Some(branch) = now.iter().position(|p| zeta(p) < 0.0) {
                let (mut lo, mut hi, mut lam) = (prev.0, v, prev.1.clone());
                let mut p = now[branch];
                while hi - lo > tol {
                    let mid = 0.5 * (lo + hi);
                    let at = self.pk_eigenvalues(t, mid, &lam)?;
                    if zeta(&at[branch]) < 0.0 {
                        hi = mid;
                        p = at[branch];
                    } else {
                        lo = mid;
                        lam = at;
                    }
                }
                let speed = 0.5 * (lo + hi);
                let frequency = p.map(|p| p.im / TAU).unwrap_or(f64::NAN);
                return Ok(FrequencyDomainFlutter {
                    speed,
                    frequency,
                    vstar: speed / (frequency * self.chord),
                });
            }
            prev = (v, now.clone());
            lambdas = now;
        }
        Err(AnalysisError::NoFlutter {
            from: speeds[0],
            to: speeds[speeds.len() - 1],
            min_damping: lambdas.iter().map(zeta).fold(f64::INFINITY, f64::min),
        })
    }

    /// k-method branches at reduced velocity V*: (ω [1/s], g [-]) per branch, each iterated
    /// from `guess` [1/s] for the viscous damping term.
    pub fn k_branches(
        &self,
        t: Transfer,
        vstar: f64,
        guess: &[f64],
    ) -> Result<Vec<(f64, f64)>, AnalysisError> {
        let kinv = self.diag(self.structure.stiffness.map(|k| 1.0 / k));
        let m = self.diag(self.structure.mass);
        let c = self.diag(self.structure.damping);
        let a = m + self.reduced_aero(t, vstar);
        guess
            .iter()
            .map(|&w0| {
                let mut omega = w0;
                for _ in 0..ITERATIONS {
                    let z = &kinv * (&a - &c * Complex::new(0.0, 1.0 / omega));
                    let mu = z
                        .eigenvalues()
                        .ok_or_else(|| {
                            AnalysisError::NoConvergence(format!(
                                "k-method eigenvalues at V* = {vstar}"
                            ))
                        })?
                        .iter()
                        .filter(|m| m.re > 0.0)
                        .min_by(|x, y| {
                            ((1.0 / x.re.sqrt()) - omega)
                                .abs()
                                .total_cmp(&((1.0 / y.re.sqrt()) - omega).abs())
                        })
                        .copied()
                        .ok_or_else(|| {
                            AnalysisError::NoConvergence(format!(
                                "k-method: no positive root at V* = {vstar}"
                            ))
                        })?;
                    let next = 1.0 / mu.re.sqrt();
                    let done = (next - omega).abs() < 1e-13 * next;
                    omega = next;
                    if done {
                        return Ok((omega, mu.im / mu.re));
                    }
                }
                Err(AnalysisError::NoConvergence(format!(
                    "k-method ω iteration at V* = {vstar}"
                )))
            })
            .collect()
    }

    /// k-method flutter: scan the reduced velocities `vstars` (increasing), bisect on V* to
    /// a relative `rtol`, where the artificial damping g of a branch turns positive.
    pub fn k_flutter(
        &self,
        t: Transfer,
        vstars: &[f64],
        rtol: f64,
    ) -> Result<FrequencyDomainFlutter, AnalysisError> {
        let mut guess = self.natural_omegas();
        let mut prev: Option<(f64, Vec<(f64, f64)>)> = None;
        for &vs in vstars {
            let now = self.k_branches(t, vs, &guess)?;
            if let (Some(branch), Some((lo0, before))) =
                (now.iter().position(|b| b.1 > 0.0), prev.as_ref())
            {
                let (mut lo, mut hi) = (*lo0, vs);
                let mut lo_omegas: Vec<f64> = before.iter().map(|b| b.0).collect();
                let mut at_hi = now[branch];
                while hi - lo > rtol * hi {
                    let mid = 0.5 * (lo + hi);
                    let at = self.k_branches(t, mid, &lo_omegas)?;
                    if at[branch].1 > 0.0 {
                        hi = mid;
                        at_hi = at[branch];
                    } else {
                        lo = mid;
                        lo_omegas = at.iter().map(|b| b.0).collect();
                    }
                }
                let vstar = 0.5 * (lo + hi);
                let frequency = at_hi.0 / TAU;
                return Ok(FrequencyDomainFlutter {
                    speed: vstar * frequency * self.chord,
                    frequency,
                    vstar,
                });
            }
            guess = now.iter().map(|b| b.0).collect();
            prev = Some((vs, now));
        }
        Err(AnalysisError::NoConvergence(format!(
            "k-method: no flutter for V* in {}..{}",
            vstars[0],
            vstars[vstars.len() - 1]
        )))
    }
}

/// Selberg's empirical flutter formula for a flat plate (as in Dyrbye & Hansen, *Wind
/// Loads on Structures*): V_f = 0.44·B·ω_θ·√[(1 − (ω_z/ω_θ)²)·√ν/μ], ν = 8(r/B)²,
/// μ = πρB²/(2m), r the radius of gyration \[m\]. Known to be accurate to about 5–10 %.
pub fn selberg(
    chord: f64,
    mass: f64,
    inertia: f64,
    f_heave: f64,
    f_torsion: f64,
    air_density: f64,
) -> f64 {
    let nu = 8.0 * inertia / mass / (chord * chord);
    let mu = PI * air_density * chord * chord / (2.0 * mass);
    0.44 * chord * TAU * f_torsion * ((1.0 - (f_heave / f_torsion).powi(2)) * nu.sqrt() / mu).sqrt()
}
