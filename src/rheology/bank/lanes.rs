//! [`RmBank::forces`] of `L` sections at once, in structure-of-arrays lanes (`x[j][l]`:
//! state j of section l), for the batched engine: per lane the operations of the one-section
//! kernel in the same order, so a lane's forces and rates equal the single section's bit for
//! bit. Lanes whose schedule angles fall in different intervals of a table each get their
//! own knots' weights (one pass over the states per knot that some lane needs).

use super::{bracket, Kernel, RmBank, Table, COLUMNS, RATE_COLUMN};

/// The RM inputs of `L` sections: per lane the fields of [`crate::rheology::RmInputs`].
#[derive(Debug, Clone, Copy)]
pub struct RmInputLanes<const L: usize> {
    /// ψ = [−ẏ/V, −ż/V, θ − θ0, u/V, w/V] [-], component-major.
    pub psi: [[f64; L]; 5],
    /// θ̇ [rad/s].
    pub rotation_rate: [f64; L],
}

/// The factors of [`RmBank::forces`] that depend on the mean speed alone, for `L` lanes:
/// formed once per advance, as the wind is held over it.
#[derive(Debug, Clone, Copy)]
pub struct RmSpeedLanes<const L: usize> {
    /// V/B [1/s].
    to_physical: [f64; L],
    /// B/V [s].
    to_reduced: [f64; L],
    /// The dynamic pressure scales [N, N, N m] of F_y, F_z and F_θ, component-major.
    pressure: [[f64; L]; 3],
}

impl<const L: usize> Default for RmSpeedLanes<L> {
    /// Zeros, to be set by [`RmBank::speed_lanes`].
    fn default() -> Self {
        Self {
            to_physical: [0.0; L],
            to_reduced: [0.0; L],
            pressure: [[0.0; L]; 3],
        }
    }
}

impl RmBank {
    /// The speed factors of `L` lanes of mean speeds `v` [m/s] (> 0).
    pub fn speed_lanes<const L: usize>(&self, v: &[f64; L]) -> RmSpeedLanes<L> {
        let q: [[f64; 3]; L] = lanes(|l| self.dynamic_pressure_scale(v[l]));
        RmSpeedLanes {
            to_physical: lanes(|l| v[l] / self.chord),
            to_reduced: lanes(|l| self.chord / v[l]),
            pressure: std::array::from_fn(|i| lanes(|l| q[l][i])),
        }
    }

    /// [`Self::forces`] of `L` sections: speed factors `speed` (from [`Self::speed_lanes`]),
    /// schedule angles `slow_angle` \[rad\], inputs, states `states` and rates `rates` [1/s]
    /// (the bank's states, lane form). Returns the forces [N, N, N m], component-major.
    #[inline(always)]
    pub fn forces_lanes<const L: usize>(
        &self,
        speed: &RmSpeedLanes<L>,
        slow_angle: &[f64; L],
        inputs: &RmInputLanes<L>,
        states: &[[f64; L]],
        rates: &mut [[f64; L]],
    ) -> [[f64; L]; 3] {
        let n = self.kernel.n_states();
        let (x, dx) = (&states[..n], &mut rates[..n]);
        self.kernel
            .rates_lanes(&speed.to_physical, &inputs.psi, x, dx);
        let f = self.outputs_lanes(&speed.to_reduced, slow_angle, inputs, x);
        let q = &speed.pressure;
        [
            lanes(|l| q[0][l] * f[0][l]),
            lanes(|l| q[1][l] * f[1][l]),
            lanes(|l| q[2][l] * f[2][l]),
        ]
    }

