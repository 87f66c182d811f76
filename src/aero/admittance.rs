//! Davenport's aerodynamic admittance (model-spec §7) and the minimum-phase filter that
//! applies it in the time domain.
//!
//! Convention (the IABSE TG3.1 benchmark's, model-spec §7 erratum): χ_D = 2(x − 1 + e^(−x))/x²,
//! x = 7f̂, f̂ = fB/V, multiplies the force AMPLITUDE, F = ½ρV²BL χ_QS χ_D w/V, so the force
//! spectrum carries χ_D². χ_D has no phase. A time domain needs a causal filter:
//! H(s) = Π_k (1 + s/z_k)/(1 + s/p_k) in the reduced Laplace variable s (Ω = ωB/V = 2πf̂),
//! with 0 < p_k, z_k, so every pole and zero is in the left half-plane (minimum phase: the
//! phase is the one the magnitude implies), H(0) = 1 (the quasi-steady limit), and |H(iΩ)| is
//! fitted to χ_D in log magnitude. Scaled by the quasi-steady admittance χ_QS, χ_QS·H is the
//! buffeting transfer function the RMs then reproduce (the buffeting RMs realise
//! χ_QS(H − 1), which vanishes at low frequency).

use super::derivatives::qstc_admittance;
use super::StaticCoefficients;
use crate::dataset::{AdmittanceModel, AdmittanceSet, Dataset, Provenance};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::TAU;

/// Davenport's function χ_D(f) [-] of a section of chord B \[m\] in a mean wind V [m/s] at
/// frequency f \[Hz\] (A. G. Davenport, "Buffeting of a suspension bridge by storm winds",
/// J. Struct. Div. ASCE 88(ST3), 1962; model-spec §7): χ_D = 2(7f̂ − 1 + e^(−7f̂)) / (7f̂)²,
/// f̂ = fB/V. It is the admittance of the force amplitude (the force PSD carries χ_D²). It
/// tends to 1 as f → 0 and to 2/(7f̂) for large f̂.
pub fn davenport(f: f64, chord: f64, v: f64) -> f64 {
    let x = 7.0 * f * chord / v;
    if x.abs() < 1e-4 {
        // Taylor series 1 − x/3 + x²/12: the closed form cancels catastrophically here.
        1.0 - x / 3.0 + x * x / 12.0
    } else {
        2.0 * (x + (-x).exp_m1()) / (x * x)
    }
}

/// Band of the fit in f̂ = fB/V [-]: from the quasi-steady end to f̂ = 20 (x = 140, χ_D ≈
/// 0.014; IABSE 11a reaches f̂ ≈ 1 at 15 m/s with 0.5 Hz).
pub const FIT_BAND: (f64, f64) = (1e-3, 20.0);
const FIT_POINTS: usize = 160;

/// Lag–lead pairs of the fit behind `admittance = "quasi-steady-davenport"` datasets
/// (flat-plate-davenport): 4 keep |H| within [`DAVENPORT_FIT_ERROR`] of χ_D over
/// [`FIT_BAND`].
pub const DAVENPORT_PAIRS: usize = 4;

/// Largest relative error of |H| against χ_D over [`FIT_BAND`] of the
/// [`DAVENPORT_PAIRS`]-pair fit (the test `four_pairs_fit_davenport` keeps it).
pub const DAVENPORT_FIT_ERROR: f64 = 0.03;

/// Reduced velocities V* [-] of the quasi-steady × Davenport admittance tables: 0.5…200, so
/// the RM fit sees the whole roll-off.
const DAVENPORT_VSTAR: [f64; 22] = [
    0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.5, 15.0, 20.0, 25.0,
    30.0, 40.0, 60.0, 100.0, 200.0,
];

/// The admittance sets of `ds` that the buffeting RMs are identified on: its tables, or for
/// `admittance = "quasi-steady-davenport"` χ_QS(α)·H(2π/V*) on every term, at each of its
/// flutter-derivative angles (0° when it has none), with χ_QS of the static coefficients at
/// the angle and H the minimum-phase fit of Davenport's χ_D.
pub fn admittance_sets(ds: &Dataset) -> Vec<AdmittanceSet> {
    if ds.admittance == AdmittanceModel::Tabulated {
        return ds.admittances.clone();
    }
    let h = MinimumPhase::fit_davenport(DAVENPORT_PAIRS);
    let coefficients = StaticCoefficients::from_table(&ds.static_coefficients);
    let mut angles: Vec<f64> = ds.flutter_derivatives.iter().map(|d| d.angle_deg).collect();
    if angles.is_empty() {
        angles.push(0.0);
    }
    angles
        .into_iter()
        .map(|angle_deg| {
            let chi_qs = qstc_admittance(&coefficients.at(angle_deg.to_radians()));
            AdmittanceSet {
                angle_deg,
                reduced_velocity: DAVENPORT_VSTAR.to_vec(),
                values: DAVENPORT_VSTAR
                    .iter()
                    .map(|&vs| {
                        let hv = h.transfer(TAU / vs);
                        chi_qs.map(|c| {
                            let x = c * hv;
                            [x.re, x.im]
                        })
                    })
                    .collect(),
                provenance: Provenance::Analytic,
            }
        })
        .collect()
}

/// A minimum-phase lag–lead cascade in reduced frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumPhase {
    /// (pole p_k, zero z_k) [-] (reduced angular frequency), both > 0.
    pub pairs: Vec<(f64, f64)>,
}

