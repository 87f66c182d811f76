//! Nonlinear corrected quasi-steady forces (QSTC), model-spec §2 (thesis eq. 1-13..1-15
//! with a B1 length per component), and their closed-form linearisation (eq. 1-43..1-45).

use super::{B1Lengths, Coefficients, StaticCoefficients};
use crate::wind::WindSample;
use nalgebra::{Matrix3, Matrix3x2, Vector2, Vector3};

/// Motion of the section: displacements [m, m, rad] and velocities [m/s, m/s, rad/s].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub disp: [f64; 3],
    pub vel: [f64; 3],
}

/// QSTC forces on the section length L and the per-component angles of attack.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QstcForces {
    /// [F_y, F_z] \[N\] and F_θ [N m].
    pub force: [f64; 3],
    /// Angle of attack α_i = θ + ψ_i \[rad\] of each component.
    pub alpha: [f64; 3],
    /// Some α_i was outside the static-coefficient table.
    pub outside: bool,
}

/// Linearised QSTC about a static equilibrium: F ≈ F0 − K_aQ x̄ − R_aQ ẋ + A_mQ b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QstcMatrices {
    /// Aerodynamic stiffness K_aQ [N/m, N/rad …], eq. 1-44.
    pub stiffness: Matrix3<f64>,
    /// Aerodynamic damping R_aQ [N s/m …], eq. 1-43.
    pub damping: Matrix3<f64>,
    /// Admittance A_mQ \[N\] per unit b = (u/V, w/V), eq. 1-45.
    pub admittance: Matrix3x2<f64>,
}

/// Angle \[rad\] of the relative wind (horizontal, vertical) components [m/s]: atan2, taken
/// for the forward flow of every non-diverged run as the branch-free
/// [`super::atan::atan_ratio`] (within 2 ulp of atan2; the batched engine runs it across
/// sections in vector lanes, so one section runs the same arithmetic as a lane).
#[inline]
pub fn flow_angle(vertical: f64, horizontal: f64) -> f64 {
    if horizontal > 0.0 {
        super::atan::atan_ratio(vertical, horizontal)
    } else {
        vertical.atan2(horizontal)
    }
}

/// The QSTC force model of one section.
#[derive(Debug, Clone, PartialEq)]
pub struct Qstc {
    pub coefficients: StaticCoefficients,
    pub b1: B1Lengths,
    /// Air density ρ [kg/m³].
    pub air_density: f64,
    /// Chord B \[m\].
    pub chord: f64,
    /// Section length L \[m\].
    pub length: f64,
    /// Include the B1 θ̇ terms (`aero.qstc.b1_correction`).
    pub b1_correction: bool,
}

impl Qstc {
    /// B1 lengths \[m\] used at slow angle `slow_angle` \[rad\] (zero when the correction is off).
    #[inline]
    pub fn b1_at(&self, slow_angle: f64) -> [f64; 3] {
        if self.b1_correction {
            self.b1.at(slow_angle)
        } else {
            [0.0; 3]
        }
    }

    /// [`Self::b1_at`] at `L` slow angles \[rad\]: `[component][lane]`.
    #[inline(always)]
    pub fn b1_lanes<const L: usize>(&self, slow_angle: &[f64; L]) -> [[f64; L]; 3] {
        if self.b1_correction {
            self.b1.at_lanes(slow_angle)
        } else {
            [[0.0; L]; 3]
        }
    }

    /// Nonlinear QSTC forces (no small-angle shortcuts). The three components are written
    /// out (no loop over a component index): this is the hot path of every RK4 stage.
    #[inline]
    pub fn forces(&self, m: &Motion, wind: &WindSample, slow_angle: f64) -> QstcForces {
        let b1 = self.b1_at(slow_angle);
        let horizontal = wind.mean_speed + wind.u - m.vel[0];
        let q = 0.5 * self.air_density * self.chord * self.length;
        let vertical = b1.map(|b1_i| wind.w - m.vel[1] - b1_i * m.vel[2]);
        let alpha = vertical.map(|v| m.disp[2] + flow_angle(v, horizontal));
        let vr2 = vertical.map(|v| horizontal * horizontal + v * v);
        let (drag_y, lift_y, outside_y) = self.coefficients.drag_lift(alpha[0]);
        let (drag_z, lift_z, outside_z) = self.coefficients.drag_lift(alpha[1]);
        let (moment, outside_theta) = self.coefficients.moment(alpha[2]);
        // V_r²(C_D cos ψ − C_L sin ψ) with cos ψ, sin ψ = (horizontal, vertical)/V_r: exact,
        // no trigonometric call and no division at zero relative wind
        QstcForces {
            force: [
                q * vr2[0].sqrt() * (drag_y * horizontal - lift_y * vertical[0]),
                q * vr2[1].sqrt() * (drag_z * vertical[1] + lift_z * horizontal),
                q * self.chord * vr2[2] * moment,
            ],
            alpha,
            outside: outside_y | outside_z | outside_theta,
        }
    }

