//! The bank of RM elements of a section: 9 motion-induced and 6 buffeting terms, each a
//! parallel sum of elements whose realisations are scheduled on the mean (slow) angle.

use super::element::{Order, Realisation};
use super::parameters::{ParameterError, RmParameters};
use super::RmInputs;

mod lanes;
pub use lanes::{RmInputLanes, RmSpeedLanes};

/// One element of one term at one tabulated mean angle (a knot): the catalogue entry that
/// [`RmBank::realisations`] reports. The hot path uses [`Interval`] instead.
#[derive(Debug, Clone, PartialEq)]
struct KnotElement {
    /// Force row 0..3 (y, z, θ).
    force: usize,
    /// Input column 0..5 of ψ.
    input: usize,
    /// Index of the term in [`RmBank::term_table`].
    term: usize,
    /// Index of the knot in the term's angles.
    knot: usize,
    realisation: Realisation,
}

/// The outputs of every term of one angle table at one of its knots, as weights over the
/// bank's states: the rows that [`Interval`] pairs for the right-hand side.
#[derive(Debug, Clone, PartialEq, Default)]
struct KnotOutputs {
    /// Output weights [-] of every state (in the [`Block`] layout) in F_y, F_z, F_θ.
    states: [Vec<f64>; 3],
    /// Per force row: Σ d0 [-] of the elements per ψ column, then at [`RATE_COLUMN`] Σ d1 [-]
    /// of the θ input's elements.
    direct: [[f64; RATE_COLUMN + 1]; 3],
}

/// Column of the feed-throughs after the five ψ columns: the θ input's ψ' feed-through, the
/// only input that may have one (`InputComponent::allows_rate_feedthrough`).
const RATE_COLUMN: usize = 5;

/// The outputs of the two knots of one interval of a table, paired lane by lane as
/// [at the lower knot, at the upper knot]: one pass over a force's run of states sums both
/// knots' outputs (a 2-lane multiply-add per state), and the schedule weight then blends
/// the two sums. Blending the knots' outputs is what [`RmBank`] schedules.
#[derive(Debug, Clone, PartialEq, Default)]
struct Interval {
    /// Per force row: the paired output weights [-] over its run of states ([`Kernel::runs`]).
    states: [Vec<[f64; 2]>; 3],
    /// Per force row: the paired feed-throughs [`KnotOutputs::direct`].
    direct: [[[f64; 2]; RATE_COLUMN + 1]; 3],
}

impl Interval {
    /// `lower` and `upper` paired over each force's run in `runs`.
    fn pair(lower: &KnotOutputs, upper: &KnotOutputs, runs: &[std::ops::Range<usize>; 3]) -> Self {
        Self {
            states: std::array::from_fn(|i| {
                runs[i]
                    .clone()
                    .map(|j| [lower.states[i][j], upper.states[i][j]])
                    .collect()
            }),
            direct: std::array::from_fn(|i| {
                std::array::from_fn(|c| [lower.direct[i][c], upper.direct[i][c]])
            }),
        }
    }
}

/// Terms tabulated at the same mean angles: the angles and the outputs of each interval
/// between adjacent angles (one interval pairing the only knot with itself when there is one).
#[derive(Debug, Clone, PartialEq, Default)]
struct Table {
    /// Mean angles [rad], strictly increasing.
    angles: Vec<f64>,
    intervals: Vec<Interval>,
}

/// Relative difference [-] below which two poles of the same input are one: their elements
/// share states. Poles that the identification shares across angles come back from the
/// mechanical parameters with rounding, amplified where r1 + r2 cancels: up to 1.4e-7 for
/// the slowest pair of bb3t Θ/Θ (a1 = 1.7e-4). Sharing at 1e-6 changes a transfer function
/// by about that, relative (δH/H ≈ δa1/a1 at a light resonance), far below any fit error.
const SHARED_POLE_TOLERANCE: f64 = 1e-6;

/// The states created for one force row's terms, contiguous from `start`:
/// `[first-order x | second-order x1 | second-order x2]`, the pairs whose x2 is weighted
/// in some knot first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Block {
    start: usize,
    /// Number of first-order states.
    first: usize,
    /// Number of second-order state pairs.
    pairs: usize,
}

