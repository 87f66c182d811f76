//! Rheological-model (RM) elements of order 0, 1 and 2 (thesis §4.3, eq. 4-9..4-16, with
//! the model-spec erratum on 4-13), in reduced time s = Vt/B.
//!
//! Every element maps an input ψ (one of −ẏ/V, −ż/V, θ, u/V, w/V) to a non-dimensional
//! force f (the force is ½ρV²BL·f, ×B for the moment). With ' = d/ds and Ω = ωB/V = 2π/V*
//! the reduced frequency, the mechanical equations are
//!
//! - order 0 (spring–dashpot, 4-9): f = k1 ψ + r1 ψ'
//! - order 1 (two in series, 4-11/4-12): f = k1(ψ − μ) + r1(ψ' − μ'),
//!   (k1 + k2) μ + (r1 + r2) μ' = k1 ψ + r1 ψ'
//! - order 2 (mass in between, 4-14/4-15): f = k1(ψ − η) + r1(ψ' − η'),
//!   m η'' + (r1 + r2) η' + (k1 + k2) η = k1 ψ + r1 ψ'
//!
//! The mechanical states μ, η are driven by ψ', i.e. by accelerations for the motion inputs.
//! [`Realisation`] rewrites the same transfer function as
//! H(s) = d1·s + d0 + C(sI − A)⁻¹B, whose states are driven by ψ only; the ψ' part is the
//! single direct feed-through d1 (an added mass for −ẏ/V, −ż/V; a damping for θ).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Order of an RM element: 0, 1 or 2 (number of mechanical degrees of freedom added is
/// 0, 1, 1; number of first-order states of the realisation is 0, 1, 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub enum Order {
    Zero,
    One,
    Two,
}

impl Order {
    /// Number of first-order states of the realisation.
    pub fn n_states(self) -> usize {
        match self {
            Order::Zero => 0,
            Order::One => 1,
            Order::Two => 2,
        }
    }
}

impl TryFrom<u8> for Order {
    type Error = ElementError;
    fn try_from(v: u8) -> Result<Self, ElementError> {
        match v {
            0 => Ok(Order::Zero),
            1 => Ok(Order::One),
            2 => Ok(Order::Two),
            _ => Err(ElementError::Order(v)),
        }
    }
}

/// Why an element cannot be used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ElementError {
    #[error("RM element order must be 0, 1 or 2, got {0}")]
    Order(u8),
    #[error("RM element {0:?} has a singular denominator")]
    Singular(Element),
    #[error("RM element {0:?} has an unstable pole")]
    Unstable(Element),
}

impl From<Order> for u8 {
    fn from(o: Order) -> u8 {
        match o {
            Order::Zero => 0,
            Order::One => 1,
            Order::Two => 2,
        }
    }
}

/// Mechanical parameters of one RM element in reduced time (thesis Figure 4.1, eq. 4-9..4-16).
/// All are non-dimensional: forces are referred to ½ρV²B (×B for the moment) per unit ψ,
/// time to B/V. Parameters an order does not use are 0 (order 0 uses k1, r1; order 1 adds
/// k2, r2; order 2 adds m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Element {
    pub order: Order,
    /// Spring k1 [-], in series with the deck side (eq. 4-9, 4-11, 4-14).
    pub k1: f64,
    /// Dashpot r1 [-] in parallel with k1 (eq. 4-9, 4-11, 4-14).
    pub r1: f64,
    /// Spring k2 [-] on the ground side (eq. 4-12, 4-15).
    #[serde(default)]
    pub k2: f64,
    /// Dashpot r2 [-] in parallel with k2 (eq. 4-12, 4-15).
    #[serde(default)]
    pub r2: f64,
    /// Mass m [-] between the two spring–dashpot pairs (eq. 4-15).
    #[serde(default)]
    pub m: f64,
}

impl Element {
    /// Closed-form transfer function f/ψ at reduced frequency Ω (eq. 4-10, 4-13 with the
    /// erratum numerator (k1 + iΩr1)(k2 + iΩr2), 4-16).
    pub fn transfer(&self, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let left = self.k1 + s * self.r1;
        match self.order {
            Order::Zero => left,
            Order::One => {
                left * (self.k2 + s * self.r2) / ((self.k1 + self.k2) + s * (self.r1 + self.r2))
            }
            Order::Two => {
                let m_s2 = s * s * self.m;
                left * (m_s2 + s * self.r2 + self.k2)
                    / (m_s2 + s * (self.r1 + self.r2) + (self.k1 + self.k2))
            }
        }
    }

