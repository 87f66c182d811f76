//! The right-hand side of [`LANES`] sections at once, in structure-of-arrays lanes (lane l =
//! one section), QSTC-only or with RM states, for the batched engine: the arithmetic of
//! [`SectionModel::rhs_slices`] operation for operation, so a lane's derivative equals the
//! single section's bit for bit. The lane loops are branch-free (the flow angles are
//! [`crate::aero::atan::atan_ratio_lanes`], the table look-ups located per lane by
//! [`crate::aero::pchip::PchipSet::values_lanes`]) and vectorise.

use super::{SectionModel, SectionOutputs, StateLayout};
use crate::aero::atan::atan_ratio_lanes;
use crate::aero::qstc::flow_angle;
use crate::aero_state::STILL_AIR_SPEED;
use crate::integrate::Lanes;
use crate::rheology::bank::{RmInputLanes, RmSpeedLanes};
use crate::wind::WindSample;

/// Sections per lane group: 8, two AVX2 vectors (four SSE2 vectors of the x86-64 baseline)
/// per operation. The RK4 stages of a group are a chain of dependent arithmetic (flow angle,
/// look-ups, forces, the next stage); with 8 lanes each step of it is two or four independent
/// vector operations, which the out-of-order core overlaps, and each constant broadcast or
/// loop test serves twice the sections. Against 4 lanes (`cargo run --release --example
/// bench_kernels`, the two builds in alternation, 2-vCPU EPYC, N = 64): AVX2 QSTC-only
/// −10 %, full model −20 %; SSE2 −10 % and −13 %. 16 lanes spill the 16 AVX2 registers:
/// QSTC-only slower again.
pub const LANES: usize = 8;

/// State dimension of a QSTC-only section: the motion and the slow angle.
pub const QSTC_DIM: usize = StateLayout::AERO + 1;

/// One value per lane.
pub type Lane = [f64; LANES];

/// The winds of [`LANES`] sections, held over an advance.
#[derive(Debug, Clone)]
pub struct WindLanes {
    /// V [m/s].
    mean_speed: Lane,
    /// u [m/s].
    u: Lane,
    /// w [m/s].
    w: Lane,
    /// The slow angle's cut-off 2πV/(B V*) [1/s].
    slow_cutoff: Lane,
    /// u/V and w/V [-], the RM bank's gust inputs.
    gust_ratio: [Lane; 2],
    /// The RM bank's speed factors.
    rm: RmSpeedLanes<LANES>,
}

impl Default for WindLanes {
    /// Zeros, to be set by [`SectionModel::wind_lanes`].
    fn default() -> Self {
        Self {
            mean_speed: [0.0; LANES],
            u: [0.0; LANES],
            w: [0.0; LANES],
            slow_cutoff: [0.0; LANES],
            gust_ratio: [[0.0; LANES]; 2],
            rm: RmSpeedLanes::default(),
        }
    }
}

/// The aerodynamics of [`LANES`] sections before the RMs ([`SectionModel::qstc_lanes`]).
struct QstcLanes {
    /// QSTC forces [N, N, N m], component-major.
    force: [Lane; 3],
    /// Rates of the slow angles [rad/s].
    slow_rate: Lane,
    /// Schedule angles of B1 and the RMs [rad].
    sched: Lane,
    /// Kinematic angles of attack [rad].
    alpha: Lane,
    /// Angles of attack [rad] of the drag and lift of F_y, of F_z and of the moment.
    attack: [Lane; 3],
}

impl SectionModel {
    /// Whether the lane right-hand sides give these sections' [`Self::rhs_slices`] (a
    /// nonlinear model in moving air: [`Self::rhs_lanes`] when the model is QSTC-only,
    /// [`Self::is_qstc_only`], else [`Self::rhs_lanes_rm`]); if they do, `lanes` is set to
    /// the lane form of `winds` (filled in place: it is held over an advance).
    pub fn wind_lanes(&self, winds: &[WindSample], lanes: &mut WindLanes) -> bool {
        let nonlinear =
            self.aero.linear.is_none() && self.layout.dim() == QSTC_DIM + self.aero.rm.n_states();
        let moving = winds.iter().all(|w| w.mean_speed > STILL_AIR_SPEED);
        let fit = nonlinear && moving && winds.len() == LANES;
        if fit {
            self.hold_lanes(winds, lanes);
        }
        fit
    }

    /// `held` set to [`LANES`] winds in moving air and the factors that the wind alone
    /// sets, formed as the single section forms them.
    fn hold_lanes(&self, winds: &[WindSample], held: &mut WindLanes) {
        let v = lanes(|l| winds[l].mean_speed);
        let (u, w) = (lanes(|l| winds[l].u), lanes(|l| winds[l].w));
        let filter = self.aero.qstc.chord * self.aero.slow_angle_vstar;
        held.mean_speed = v;
        held.u = u;
        held.w = w;
        held.slow_cutoff = lanes(|l| std::f64::consts::TAU * v[l] / filter);
        held.gust_ratio = [lanes(|l| u[l] / v[l]), lanes(|l| w[l] / v[l])];
        if !self.aero.rm.is_empty() {
            held.rm = self.aero.rm.speed_lanes(&v);
        }
    }