    /// [`Self::outputs`] of `L` lanes.
    #[inline(always)]
    fn outputs_lanes<const L: usize>(
        &self,
        to_reduced: &[f64; L],
        slow_angle: &[f64; L],
        inputs: &RmInputLanes<L>,
        x: &[[f64; L]],
    ) -> [[f64; L]; 3] {
        let mut direct_inputs = [[0.0; L]; RATE_COLUMN + 1];
        direct_inputs[..RATE_COLUMN].copy_from_slice(&inputs.psi);
        direct_inputs[RATE_COLUMN] = lanes(|l| to_reduced[l] * inputs.rotation_rate[l]);
        let mut f = [[0.0; L]; 3];
        for table in &self.tables {
            let mut brackets = [(0, 0.0); L];
            for (b, angle) in brackets.iter_mut().zip(slow_angle) {
                *b = bracket(&table.angles, *angle);
            }
            // per force, per lane: the outputs at the lower and at the upper knot
            let (mut lower, mut upper) = ([[0.0; L]; 3], [[0.0; L]; 3]);
            let first = brackets.iter().map(|b| b.0).min().unwrap_or(0);
            let last = brackets.iter().map(|b| b.0 + 1).max().unwrap_or(0);
            for start in (first..=last).step_by(KNOT_WINDOW) {
                let at = self.knot_window_lanes(
                    table,
                    start..=last.min(start + KNOT_WINDOW - 1),
                    &brackets,
                    &direct_inputs,
                    x,
                );
                for (l, b) in brackets.iter().enumerate() {
                    let (at_lower, at_upper) =
                        (b.0.wrapping_sub(start), (b.0 + 1).wrapping_sub(start));
                    for i in 0..3 {
                        if at_lower < KNOT_WINDOW {
                            lower[i][l] = at[at_lower][i][l];
                        }
                        if at_upper < KNOT_WINDOW {
                            upper[i][l] = at[at_upper][i][l];
                        }
                    }
                }
            }
            let t: [f64; L] = lanes(|l| brackets[l].1);
            for ((f, lower), upper) in f.iter_mut().zip(&lower).zip(&upper) {
                for l in 0..L {
                    f[l] += (1.0 - t[l]) * lower[l] + t[l] * upper[l];
                }
            }
        }
        f
    }
}

/// Knots of a table whose outputs [`RmBank::knot_window_lanes`] forms at a time.
const KNOT_WINDOW: usize = 4;

impl RmBank {
    /// The outputs (feed-through + states, per force, per lane) at the knots `knots` of
    /// `table` (at most [`KNOT_WINDOW`]) that some lane's bracket in `brackets` needs, in
    /// the order of [`Self::outputs`]; knot `knots.start() + k` at entry k. Each knot's
    /// sums are formed once for every lane, as whole lanes: a knot's outputs are the same
    /// row whether it is the lower knot of one lane's interval or the upper of another's.
    #[inline(always)]
    fn knot_window_lanes<const L: usize>(
        &self,
        table: &Table,
        knots: std::ops::RangeInclusive<usize>,
        brackets: &[(usize, f64); L],
        direct_inputs: &[[f64; L]],
        x: &[[f64; L]],
    ) -> [[[f64; L]; 3]; KNOT_WINDOW] {
        let mut at = [[[0.0; L]; 3]; KNOT_WINDOW];
        for (knot, at) in knots.zip(&mut at) {
            if !brackets.iter().any(|b| b.0 == knot || b.0 + 1 == knot) {
                continue;
            }
            // the knot's row: the lower of its interval, or the last interval's upper
            let (interval, column) = if knot < table.intervals.len() {
                (&table.intervals[knot], 0)
            } else {
                (&table.intervals[knot - 1], 1)
            };
            for (i, at) in at.iter_mut().enumerate() {
                let direct = paired_dot_lanes(&interval.direct[i], column, direct_inputs);
                let run = self.kernel.runs[i].clone();
                let states = paired_dot_lanes(&interval.states[i], column, &x[run]);
                *at = lanes(|l| direct[l] + states[l]);
            }
        }
        at
    }
}