    /// The ψ-driven realisation, or why the element cannot be realised (unstable or
    /// singular denominator).
    pub fn realisation(&self) -> Result<Realisation, ElementError> {
        let Element {
            order,
            k1,
            r1,
            k2,
            r2,
            m,
        } = *self;
        let (k, r) = (k1 + k2, r1 + r2);
        let finite = |x: f64| x.is_finite();
        let re = match order {
            Order::Zero => Realisation {
                order,
                rate_gain: r1,
                direct_gain: k1,
                static_gain: k1,
                den: [0.0; 2],
                c1: 0.0,
            },
            Order::One => {
                // H = N(s)/(R s + K), N = (k1 + r1 s)(k2 + r2 s); pole −a0 with a0 = K/R.
                let a0 = k / r;
                let d1 = r1 * r2 / r;
                let d0 = (k1 * r2 + k2 * r1 - k * d1) / r;
                Realisation {
                    order,
                    rate_gain: d1,
                    direct_gain: d0,
                    static_gain: k1 * k2 / k,
                    den: [a0, 0.0],
                    c1: 0.0,
                }
            }
            Order::Two => {
                // H = (k1 + r1 s)(m s² + r2 s + k2)/(m s² + R s + K): polynomial division
                // gives d1 = r1, d0 = k1 − r1²/m and the remainder (b1 s + b0)/(m s² + R s + K)
                // with b1 = k1(r2 − r1) − d0 R, b0 = k1 k2 − d0 K (so H(0) = k1 k2/K).
                let d0 = k1 - r1 * r1 / m;
                let b1 = k1 * (r2 - r1) - d0 * r;
                Realisation {
                    order,
                    rate_gain: r1,
                    direct_gain: d0,
                    static_gain: k1 * k2 / k,
                    den: [k / m, r / m],
                    c1: b1 / m,
                }
            }
        };
        let values = [
            re.rate_gain,
            re.direct_gain,
            re.static_gain,
            re.den[0],
            re.den[1],
            re.c1,
        ];
        if !values.iter().all(|&x| finite(x)) {
            return Err(ElementError::Singular(*self));
        }
        if !re.is_stable() {
            return Err(ElementError::Unstable(*self));
        }
        Ok(re)
    }
}

/// State-space form of one element in reduced time, H(s) = d1·s + d0 + C(sI − A)⁻¹B with
/// states driven by ψ only:
///
/// - order 0: no state, H = d1 s + d0 (d1 = r1, d0 = k1);
/// - order 1: x' = −a0 x + ψ, f = c0 x + d0 ψ + d1 ψ';
/// - order 2: x1' = x2, x2' = −a0 x1 − a1 x2 + ψ, f = c0 x1 + c1 x2 + d0 ψ + d1 ψ'.
///
/// It is stored through [`Realisation::coefficients`] = [d1, d0, G, a0, a1, c1] with the static
/// gain G = H(0) in place of c0 = a0 (G − d0); interpolating these linearly in the mean angle
/// keeps the poles stable (a0, a1 > 0 is convex) and a zero static gain zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Realisation {
    pub order: Order,
    /// d1 [-]: feed-through of ψ' = dψ/ds.
    pub rate_gain: f64,
    /// d0 [-]: feed-through of ψ.
    pub direct_gain: f64,
    /// G = H(0) [-]: static gain.
    pub static_gain: f64,
    /// Monic denominator coefficients [a0, a1] of s + a0 (order 1) or s² + a1 s + a0 (order 2).
    pub den: [f64; 2],
    /// c1 [-]: output weight of x2 (order 2).
    pub c1: f64,
}

/// Number of interpolation coordinates of a [`Realisation`].
pub const N_COEFFICIENTS: usize = 6;

impl Realisation {
    /// [d1, d0, G, a0, a1, c1].
    pub fn coefficients(&self) -> [f64; N_COEFFICIENTS] {
        [
            self.rate_gain,
            self.direct_gain,
            self.static_gain,
            self.den[0],
            self.den[1],
            self.c1,
        ]
    }