    /// No RM term: the state is the motion and the slow angle ([`QSTC_DIM`]).
    pub fn is_qstc_only(&self) -> bool {
        self.aero.rm.is_empty()
    }

    /// State derivatives `dx` of [`LANES`] QSTC-only sections at states `x` in winds
    /// `winds` (from [`Self::wind_lanes`]).
    #[inline(always)]
    pub fn rhs_lanes(
        &self,
        winds: &WindLanes,
        x: &Lanes<QSTC_DIM, LANES>,
        dx: &mut Lanes<QSTC_DIM, LANES>,
    ) {
        let qstc = self.qstc_lanes(winds, x);
        dx[StateLayout::SLOW_ANGLE] = qstc.slow_rate;
        self.structure_lanes(x, &qstc.force, dx);
    }

    /// State derivatives `dx` of [`LANES`] sections of a model with RM states at states `x`
    /// in winds `winds` (from [`Self::wind_lanes`]): the QSTC and the RM bank's forces and
    /// rates ([`crate::rheology::RmBank::forces_lanes`]). `x` and `dx` hold the layout's
    /// [`StateLayout::dim`] components.
    #[inline(always)]
    pub fn rhs_lanes_rm(&self, winds: &WindLanes, x: &[Lane], dx: &mut [Lane]) {
        self.derivatives_lanes(winds, x, dx);
    }

    /// [`Self::evaluate_slices`] of [`LANES`] sections, QSTC-only or with RM states: the
    /// outputs at states `x` in winds `winds` (lane form of `samples`, from
    /// [`Self::wind_lanes`]), their derivatives into `dx`.
    #[inline(always)]
    pub fn outputs_lanes(
        &self,
        samples: &[WindSample],
        winds: &WindLanes,
        x: &[Lane],
        dx: &mut [Lane],
    ) -> Option<[SectionOutputs; LANES]> {
        let qstc = self.derivatives_lanes(winds, x, dx)?;
        let (x, dx) = (x.first_chunk::<QSTC_DIM>()?, dx.first_chunk::<QSTC_DIM>()?);
        let sample = samples.first_chunk::<LANES>()?;
        let coefficients = &self.aero.qstc.coefficients;
        let outside = qstc.attack.map(|a| coefficients.outside_lanes(&a));
        let component = |x: &Lanes<QSTC_DIM, LANES>, first: usize, l: usize| {
            [x[first][l], x[first + 1][l], x[first + 2][l]]
        };
        Some(std::array::from_fn(|l| SectionOutputs {
            wind: sample[l],
            disp: component(x, StateLayout::DISP, l),
            vel: component(x, StateLayout::VEL, l),
            acc: component(dx, StateLayout::VEL, l),
            force: qstc.force.map(|f| f[l]),
            alpha: qstc.alpha[l],
            slow_angle: x[StateLayout::SLOW_ANGLE][l],
            outside_table: outside.iter().any(|o| o[l]),
        }))
    }

    /// The derivatives `dx` at `x` (the layout's components) and the aerodynamics, the RM
    /// forces added to the QSTC's in `force`; None if `x` or `dx` is shorter than the QSTC
    /// part.
    #[inline(always)]
    fn derivatives_lanes(
        &self,
        winds: &WindLanes,
        x: &[Lane],
        dx: &mut [Lane],
    ) -> Option<QstcLanes> {
        let (head, states) = x.split_first_chunk::<QSTC_DIM>()?;
        let (dhead, rates) = dx.split_first_chunk_mut::<QSTC_DIM>()?;
        let aero = &self.aero;
        let mut qstc = self.qstc_lanes(winds, head);
        // QSTC only: no RM inputs to form and no zero forces to add (as the single section)
        if !aero.rm.is_empty() {
            let v = &winds.mean_speed;
            let [_, _, theta, ydot, zdot, thetadot, _] = head;
            let inputs = RmInputLanes {
                psi: [
                    lanes(|l| -ydot[l] / v[l]),
                    lanes(|l| -zdot[l] / v[l]),
                    lanes(|l| theta[l] - aero.static_angle),
                    winds.gust_ratio[0],
                    winds.gust_ratio[1],
                ],
                rotation_rate: *thetadot,
            };
            let rm = aero
                .rm
                .forces_lanes(&winds.rm, &qstc.sched, &inputs, states, rates);
            for (f, rm) in qstc.force.iter_mut().zip(&rm) {
                *f = lanes(|l| f[l] + rm[l]);
            }
        }
        dhead[StateLayout::SLOW_ANGLE] = qstc.slow_rate;
        self.structure_lanes(head, &qstc.force, dhead);
        Some(qstc)
    }