impl MinimumPhase {
    /// H(iΩ) at reduced angular frequency Ω = 2π/V* [-].
    pub fn transfer(&self, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        self.pairs
            .iter()
            .map(|&(p, z)| (1.0 + s / z) / (1.0 + s / p))
            .product()
    }

    /// Least-squares fit of ln|H| to ln χ_D of Davenport with `n_pairs` lag–lead pairs
    /// (Levenberg–Marquardt on ln p, ln z; pairs started one decade apart).
    pub fn fit_davenport(n_pairs: usize) -> Self {
        let grid: Vec<f64> = (0..FIT_POINTS)
            .map(|j| {
                (FIT_BAND.0.ln()
                    + (FIT_BAND.1 / FIT_BAND.0).ln() * j as f64 / (FIT_POINTS - 1) as f64)
                    .exp()
            })
            .collect();
        let target: Vec<f64> = grid
            .iter()
            .map(|&fh| davenport(fh, 1.0, 1.0).ln())
            .collect();
        let of = |q: &DVector<f64>| Self {
            pairs: (0..n_pairs)
                .map(|k| (q[2 * k].exp(), q[2 * k + 1].exp()))
                .collect(),
        };
        let residuals = |q: &DVector<f64>| {
            let h = of(q);
            DVector::from_iterator(
                grid.len(),
                grid.iter()
                    .zip(&target)
                    .map(|(&fh, t)| h.transfer(TAU * fh).norm().ln() - t),
            )
        };
        // poles spread log-uniformly over Ω = 0.5…100 (the roll-off starts near x = 7f̂ = 1),
        // zeros 2.5× above them
        let start = |k: usize| 0.5 * 200f64.powf(k as f64 / (n_pairs.max(2) - 1) as f64);
        let mut q = DVector::from_iterator(
            2 * n_pairs,
            (0..n_pairs).flat_map(|k| [start(k).ln(), (2.5 * start(k)).ln()]),
        );
        let mut r = residuals(&q);
        let mut lambda = 1e-3;
        for _ in 0..500 {
            let mut jac = DMatrix::zeros(grid.len(), q.len());
            for c in 0..q.len() {
                let mut qp = q.clone();
                qp[c] += 1e-7;
                jac.set_column(c, &((residuals(&qp) - &r) / 1e-7));
            }
            let jtj = jac.transpose() * &jac;
            let g = jac.transpose() * &r;
            let damped = &jtj + DMatrix::from_diagonal(&jtj.diagonal()) * lambda;
            let Some(step) = damped.lu().solve(&(-g)) else {
                break;
            };
            let trial = &q + &step;
            let rt = residuals(&trial);
            if rt.norm_squared() < r.norm_squared() {
                let done =
                    r.norm_squared() - rt.norm_squared() < 1e-15 * r.norm_squared().max(1e-300);
                (q, r, lambda) = (trial, rt, lambda * 0.3);
                if done {
                    break;
                }
            } else {
                lambda *= 10.0;
            }
        }
        let mut fit = of(&q);
        // a pair may have swapped (p > z is a lead, still minimum phase); keep them sorted
        fit.pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        fit
    }

    /// Largest relative error of |H| against Davenport's χ_D over `band` (f̂) [-].
    pub fn max_relative_error(&self, band: (f64, f64)) -> f64 {
        (0..400)
            .map(|j| (band.0.ln() + (band.1 / band.0).ln() * j as f64 / 399.0).exp())
            .map(|fh| (self.transfer(TAU * fh).norm() / davenport(fh, 1.0, 1.0) - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four pairs fit χ_D within [`DAVENPORT_FIT_ERROR`] over [`FIT_BAND`]; every pole and
    /// zero is in the left half-plane and H(0) = 1.
    #[test]
    fn four_pairs_fit_davenport() {
        let h = MinimumPhase::fit_davenport(DAVENPORT_PAIRS);
        let (near, far) = (
            h.max_relative_error((1e-3, 2.0)),
            h.max_relative_error(FIT_BAND),
        );
        println!(
            "{:?}: max |H|/χ_D − 1 = {near:.4} (f̂ ≤ 2), {far:.4} (f̂ ≤ 20)",
            h.pairs
        );
        assert!(h.pairs.iter().all(|&(p, z)| p > 0.0 && z > 0.0));
        assert!((h.transfer(0.0) - Complex::new(1.0, 0.0)).norm() < 1e-15);
        assert!(near <= far && far < DAVENPORT_FIT_ERROR, "{near} {far}");
    }

    #[test]
    fn davenport_admittance_limits_and_known_value() {
        let (b, v) = (0.3, 10.0);
        assert_eq!(davenport(0.0, b, v), 1.0);
        assert!((davenport(1e-9, b, v) - 1.0).abs() < 1e-9);
        // Continuity across the series/closed-form switch at 7f̂ = 1e-4.
        let f_switch = 1e-4 * v / (7.0 * b);
        let (below, above) = (
            davenport(f_switch * 0.999, b, v),
            davenport(f_switch * 1.001, b, v),
        );
        assert!((below - above).abs() < 1e-7);
        // f̂ = 1: 2(6 + e^−7)/49 = 0.2449352 (hand value).
        let f1 = v / b;
        assert!((davenport(f1, b, v) - 0.244_935_18).abs() < 1e-8);
        // Large f̂: → 2/(7f̂).
        assert!((davenport(1e3 * f1, b, v) * 7e3 / 2.0 - 1.0).abs() < 2e-3);
        // Monotone decreasing.
        let mut prev = 1.0;
        for i in 1..200 {
            let x = davenport(i as f64 * 0.05 * f1, b, v);
            assert!(x < prev);
            prev = x;
        }
    }
}