    /// Inverse of [`Realisation::coefficients`].
    pub fn from_coefficients(order: Order, c: &[f64; N_COEFFICIENTS]) -> Self {
        Self {
            order,
            rate_gain: c[0],
            direct_gain: c[1],
            static_gain: c[2],
            den: [c[3], c[4]],
            c1: c[5],
        }
    }

    /// c0 [-]: output weight of x (order 1) or x1 (order 2).
    #[inline]
    pub fn c0(&self) -> f64 {
        self.den[0] * (self.static_gain - self.direct_gain)
    }

    /// Every pole in the open left half-plane.
    pub fn is_stable(&self) -> bool {
        match self.order {
            Order::Zero => true,
            Order::One => self.den[0] > 0.0,
            Order::Two => self.den[0] > 0.0 && self.den[1] > 0.0,
        }
    }

    /// Transfer function at reduced frequency Ω from the realisation.
    pub fn transfer(&self, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let direct = s * self.rate_gain + self.direct_gain;
        match self.order {
            Order::Zero => direct,
            Order::One => direct + self.c0() / (s + self.den[0]),
            Order::Two => {
                direct + (s * self.c1 + self.c0()) / (s * s + s * self.den[1] + self.den[0])
            }
        }
    }

    /// Output f without the ψ' feed-through: C x + d0 ψ.
    #[inline]
    pub fn output(&self, states: &[f64], psi: f64) -> f64 {
        let direct = self.direct_gain * psi;
        match self.order {
            Order::Zero => direct,
            Order::One => direct + self.c0() * states[0],
            Order::Two => direct + self.c0() * states[0] + self.c1 * states[1],
        }
    }

    /// State derivatives with respect to reduced time, dx/ds = A x + B ψ.
    #[inline]
    pub fn reduced_rates(&self, states: &[f64], psi: f64, rates: &mut [f64]) {
        match self.order {
            Order::Zero => {}
            Order::One => rates[0] = psi - self.den[0] * states[0],
            Order::Two => {
                rates[0] = states[1];
                rates[1] = psi - self.den[0] * states[0] - self.den[1] * states[1];
            }
        }
    }

