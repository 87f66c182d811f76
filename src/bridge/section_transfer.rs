//! The transfer functions of the section model a force-element FMU runs (QSTC, slow angle
//! and RM states, [`AeroModel`]), linearised about a deck at rest at angle θ0 in steady wind:
//! aux' = A aux + B_m m + B_g g, F = C aux + D_m m + D_g g, with m = (y, z, θ, ẏ, ż, θ̇) and
//! g = (u, w). For harmonic motion x e^{iωt} the force is F = H(iω) x with
//! H = C (iω − A)⁻¹ (B_d + iω B_v) + D_d + iω D_v, written in the layout of
//! [`crate::aero::derivatives::motion_transfer`] (F_r = ½ρV²BL s_r Σ_c T_rc w_c x_c,
//! s = (1, 1, B), w = (−iω/V, −iω/V, 1)); the gust transfer likewise,
//! F_r = ½ρVBL s_r Σ_c G_rc g_c. Every part of the model is written in reduced time, so T
//! and G depend on V* = 2πV/(ωB) only (checked in tests/bridge.rs).

use super::BridgeError;
use crate::aero::Motion;
use crate::aero_state::{AeroInputs, AeroModel};
use crate::wind::WindSample;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::TAU;

/// Relative step of the central differences: the model is smooth in the states and the
/// motion (the static table is smooth at θ0 away from a knot), so the truncation error
/// O(h²) ≈ 1e-12 and the round-off O(ε/h) ≈ 1e-10 are far below the RM fit errors (≈ 1e-2).
const REL_STEP: f64 = 1e-6;

/// A section model linearised at one speed and angle.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearisedSection {
    /// Speed of the linearisation [m/s].
    pub speed: f64,
    /// Chord B \[m\].
    pub chord: f64,
    /// ½ρV²BL [N] at `speed`.
    q: f64,
    a: DMatrix<f64>,
    /// Columns y, z, θ, ẏ, ż, θ̇, u, w.
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

/// Forces [N, N, N m] and auxiliary rates of `model` at aux state `aux` and inputs `z`
/// = (y, z, θ, ẏ, ż, θ̇, u, w).
fn evaluate(model: &AeroModel, v: f64, aux: &[f64], z: &[f64; 8]) -> ([f64; 3], Vec<f64>) {
    let inputs = AeroInputs {
        wind: WindSample {
            mean_speed: v,
            u: z[6],
            w: z[7],
        },
        motion: Motion {
            disp: [z[0], z[1], z[2]],
            vel: [z[3], z[4], z[5]],
        },
    };
    let mut rates = vec![0.0; aux.len()];
    let out = model.evaluate(&inputs, aux, &mut rates);
    (out.force, rates)
}