impl Kernel {
    /// State rates dx [1/s] = (V/B)(ψ − A x) of `L` lanes at states `x`; `to_physical` =
    /// V/B [1/s] per lane.
    #[inline(always)]
    pub(super) fn rates_lanes<const L: usize>(
        &self,
        to_physical: &[f64; L],
        inputs: &[[f64; L]; 5],
        x: &[[f64; L]],
        dx: &mut [[f64; L]],
    ) {
        let mut psi = [[0.0; L]; COLUMNS];
        for (p, input) in psi.iter_mut().zip(inputs) {
            *p = lanes(|l| to_physical[l] * input[l]);
        }
        for b in &self.blocks {
            let (first, pairs) = (
                b.start..b.start + b.first,
                b.start + b.first..b.start + b.first + 2 * b.pairs,
            );
            let columns = self.input[first.clone()]
                .iter()
                .zip(&self.coefficient[first.clone()]);
            for ((dx, x), (input, a0)) in dx[first.clone()].iter_mut().zip(&x[first]).zip(columns) {
                let p = &psi[*input as usize & (COLUMNS - 1)];
                *dx = lanes(|l| p[l] - to_physical[l] * a0 * x[l]);
            }
            let (x1, x2) = x[pairs.clone()].split_at(b.pairs);
            let (dx1, dx2) = dx[pairs.clone()].split_at_mut(b.pairs);
            let (a0, a1) = self.coefficient[pairs.clone()].split_at(b.pairs);
            let columns = self.input[pairs].iter().zip(a0.iter().zip(a1));
            for (((d1, d2), (x1, x2)), (input, (a0, a1))) in
                dx1.iter_mut().zip(dx2).zip(x1.iter().zip(x2)).zip(columns)
            {
                let p = &psi[*input as usize & (COLUMNS - 1)];
                *d1 = lanes(|l| to_physical[l] * x2[l]);
                *d2 = lanes(|l| p[l] - to_physical[l] * (a0 * x1[l] + a1 * x2[l]));
            }
        }
    }
}

/// Knot `column` (0: lower, 1: upper) of [`super::paired_dot`] for every lane of `x`, with
/// the same weights `w`: per lane the same partial sums in the same order.
#[inline(always)]
fn paired_dot_lanes<const L: usize>(w: &[[f64; 2]], column: usize, x: &[[f64; L]]) -> [f64; L] {
    let (w2, w_tail) = w.as_chunks::<2>();
    let (x2, x_tail) = x.as_chunks::<2>();
    let mut tail = [0.0; L];
    for (w, x) in w_tail.iter().zip(x_tail) {
        tail = lanes(|l| tail[l] + w[column] * x[l]);
    }
    let (mut even, mut odd) = ([0.0; L], [0.0; L]);
    for ([we, wo], [xe, xo]) in w2.iter().zip(x2) {
        let (we, wo) = (we[column], wo[column]);
        for l in 0..L {
            even[l] += we * xe[l];
            odd[l] += wo * xo[l];
        }
    }
    lanes(|l| (even[l] + odd[l]) + tail[l])
}