    /// States in equilibrium with a constant ψ: x = −A⁻¹Bψ.
    #[inline]
    pub fn steady_states(&self, psi: f64, states: &mut [f64]) {
        match self.order {
            Order::Zero => {}
            Order::One => states[0] = psi / self.den[0],
            Order::Two => {
                states[0] = psi / self.den[0];
                states[1] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples() -> Vec<Element> {
        vec![
            Element {
                order: Order::Zero,
                k1: 0.7,
                r1: -1.3,
                k2: 0.0,
                r2: 0.0,
                m: 0.0,
            },
            Element {
                order: Order::One,
                k1: 0.4,
                r1: 1.1,
                k2: 0.9,
                r2: -0.3,
                m: 0.0,
            },
            Element {
                order: Order::One,
                k1: -0.4,
                r1: 0.5,
                k2: 0.0,
                r2: -1.7,
                m: 0.0,
            },
            Element {
                order: Order::Two,
                k1: 1.2,
                r1: -0.6,
                k2: 2.5,
                r2: 0.8,
                m: 0.9,
            },
            Element {
                order: Order::Two,
                k1: -0.3,
                r1: 0.2,
                k2: -1.0,
                r2: -0.5,
                m: -0.4,
            },
        ]
    }

    /// The realisation (A, B, C, d0, d1) reproduces eq. 4-10/4-13/4-16 at every Ω. Both are
    /// closed forms in f64, so the only error is rounding: 1e-12 relative.
    #[test]
    fn realisation_matches_closed_form() {
        for e in samples() {
            let r = e.realisation().unwrap();
            for &omega in &[0.0, 0.05, 0.3, 1.0, 3.0, 20.0] {
                let (h, hr) = (e.transfer(omega), r.transfer(omega));
                assert!(
                    (h - hr).norm() <= 1e-12 * (1.0 + h.norm()),
                    "{e:?} at Ω={omega}: {h} vs {hr}"
                );
            }
            assert!((r.transfer(0.0).re - r.static_gain).abs() < 1e-12);
        }
    }

    #[test]
    fn unstable_elements_are_refused() {
        let e = Element {
            order: Order::One,
            k1: 1.0,
            r1: -2.0,
            k2: 0.5,
            r2: 0.5,
            m: 0.0,
        };
        assert!(matches!(e.realisation(), Err(ElementError::Unstable(_))));
        let e = Element {
            order: Order::Two,
            k1: 1.0,
            r1: 1.0,
            k2: 1.0,
            r2: 1.0,
            m: 0.0,
        };
        assert!(e.realisation().is_err());
    }

    /// Simulate the *mechanical* equations (4-11/4-12, 4-14/4-15, states driven by ψ') and the
    /// realisation (states driven by ψ) side by side with RK4 under ψ = sin(Ωs); both outputs
    /// must equal |H| sin(Ωs + arg H) once transients are gone. Step: 400 per period and per
    /// 1/|pole|; RK4's global error ~ (Ωh)⁴/…  ≈ 1e-9 here, far below the 1e-6 asserted.
    #[test]
    fn mechanical_and_realised_states_agree_in_time() {
        for e in samples().into_iter().filter(|e| e.order != Order::Zero) {
            let r = e.realisation().unwrap();
            let omega = 0.8;
            let h = e.transfer(omega);
            let dt =
                (std::f64::consts::TAU / omega).min(1.0 / r.den[0].max(r.den[1]).max(1.0)) / 400.0;
            let (kk, rr) = (e.k1 + e.k2, e.r1 + e.r2);
            // mechanical: q = [μ] or [η, η'];  realisation: x
            let mech = |s: f64, q: &[f64; 2]| -> [f64; 2] {
                let (psi, dpsi) = ((omega * s).sin(), omega * (omega * s).cos());
                match e.order {
                    Order::One => [(e.k1 * psi + e.r1 * dpsi - kk * q[0]) / rr, 0.0],
                    _ => [
                        q[1],
                        (e.k1 * psi + e.r1 * dpsi - rr * q[1] - kk * q[0]) / e.m,
                    ],
                }
            };
            let real = |s: f64, x: &[f64; 2]| -> [f64; 2] {
                let mut d = [0.0; 2];
                r.reduced_rates(x, (omega * s).sin(), &mut d);
                d
            };
            let rk4 = |f: &dyn Fn(f64, &[f64; 2]) -> [f64; 2], s: f64, x: &mut [f64; 2]| {
                let add = |a: &[f64; 2], b: &[f64; 2], c: f64| [a[0] + c * b[0], a[1] + c * b[1]];
                let k1 = f(s, x);
                let k2 = f(s + dt / 2.0, &add(x, &k1, dt / 2.0));
                let k3 = f(s + dt / 2.0, &add(x, &k2, dt / 2.0));
                let k4 = f(s + dt, &add(x, &k3, dt));
                for i in 0..2 {
                    x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            };
            let (mut q, mut x, mut s) = ([0.0; 2], [0.0; 2], 0.0);
            let decay = r.den[0].min(if e.order == Order::Two {
                r.den[1] / 2.0
            } else {
                f64::INFINITY
            });
            while s < 30.0 / decay {
                rk4(&mech, s, &mut q);
                rk4(&real, s, &mut x);
                s += dt;
            }
            let (psi, dpsi) = ((omega * s).sin(), omega * (omega * s).cos());
            let dq = mech(s, &q);
            let f_mech = match e.order {
                Order::One => e.k1 * (psi - q[0]) + e.r1 * (dpsi - dq[0]),
                _ => e.k1 * (psi - q[0]) + e.r1 * (dpsi - q[1]),
            };
            let f_real = r.output(&x, psi) + r.rate_gain * dpsi;
            let f_exact = h.norm() * (omega * s + h.arg()).sin();
            assert!(
                (f_mech - f_exact).abs() < 1e-6 * h.norm(),
                "{e:?}: mech {f_mech} vs {f_exact}"
            );
            assert!(
                (f_real - f_exact).abs() < 1e-6 * h.norm(),
                "{e:?}: realised {f_real} vs {f_exact}"
            );
        }
    }
}