    /// The QSTC part of [`crate::aero_state::AeroModel::evaluate`] for [`LANES`] sections:
    /// the aerodynamics before the RMs.
    #[inline(always)]
    fn qstc_lanes(&self, winds: &WindLanes, x: &Lanes<QSTC_DIM, LANES>) -> QstcLanes {
        let aero = &self.aero;
        let qstc = &aero.qstc;
        let (mean_speed, u, w) = (&winds.mean_speed, &winds.u, &winds.w);
        let [_, _, theta, ydot, zdot, thetadot, slow_angle] = x;
        let sched = if aero.schedule_on_slow_angle {
            *slow_angle
        } else {
            [aero.static_angle; LANES]
        };
        let b1 = qstc.b1_lanes(&sched);
        let horizontal = lanes(|l| mean_speed[l] + u[l] - ydot[l]);
        let kinematic = lanes(|l| w[l] - zdot[l]);
        let vertical: [Lane; 3] = each(|i| lanes(|l| kinematic[l] - b1[i][l] * thetadot[l]));
        let forward = horizontal.iter().all(|&h| h > 0.0);
        let alpha = flow_angles(forward, &kinematic, &horizontal, theta);
        // written out, not mapped: each flow angle inlined (a closure holding one may not be)
        let attack = [
            flow_angles(forward, &vertical[0], &horizontal, theta),
            flow_angles(forward, &vertical[1], &horizontal, theta),
            flow_angles(forward, &vertical[2], &horizontal, theta),
        ];
        let vr2: [Lane; 3] =
            each(|i| lanes(|l| horizontal[l] * horizontal[l] + vertical[i][l] * vertical[i][l]));
        let coefficients = &qstc.coefficients;
        let [drag_y, lift_y] = coefficients.drag_lift_lanes(&attack[0]);
        let [drag_z, lift_z] = coefficients.drag_lift_lanes(&attack[1]);
        let moment = coefficients.moment_lanes(&attack[2]);
        let q = 0.5 * qstc.air_density * qstc.chord * qstc.length;
        let force = [
            lanes(|l| {
                q * vr2[0][l].sqrt() * (drag_y[l] * horizontal[l] - lift_y[l] * vertical[0][l])
            }),
            lanes(|l| {
                q * vr2[1][l].sqrt() * (drag_z[l] * vertical[1][l] + lift_z[l] * horizontal[l])
            }),
            lanes(|l| q * qstc.chord * vr2[2][l] * moment[l]),
        ];
        let cutoff = &winds.slow_cutoff;
        let slow_rate = lanes(|l| cutoff[l] * (alpha[l] - slow_angle[l]));
        QstcLanes {
            force,
            slow_rate,
            sched,
            alpha,
            attack,
        }
    }

    /// The structure's rows of `dx` under the aerodynamic forces `force`.
    #[inline(always)]
    fn structure_lanes(
        &self,
        x: &Lanes<QSTC_DIM, LANES>,
        force: &[Lane; 3],
        dx: &mut Lanes<QSTC_DIM, LANES>,
    ) {
        let s = &self.structure;
        for i in 0..3 {
            let (disp, vel) = (&x[StateLayout::DISP + i], &x[StateLayout::VEL + i]);
            let held = s.restrained[i];
            dx[StateLayout::DISP + i] = lanes(|l| if held { 0.0 } else { vel[l] });
            dx[StateLayout::VEL + i] = lanes(|l| {
                let restoring = s.stiffness[i] * (disp[l] - s.rest[i]) + s.damping[i] * vel[l];
                if held {
                    0.0
                } else {
                    (force[i][l] - restoring) / s.mass[i]
                }
            });
        }
    }
}

/// θ + the flow angle of (vertical, horizontal) per lane: [`flow_angle`], branch-free in
/// the lanes when every lane's horizontal flow is `forward` (every non-diverged run).
#[allow(clippy::needless_range_loop)] // l indexes three lane arrays
#[inline(always)]
fn flow_angles(forward: bool, vertical: &Lane, horizontal: &Lane, theta: &Lane) -> Lane {
    let mut psi = [0.0; LANES];
    if forward {
        psi = atan_ratio_lanes(vertical, horizontal);
    } else {
        for l in 0..LANES {
            psi[l] = flow_angle(vertical[l], horizontal[l]);
        }
    }
    lanes(|l| theta[l] + psi[l])
}

/// `[f(0), …, f(LANES − 1)]`, a plain loop (`array::from_fn` may stay a call).
#[inline(always)]
fn lanes(mut f: impl FnMut(usize) -> f64) -> Lane {
    let mut out = [0.0; LANES];
    for (l, o) in out.iter_mut().enumerate() {
        *o = f(l);
    }
    out
}

/// `[f(0), f(1), f(2)]`, written out.
#[inline(always)]
fn each<T>(mut f: impl FnMut(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}
