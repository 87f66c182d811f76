//! Fixtures that carry their analytic answer, shared by tests, benches and examples.

use crate::cases::{self, Suspension};
use crate::config::Config;
use crate::integrate::OdeSystem;
use nalgebra::DVector;

/// A damped linear oscillator ẍ + 2ζωẋ + ω²x = 0 with its exact solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedOscillator {
    /// Natural circular frequency ω [rad/s].
    pub omega: f64,
    /// Damping ratio ζ [-] (< 1).
    pub zeta: f64,
}

impl OdeSystem for DampedOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * self.omega * x[1] - self.omega * self.omega * x[0];
    }
}

impl DampedOscillator {
    /// Exact [x, ẋ] at time t from x(0) = x0, ẋ(0) = v0.
    pub fn exact(&self, t: f64, x0: f64, v0: f64) -> [f64; 2] {
        let wd = self.omega * (1.0 - self.zeta * self.zeta).sqrt();
        let s = self.zeta * self.omega;
        let b = (v0 + s * x0) / wd;
        let e = (-s * t).exp();
        let (sn, cs) = (wd * t).sin_cos();
        let x = e * (x0 * cs + b * sn);
        let v = e * (-s * (x0 * cs + b * sn) + (-x0 * wd * sn + b * wd * cs));
        [x, v]
    }
}

/// Free decay in still air of a BB3T suspension configuration, with its Table 2.5 answer.
#[derive(Debug, Clone)]
pub struct FreeDecay {
    pub config: Config,
    /// Table 2.5 natural frequencies \[Hz\] of z and θ.
    pub frequency: [f64; 2],
    /// Table 2.5 damping ratios [-] of z and θ.
    pub damping_ratio: [f64; 2],
}

impl FreeDecay {
    pub fn bb3t(s: Suspension) -> Self {
        let name = match s {
            Suspension::One => "bb3t-c1-decay",
            Suspension::Two => "bb3t-c2-decay",
        };
        let st = cases::bb3t_structure(s);
        Self {
            config: cases::get(name).expect("built-in case"),
            frequency: [st.frequency.z, st.frequency.theta],
            damping_ratio: [st.damping_ratio.z, st.damping_ratio.theta],
        }
    }
}
