//! The joint fit of one structure at every mean angle with the poles shared.

use super::parametrisation::{minimise, Parametrisation};
use super::target::FitTarget;
use nalgebra::DVector;

/// Weight [-] of the gains in the joint fit's cost, relative to the normalised residuals
/// (whose squares sum to about the squared error, 1e-4 at 1 %): Σ μ (d/scale)² over every
/// element's high-frequency gains d0 and Ω_max·d1, d/scale measured against the term's
/// error normalisation. With μ = 1e-9 a gain of 10⁴ times the scale costs 0.1 and one of
/// 10² costs 10⁻⁵, below any fit error that matters; without it the joint fit of bb3t
/// F_z/(−ż/V) paired two resonances with cancelling gains of ±4·10⁵.
pub(super) const GAIN_WEIGHT: f64 = 1e-9;

/// [`GAIN_WEIGHT`] for the inputs −ẏ/V, −ż/V [-]. There a large high-frequency gain is an
/// aerodynamic added mass in disguise (the ψ' feed-through the bank refuses): with
/// μ = 1e-9, bb3t F_z/(−ż/V) kept a pair of resonances at Ω ≈ 9 with gains ∓370, +440 that
/// coupled with the heave into an unstable eigenvalue (+11 ± 87i 1/s at 13.3 m/s). At
/// μ = 1e-5 (a gain of 10 times the scale costs 10⁻³) its gains stay below 30 and the
/// section is stable, for a fit error 0.2–1.2 points higher (the shipped fit: 13.0, 7.2,
/// 11.4, 16.0 % at 0, 3, 5, 6°, against 12.3, 7.4, 10.6, 14.8 % at μ = 1e-9).
pub(super) const MOTION_GAIN_WEIGHT: f64 = 1e-5;

/// A joint fit of one structure at every angle with the poles shared across angles: the
/// parameter vector is [pole parameters | gains at angle 0 | gains at angle 1 | …]. Only the
/// gains then change with the angle, so the bank runs one set of states per element instead
/// of one per element and angle (it shares states of equal poles), and blending the angles'
/// outputs is interpolating their gains.
pub(super) struct SharedPoles<'a> {
    pub(super) model: &'a Parametrisation<'a>,
    pub(super) poles: Vec<usize>,
    pub(super) gains: Vec<usize>,
    /// [`GAIN_WEIGHT`] or [`MOTION_GAIN_WEIGHT`] [-].
    pub(super) gain_weight: f64,
}

impl<'a> SharedPoles<'a> {
    pub(super) fn new(model: &'a Parametrisation<'a>, gain_weight: f64) -> Self {
        let poles = model.pole_indices();
        let gains = (0..model.n_params())
            .filter(|i| !poles.contains(i))
            .collect();
        Self {
            model,
            poles,
            gains,
            gain_weight,
        }
    }

    /// The element-by-element parameters of angle `i`.
    pub(super) fn at_angle(&self, q: &[f64], i: usize) -> Vec<f64> {
        let mut p = vec![0.0; self.model.n_params()];
        for (k, &j) in self.poles.iter().enumerate() {
            p[j] = q[k];
        }
        let gains = &q[self.poles.len() + i * self.gains.len()..];
        for (k, &j) in self.gains.iter().enumerate() {
            p[j] = gains[k];
        }
        p
    }

    /// Joint vector with the poles of `per_angle[reference]` (their mean parameters over the
    /// angles if `reference` is past the last angle) and every angle's gains re-solved by
    /// linear least squares for those poles (ρ kept).
    pub(super) fn start(
        &self,
        per_angle: &[Vec<f64>],
        reference: usize,
        targets: &[FitTarget],
    ) -> Vec<f64> {
        let linear = self.model.linear_indices();
        let mut q: Vec<f64> = if reference < per_angle.len() {
            self.poles
                .iter()
                .map(|&j| per_angle[reference][j])
                .collect()
        } else {
            // the mean pole parameter over the angles (continuation keeps element k on one branch)
            self.poles
                .iter()
                .map(|&j| per_angle.iter().map(|p| p[j]).sum::<f64>() / per_angle.len() as f64)
                .collect()
        };
        for (p, target) in per_angle.iter().zip(targets) {
            let mut p = p.clone();
            for (k, &j) in self.poles.iter().enumerate() {
                p[j] = q[k];
            }
            self.model.solve_linear(&mut p, &linear, target);
            q.extend(self.gains.iter().map(|&j| p[j]));
        }
        q
    }

    /// Residuals of every angle, each scaled by 1/(its error normalisation · √points) so
    /// that the angles weigh as in the error of eq. 4-34, then the gain rows of every angle
    /// ([`GAIN_WEIGHT`]).
    pub(super) fn residuals(
        &self,
        q: &[f64],
        targets: &[FitTarget],
        scales: &[f64],
        out: &mut DVector<f64>,
    ) {
        let mut row = 0;
        let n_elements = self.model.orders.len();
        for (i, (target, scale)) in targets.iter().zip(scales).enumerate() {
            let p = self.at_angle(q, i);
            let n = target.vstar.len();
            let weight = 1.0 / (scale * (n as f64).sqrt());
            for (r, (w, d)) in target.omegas().zip(&target.difference).enumerate() {
                let e = (self.model.transfer(&p, w) - d) * weight;
                out[row + r] = e.re;
                out[row + n + r] = e.im;
            }
            row += 2 * n;
            let nb = self.model.n_beyond();
            self.model
                .beyond_data(&p, target, &mut out.as_mut_slice()[row..row + nb]);
            for o in &mut out.as_mut_slice()[row..row + nb] {
                *o *= weight;
            }
            row += nb;
            let na = 2 * target.anchors.len();
            self.model
                .anchor_rows(&p, target, weight, &mut out.as_mut_slice()[row..row + na]);
            row += na;
            let w_max = target.omegas().fold(0.0, f64::max);
            for (k, gains) in self.model.high_frequency_gains(&p).into_iter().enumerate() {
                out[row + k] = self.gain_weight.sqrt() * gains[0] / scale;
                out[row + n_elements + k] = self.gain_weight.sqrt() * w_max * gains[1] / scale;
            }
            row += 2 * n_elements;
        }
    }

    /// Levenberg–Marquardt from `q0`.
    pub(super) fn fit(
        &self,
        q0: &[f64],
        targets: &[FitTarget],
        scales: &[f64],
        max_iterations: usize,
    ) -> Vec<f64> {
        let m = targets
            .iter()
            .map(|t| {
                2 * (t.vstar.len() + t.anchors.len() + self.model.orders.len())
                    + self.model.n_beyond()
            })
            .sum();
        let residuals = |q: &[f64], out: &mut DVector<f64>| {
            self.residuals(q, targets, scales, out);
            true
        };
        minimise(q0, m, &residuals, max_iterations)
    }
}