impl LinearisedSection {
    /// Linearise `model` at mean speed `v` [m/s] with the deck at rest at `angle` \[rad\] and
    /// the auxiliary states in steady state.
    pub fn new(model: &AeroModel, v: f64, angle: f64) -> Result<Self, BridgeError> {
        if !(v.is_finite() && v > crate::aero_state::STILL_AIR_SPEED) {
            return Err(BridgeError::BadInput(format!(
                "linearisation speed {v} m/s must exceed the still-air speed"
            )));
        }
        if !angle.is_finite() {
            return Err(BridgeError::BadInput(format!(
                "linearisation angle {angle} rad"
            )));
        }
        let chord = model.qstc.chord;
        let n = model.n_states();
        let z0 = [0.0, 0.0, angle, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut aux0 = vec![0.0; n];
        model.steady_states(
            &AeroInputs {
                wind: WindSample {
                    mean_speed: v,
                    u: 0.0,
                    w: 0.0,
                },
                motion: Motion {
                    disp: [0.0, 0.0, angle],
                    vel: [0.0; 3],
                },
            },
            &mut aux0,
        );
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(3, n);
        for j in 0..n {
            let h = REL_STEP * aux0[j].abs().max(1.0);
            let (mut xp, mut xm) = (aux0.clone(), aux0.clone());
            xp[j] += h;
            xm[j] -= h;
            let ((fp, rp), (fm, rm)) = (evaluate(model, v, &xp, &z0), evaluate(model, v, &xm, &z0));
            for i in 0..n {
                a[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
            }
            for i in 0..3 {
                c[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        // input scales: displacements per chord, rotations per rad, velocities and gusts per V
        let scale = [chord, chord, 1.0, v, v, v / chord, v, v];
        let mut b = DMatrix::zeros(n, 8);
        let mut d = DMatrix::zeros(3, 8);
        for k in 0..8 {
            let h = REL_STEP * scale[k];
            let (mut zp, mut zm) = (z0, z0);
            zp[k] += h;
            zm[k] -= h;
            let ((fp, rp), (fm, rm)) = (
                evaluate(model, v, &aux0, &zp),
                evaluate(model, v, &aux0, &zm),
            );
            for i in 0..n {
                b[(i, k)] = (rp[i] - rm[i]) / (2.0 * h);
            }
            for i in 0..3 {
                d[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let q = 0.5 * model.qstc.air_density * v * v * chord * model.qstc.length;
        if [&a, &b, &c, &d]
            .iter()
            .any(|m| m.iter().any(|x| !x.is_finite()))
        {
            return Err(BridgeError::BadInput(format!(
                "the section model is not finite about θ0 = {angle} rad at {v} m/s"
            )));
        }
        Ok(Self {
            speed: v,
            chord,
            q,
            a,
            b,
            c,
            d,
        })
    }

    /// H(iω) [force per unit input] for the input columns `cols` (of y, z, θ, ẏ, ż, θ̇, u, w)
    /// combined as Σ_k weights[k]·column: one 3-vector per input group.
    fn response(
        &self,
        omega: f64,
        groups: &[[(usize, Complex<f64>); 2]],
    ) -> Vec<[Complex<f64>; 3]> {
        let n = self.a.nrows();
        let iw = Complex::new(0.0, omega);
        let mut m = self.a.map(|x| Complex::new(-x, 0.0));
        for i in 0..n {
            m[(i, i)] += iw;
        }
        let lu = m.lu();
        groups
            .iter()
            .map(|g| {
                let rhs = nalgebra::DVector::from_fn(n, |i, _| {
                    g.iter()
                        .map(|&(k, wk)| wk * self.b[(i, k)])
                        .sum::<Complex<f64>>()
                });
                let x = lu
                    .solve(&rhs)
                    .unwrap_or_else(|| rhs.map(|_| Complex::new(f64::NAN, 0.0)));
                std::array::from_fn(|r| {
                    let states: Complex<f64> =
                        (0..n).map(|i| self.c[(r, i)] * x[i]).sum::<Complex<f64>>();
                    states
                        + g.iter()
                            .map(|&(k, wk)| wk * self.d[(r, k)])
                            .sum::<Complex<f64>>()
                })
            })
            .collect()
    }

    /// Motion transfer T_rc(V*) [-] (layout of [`crate::aero::derivatives::motion_transfer`]).
    pub fn motion_transfer(&self, vstar: f64) -> [[Complex<f64>; 3]; 3] {
        let (v, b) = (self.speed, self.chord);
        let omega = TAU * v / (vstar * b);
        let iw = Complex::new(0.0, omega);
        let one = Complex::new(1.0, 0.0);
        // unit harmonic displacement of DOF c: disp column c, velocity column 3 + c (iω)
        let h = self.response(
            omega,
            &[
                [(0, one), (3, iw)],
                [(1, one), (4, iw)],
                [(2, one), (5, iw)],
            ],
        );
        let w = [-iw / v, -iw / v, one];
        let s = [1.0, 1.0, b];
        std::array::from_fn(|r| std::array::from_fn(|c| h[c][r] / (self.q * s[r] * w[c])))
    }

    /// Gust transfer G_rc(V*) [-] of u, w: F_r = ½ρVBL s_r G_rc g_c.
    pub fn gust_transfer(&self, vstar: f64) -> [[Complex<f64>; 2]; 3] {
        let (v, b) = (self.speed, self.chord);
        let omega = TAU * v / (vstar * b);
        let zero = Complex::new(0.0, 0.0);
        let one = Complex::new(1.0, 0.0);
        let h = self.response(omega, &[[(6, one), (6, zero)], [(7, one), (7, zero)]]);
        let s = [1.0, 1.0, b];
        std::array::from_fn(|r| std::array::from_fn(|c| h[c][r] * v / (self.q * s[r])))
    }
}
