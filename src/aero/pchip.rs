//! Monotone piecewise-cubic Hermite interpolation (PCHIP, Fritsch–Carlson slopes) with
//! analytic derivatives. Outside the table the end slope is held (linear extrapolation) and
//! the caller is told, so runs can count excursions.
//!
//! [`PchipSet`] holds several curves on shared knots (C_D, C_L, C_M; the three B1 ratios):
//! one interval search serves them all, and each interval stores its cubics in Horner form
//! about its left knot, so a value costs three multiply–adds (and, in lanes, the three of
//! every curve at once). The two extrapolation lines
//! are stored as two more "intervals" (cubic and quadratic terms zero), so evaluation has no
//! branch on the side. Uniform knots (every static table of the datasets) are located by
//! one division instead of a binary search.

/// Value, slope and whether the abscissa was outside the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub value: f64,
    pub slope: f64,
    pub outside: bool,
}

/// Where an abscissa falls: the coefficient row (0 = left extrapolation, 1..n−1 = the
/// intervals, n = right extrapolation) and the offset from the row's anchor knot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Location {
    row: usize,
    offset: f64,
    /// The abscissa was outside the table (or NaN).
    pub outside: bool,
}

/// Most knots of a non-uniform table that [`PchipSet::values_lanes`] counts in lanes; above,
/// each lane is searched.
pub const COUNTED_KNOTS: usize = 32;

/// `N` PCHIP curves y_k(x) on the same strictly increasing knots.
#[derive(Debug, Clone, PartialEq)]
pub struct PchipSet<const N: usize> {
    knots: Vec<f64>,
    /// (first knot, 1/spacing) when the knots are uniform to round-off.
    uniform: Option<(f64, f64)>,
    /// The left extrapolation, the intervals and the right extrapolation, padded by copies
    /// of the last to a power of two.
    rows: Vec<Row>,
    /// Each row's anchor abscissa.
    anchors: Vec<f64>,
}

/// 2⁵²: a float in [0, 2⁵¹) plus it is rounded to an integer in the low mantissa bits.
const ROUND: f64 = 4_503_599_627_370_496.0;

/// Most curves of a [`PchipSet`]: a row holds each Horner coefficient of every curve as one
/// vector of 4 doubles (an AVX2 register), zero-padded.
pub const MAX_CURVES: usize = 4;

/// One row of a [`PchipSet`]: each curve's cubic about the row's anchor abscissa,
/// coefficient-major, so that [`PchipSet::values_lanes`] evaluates every curve of a lane
/// with whole-vector loads (aligned, 128 bytes: a row's address is a shift of its index).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
struct Row {
    /// Horner coefficients: y_k = c0[k] + d(c1[k] + d(c2[k] + d c3[k])), d = x − anchor,
    /// for curve k (zero past the set's curves).
    coef: [[f64; MAX_CURVES]; 4],
}

impl Row {
    /// The row of the cubics `cubic[k]` = [c0, c1, c2, c3] of the curves k.
    fn new<const N: usize>(cubic: [[f64; 4]; N]) -> Self {
        let mut coef = [[0.0; MAX_CURVES]; 4];
        for (k, c) in cubic.iter().enumerate() {
            for (j, &cj) in c.iter().enumerate() {
                coef[j][k] = cj;
            }
        }
        Self { coef }
    }

    /// Every curve's value at offset `d` from the anchor.
    #[inline(always)]
    fn curves_at(&self, d: f64) -> [f64; MAX_CURVES] {
        let [c0, c1, c2, c3] = &self.coef;
        let mut v = [0.0; MAX_CURVES];
        for k in 0..MAX_CURVES {
            v[k] = c0[k] + d * (c1[k] + d * (c2[k] + d * c3[k]));
        }
        v
    }

    /// [c0, c1, c2, c3] of curve `k`.
    #[inline(always)]
    fn cubic(&self, k: usize) -> [f64; 4] {
        self.coef.map(|c| c[k])
    }
}