/// Structure-of-arrays states. An element's states x' = A x + bψ depend only on its input
/// and its poles, so elements of one input with the same poles (the same element at every
/// angle when the identification shares poles across angles, or two terms of one input)
/// share one set of states and differ only in their output weights. The states are laid
/// out in one [`Block`] per force row, so that each force's outputs are one pass over one
/// run of states (plus the few it shares with another force's terms).
#[derive(Debug, Clone, PartialEq, Default)]
struct Kernel {
    blocks: Vec<Block>,
    /// Per state: a0 [-] of a first-order state (s + a0), a0 at x1 and a1 at x2 of a
    /// second-order pair (s² + a1 s + a0).
    coefficient: Vec<f64>,
    /// Per state: its ψ column (< 5, padded to [`COLUMNS`]).
    input: Vec<u8>,
    /// Per force row: the run of states from the first to the last that its outputs weight
    /// in some knot (its block, and any state it shares with another force's terms).
    runs: [std::ops::Range<usize>; 3],
    /// [`RmBank::fastest_reduced_rate`], computed once (every integrator step asks for it).
    fastest_rate: f64,
}

/// The ψ columns padded to 8, so that a state's column indexes them with a mask
/// (`COLUMNS − 1`) and no bounds check.
const COLUMNS: usize = 8;

/// One element's view for [`Kernel::layout`]: force row, ψ column, realisation.
type Placed<'a> = (usize, usize, &'a Realisation);

impl Kernel {
    fn n_states(&self) -> usize {
        self.coefficient.len()
    }

    /// Lays out the states of `elements`, returning for each element the index of its
    /// first-order state or of x1 of its pair (x2 is its block's `pairs` further on), and
    /// that block's `pairs`; `None` for order 0. Elements of one input with the same
    /// denominator, within [`SHARED_POLE_TOLERANCE`], share states.
    fn layout(elements: &[Placed]) -> (Self, Vec<Option<(usize, usize)>>) {
        let same = |a: f64, b: f64| (a - b).abs() <= SHARED_POLE_TOLERANCE * a.abs().max(b.abs());
        // per force: distinct (input, a0) first-order states and (input, [a0, a1], x2 used) pairs
        let mut firsts: [Vec<(usize, f64)>; 3] = Default::default();
        let mut pairs: [Vec<(usize, [f64; 2], bool)>; 3] = Default::default();
        let mut slots = vec![None; elements.len()];
        for (i, &(force, input, r)) in elements.iter().enumerate() {
            slots[i] = match r.order {
                Order::Zero => None,
                Order::One => {
                    let found = (0..3).find_map(|f| {
                        firsts[f]
                            .iter()
                            .position(|s| s.0 == input && same(s.1, r.den[0]))
                            .map(|k| (f, k))
                    });
                    let slot = found.unwrap_or_else(|| {
                        firsts[force].push((input, r.den[0]));
                        (force, firsts[force].len() - 1)
                    });
                    Some((Order::One, slot))
                }
                Order::Two => {
                    let found = (0..3).find_map(|f| {
                        pairs[f]
                            .iter()
                            .position(|s| {
                                s.0 == input && same(s.1[0], r.den[0]) && same(s.1[1], r.den[1])
                            })
                            .map(|k| (f, k))
                    });
                    let (f, k) = found.unwrap_or_else(|| {
                        pairs[force].push((input, r.den, false));
                        (force, pairs[force].len() - 1)
                    });
                    pairs[f][k].2 |= r.c1 != 0.0;
                    Some((Order::Two, (f, k)))
                }
            };
        }
        let mut k = Kernel::default();
        let mut pair_position = [vec![], vec![], vec![]];
        for force in 0..3 {
            let (first, pairs) = (&firsts[force], &pairs[force]);
            let block = Block {
                start: k.n_states(),
                first: first.len(),
                pairs: pairs.len(),
            };
            // the pairs with a weighted x2 first: the force's run then ends with them
            let mut sorted: Vec<usize> = (0..pairs.len()).collect();
            sorted.sort_by_key(|&p| !pairs[p].2);
            pair_position[force] = vec![0; pairs.len()];
            for (position, &p) in sorted.iter().enumerate() {
                pair_position[force][p] = position;
            }
            k.coefficient.extend(first.iter().map(|s| s.1));
            k.coefficient.extend(sorted.iter().map(|&p| pairs[p].1[0]));
            k.coefficient.extend(sorted.iter().map(|&p| pairs[p].1[1]));
            k.input.extend(first.iter().map(|s| s.0 as u8));
            k.input
                .extend(sorted.iter().chain(&sorted).map(|&p| pairs[p].0 as u8));
            k.blocks.push(block);
            let first = first.iter().map(|s| s.1.abs());
            let second = pairs.iter().map(|s| s.1[1].abs().max(s.1[0].abs().sqrt()));
            k.fastest_rate = first.chain(second).fold(k.fastest_rate, f64::max);
        }
        let state = |(order, (f, index)): (Order, (usize, usize))| {
            let b = &k.blocks[f];
            match order {
                Order::One => (b.start + index, b.pairs),
                _ => (b.start + b.first + pair_position[f][index], b.pairs),
            }
        };
        let slots = slots.into_iter().map(|s| s.map(state)).collect();
        (k, slots)
    }

