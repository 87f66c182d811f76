//! Frequency-domain buffeting straight from a dataset's flutter derivatives (no RM, no
//! linearisation), the way the IABSE TG3.1 benchmarks define it (model-spec §4, §7, §8).
//!
//! At frequency f, ω = 2πf, V* = V/(fB): the free DOFs' receptance
//! H(ω) = (−ω²M + iωC + K − Q(ω, V))⁻¹ with Q the self-excited forces of [`super::pk`], and
//! the buffeting force per unit u/V and w/V F_b = ½ρV²BL·s·χ_QS,b·χ_D(f) (s = (1, 1, B);
//! χ_D Davenport's amplitude admittance, section 7, or 1). The one-sided response PSD is
//! G = Σ_b |H F_b|² S_b(f) with S_b the von Kármán PSDs of u/V and w/V (taken uncorrelated).

use super::buffeting::{integrate_response, SpectralStats};
use super::pk::{FlutterSection, Transfer};
use super::AnalysisError;
use crate::aero::admittance::davenport;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::TAU;

/// Buffeting inputs of the derivative-based frequency domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Buffeting {
    /// Quasi-steady admittances [χ_yu, χ_yw, χ_zu, χ_zw, χ_θu, χ_θw] [-] (model-spec §4).
    pub chi_qs: [f64; 6],
    /// Multiply every term by Davenport's χ_D (amplitude, model-spec §7).
    pub davenport: bool,
}

impl FlutterSection {
    /// One-sided PSD [m²/Hz, m²/Hz, rad²/Hz] of (y, z, θ) at `f` \[Hz\] and mean speed `v`
    /// [m/s] for the input PSDs `s_b` = (S_u/V², S_w/V²) [1/Hz]; zero on restrained DOFs.
    pub fn buffeting_psd(
        &self,
        t: Transfer,
        b: &Buffeting,
        v: f64,
        f: f64,
        s_b: [f64; 2],
    ) -> [f64; 3] {
        let free: Vec<usize> = (0..3).filter(|&d| !self.structure.restrained[d]).collect();
        let n = free.len();
        let omega = TAU * f;
        let vstar = v / (f * self.chord);
        let q = self.reduced_aero(t, vstar) * Complex::new(omega * omega, 0.0);
        let s = &self.structure;
        let dyn_stiffness = DMatrix::from_fn(n, n, |i, j| {
            let d = free[i];
            let diag = if i == j {
                Complex::new(
                    s.stiffness[d] - omega * omega * s.mass[d],
                    omega * s.damping[d],
                )
            } else {
                Complex::new(0.0, 0.0)
            };
            diag - q[(i, j)]
        });
        let lu = dyn_stiffness.lu();
        let chi_d = if b.davenport {
            davenport(f, self.chord, v)
        } else {
            1.0
        };
        let scale = 0.5 * self.air_density * v * v * self.chord * self.length * chi_d;
        let arm = [1.0, 1.0, self.chord];
        let mut g = [0.0; 3];
        for (input, sb) in s_b.iter().enumerate() {
            let force = DVector::from_fn(n, |i, _| {
                Complex::new(scale * arm[free[i]] * b.chi_qs[2 * free[i] + input], 0.0)
            });
            let x = lu
                .solve(&force)
                .unwrap_or_else(|| DVector::from_element(n, Complex::new(f64::INFINITY, 0.0)));
            for (i, &d) in free.iter().enumerate() {
                g[d] += x[i].norm_sqr() * sb;
            }
        }
        g
    }

    /// σ and B_e of the buffeting response at speed `v` [m/s], integrated over (0, `f_max`]
    /// \[Hz\] with break points at the p-k modes of `modes` (eigenvalues [1/s]).
    pub fn buffeting_response(
        &self,
        t: Transfer,
        b: &Buffeting,
        v: f64,
        s_b: &dyn Fn(f64) -> [f64; 2],
        modes: &[Complex<f64>],
        f_max: f64,
    ) -> Result<SpectralStats, AnalysisError> {
        if modes.iter().any(|p| p.re >= 0.0) {
            return Err(AnalysisError::BadInput(format!(
                "V = {v} m/s is at or above the flutter speed: no stationary response"
            )));
        }
        let poles: Vec<(f64, f64)> = modes
            .iter()
            .map(|p| (p.im.abs() / TAU, (-p.re / p.norm()).max(1e-4)))
            .collect();
        Ok(integrate_response(
            &|f| self.buffeting_psd(t, b, v, f, s_b(f)),
            &poles,
            f_max,
        ))
    }
}