/// `[f(0), …, f(L − 1)]`, a plain loop.
#[inline(always)]
fn lanes<T: Copy + Default, const L: usize>(mut f: impl FnMut(usize) -> T) -> [T; L] {
    let mut out = [T::default(); L];
    for (l, o) in out.iter_mut().enumerate() {
        *o = f(l);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::{one, scaled, term};
    use super::*;
    use crate::rheology::element::{Element, Order};
    use crate::rheology::parameters::{ForceComponent, InputComponent, RmParameters};
    use crate::rheology::RmInputs;

    /// Two terms at knots −2°, 2°, 6°, 10° (one table), one at −2°, 2°, 6° (a second) and
    /// one at −2°, 2°, …, 34° (a third, wider than [`KNOT_WINDOW`]): first-order states of
    /// their own per knot, second-order pairs shared across knots with knot-dependent
    /// gains, on inputs θ (with its ψ' feed-through), w and u.
    fn bank() -> RmBank {
        let two = Element {
            order: Order::Two,
            k1: 1.5,
            r1: 0.4,
            k2: 0.0,
            r2: 0.6,
            m: 0.8,
        };
        // no ψ' feed-through: allowed on every input
        let no_rate = Element { r1: 0.0, ..two };
        let knots = |n: usize, f: &dyn Fn(f64) -> Vec<Element>| -> Vec<Vec<Element>> {
            (0..n).map(|k| f(k as f64)).collect()
        };
        let params = RmParameters {
            source: String::new(),
            terms: vec![
                term(
                    ForceComponent::Z,
                    InputComponent::Theta,
                    knots(4, &|k| {
                        vec![one(0.3 + 0.1 * k, 0.5, 1.0), scaled(two, 1.0 + 0.3 * k)]
                    }),
                ),
                term(
                    ForceComponent::Theta,
                    InputComponent::W,
                    knots(4, &|k| vec![one(0.5 + 0.1 * k, 0.0, 2.0 - 0.2 * k)]),
                ),
                term(
                    ForceComponent::Y,
                    InputComponent::U,
                    knots(3, &|k| {
                        vec![one(0.4, 0.0, 1.0 + 0.5 * k), scaled(no_rate, 0.5 + k)]
                    }),
                ),
                term(
                    ForceComponent::Y,
                    InputComponent::W,
                    knots(10, &|k| vec![one(0.45 + 0.02 * k, 0.0, 1.5 - 0.1 * k)]),
                ),
            ],
        };
        RmBank::new(&params, 1.2, 2.0, 1.0, true, true).unwrap()
    }

    /// Lane l of `lanes`.
    fn lane<const L: usize>(lanes: &[[f64; L]], l: usize) -> Vec<f64> {
        lanes.iter().map(|x| x[l]).collect()
    }

    /// Every lane's forces and rates equal the one-section kernel's bit for bit, with the
    /// lanes' schedule angles in one interval, straddling knots, on a knot, beyond both ends,
    /// NaN (a diverging state) and spread over more knots than one window, in every table.
    #[test]
    fn lanes_equal_single_sections_bit_for_bit() {
        let bank = bank();
        assert_eq!(bank.tables.len(), 3);
        let n = bank.n_states();
        let deg = f64::to_radians;
        let angle_sets = [
            [deg(0.5), deg(1.0), deg(1.5), deg(-1.0)],
            [deg(1.0), deg(3.0), deg(7.0), deg(2.0)],
            [deg(-5.0), deg(-2.0), deg(10.0), deg(12.0)],
            [f64::NAN, deg(5.99), deg(6.0), deg(6.01)],
            [deg(-5.0), deg(3.0), deg(19.0), deg(33.0)],
            [deg(30.5), deg(1.0), deg(31.0), deg(40.0)],
        ];
        for (s, angles) in angle_sets.iter().enumerate() {
            let v = [4.0, 11.0, 13.3, 25.0];
            let value = |j: usize, l: usize| ((j * 7 + l * 3 + s) as f64 * 0.37).sin();
            let states: Vec<[f64; 4]> = (0..n)
                .map(|j| std::array::from_fn(|l| value(j, l)))
                .collect();
            let inputs = RmInputLanes {
                psi: std::array::from_fn(|c| std::array::from_fn(|l| 0.1 * value(n + c, l))),
                rotation_rate: std::array::from_fn(|l| value(n + 5, l)),
            };
            let mut rates = vec![[0.0; 4]; n];
            let forces =
                bank.forces_lanes(&bank.speed_lanes(&v), angles, &inputs, &states, &mut rates);
            for l in 0..4 {
                let single = RmInputs {
                    psi: std::array::from_fn(|c| inputs.psi[c][l]),
                    rotation_rate: inputs.rotation_rate[l],
                };
                let mut dx = vec![0.0; n];
                let f = bank.forces(v[l], angles[l], &single, &lane(&states, l), &mut dx);
                let lane_forces = [forces[0][l], forces[1][l], forces[2][l]];
                assert_eq!(lane_forces, f, "angles {s}, lane {l}: forces");
                assert_eq!(lane(&rates, l), dx, "angles {s}, lane {l}: rates");
                assert!(f.iter().all(|f| f.is_finite() && *f != 0.0), "{f:?}");
            }
        }
    }
}