    /// Closed-form linearisation at rest at angle `theta0` \[rad\] in mean wind `v` [m/s],
    /// eq. 1-43..1-45 with the B1 lengths at `theta0` (and the moment row of A_m carrying B,
    /// which eq. 1-45 drops by a typo).
    pub fn linearization(&self, theta0: f64, v: f64) -> QstcMatrices {
        self.tangent(theta0).matrices(self, v)
    }

    /// The tangent of the forces at rest at angle `theta0` \[rad\] (`aero.linearized`).
    pub fn tangent(&self, theta0: f64) -> QstcTangent {
        QstcTangent {
            angle: theta0,
            coefficients: self.coefficients.at(theta0),
            b1: self.b1_at(theta0),
        }
    }

    /// Forces of the tangent `t` (every term of second order in u, w and the motion
    /// dropped): F = F0 + K_aQ·(θ0 − θ) e_θ − R_aQ ẋ + A_mQ (u, w)/V, with F0, K_aQ, R_aQ and
    /// A_mQ at the sample's mean speed; the angles of attack are the kinematic ones.
    #[inline]
    pub fn linear_forces(&self, t: &QstcTangent, m: &Motion, wind: &WindSample) -> QstcForces {
        let v = wind.mean_speed;
        let c = &t.coefficients;
        let q = 0.5 * self.air_density * self.chord * self.length * v * v;
        let mat = t.matrices(self, v);
        let rotation = Vector3::new(0.0, 0.0, m.disp[2] - t.angle);
        let b = Vector2::new(wind.u / v, wind.w / v);
        let f0 = Vector3::new(q * c.drag, q * c.lift, q * self.chord * c.moment);
        let force =
            f0 - mat.stiffness * rotation - mat.damping * Vector3::from(m.vel) + mat.admittance * b;
        let mut out = QstcForces {
            force: force.into(),
            ..QstcForces::default()
        };
        for (alpha, b1) in out.alpha.iter_mut().zip(t.b1) {
            *alpha =
                m.disp[2] + flow_angle(wind.w - m.vel[1] - b1 * m.vel[2], v + wind.u - m.vel[0]);
        }
        let (lo, hi) = self.coefficients.range();
        out.outside = out.alpha.iter().any(|&a| a < lo || a > hi);
        out
    }
}

/// The QSTC at rest at one angle: the coefficients, slopes and B1 lengths there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QstcTangent {
    /// Angle θ0 \[rad\] of the tangent (the static angle).
    pub angle: f64,
    coefficients: Coefficients,
    /// B1 lengths [m] at θ0 (zero when the correction is off).
    b1: [f64; 3],
}

impl QstcTangent {
    /// K_aQ, R_aQ, A_mQ of `qstc` at mean speed `v` [m/s], eq. 1-43..1-45.
    fn matrices(&self, qstc: &Qstc, v: f64) -> QstcMatrices {
        let c = &self.coefficients;
        let [b1y, b1z, b1t] = self.b1;
        let b = qstc.chord;
        let q = 0.5 * qstc.air_density * b * qstc.length;
        let (kd_cl, kl_cd) = (c.drag_slope - c.lift, c.lift_slope + c.drag);
        let damping = q
            * v
            * Matrix3::new(
                2.0 * c.drag,
                kd_cl,
                kd_cl * b1y,
                2.0 * c.lift,
                kl_cd,
                kl_cd * b1z,
                2.0 * b * c.moment,
                b * c.moment_slope,
                b * c.moment_slope * b1t,
            );
        let stiffness = -q
            * v
            * v
            * Matrix3::new(
                0.0,
                0.0,
                c.drag_slope,
                0.0,
                0.0,
                c.lift_slope,
                0.0,
                0.0,
                b * c.moment_slope,
            );
        let admittance = q
            * v
            * v
            * Matrix3x2::new(
                2.0 * c.drag,
                kd_cl,
                2.0 * c.lift,
                kl_cd,
                2.0 * b * c.moment,
                b * c.moment_slope,
            );
        QstcMatrices {
            stiffness,
            damping,
            admittance,
        }
    }
}
