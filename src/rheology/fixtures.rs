//! The Theodorsen flat plate as an analytic identification target (model-spec §4), in the
//! normalisation of the RM terms: force / (½ρV²B (×B)) per unit ψ, ψ ∈ {−ż/V, θ}.
//!
//! C(k) is [`crate::aero::theodorsen::theodorsen`].

use crate::aero::theodorsen::theodorsen;
use nalgebra::Complex;
use std::f64::consts::PI;

/// The four non-zero flat-plate terms (drag terms are zero: C_D = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlatPlateTerm {
    /// F_z / (−ż/V)
    LiftHeave,
    /// F_z / θ
    LiftPitch,
    /// F_θ / (−ż/V)
    MomentHeave,
    /// F_θ / θ
    MomentPitch,
}

impl FlatPlateTerm {
    pub const ALL: [FlatPlateTerm; 4] = [
        FlatPlateTerm::LiftHeave,
        FlatPlateTerm::LiftPitch,
        FlatPlateTerm::MomentHeave,
        FlatPlateTerm::MomentPitch,
    ];

    /// Theodorsen transfer function at V* (s = iΩ, Ω = 2π/V*, k = Ω/2, pitch axis at
    /// mid-chord), from L_up = 2πρUbC(−ż + Uθ + (b/2)θ̇) + πρb²(−z̈ + Uθ̇) and
    /// M = −πρb³(−½z̈ + Uθ̇ + (b/8)θ̈) + (b/2)L_up with b = B/2:
    /// 2πC + πs/2, 2πC(1 + s/4) + πs/2, πC/2, πC(1 + s/4)/2 − πs/8 − πs²/64.
    pub fn theodorsen(self, vstar: f64) -> Complex<f64> {
        let omega = 2.0 * PI / vstar;
        let s = Complex::new(0.0, omega);
        let c = theodorsen(omega / 2.0);
        match self {
            FlatPlateTerm::LiftHeave => c * 2.0 * PI + s * (PI / 2.0),
            FlatPlateTerm::LiftPitch => c * (s / 4.0 + 1.0) * 2.0 * PI + s * (PI / 2.0),
            FlatPlateTerm::MomentHeave => c * (PI / 2.0),
            FlatPlateTerm::MomentPitch => {
                c * (s / 4.0 + 1.0) * (PI / 2.0) - s * (PI / 8.0) - s * s * (PI / 64.0)
            }
        }
    }

    /// Linearised QSTC of the flat plate (K_L = 2π, K_M = π/2, C_D = 0):
    /// 2π, 2π(1 − s B1_z/B), π/2, (π/2)(1 − s B1_θ/B), with B1_z/B = h2*/h1* and
    /// B1_θ/B = a2*/a1* of Theodorsen at `vstar_high` (the highest measured V*, eq. 1-52).
    pub fn qstc(self, vstar: f64, vstar_high: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI / vstar);
        let omega_high = 2.0 * PI / vstar_high;
        // h2* = −Im(F_z/θ)/Ω, h1* = Re(F_z/(−ż/V)); likewise a2*, a1*.
        let b1_z = -FlatPlateTerm::LiftPitch.theodorsen(vstar_high).im
            / omega_high
            / FlatPlateTerm::LiftHeave.theodorsen(vstar_high).re;
        let b1_theta = -FlatPlateTerm::MomentPitch.theodorsen(vstar_high).im
            / omega_high
            / FlatPlateTerm::MomentHeave.theodorsen(vstar_high).re;
        match self {
            FlatPlateTerm::LiftHeave => Complex::new(2.0 * PI, 0.0),
            FlatPlateTerm::LiftPitch => (Complex::new(1.0, 0.0) - s * b1_z) * 2.0 * PI,
            FlatPlateTerm::MomentHeave => Complex::new(PI / 2.0, 0.0),
            FlatPlateTerm::MomentPitch => (Complex::new(1.0, 0.0) - s * b1_theta) * (PI / 2.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The PoliMi derivatives of model-spec §4 at V* = 5 and 10 (3 decimals given), from the
    /// transfer functions: h1 + iπ²h4/V* = F_z/(−ż/V), h3 − i2πh2/V* = F_z/θ, same with a.
    #[test]
    fn reproduces_the_spec_derivatives() {
        let cases = [
            (
                5.0,
                [3.609, -1.801, 3.874, 0.572],
                [0.902, 0.335, 1.046, -0.107],
            ),
            (
                10.0,
                [4.136, -0.831, 4.311, -0.129],
                [1.034, 0.578, 1.097, -0.282],
            ),
        ];
        for (vs, h, a) in cases {
            let derivs = |heave: FlatPlateTerm, pitch: FlatPlateTerm| {
                let (th, tp) = (heave.theodorsen(vs), pitch.theodorsen(vs));
                [
                    th.re,
                    -tp.im * vs / (2.0 * PI),
                    tp.re,
                    th.im * vs / (PI * PI),
                ]
            };
            let hh = derivs(FlatPlateTerm::LiftHeave, FlatPlateTerm::LiftPitch);
            let aa = derivs(FlatPlateTerm::MomentHeave, FlatPlateTerm::MomentPitch);
            for i in 0..4 {
                assert!(
                    (hh[i] - h[i]).abs() < 1.5e-3,
                    "V*={vs} h{}: {} vs {}",
                    [1, 2, 3, 4][i],
                    hh[i],
                    h[i]
                );
                assert!(
                    (aa[i] - a[i]).abs() < 1.5e-3,
                    "V*={vs} a{}: {} vs {}",
                    [1, 2, 3, 4][i],
                    aa[i],
                    a[i]
                );
            }
        }
    }
}