impl<const N: usize> PchipSet<N> {
    /// Build from knots (strictly increasing, checked by the dataset layer) and the values
    /// of each curve.
    pub fn new(x: Vec<f64>, ys: [Vec<f64>; N]) -> Self {
        assert!(
            x.len() >= 2 && ys.iter().all(|y| y.len() == x.len()),
            "PCHIP needs matching knots and values, at least 2"
        );
        const {
            assert!(
                N <= MAX_CURVES,
                "a PCHIP set holds at most MAX_CURVES curves"
            )
        };
        let n = x.len();
        let slopes = ys.each_ref().map(|y| fritsch_carlson_slopes(&x, y));
        let mut rows = Vec::with_capacity(n + 1);
        let mut anchors = Vec::with_capacity(n + 1);
        anchors.push(x[0]);
        rows.push(Row::new::<N>(std::array::from_fn(|k| {
            [ys[k][0], slopes[k][0], 0.0, 0.0]
        })));
        for i in 0..n - 1 {
            let h = x[i + 1] - x[i];
            anchors.push(x[i]);
            rows.push(Row::new::<N>(std::array::from_fn(|k| {
                let (y0, y1, m0, m1) = (ys[k][i], ys[k][i + 1], slopes[k][i], slopes[k][i + 1]);
                let delta = (y1 - y0) / h;
                [
                    y0,
                    m0,
                    (3.0 * delta - 2.0 * m0 - m1) / h,
                    (m0 + m1 - 2.0 * delta) / (h * h),
                ]
            })));
        }
        anchors.push(x[n - 1]);
        rows.push(Row::new::<N>(std::array::from_fn(|k| {
            [ys[k][n - 1], slopes[k][n - 1], 0.0, 0.0]
        })));
        // a power of two of rows: a row index is masked into them, one instruction per lane
        let padded = rows.len().next_power_of_two();
        rows.resize(padded, rows[n]);
        anchors.resize(padded, x[n - 1]);
        let spacing = (x[n - 1] - x[0]) / (n - 1) as f64;
        let is_uniform = x
            .iter()
            .enumerate()
            .all(|(i, &xi)| (xi - (x[0] + i as f64 * spacing)).abs() <= 1e-9 * spacing);
        Self {
            uniform: is_uniform.then(|| (x[0], 1.0 / spacing)),
            knots: x,
            rows,
            anchors,
        }
    }

    /// Knots of the table.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Locate `x` once for every curve. A NaN lands outside (left row), no panic.
    #[inline]
    pub fn locate(&self, x: f64) -> Location {
        let n = self.knots.len();
        let (first, last) = (self.knots[0], self.knots[n - 1]);
        let outside = !(x >= first && x <= last);
        let row = if x.is_nan() || x < first {
            0
        } else if x >= last {
            n
        } else if let Some((x0, inv_h)) = self.uniform {
            // round-off may put x one interval off near a knot: the cubic is C¹ there; the
            // quotient is in [0, n − 1] here, so the plain (signed) conversion is exact
            (((x - x0) * inv_h) as i64 as usize).min(n - 2) + 1
        } else {
            self.knots.partition_point(|&k| k <= x)
        };
        Location {
            row,
            offset: x - self.anchors[row],
            outside,
        }
    }

