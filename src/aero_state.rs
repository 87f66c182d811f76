//! The aerodynamic state model: QSTC forces + slow angle of attack + RM states. It takes
//! wind and section motion and returns forces; it knows nothing of the structure, so the
//! same model drives the section FMU and the force-element FMU. It sits above [`crate::aero`]
//! and [`crate::rheology`] (the RMs correct the QSTC and are identified against it).

use crate::aero::{Motion, Qstc, QstcTangent};
use crate::rheology::{RmBank, RmInputs};
use crate::wind::WindSample;

/// Below this mean speed [m/s] the air is taken as still: no aerodynamic force, the
/// slow-angle filter frozen, the RMs inactive. Reduced time and the RM inputs ψ = −ẋ/V are
/// undefined at V = 0, the quasi-steady theory does not hold there, and the still-air
/// damping of the model is part of the structural damping measured in Table 2.5.
pub const STILL_AIR_SPEED: f64 = 0.1;

/// Inputs at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroInputs {
    pub wind: WindSample,
    pub motion: Motion,
}

/// Outputs at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroOutputs {
    /// Total aerodynamic force [F_y N, F_z N, F_θ N m] on length L.
    pub force: [f64; 3],
    /// Kinematic angle of attack α = θ + atan2(w − ż, V + u − ẏ) \[rad\].
    pub alpha: f64,
    /// Slow angle of attack α_s \[rad\] (low-pass filtered α).
    pub slow_angle: f64,
    /// Some angle was outside the static table.
    pub outside: bool,
}

/// Aerodynamic model with auxiliary states `[slow_angle, rm states…]`.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroModel {
    pub qstc: Qstc,
    pub rm: RmBank,
    /// V*_LF [-]: cut-off of the slow-angle filter f_c = V/(B V*_LF).
    pub slow_angle_vstar: f64,
    /// Schedule B1 and RMs on α_s; otherwise on `static_angle`.
    pub schedule_on_slow_angle: bool,
    /// Static angle θ0 \[rad\] used when scheduling is frozen.
    pub static_angle: f64,
    /// The QSTC replaced by its tangent at the static angle and the RMs frozen there
    /// (`aero.linearized`): the section linearised about the mean wind. None: nonlinear.
    pub linear: Option<QstcTangent>,
}

impl AeroModel {
    /// Number of auxiliary states.
    pub fn n_states(&self) -> usize {
        1 + self.rm.n_states()
    }

    /// Index of the slow angle in the auxiliary states.
    pub const SLOW_ANGLE: usize = 0;

    /// Kinematic angle of attack \[rad\].
    #[inline]
    pub fn kinematic_angle(inp: &AeroInputs) -> f64 {
        let m = &inp.motion;
        m.disp[2]
            + crate::aero::qstc::flow_angle(
                inp.wind.w - m.vel[1],
                inp.wind.mean_speed + inp.wind.u - m.vel[0],
            )
    }

    #[inline]
    fn schedule_angle(&self, slow_angle: f64) -> f64 {
        if self.schedule_on_slow_angle && self.linear.is_none() {
            slow_angle
        } else {
            self.static_angle
        }
    }

    /// RM inputs; the rotation enters as its deviation from the static angle, so that a
    /// change of the scheduled parameters does not act on the static rotation (the RM
    /// transfer functions have zero static gain: only the dynamic part matters).
    #[inline]
    fn rm_inputs(&self, inp: &AeroInputs) -> RmInputs {
        let v = inp.wind.mean_speed;
        let m = &inp.motion;
        RmInputs {
            psi: [
                -m.vel[0] / v,
                -m.vel[1] / v,
                m.disp[2] - self.static_angle,
                inp.wind.u / v,
                inp.wind.w / v,
            ],
            rotation_rate: m.vel[2],
        }
    }

    /// Forces and auxiliary-state rates.
    #[inline(always)]
    pub fn evaluate(&self, inp: &AeroInputs, aux: &[f64], rates: &mut [f64]) -> AeroOutputs {
        let slow_angle = aux[Self::SLOW_ANGLE];
        let alpha = Self::kinematic_angle(inp);
        let v = inp.wind.mean_speed;
        let sched = self.schedule_angle(slow_angle);
        if v <= STILL_AIR_SPEED {
            rates.iter_mut().for_each(|r| *r = 0.0);
            // no flow: the angle of attack is the deck rotation
            return AeroOutputs {
                force: [0.0; 3],
                alpha: inp.motion.disp[2],
                slow_angle,
                outside: false,
            };
        }
        let q = match &self.linear {
            Some(t) => self.qstc.linear_forces(t, &inp.motion, &inp.wind),
            None => self.qstc.forces(&inp.motion, &inp.wind, sched),
        };
        let mut force = q.force;
        let cutoff = std::f64::consts::TAU * v / (self.qstc.chord * self.slow_angle_vstar);
        rates[Self::SLOW_ANGLE] = cutoff * (alpha - slow_angle);
        // QSTC only: no RM inputs to form (four divisions) and no zero forces to add
        if !self.rm.is_empty() {
            let rm = self
                .rm
                .forces(v, sched, &self.rm_inputs(inp), &aux[1..], &mut rates[1..]);
            for i in 0..3 {
                force[i] += rm[i];
            }
        }
        AeroOutputs {
            force,
            alpha,
            slow_angle,
            outside: q.outside,
        }
    }

    /// Auxiliary states in steady state at rest at angle `theta0` in mean wind `v`.
    pub fn steady_states(&self, inp: &AeroInputs, aux: &mut [f64]) {
        aux[Self::SLOW_ANGLE] = Self::kinematic_angle(inp);
        if inp.wind.mean_speed > STILL_AIR_SPEED {
            let sched = self.schedule_angle(aux[Self::SLOW_ANGLE]);
            self.rm.steady_states(
                inp.wind.mean_speed,
                sched,
                &self.rm_inputs(inp),
                &mut aux[1..],
            );
        } else {
            aux[1..].iter_mut().for_each(|a| *a = 0.0);
        }
    }
}
