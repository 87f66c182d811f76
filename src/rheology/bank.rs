//! The bank of RM elements of a section: 9 motion-induced and 6 buffeting terms, each a
//! parallel sum of elements whose realisations are scheduled on the mean (slow) angle.

use super::element::{Order, Realisation};
use super::parameters::{ParameterError, RmParameters};
use super::RmInputs;

/// Most terms a bank can hold: 3 forces × 5 inputs.
const MAX_TERMS: usize = 15;

/// One element of one term at one tabulated mean angle (a knot): the catalogue entry that
/// [`RmBank::realisations`] reports. The hot path uses [`Slot`]s instead.
#[derive(Debug, Clone, PartialEq)]
struct KnotElement {
    /// Force row 0..3 (y, z, θ).
    force: usize,
    /// Input column 0..5 of ψ.
    input: usize,
    /// Index of the term in [`RmBank::term_angles`].
    term: usize,
    /// Index of the knot in the term's angles.
    knot: usize,
    realisation: Realisation,
}

/// The elements of one term at one knot, as the right-hand side walks them: one input, one
/// force, one schedule weight, the summed feed-throughs, and contiguous ranges of its
/// first- and second-order elements in [`Kernel`].
#[derive(Debug, Clone, PartialEq, Default)]
struct Slot {
    force: usize,
    input: usize,
    term: usize,
    knot: usize,
    /// Σ d0 [-] of the slot's elements.
    direct_gain: f64,
    /// Σ d1 [-] of the slot's elements.
    rate_gain: f64,
    first: std::ops::Range<usize>,
    second: std::ops::Range<usize>,
}

/// Structure-of-arrays coefficients of every element with states. States are laid out as
/// `[first-order x | second-order x1 | second-order x2]`, each block in slot order, slots
/// sorted by input so that one ψ drives a contiguous run of every block.
#[derive(Debug, Clone, PartialEq, Default)]
struct Kernel {
    /// Elements of each ψ input in the first- and in the second-order block.
    first_of_input: [std::ops::Range<usize>; 5],
    second_of_input: [std::ops::Range<usize>; 5],
    /// First order: pole a0 [-] and output weight c0 [-].
    first_pole: Vec<f64>,
    first_out: Vec<f64>,
    /// Second order: denominator s² + a1 s + a0 [-] and output weights c0, c1 [-].
    second_a0: Vec<f64>,
    second_a1: Vec<f64>,
    second_c0: Vec<f64>,
    second_c1: Vec<f64>,
    /// [`RmBank::fastest_reduced_rate`], computed once (every integrator step asks for it).
    fastest_rate: f64,
}

impl Kernel {
    fn n_first(&self) -> usize {
        self.first_pole.len()
    }
    fn n_second(&self) -> usize {
        self.second_a0.len()
    }
    fn n_states(&self) -> usize {
        self.n_first() + 2 * self.n_second()
    }
}

/// Σ aᵢbᵢ over equal-length slices.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// Interpolation bracket of `angle` [rad] in `angles` (strictly increasing): the lower knot
/// and the weight t ∈ [0, 1] of the upper one; held at the ends. `!(angle > first)` also
/// catches a NaN angle (a diverging state): no panic, the caller detects the divergence
/// after the step.
#[inline]
fn bracket(angles: &[f64], angle: f64) -> (usize, f64) {
    let n = angles.len();
    if n == 1 || !(angle > angles[0]) {
        (0, 0.0)
    } else if angle >= angles[n - 1] {
        (n - 1, 0.0)
    } else {
        let i = angles.partition_point(|&a| a <= angle) - 1;
        (i, (angle - angles[i]) / (angles[i + 1] - angles[i]))
    }
}

/// Weight [-] of knot `knot` in the bracket `(lower, t)`.
#[inline]
fn weight((lower, t): (usize, f64), knot: usize) -> f64 {
    if knot == lower {
        1.0 - t
    } else if knot == lower + 1 {
        t
    } else {
        0.0
    }
}