    /// The values of every curve at `L` abscissae, `[curve][lane]`: [`Self::locate`] and
    /// [`Self::value_at`] per lane, branch-free so the lanes vectorise. The rows come from
    /// the selects of `locate`'s branches for uniform knots, else (up to [`COUNTED_KNOTS`]
    /// knots) from the count of knots at or below each abscissa, which is the search's
    /// `partition_point`. Each lane then evaluates every curve of its row at once, the
    /// row's coefficients loaded as whole vectors: fewer instructions than gathering each
    /// coefficient across the lanes (`scripts/callgrind-batch`: 960 against 1 005 per
    /// QSTC-only section-step, AVX2).
    #[inline(always)]
    pub fn values_lanes<const L: usize>(&self, x: &[f64; L]) -> [[f64; L]; N] {
        let located = match self.uniform {
            Some((x0, inv_h)) => self.uniform_rows(x0, inv_h, x),
            None if self.knots.len() <= COUNTED_KNOTS => self.counted_rows(x),
            None => x.map(|x| self.locate(x).row),
        };
        // rows ≤ n by construction; the mask lets the compiler drop the bounds checks
        let Some(last) = self.rows.len().checked_sub(1) else {
            return [[f64::NAN; L]; N];
        };
        // per lane, every curve at once: Horner on the row's coefficient vectors, the lanes
        // written out four at a time (a loop over lanes is vectorised across them instead,
        // gathering each coefficient), by a function (a closure, left as a call, would run
        // its baseline build: see `batch::kernel`)
        let mut per_lane = [[0.0; MAX_CURVES]; L];
        let (rows, anchors) = (&self.rows[..=last], &self.anchors[..=last]);
        let (quads, rest) = per_lane.as_chunks_mut::<4>();
        for (q, v) in quads.iter_mut().enumerate() {
            let l = 4 * q;
            *v = [
                lane_curves(rows, anchors, located[l], x[l]),
                lane_curves(rows, anchors, located[l + 1], x[l + 1]),
                lane_curves(rows, anchors, located[l + 2], x[l + 2]),
                lane_curves(rows, anchors, located[l + 3], x[l + 3]),
            ];
        }
        for (i, v) in rest.iter_mut().enumerate() {
            let l = 4 * quads.len() + i;
            *v = lane_curves(rows, anchors, located[l], x[l]);
        }
        let mut values = [[0.0; L]; N];
        for (k, values) in values.iter_mut().enumerate() {
            for (v, lane) in values.iter_mut().zip(&per_lane) {
                *v = lane[k];
            }
        }
        values
    }

    /// [`Self::locate`]'s rows of uniform knots from `x0` with 1/spacing `inv_h`: the interval
    /// clamped to the table, floored by float arithmetic (a saturating `as` conversion does
    /// not vectorise), then the selects for the lanes outside.
    #[inline(always)]
    fn uniform_rows<const L: usize>(&self, x0: f64, inv_h: f64, x: &[f64; L]) -> [usize; L] {
        let n = self.knots.len();
        let (first, last) = (self.knots[0], self.knots[n - 1]);
        let top = (n - 2) as f64;
        let mut rows = [0; L];
        for (row, &x) in rows.iter_mut().zip(x) {
            // in [0, n − 2], NaN to 0: locate's quotient for the lanes inside
            let q = ((x - x0) * inv_h).max(0.0).min(top);
            let rounded = q + ROUND;
            let floor = rounded.to_bits() - ROUND.to_bits() - u64::from(rounded - ROUND > q);
            let inside = floor as usize + 1;
            let r = if x >= last { n } else { inside };
            *row = if x >= first { r } else { 0 };
        }
        rows
    }

    /// The number of knots at or below each of `L` abscissae (0 for NaN): the row of
    /// strictly increasing knots, one compare per knot and lane.
    #[inline(always)]
    fn counted_rows<const L: usize>(&self, x: &[f64; L]) -> [usize; L] {
        // counted in floats, whose sums the compiler keeps in order: vectorised across the
        // lanes (an integer count was vectorised across the knots, then summed per lane)
        let mut count = [0.0; L];
        for &k in &self.knots {
            for (c, &x) in count.iter_mut().zip(x) {
                *c += if k <= x { 1.0 } else { 0.0 };
            }
        }
        // an integer below 2⁵¹ plus 2⁵² is itself in the low mantissa bits
        count.map(|c| ((c + ROUND).to_bits() - ROUND.to_bits()) as usize)
    }

