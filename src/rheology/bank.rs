//! The bank of RM elements of a section: 9 motion-induced and 6 buffeting terms, each a
//! parallel sum of elements whose realisations are scheduled on the mean (slow) angle.

use super::element::{Order, Realisation, N_COEFFICIENTS};
use super::parameters::{ParameterError, RmParameters};
use super::RmInputs;
use nalgebra::Matrix3;

/// One element with its realisation coefficients tabulated against the mean angle.
#[derive(Debug, Clone, PartialEq)]
struct ScheduledElement {
    /// Force row 0..3 (y, z, θ).
    force: usize,
    /// Input column 0..5 of ψ.
    input: usize,
    order: Order,
    /// Offset of the element's first state in the bank's states.
    state: usize,
    /// Mean angles [rad], strictly increasing.
    angles: Vec<f64>,
    /// [`Realisation::coefficients`] at each angle.
    coefficients: Vec<[f64; N_COEFFICIENTS]>,
}

impl ScheduledElement {
    /// Realisation at `angle` [rad]: linear interpolation of the coefficients (continuous in
    /// angle; a0, a1 stay positive, so the poles stay stable); held constant outside the
    /// table (extrapolation could leave the stable region).
    #[inline]
    fn at(&self, angle: f64) -> Realisation {
        let n = self.angles.len();
        // `!(angle > first)` also catches a NaN angle (a diverging state): no panic, the caller
        // detects the divergence after the step.
        let c = if n == 1 || !(angle > self.angles[0]) {
            self.coefficients[0]
        } else if angle >= self.angles[n - 1] {
            self.coefficients[n - 1]
        } else {
            let i = self.angles.partition_point(|&a| a <= angle) - 1;
            let t = (angle - self.angles[i]) / (self.angles[i + 1] - self.angles[i]);
            let (lo, hi) = (&self.coefficients[i], &self.coefficients[i + 1]);
            std::array::from_fn(|k| lo[k] + t * (hi[k] - lo[k]))
        };
        Realisation::from_coefficients(self.order, &c)
    }
}

/// All RM elements of a section, with parameters scheduled on the slow angle.
///
/// Forces F_i = ½ρV²BL·(B for the moment)·Σ_elements f, the element outputs f being
/// non-dimensional functions of ψ in reduced time s = Vt/B; the states obey
/// dx/dt = (V/B)(A x + Bψ) with the instantaneous V.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RmBank {
    /// Air density ρ [kg/m³].
    air_density: f64,
    /// Deck chord B [m].
    chord: f64,
    /// Section length L [m].
    length: f64,
    elements: Vec<ScheduledElement>,
    n_states: usize,
}

impl RmBank {
    /// A bank with no elements (QSTC only).
    pub fn empty() -> Self {
        Self::default()
    }