    /// State rates dx [1/s] = (V/B)(ψ − A x) at states `x`; `to_physical` = V/B [1/s]: the
    /// one-lane case of [`Self::rates_lanes`].
    #[inline(always)]
    fn rates(&self, to_physical: f64, inputs: &[f64; 5], x: &[f64], dx: &mut [f64]) {
        let (x, _) = x.as_chunks::<1>();
        let (dx, _) = dx.as_chunks_mut::<1>();
        self.rates_lanes(&[to_physical], &inputs.map(|i| [i]), x, dx);
    }

    /// The run of `rows` (every knot's row of one force) from the first to the last
    /// non-zero weight (empty if none).
    fn run<'a>(rows: impl Iterator<Item = &'a [f64]>) -> std::ops::Range<usize> {
        let (mut first, mut last) = (usize::MAX, 0);
        for row in rows {
            if let Some(j) = row.iter().position(|w| *w != 0.0) {
                first = first.min(j);
                last = last.max(row.iter().rposition(|w| *w != 0.0).unwrap_or(j) + 1);
            }
        }
        if first == usize::MAX {
            0..0
        } else {
            first..last
        }
    }
}

/// The paired sums Σ wᵢxᵢ of both lanes of `w` over equal-length slices, in two
/// independent partial sums per lane (even and odd i; one running sum would chain every
/// addition on the previous one).
#[inline(always)]
fn paired_dot(w: &[[f64; 2]], x: &[f64]) -> [f64; 2] {
    let (w2, x2) = (w.chunks_exact(2), x.chunks_exact(2));
    let mut tail = [0.0; 2];
    for (w, x) in w2.remainder().iter().zip(x2.remainder()) {
        tail = [tail[0] + w[0] * x, tail[1] + w[1] * x];
    }
    let (mut even, mut odd) = ([0.0; 2], [0.0; 2]);
    for (w, x) in w2.zip(x2) {
        even = [even[0] + w[0][0] * x[0], even[1] + w[0][1] * x[0]];
        odd = [odd[0] + w[1][0] * x[1], odd[1] + w[1][1] * x[1]];
    }
    [(even[0] + odd[0]) + tail[0], (even[1] + odd[1]) + tail[1]]
}