    /// Value of curve `curve` at a located abscissa.
    #[inline]
    pub fn value_at(&self, at: &Location, curve: usize) -> f64 {
        let [c0, c1, c2, c3] = self.rows[at.row].cubic(curve);
        let d = at.offset;
        c0 + d * (c1 + d * (c2 + d * c3))
    }

    /// Value and slope of curve `curve` at `x`.
    pub fn sample(&self, x: f64, curve: usize) -> Sample {
        let at = self.locate(x);
        let [_, c1, c2, c3] = self.rows[at.row].cubic(curve);
        let d = at.offset;
        Sample {
            value: self.value_at(&at, curve),
            slope: c1 + d * (2.0 * c2 + 3.0 * d * c3),
            outside: at.outside,
        }
    }
}

/// A single PCHIP curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Pchip(PchipSet<1>);

impl Pchip {
    /// Build from knots (strictly increasing, checked by the dataset layer) and values.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Self {
        Self(PchipSet::new(x, [y]))
    }

    /// Knots of the table.
    pub fn knots(&self) -> &[f64] {
        self.0.knots()
    }

    /// Evaluate value and slope at `xq`.
    #[inline]
    pub fn sample(&self, xq: f64) -> Sample {
        self.0.sample(xq, 0)
    }
}

/// Every curve's value at `x` in row `row` of `rows`, anchored at `anchors` (both of the
/// same power-of-two length, which masks `row`).
#[inline(always)]
fn lane_curves(rows: &[Row], anchors: &[f64], row: usize, x: f64) -> [f64; MAX_CURVES] {
    let row = row & (rows.len() - 1);
    rows[row].curves_at(x - anchors[row])
}