/// All RM elements of a section, with parameters scheduled on the slow angle.
///
/// Forces F_i = ½ρV²BL·(B for the moment)·Σ_elements f, the element outputs f being
/// non-dimensional functions of ψ in reduced time s = Vt/B; the states obey
/// dx/dt = (V/B)(A x + Bψ) with the instantaneous V.
///
/// Scheduling blends outputs, not parameters: every element of every tabulated angle (knot)
/// keeps its own states, all driven by the same ψ, and a term's force is the linear
/// interpolation in the schedule angle of its knots' outputs. At a frozen angle the transfer
/// function is therefore exactly the linear interpolation of the knots' (as the tabulated
/// derivatives are interpolated), the poles are the knots' (stable whatever the fit), and
/// the force is continuous in angle. Interpolating the parameters instead is stable element by
/// element but not for the section: identified elements can cancel each other with large
/// gains at a knot, and the interpolated ones then do not.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RmBank {
    /// Air density ρ [kg/m³].
    air_density: f64,
    /// Deck chord B [m].
    chord: f64,
    /// Section length L [m].
    length: f64,
    /// Tabulated mean angles [rad] of each term, strictly increasing.
    term_angles: Vec<Vec<f64>>,
    elements: Vec<KnotElement>,
    slots: Vec<Slot>,
    kernel: Kernel,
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
        let mut bank = Self { air_density, chord, length, ..Self::default() };
        for term in &params.terms {
            let wanted = if term.input.is_turbulence() { buffeting } else { self_excited };
            if !wanted {
                continue;
            }
            let index = bank.term_angles.len();
            bank.term_angles.push(term.angles.iter().map(|a| a.angle_deg.to_radians()).collect());
            for (knot, at_angle) in term.angles.iter().enumerate() {
                for element in &at_angle.elements {
                    let mut realisation = element.realisation().map_err(ParameterError)?;
                    if !term.input.allows_rate_feedthrough() {
                        realisation.rate_gain = 0.0; // no ψ' feed-through (validated to round-off)
                    }
                    bank.elements.push(KnotElement {
                        force: term.force.index(),
                        input: term.input.index(),
                        term: index,
                        knot,
                        realisation,
                    });
                }
            }
        }
        debug_assert!(bank.term_angles.len() <= MAX_TERMS);
        bank.build_kernel();
        Ok(bank)
    }

    /// Slots and structure-of-arrays coefficients from the catalogue (elements are pushed
    /// term by term, knot by knot, so each slot's elements are consecutive, and stay so
    /// under a stable sort by input).
    fn build_kernel(&mut self) {
        let mut order: Vec<&KnotElement> = self.elements.iter().collect();
        order.sort_by_key(|e| e.input);
        let (mut slots, mut k) = (Vec::<Slot>::new(), Kernel::default());
        for e in order {
            if slots.last().is_none_or(|s| (s.term, s.knot) != (e.term, e.knot)) {
                let (f, s) = (k.n_first(), k.n_second());
                slots.push(Slot { force: e.force, input: e.input, term: e.term, knot: e.knot, first: f..f, second: s..s, ..Slot::default() });
            }
            let slot = slots.last_mut().expect("pushed above");
            let r = &e.realisation;
            slot.direct_gain += r.direct_gain;
            slot.rate_gain += r.rate_gain;
            match r.order {
                Order::Zero => {}
                Order::One => {
                    k.first_pole.push(r.den[0]);
                    k.first_out.push(r.c0());
                    slot.first.end += 1;
                }
                Order::Two => {
                    k.second_a0.push(r.den[0]);
                    k.second_a1.push(r.den[1]);
                    k.second_c0.push(r.c0());
                    k.second_c1.push(r.c1);
                    slot.second.end += 1;
                }
            }
        }
        // the sort made each input's elements one run of each block
        let (mut f, mut s) = (0, 0);
        for input in 0..5 {
            let count = |order| self.elements.iter().filter(|e| e.input == input && e.realisation.order == order).count();
            k.first_of_input[input] = f..f + count(Order::One);
            k.second_of_input[input] = s..s + count(Order::Two);
            (f, s) = (k.first_of_input[input].end, k.second_of_input[input].end);
        }
        let first = k.first_pole.iter().map(|a| a.abs());
        let second = k.second_a0.iter().zip(&k.second_a1).map(|(a0, a1)| a1.abs().max(a0.abs().sqrt()));
        k.fastest_rate = first.chain(second).fold(0.0, f64::max);
        self.slots = slots;
        self.kernel = k;
    }

    /// Interpolation brackets of every term at `angle` [rad].
    #[inline]
    fn brackets(&self, angle: f64) -> [(usize, f64); MAX_TERMS] {
        let mut out = [(0, 0.0); MAX_TERMS];
        for (b, angles) in out.iter_mut().zip(&self.term_angles) {
            *b = bracket(angles, angle);
        }
        out
    }

    /// Number of auxiliary states.
    pub fn n_states(&self) -> usize {
        self.kernel.n_states()
    }

    /// Upper bound of the pole magnitudes [-] (reduced time) over every element: a0 for a
    /// first-order pole, max(a1, √a0) for s² + a1 s + a0 (the knots' poles are the bank's
    /// at every angle). Explicit integrators need |h λ| = h·bound·V/B inside their
    /// stability region.
    pub fn fastest_reduced_rate(&self) -> f64 {
        self.kernel.fastest_rate
    }

    /// Every element at `angle` [rad] as (force row, input column, realisation with its
    /// output gains scaled by the knot's weight): their transfer functions sum to the
    /// bank's at that angle.
    pub fn realisations(&self, angle: f64) -> impl Iterator<Item = (usize, usize, Realisation)> + '_ {
        let brackets = self.brackets(angle);
        self.elements.iter().map(move |e| {
            let w = weight(brackets[e.term], e.knot);
            let r = e.realisation;
            let scaled = Realisation {
                rate_gain: w * r.rate_gain,
                direct_gain: w * r.direct_gain,
                static_gain: w * r.static_gain,
                c1: w * r.c1,
                ..r
            };
            (e.force, e.input, scaled)
        })
    }

    #[inline]
    fn dynamic_pressure_scale(&self, v: f64) -> [f64; 3] {
        let q = 0.5 * self.air_density * v * v * self.chord * self.length;
        [q, q, q * self.chord]
    }

    /// RM forces [N, N, N m] and state rates [1/s].
    /// `v` mean wind speed [m/s] (> 0), `slow_angle` schedule angle [rad]. The ψ' feed-through
    /// uses `inputs.psi_rate` (d/dt, converted here to d/ds = (B/V) d/dt).
    #[inline]
    pub fn forces(&self, v: f64, slow_angle: f64, inputs: &RmInputs, states: &[f64], rates: &mut [f64]) -> [f64; 3] {
        let (to_reduced, to_physical) = (self.chord / v, v / self.chord);
        let brackets = self.brackets(slow_angle);
        let k = &self.kernel;
        let (n1, n2) = (k.n_first(), k.n_second());
        let (x_first, x_second) = states[..k.n_states()].split_at(n1);
        let (x1, x2) = x_second.split_at(n2);
        let (dx_first, dx_second) = rates[..k.n_states()].split_at_mut(n1);
        let (dx1, dx2) = dx_second.split_at_mut(n2);
        // rates, one input at a time: ψ is constant over each run (vectorisable)
        for input in 0..5 {
            let psi = inputs.psi[input];
            let r = k.first_of_input[input].clone();
            for ((dx, x), a0) in dx_first[r.clone()].iter_mut().zip(&x_first[r.clone()]).zip(&k.first_pole[r]) {
                *dx = to_physical * (psi - a0 * x);
            }
            let r = k.second_of_input[input].clone();
            let coefficients = k.second_a0[r.clone()].iter().zip(&k.second_a1[r.clone()]);
            let motion = x1[r.clone()].iter().zip(&x2[r.clone()]).zip(dx1[r.clone()].iter_mut().zip(&mut dx2[r]));
            for (((p, v_), (d1, d2)), (a0, a1)) in motion.zip(coefficients) {
                *d1 = to_physical * v_;
                *d2 = to_physical * (psi - a0 * p - a1 * v_);
            }
        }
        // outputs of the knots the schedule weights (at most two per term)
        let mut f = [0.0; 3];
        for slot in &self.slots {
            let w = weight(brackets[slot.term], slot.knot);
            if w == 0.0 {
                continue;
            }
            let psi = inputs.psi[slot.input];
            let mut out = slot.direct_gain * psi + slot.rate_gain * inputs.psi_rate[slot.input] * to_reduced;
            let r = slot.first.clone();
            out += dot(&k.first_out[r.clone()], &x_first[r]);
            let r = slot.second.clone();
            out += dot(&k.second_c0[r.clone()], &x1[r.clone()]) + dot(&k.second_c1[r.clone()], &x2[r]);
            f[slot.force] += w * out;
        }
        let q = self.dynamic_pressure_scale(v);
        [q[0] * f[0], q[1] * f[1], q[2] * f[2]]
    }

    /// States in steady state for constant inputs (x = −A⁻¹Bψ, independent of V and of the
    /// schedule angle: every knot's states follow ψ).
    pub fn steady_states(&self, _v: f64, _slow_angle: f64, inputs: &RmInputs, states: &mut [f64]) {
        let k = &self.kernel;
        let (n1, n2) = (k.n_first(), k.n_second());
        for (input, psi) in inputs.psi.iter().enumerate() {
            for j in k.first_of_input[input].clone() {
                states[j] = psi / k.first_pole[j];
            }
            for j in k.second_of_input[input].clone() {
                states[n1 + j] = psi / k.second_a0[j];
                states[n1 + n2 + j] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rheology::element::{Element, Order};
    use crate::rheology::parameters::{
        AngleParameters, ForceComponent, InputComponent, TermParameters,
    };

    fn term(
        force: ForceComponent,
        input: InputComponent,
        elements: Vec<Vec<Element>>,
    ) -> TermParameters {
        let angles = elements
            .into_iter()
            .enumerate()
            .map(|(i, elements)| AngleParameters {
                angle_deg: -2.0 + 4.0 * i as f64,
                fit_error: None,
                elements,
            })
            .collect();
        TermParameters {
            force,
            input,
            angles,
        }
    }

    fn one(k1: f64, r1: f64, r2: f64) -> Element {
        Element {
            order: Order::One,
            k1,
            r1,
            k2: 0.0,
            r2,
            m: 0.0,
        }
    }

    fn params() -> RmParameters {
        let two = Element {
            order: Order::Two,
            k1: 1.5,
            r1: 0.4,
            k2: 0.0,
            r2: 0.6,
            m: 0.8,
        };
        RmParameters {
            source: String::new(),
            terms: vec![
                term(
                    ForceComponent::Z,
                    InputComponent::Theta,
                    vec![vec![one(0.3, 0.5, 1.0), two], vec![one(0.6, 0.2, 1.4), two]],
                ),
                term(
                    ForceComponent::Theta,
                    InputComponent::W,
                    vec![vec![one(0.5, 0.0, 2.0)], vec![one(0.7, 0.0, 1.5)]],
                ),
            ],
        }
    }

    /// Every knot (tabulated angle) keeps its own states: 2 knots × (1 + 2) for Z/Θ, 2 × 1
    /// for Θ/W.
    #[test]
    fn switches_select_terms_and_states() {
        let p = params();
        assert_eq!(
            RmBank::new(&p, 1.2, 2.0, 1.0, true, true)
                .unwrap()
                .n_states(),
            8
        );
        assert_eq!(
            RmBank::new(&p, 1.2, 2.0, 1.0, true, false)
                .unwrap()
                .n_states(),
            6
        );
        assert_eq!(
            RmBank::new(&p, 1.2, 2.0, 1.0, false, true)
                .unwrap()
                .n_states(),
            2
        );
    }

    /// Between two knots the bank's transfer function is the linear interpolation of the
    /// knots' (output blending), with the knots' poles; at a knot it is that knot's alone.
    #[test]
    fn transfer_function_interpolates_linearly_between_knots() {
        let p = params();
        let bank = RmBank::new(&p, 1.2, 2.0, 1.0, true, false).unwrap();
        let knot = |k: usize, w: f64| -> nalgebra::Complex<f64> {
            p.terms[0].angles[k]
                .elements
                .iter()
                .map(|e| e.transfer(w))
                .sum()
        };
        for (deg, t) in [
            (-2.0, 0.0),
            (-1.0, 0.25),
            (0.0, 0.5),
            (2.0, 1.0),
            (5.0, 1.0),
        ] {
            for omega in [0.1, 1.0, 4.0] {
                let h: nalgebra::Complex<f64> = bank
                    .realisations(f64::to_radians(deg))
                    .map(|(_, _, r)| r.transfer(omega))
                    .sum();
                let expected = knot(0, omega) * (1.0 - t) + knot(1, omega) * t;
                assert!(
                    (h - expected).norm() < 1e-12 * (1.0 + expected.norm()),
                    "{deg}°, Ω {omega}: {h} vs {expected}"
                );
            }
        }
    }

    /// The right-hand side's transfer function force/ψ at reduced frequency Ω, from the
    /// state-space matrices read off `forces` by unit perturbations (it is linear in states,
    /// ψ and ψ'): C(iΩ − A)⁻¹B + D + iΩ D', at V = B so that reduced and physical time coincide.
    fn kernel_transfer(bank: &RmBank, angle: f64, force: usize, input: usize, omega: f64) -> nalgebra::Complex<f64> {
        use nalgebra::{Complex, DMatrix, DVector};
        let (n, chord) = (bank.n_states(), bank.chord);
        let q = bank.dynamic_pressure_scale(chord)[force];
        let eval = |x: &[f64], psi_value: f64, psi_rate: f64| {
            let mut inputs = RmInputs::default();
            inputs.psi[input] = psi_value;
            inputs.psi_rate[input] = psi_rate;
            let mut dx = vec![0.0; n];
            let f = bank.forces(chord, angle, &inputs, x, &mut dx);
            (f[force] / q, dx)
        };
        let (d, b) = eval(&vec![0.0; n], 1.0, 0.0);
        let (d_rate, _) = eval(&vec![0.0; n], 0.0, 1.0);
        let mut a = DMatrix::<Complex<f64>>::zeros(n, n);
        let mut c = DVector::<Complex<f64>>::zeros(n);
        for j in 0..n {
            let mut x = vec![0.0; n];
            x[j] = 1.0;
            let (cj, column) = eval(&x, 0.0, 0.0);
            c[j] = cj.into();
            for i in 0..n {
                a[(i, j)] = (if i == j { Complex::new(0.0, omega) } else { Complex::default() }) - column[i];
            }
        }
        let b = DVector::from_iterator(n, b.into_iter().map(Complex::from));
        let solved = a.lu().solve(&b).expect("stable poles: iΩ − A is regular");
        c.dot(&solved) + d + Complex::new(0.0, omega) * d_rate
    }

    /// The structure-of-arrays right-hand side realises exactly the catalogue of weighted
    /// realisations (both f64 closed forms: 1e-12 relative), for every term, at knots and
    /// between them.
    #[test]
    fn right_hand_side_realises_the_catalogue() {
        let bank = RmBank::new(&params(), 1.2, 2.0, 1.0, true, true).unwrap();
        for deg in [-3.0, -2.0, 0.5, 2.0] {
            let angle = f64::to_radians(deg);
            for (force, input) in [(1, 2), (2, 4)] {
                for omega in [0.2, 1.0, 5.0] {
                    let expected: nalgebra::Complex<f64> = bank
                        .realisations(angle)
                        .filter(|(f, i, _)| (*f, *i) == (force, input))
                        .map(|(_, _, r)| r.transfer(omega))
                        .sum();
                    let h = kernel_transfer(&bank, angle, force, input, omega);
                    assert!((h - expected).norm() < 1e-12 * (1.0 + expected.norm()), "{deg}° {force}/{input} Ω {omega}: {h} vs {expected}");
                }
            }
        }
    }

    /// Constant inputs at the steady states: zero rates, and (zero static gain elements) zero
    /// force, i.e. the RMs add nothing to the static QSTC equilibrium.
    #[test]
    fn steady_states_are_equilibria_with_zero_static_force() {
        let bank = RmBank::new(&params(), 1.2, 2.0, 1.0, true, true).unwrap();
        let inputs = RmInputs {
            psi: [0.01, -0.02, 0.05, 0.1, 0.03],
            psi_rate: [0.0; 5],
        };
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
        assert!(bank.slots.iter().any(|s| s.input == InputComponent::Theta.index() && s.rate_gain != 0.0));
    }
}