/// Interpolation bracket of `angle` [rad] in `angles` (strictly increasing): the interval
/// (its lower knot) and the weight t ∈ [0, 1] of its upper knot; held at the ends (t = 0 in
/// the first interval, t = 1 in the last). A NaN angle (a diverging state) takes the first
/// knot: no panic, the caller detects the divergence after the step.
#[inline(always)]
fn bracket(angles: &[f64], angle: f64) -> (usize, f64) {
    let n = angles.len();
    if n == 1 || angle.is_nan() || angle <= angles[0] {
        (0, 0.0)
    } else if angle >= angles[n - 1] {
        (n - 2, 1.0)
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
/// Scheduling blends outputs, not poles: a term's force is the linear interpolation in the
/// schedule angle of its knots' (tabulated angles') element outputs, all driven by the same
/// ψ. At a frozen angle the transfer function is therefore exactly the linear interpolation
/// of the knots' (as the tabulated derivatives are interpolated), the poles are the knots'
/// (stable whatever the fit), and the force is continuous in angle. Knots whose elements have
/// the same poles (the identification shares them across angles) share the states, so that
/// blending their outputs is interpolating their gains; knots with poles of their own keep
/// their own states. Interpolating the poles instead is stable element by element but not
/// for the section: identified elements can cancel each other with large gains at a knot,
/// and interpolated ones then do not.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RmBank {
    /// Air density ρ [kg/m³].
    air_density: f64,
    /// Deck chord B [m].
    chord: f64,
    /// Section length L [m].
    length: f64,
    /// The distinct angle tables of the terms: usually one, every term tabulated at the same
    /// angles, so one bracket serves every term.
    tables: Vec<Table>,
    /// Index in `tables` of each term's angles.
    term_table: Vec<usize>,
    elements: Vec<KnotElement>,
    kernel: Kernel,
}

impl RmBank {
    /// A bank with no elements (QSTC only).
    pub fn empty() -> Self {
        Self::default()
    }

    /// Bank of the terms of `params`: motion-induced terms if `self_excited`, turbulence
    /// terms if `buffeting`. `air_density` ρ [kg/m³], `chord` B \[m\], `length` L \[m\].
    pub fn new(
        params: &RmParameters,
        air_density: f64,
        chord: f64,
        length: f64,
        self_excited: bool,
        buffeting: bool,
    ) -> Result<Self, ParameterError> {
        params.validate()?;
        let mut bank = Self {
            air_density,
            chord,
            length,
            ..Self::default()
        };
        for term in &params.terms {
            let wanted = if term.input.is_turbulence() {
                buffeting
            } else {
                self_excited
            };
            if !wanted {
                continue;
            }
            let index = bank.term_table.len();
            let angles: Vec<f64> = term
                .angles
                .iter()
                .map(|a| a.angle_deg.to_radians())
                .collect();
            let table = bank
                .tables
                .iter()
                .position(|t| t.angles == angles)
                .unwrap_or_else(|| {
                    bank.tables.push(Table {
                        angles,
                        intervals: vec![],
                    });
                    bank.tables.len() - 1
                });
            bank.term_table.push(table);
            for (knot, at_angle) in term.angles.iter().enumerate() {
                for element in &at_angle.elements {
                    let mut realisation =
                        element
                            .realisation()
                            .map_err(|source| ParameterError::Element {
                                term: format!("{:?}/{:?}", term.force, term.input),
                                angle_deg: at_angle.angle_deg,
                                source,
                            })?;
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
        bank.build_kernel();
        Ok(bank)
    }

    /// Shared states ([`Kernel::layout`]), the knots' output rows from the catalogue, each
    /// force's runs of states and the tables' paired intervals.
    fn build_kernel(&mut self) {
        let placed: Vec<Placed> = self
            .elements
            .iter()
            .map(|e| (e.force, e.input, &e.realisation))
            .collect();
        let (mut k, slots) = Kernel::layout(&placed);
        let n = k.n_states();
        let blank = KnotOutputs {
            states: std::array::from_fn(|_| vec![0.0; n]),
            ..KnotOutputs::default()
        };
        let mut knots: Vec<Vec<KnotOutputs>> = self
            .tables
            .iter()
            .map(|t| vec![blank.clone(); t.angles.len()])
            .collect();
        for (e, slot) in self.elements.iter().zip(slots) {
            let knot = &mut knots[self.term_table[e.term]][e.knot];
            let (r, row) = (&e.realisation, &mut knot.states[e.force]);
            knot.direct[e.force][e.input] += r.direct_gain;
            knot.direct[e.force][RATE_COLUMN] += r.rate_gain; // zero on every input but θ (set in `new`)
            if let Some((j, pairs)) = slot {
                row[j] += r.c0();
                if r.order == Order::Two {
                    row[j + pairs] += r.c1;
                }
            }
        }
        k.runs = std::array::from_fn(|i| {
            Kernel::run(knots.iter().flatten().map(|knot| knot.states[i].as_slice()))
        });
        for (table, knots) in self.tables.iter_mut().zip(&knots) {
            let upper = &knots[knots.len().clamp(1, 2) - 1..];
            table.intervals = knots
                .iter()
                .zip(upper)
                .map(|(lower, upper)| Interval::pair(lower, upper, &k.runs))
                .collect();
        }
        self.kernel = k;
    }

    /// Number of auxiliary states.
    pub fn n_states(&self) -> usize {
        self.kernel.n_states()
    }

    /// No terms (QSTC only): no states and zero forces.
    pub fn is_empty(&self) -> bool {
        self.tables.is_empty()
    }

    /// Upper bound of the pole magnitudes [-] (reduced time) over every element: a0 for a
    /// first-order pole, max(a1, √a0) for s² + a1 s + a0 (the knots' poles are the bank's
    /// at every angle). Explicit integrators need |h λ| = h·bound·V/B inside their
    /// stability region.
    pub fn fastest_reduced_rate(&self) -> f64 {
        self.kernel.fastest_rate
    }

    /// Every element at `angle` \[rad\] as (force row, input column, realisation with its
    /// output gains scaled by the knot's weight): their transfer functions sum to the
    /// bank's at that angle.
    pub fn realisations(
        &self,
        angle: f64,
    ) -> impl Iterator<Item = (usize, usize, Realisation)> + '_ {
        let brackets: Vec<(usize, f64)> = self
            .tables
            .iter()
            .map(|t| bracket(&t.angles, angle))
            .collect();
        self.elements.iter().map(move |e| {
            let w = weight(brackets[self.term_table[e.term]], e.knot);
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

    #[inline(always)]
    fn dynamic_pressure_scale(&self, v: f64) -> [f64; 3] {
        let q = 0.5 * self.air_density * v * v * self.chord * self.length;
        [q, q, q * self.chord]
    }

    /// RM forces [N, N, N m] and state rates [1/s].
    /// `v` mean wind speed [m/s] (> 0), `slow_angle` schedule angle \[rad\]. The ψ' feed-through
    /// uses `inputs.rotation_rate` (d/dt, converted here to d/ds = (B/V) d/dt).
    #[inline(always)]
    pub fn forces(
        &self,
        v: f64,
        slow_angle: f64,
        inputs: &RmInputs,
        states: &[f64],
        rates: &mut [f64],
    ) -> [f64; 3] {
        let n = self.kernel.n_states();
        let (x, dx) = (&states[..n], &mut rates[..n]);
        self.kernel.rates(v / self.chord, &inputs.psi, x, dx);
        let f = self.outputs(self.chord / v, slow_angle, inputs, x);
        let q = self.dynamic_pressure_scale(v);
        [q[0] * f[0], q[1] * f[1], q[2] * f[2]]
    }

    /// Non-dimensional outputs Σ f of every force row: the two knots of each table's
    /// interval that the schedule weights, summed in one pass ([`Interval`]) and blended.
    /// `to_reduced` = B/V [s].
    #[inline(always)]
    fn outputs(&self, to_reduced: f64, slow_angle: f64, inputs: &RmInputs, x: &[f64]) -> [f64; 3] {
        let mut direct_inputs = [0.0; RATE_COLUMN + 1];
        direct_inputs[..RATE_COLUMN].copy_from_slice(&inputs.psi);
        direct_inputs[RATE_COLUMN] = to_reduced * inputs.rotation_rate;
        let mut f = [0.0; 3];
        for table in &self.tables {
            let (lower, t) = bracket(&table.angles, slow_angle);
            let interval = &table.intervals[lower];
            for (i, f) in f.iter_mut().enumerate() {
                let [direct_lower, direct_upper] = paired_dot(&interval.direct[i], &direct_inputs);
                let [at_lower, at_upper] =
                    paired_dot(&interval.states[i], &x[self.kernel.runs[i].clone()]);
                *f += (1.0 - t) * (direct_lower + at_lower) + t * (direct_upper + at_upper);
            }
        }
        f
    }

    /// States in steady state for constant inputs (x = −A⁻¹Bψ, independent of V and of the
    /// schedule angle: every state follows ψ alone).
    pub fn steady_states(&self, _v: f64, _slow_angle: f64, inputs: &RmInputs, states: &mut [f64]) {
        let k = &self.kernel;
        for b in &k.blocks {
            let psi = |j: usize| inputs.psi[k.input[j] as usize];
            #[allow(clippy::needless_range_loop)] // j indexes states, input and coefficient
            for j in b.start..b.start + b.first {
                states[j] = psi(j) / k.coefficient[j];
            }
            for j in b.start + b.first..b.start + b.first + b.pairs {
                states[j] = psi(j) / k.coefficient[j];
                states[j + b.pairs] = 0.0;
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

    pub(super) fn term(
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

    pub(super) fn one(k1: f64, r1: f64, r2: f64) -> Element {
        Element {
            order: Order::One,
            k1,
            r1,
            k2: 0.0,
            r2,
            m: 0.0,
        }
    }

    /// Every mechanical parameter × `factor`: same poles, transfer function × `factor`.
    pub(super) fn scaled(e: Element, factor: f64) -> Element {
        Element {
            k1: factor * e.k1,
            r1: factor * e.r1,
            k2: factor * e.k2,
            r2: factor * e.r2,
            m: factor * e.m,
            ..e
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
                    // the pair's poles k1/m and (r1 + r2)/m are the same at both knots, its
                    // gains 1.7× (a shared state pair with knot-dependent taps)
                    vec![
                        vec![one(0.3, 0.5, 1.0), two],
                        vec![one(0.6, 0.2, 1.4), scaled(two, 1.7)],
                    ],
                ),
                term(
                    ForceComponent::Theta,
                    InputComponent::W,
                    vec![vec![one(0.5, 0.0, 2.0)], vec![one(0.7, 0.0, 1.5)]],
                ),
            ],
        }
    }

    /// A knot (tabulated angle) keeps its own states for poles of its own and shares them
    /// where the poles are the same: Z/Θ has 2 first-order poles and one second-order pair
    /// common to both knots (1 + 1 + 2 states), Θ/W two first-order poles.
    #[test]
    fn switches_select_terms_and_states() {
        let p = params();
        assert_eq!(
            RmBank::new(&p, 1.2, 2.0, 1.0, true, true)
                .unwrap()
                .n_states(),
            6
        );
        assert_eq!(
            RmBank::new(&p, 1.2, 2.0, 1.0, true, false)
                .unwrap()
                .n_states(),
            4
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
    fn kernel_transfer(
        bank: &RmBank,
        angle: f64,
        force: usize,
        input: usize,
        omega: f64,
    ) -> nalgebra::Complex<f64> {
        use nalgebra::{Complex, DMatrix, DVector};
        let (n, chord) = (bank.n_states(), bank.chord);
        let q = bank.dynamic_pressure_scale(chord)[force];
        let eval = |x: &[f64], psi_value: f64, psi_rate: f64| {
            let mut inputs = RmInputs::default();
            inputs.psi[input] = psi_value;
            if input == InputComponent::Theta.index() {
                inputs.rotation_rate = psi_rate; // d/dt = d/ds at V = B
            }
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
                a[(i, j)] = (if i == j {
                    Complex::new(0.0, omega)
                } else {
                    Complex::default()
                }) - column[i];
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
                    assert!(
                        (h - expected).norm() < 1e-12 * (1.0 + expected.norm()),
                        "{deg}° {force}/{input} Ω {omega}: {h} vs {expected}"
                    );
                }
            }
        }
    }

    /// Terms of two force rows on one input with the same pole share its state: the state
    /// lives in the first force's block, the second force's run widens to reach it, and the
    /// right-hand side still realises the catalogue of both terms.
    #[test]
    fn forces_of_one_input_share_equal_poles() {
        let mut p = params();
        let mut lift = p.terms[1].clone();
        lift.force = ForceComponent::Z;
        for a in &mut lift.angles {
            for e in &mut a.elements {
                *e = scaled(*e, -0.5);
            }
        }
        p.terms.push(lift);
        let bank = RmBank::new(&p, 1.2, 2.0, 1.0, true, true).unwrap();
        assert_eq!(
            bank.n_states(),
            6,
            "Θ/W and Z/W share their two first-order states"
        );
        let (z, theta) = (bank.kernel.runs[1].clone(), bank.kernel.blocks[2]);
        assert!(
            z.end > theta.start,
            "the Z run {z:?} reaches the shared states of the Θ block {theta:?}"
        );
        for deg in [-2.0, 0.5] {
            let angle = f64::to_radians(deg);
            for omega in [0.2, 1.0, 5.0] {
                let expected: nalgebra::Complex<f64> = bank
                    .realisations(angle)
                    .filter(|(f, i, _)| (*f, *i) == (1, 4))
                    .map(|(_, _, r)| r.transfer(omega))
                    .sum();
                let h = kernel_transfer(&bank, angle, 1, 4, omega);
                assert!(
                    (h - expected).norm() < 1e-12 * (1.0 + expected.norm()),
                    "{deg}° Ω {omega}: {h} vs {expected}"
                );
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
            rotation_rate: 0.0,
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
        let rates = bank
            .tables
            .iter()
            .flat_map(|t| &t.intervals)
            .flat_map(|i| i.direct.iter().map(|d| d[RATE_COLUMN]));
        assert!(rates.flatten().any(|d1| d1 != 0.0));
    }
}