/// Fritsch–Carlson knot slopes (weighted harmonic mean, zero at a local extremum) with
/// shape-preserving three-point end slopes.
fn fritsch_carlson_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let mut slope = vec![0.0; n];
    for i in 1..n - 1 {
        if delta[i - 1] * delta[i] > 0.0 {
            let w1 = 2.0 * h[i] + h[i - 1];
            let w2 = h[i] + 2.0 * h[i - 1];
            slope[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
        }
    }
    slope[0] = end_slope(h[0], h[1], delta[0], delta[1]);
    slope[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    slope
}

/// Three-point end slope, limited to keep the shape (Fritsch–Carlson / scipy's rule).
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if d.signum() != d0.signum() {
        0.0
    } else if d0.signum() != d1.signum() && d.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_knots_and_cubic_slope_is_consistent() {
        let p = Pchip::new(vec![0.0, 1.0, 2.5, 4.0], vec![0.0, 1.0, 1.5, 3.0]);
        for (x, y) in [(0.0, 0.0), (1.0, 1.0), (2.5, 1.5), (4.0, 3.0)] {
            assert!((p.sample(x).value - y).abs() < 1e-14);
        }
        // analytic slope equals a central difference of the value (truncation O(h²) ~ 1e-10)
        for &x in &[0.3, 1.7, 3.1] {
            let h = 1e-6;
            let fd = (p.sample(x + h).value - p.sample(x - h).value) / (2.0 * h);
            assert!((fd - p.sample(x).slope).abs() < 1e-7, "x={x}");
        }
    }

    /// The one-division location of uniform knots picks the same interval (or its neighbour
    /// at a knot, where the cubic is C¹) as the search: values agree to round-off.
    #[test]
    fn uniform_knots_locate_like_the_search() {
        let x: Vec<f64> = (0..41).map(|i| -0.1 + 0.005 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| (7.0 * v).sin() + 3.0 * v * v).collect();
        let fast = PchipSet::new(x.clone(), [y]);
        assert!(fast.uniform.is_some());
        let searched = PchipSet {
            uniform: None,
            ..fast.clone()
        };
        for k in 0..=1000 {
            let xq = -0.12 + 0.24 * k as f64 / 1000.0;
            let (a, b) = (fast.sample(xq, 0), searched.sample(xq, 0));
            assert!(
                (a.value - b.value).abs() < 1e-14 && (a.slope - b.slope).abs() < 1e-12,
                "x={xq}"
            );
            assert_eq!(a.outside, b.outside);
        }
        assert!(fast.locate(f64::NAN).outside);
    }

    /// Abscissae for the lane tests: a sweep past both ends of `knots`, every knot and its
    /// neighbours one ulp away, ±∞ and NaN.
    fn probes(knots: &[f64]) -> Vec<f64> {
        let (lo, hi) = (knots[0], knots[knots.len() - 1]);
        let mut x: Vec<f64> = (0..=997)
            .map(|k| lo - 0.3 + (hi - lo + 0.6) * k as f64 / 997.0)
            .collect();
        for &k in knots {
            x.extend([k.next_down(), k, k.next_up()]);
        }
        x.extend([f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -0.0, 0.0]);
        x
    }

    /// `values_lanes` gives `locate` and `value_at` bit for bit, every curve in every lane, on uniform
    /// knots (one division), on few non-uniform knots (counted) and on many (searched).
    #[test]
    fn lanes_locate_like_one_abscissa() {
        let uniform: Vec<f64> = (0..41)
            .map(|i| (-10.0 + 0.5 * i as f64).to_radians())
            .collect();
        let few = vec![
            0.0,
            3.0f64.to_radians(),
            5.0f64.to_radians(),
            6.0f64.to_radians(),
        ];
        let many: Vec<f64> = (0..=COUNTED_KNOTS).map(|i| (i * i) as f64 * 1e-3).collect();
        for (name, knots, is_uniform) in [
            ("uniform", uniform, true),
            ("few", few, false),
            ("many", many, false),
        ] {
            let y = |f: fn(f64) -> f64| knots.iter().map(|&v| f(v)).collect::<Vec<f64>>();
            let set = PchipSet::new(
                knots.clone(),
                [y(f64::sin), y(|v| v * v * v - v), y(f64::exp)],
            );
            assert_eq!(set.uniform.is_some(), is_uniform, "{name}");
            // the lanes mask row indices into the rows
            assert!(set.rows.len().is_power_of_two() && set.rows.len() > knots.len());
            assert_eq!(set.rows.len(), set.anchors.len());
            let x = probes(&knots);
            // whole quads of lanes, and quads plus a remainder
            lanes_agree::<4, 3>(name, &set, &x);
            lanes_agree::<6, 3>(name, &set, &x);
        }
    }

    /// `set.values_lanes` in `L` lanes against `locate` and `value_at`, each probe of `x` in
    /// every lane.
    fn lanes_agree<const L: usize, const N: usize>(name: &str, set: &PchipSet<N>, x: &[f64]) {
        for (c, chunk) in x.chunks(L).enumerate() {
            // each probe in every lane: rotate the chunk
            let mut lanes = [f64::NAN; L];
            lanes[..chunk.len()].copy_from_slice(chunk);
            for shift in 0..L {
                lanes.rotate_left(usize::from(shift > 0));
                let values = set.values_lanes(&lanes);
                for l in 0..L {
                    let one = set.locate(lanes[l]);
                    let at = format!("{name}: x = {:e} (chunk {c}, lane {l} of {L})", lanes[l]);
                    for (k, values) in values.iter().enumerate() {
                        let want = set.value_at(&one, k);
                        assert_eq!(values[l].to_bits(), want.to_bits(), "{at}, curve {k}");
                    }
                }
            }
        }
    }

    #[test]
    fn monotone_data_give_monotone_interpolant_and_linear_extrapolation() {
        let p = Pchip::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 0.1, 2.0, 2.05]);
        let mut last = f64::NEG_INFINITY;
        for k in 0..=300 {
            let v = p.sample(k as f64 * 0.01).value;
            assert!(v >= last - 1e-15);
            last = v;
        }
        let s = p.sample(4.0);
        assert!(s.outside);
        assert!((s.value - (2.05 + s.slope)).abs() < 1e-12);
    }
}