    /// Bank of the terms of `params`: motion-induced terms if `self_excited`, turbulence
    /// terms if `buffeting`. `air_density` ρ [kg/m³], `chord` B [m], `length` L [m].
    pub fn new(
        params: &RmParameters,
        air_density: f64,
        chord: f64,
        length: f64,
        self_excited: bool,
        buffeting: bool,
    ) -> Result<Self, ParameterError> {
        params.validate()?;
        let mut bank = Self { air_density, chord, length, elements: Vec::new(), n_states: 0 };
        for term in &params.terms {
            let wanted = if term.input.is_turbulence() { buffeting } else { self_excited };
            if !wanted {
                continue;
            }
            let angles: Vec<f64> = term.angles.iter().map(|a| a.angle_deg.to_radians()).collect();
            for (k, order) in term.orders().into_iter().enumerate() {
                let coefficients = term
                    .angles
                    .iter()
                    .map(|a| {
                        a.elements[k].realisation().map_err(ParameterError).map(|r| {
                            let mut c = r.coefficients();
                            if !term.input.allows_rate_feedthrough() {
                                c[0] = 0.0; // no ψ' feed-through (validated to round-off)
                            }
                            c
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                bank.elements.push(ScheduledElement {
                    force: term.force.index(),
                    input: term.input.index(),
                    order,
                    state: bank.n_states,
                    angles: angles.clone(),
                    coefficients,
                });
                bank.n_states += order.n_states();
            }
        }
        Ok(bank)
    }

    /// Number of auxiliary states.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Upper bound of the pole magnitudes [-] (reduced time) over every element and angle:
    /// a0 for a first-order pole, max(a1, √a0) for s² + a1 s + a0. Interpolation in angle is
    /// linear in (a0, a1), so the tabulated angles bound every angle. Explicit integrators
    /// need |h λ| = h·bound·V/B inside their stability region.
    pub fn fastest_reduced_rate(&self) -> f64 {
        self.elements
            .iter()
            .flat_map(|e| e.coefficients.iter().map(move |c| (e.order, c)))
            .map(|(order, c)| match order.n_states() {
                0 => 0.0,
                1 => c[3].abs(),
                _ => c[4].abs().max(c[3].abs().sqrt()),
            })
            .fold(0.0, f64::max)
    }

    /// Realisations of every element at `angle` [rad] as (force row, input column, realisation).
    pub fn realisations(&self, angle: f64) -> impl Iterator<Item = (usize, usize, Realisation)> + '_ {
        self.elements.iter().map(move |e| (e.force, e.input, e.at(angle)))
    }

    #[inline]
    fn dynamic_pressure_scale(&self, v: f64) -> [f64; 3] {
        let q = 0.5 * self.air_density * v * v * self.chord * self.length;
        [q, q, q * self.chord]
    }

    /// RM forces [N, N, N m] (without the acceleration feed-through) and state rates [1/s].
    /// `v` mean wind speed [m/s] (> 0), `slow_angle` schedule angle [rad]. The ψ' feed-through
    /// uses `inputs.psi_rate` (d/dt, converted here to d/ds = (B/V) d/dt).
    #[inline]
    pub fn forces(&self, v: f64, slow_angle: f64, inputs: &RmInputs, states: &[f64], rates: &mut [f64]) -> [f64; 3] {
        let to_reduced = self.chord / v;
        let mut f = [0.0; 3];
        for e in &self.elements {
            let r = e.at(slow_angle);
            let n = e.order.n_states();
            let (x, dx) = (&states[e.state..e.state + n], &mut rates[e.state..e.state + n]);
            let psi = inputs.psi[e.input];
            f[e.force] += r.output(x, psi) + r.rate_gain * inputs.psi_rate[e.input] * to_reduced;
            r.reduced_rates(x, psi, dx);
            dx.iter_mut().for_each(|d| *d /= to_reduced);
        }
        let q = self.dynamic_pressure_scale(v);
        [q[0] * f[0], q[1] * f[1], q[2] * f[2]]
    }

    /// Force per unit acceleration dF/dẍ [kg, kg m, kg m²] at wind speed `v`: for ψ_j = −ẋ_j/V,
    /// ψ_j' = −(B/V²)ẍ_j, so dF_i/dẍ_j = −½ρB²L(·B)·Σd1 (independent of V; θ has no θ̈ term).
    pub fn added_mass(&self, v: f64, slow_angle: f64) -> Matrix3<f64> {
        let q = self.dynamic_pressure_scale(v);
        let per_d1 = -self.chord / (v * v);
        let mut m = Matrix3::zeros();
        for e in self.elements.iter().filter(|e| e.input < 2) {
            m[(e.force, e.input)] += q[e.force] * per_d1 * e.at(slow_angle).rate_gain;
        }
        m
    }

    /// States in steady state for constant inputs (x = −A⁻¹Bψ, independent of V).
    pub fn steady_states(&self, _v: f64, slow_angle: f64, inputs: &RmInputs, states: &mut [f64]) {
        for e in &self.elements {
            let n = e.order.n_states();
            e.at(slow_angle).steady_states(inputs.psi[e.input], &mut states[e.state..e.state + n]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rheology::element::Element;
    use crate::rheology::parameters::{AngleParameters, ForceComponent, InputComponent, TermParameters};

    fn term(force: ForceComponent, input: InputComponent, elements: Vec<Vec<Element>>) -> TermParameters {
        let angles = elements
            .into_iter()
            .enumerate()
            .map(|(i, elements)| AngleParameters { angle_deg: -2.0 + 4.0 * i as f64, fit_error: None, elements })
            .collect();
        TermParameters { force, input, angles }
    }

    fn one(k1: f64, r1: f64, r2: f64) -> Element {
        Element { order: Order::One, k1, r1, k2: 0.0, r2, m: 0.0 }
    }

    fn params() -> RmParameters {
        let two = Element { order: Order::Two, k1: 1.5, r1: 0.4, k2: 0.0, r2: 0.6, m: 0.8 };
        RmParameters {
            source: String::new(),
            terms: vec![
                term(ForceComponent::Z, InputComponent::Theta, vec![vec![one(0.3, 0.5, 1.0), two], vec![one(0.6, 0.2, 1.4), two]]),
                term(ForceComponent::Theta, InputComponent::W, vec![vec![one(0.5, 0.0, 2.0)], vec![one(0.7, 0.0, 1.5)]]),
            ],
        }
    }

    #[test]
    fn switches_select_terms_and_states() {
        let p = params();
        assert_eq!(RmBank::new(&p, 1.2, 2.0, 1.0, true, true).unwrap().n_states(), 4);
        assert_eq!(RmBank::new(&p, 1.2, 2.0, 1.0, true, false).unwrap().n_states(), 3);
        assert_eq!(RmBank::new(&p, 1.2, 2.0, 1.0, false, true).unwrap().n_states(), 1);
    }

    /// Constant inputs at the steady states: zero rates, and (zero static gain elements) zero
    /// force, i.e. the RMs add nothing to the static QSTC equilibrium.
    #[test]
    fn steady_states_are_equilibria_with_zero_static_force() {
        let bank = RmBank::new(&params(), 1.2, 2.0, 1.0, true, true).unwrap();
        let inputs = RmInputs { psi: [0.01, -0.02, 0.05, 0.1, 0.03], psi_rate: [0.0; 5] };
        let mut x = vec![0.0; bank.n_states()];
        let mut dx = vec![1.0; bank.n_states()];
        bank.steady_states(12.0, 0.01, &inputs, &mut x);
        let f = bank.forces(12.0, 0.01, &inputs, &x, &mut dx);
        assert!(dx.iter().all(|d| d.abs() < 1e-14), "{dx:?}");
        assert!(f.iter().all(|f| f.abs() < 1e-12), "{f:?}");
    }

    /// A ψ' feed-through is refused on −ż/V (it would be an added mass, an algebraic loop
    /// through the accelerations) and accepted on θ, where it is a damping on θ̇; so a valid
    /// bank has no added mass.
    #[test]
    fn rate_feedthrough_only_on_rotation() {
        let mut p = params();
        p.terms[0].input = InputComponent::Z;
        assert!(RmBank::new(&p, 1.2, 2.0, 3.0, true, true).is_err());
        let bank = RmBank::new(&params(), 1.2, 2.0, 3.0, true, true).unwrap();
        assert_eq!(bank.added_mass(7.0, (-2f64).to_radians()), Matrix3::zeros());
    }
}
