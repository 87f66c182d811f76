//! A branch-free arctangent of a ratio, the flow angle of every right-hand side: plain
//! arithmetic and selects (no libm call, no branch on the argument), so a loop of it over
//! sections vectorises and one section runs the same operations as a lane.
//!
//! Cephes' `atan` (S. L. Moshier): the argument reduced to |x| ≤ 0.66 by atan(x) = π/4 +
//! atan((x − 1)/(x + 1)) or π/2 + atan(−1/x), then x + x³ P(x²)/Q(x²), a (4, 5) rational
//! minimax form. Cephes quotes a peak relative error of 1.9e-16 over ±10 (IEEE); the unit
//! test below bounds it by 2 ulp against std's `atan`/`atan2` over the whole range.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// tan(3π/8): above it the argument is reduced by −1/x.
const TAN_3PI_8: f64 = 2.414_213_562_373_095;
/// Below it (times the denominator) no reduction.
const NO_REDUCTION: f64 = 0.66;
/// Cephes' low part of π/2 (the bits the f64 `FRAC_PI_2` drops, 6.123 233 995 736 766e-17)
/// per unit of `FRAC_PI_2`, rounded so that `FRAC_PI_2` and `FRAC_PI_4` times it give that
/// low part and its half exactly (unit-tested): the low part of an offset without a select.
const LOW_PER_OFFSET: f64 = 3.898_171_832_519_375_5e-17;
const P: [f64; 5] = [
    -0.875_060_860_003_190_4,
    -16.157_537_187_333_652,
    -75.008_557_923_147_05,
    -122.886_668_449_013_61,
    -64.850_219_049_420_25,
];
/// The denominator's coefficients after its leading 1.
const Q: [f64; 5] = [
    24.858_464_901_423_062,
    165.027_009_831_698_85,
    432.881_060_491_290_27,
    485.390_399_635_913_7,
    194.550_657_148_261_4,
];

/// atan(num/den) \[rad\] for den > 0 (the caller's condition: atan2(num, den) there), without
/// forming num/den before the reduction: one division for the reduced argument, one for
/// the rational form. NaN in num gives NaN; num = ±∞ gives ±π/2.
#[inline(always)]
pub fn atan_ratio(num: f64, den: f64) -> f64 {
    let a = num.abs();
    let big = a > TAN_3PI_8 * den;
    let mid = a > NO_REDUCTION * den;
    let n = select(big, -den, select(mid, a - den, a));
    let d = select(big, a, select(mid, a + den, den));
    let offset = select(big, FRAC_PI_2, select(mid, FRAC_PI_4, 0.0));
    let low = offset * LOW_PER_OFFSET;
    (offset + (reduced(n / d) + low)).copysign(num)
}

/// [`atan_ratio`] of `L` lanes, bit for bit: when no lane needs the reduction (every
/// |num| ≤ 0.66 den, flow angles within ±33°: any wind on a deck but the stillest), the
/// rational form alone (one division instead of two, no selects); else [`atan_ratio`] in
/// each lane.
#[inline(always)]
pub fn atan_ratio_lanes<const L: usize>(num: &[f64; L], den: &[f64; L]) -> [f64; L] {
    let a = num.map(f64::abs);
    // NaN lanes stay unreduced in atan_ratio too
    let some_reduced = a
        .iter()
        .zip(den)
        .fold(false, |any, (&a, &den)| any | (a > NO_REDUCTION * den));
    let mut angle = [0.0; L];
    if !some_reduced {
        // atan_ratio with offset and low part 0: (0 + (r + 0)) is r for r ≥ +0
        for ((angle, &a), (&num, &den)) in angle.iter_mut().zip(&a).zip(num.iter().zip(den)) {
            *angle = reduced(a / den).copysign(num);
        }
    } else {
        for (angle, (&num, &den)) in angle.iter_mut().zip(num.iter().zip(den)) {
            *angle = atan_ratio(num, den);
        }
    }
    angle
}

/// atan(x) \[rad\] for |x| ≤ 0.66 (the reduced argument): x + x³ P(x²)/Q(x²).
#[inline(always)]
fn reduced(x: f64) -> f64 {
    let z = x * x;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    x * (z * p / q) + x
}

/// atan(x) \[rad\], the same arithmetic ([`atan_ratio`] with den = 1).
#[inline]
pub fn atan(x: f64) -> f64 {
    atan_ratio(x, 1.0)
}

/// `if c { a } else { b }` on values, which LLVM emits as a select (a blend in a loop).
#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    if c {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bits of π/2 that the f64 `FRAC_PI_2` drops (Cephes' MOREBITS).
    const PI_2_LOW: f64 = 6.123_233_995_736_766e-17;

    /// Distance in units in the last place (of the reference) between two finite values.
    fn ulps(got: f64, want: f64) -> f64 {
        let ulp = (want.abs().max(f64::MIN_POSITIVE) * f64::EPSILON).max(f64::from_bits(1));
        (got - want).abs() / ulp
    }

    /// A deterministic log-uniform sweep of |x| over 1e-310 … 1e300 (denormals included),
    /// both signs, plus the reduction's breakpoints and their neighbours.
    fn arguments() -> Vec<f64> {
        let mut x: Vec<f64> = (0..200_000)
            .map(|k| 10f64.powf(-310.0 + 610.0 * (k as f64 + 0.5) / 200_000.0))
            .collect();
        for b in [NO_REDUCTION, TAN_3PI_8, 1.0, 0.5, 2.0] {
            let mut v = b;
            for _ in 0..8 {
                x.extend([v, f64::from_bits(v.to_bits() + 1)]);
                v = f64::from_bits(v.to_bits() - 1);
            }
        }
        let neg: Vec<f64> = x.iter().map(|v| -v).collect();
        x.extend(neg);
        x
    }

    /// The error bound the docs state: 2 ulp of std's atan (itself within 1 ulp of the
    /// exact value), ~4.4e-16 relative, a million times below any angle a table resolves.
    #[test]
    fn atan_within_two_ulp_of_std_and_special_values() {
        let worst = arguments()
            .into_iter()
            .map(|x| ulps(atan(x), x.atan()))
            .fold(0.0, f64::max);
        assert!(worst <= 2.0, "worst {worst} ulp");
        for x in [0.0, -0.0, f64::from_bits(1), -f64::from_bits(1), 1e-300] {
            assert_eq!(atan(x).to_bits(), x.to_bits(), "atan({x:e}) = x exactly");
        }
        assert_eq!(atan(f64::INFINITY), FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
        assert_eq!(FRAC_PI_2 * LOW_PER_OFFSET, PI_2_LOW);
        assert_eq!(FRAC_PI_4 * LOW_PER_OFFSET, 0.5 * PI_2_LOW);
    }

    /// The ratio form against atan2 for den > 0 over a grid of magnitudes of both.
    #[test]
    fn atan_ratio_within_two_ulp_of_atan2() {
        let mags: Vec<f64> = (0..600)
            .map(|k| 10f64.powf(-150.0 + 300.0 * k as f64 / 599.0))
            .collect();
        let mut worst: f64 = 0.0;
        for &den in mags.iter().step_by(7) {
            for &num in &mags {
                for n in [num, -num] {
                    worst = worst.max(ulps(atan_ratio(n, den), n.atan2(den)));
                }
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        assert_eq!(atan_ratio(f64::INFINITY, 3.0), FRAC_PI_2);
        assert_eq!(atan_ratio(-0.0, 3.0).to_bits(), (-0.0f64).to_bits());
        assert!(atan_ratio(f64::NAN, 1.0).is_nan());
    }

    /// The lanes give `atan_ratio` bit for bit, through the unreduced form (every lane
    /// within |num| ≤ 0.66 den: ratios to the bound and one ulp past it, ±0, denormals,
    /// NaN) and through the full one (one lane past the bound, ±∞).
    #[test]
    fn lanes_give_atan_ratio_bit_for_bit() {
        let bound = NO_REDUCTION;
        let mut ratios: Vec<f64> = (0..=20_000)
            .map(|k| bound * (k as f64 / 10_000.0 - 1.0))
            .collect();
        ratios.extend([
            0.0,
            -0.0,
            1e-310,
            -1e-310,
            bound.next_up(),
            -bound.next_up(),
        ]);
        ratios.extend([f64::NAN, 1.0, -5.0, 1e300]);
        let mut checked = [0_usize; 2];
        for den in [1e-3, 0.7, 1.0, 13.3, 2e5] {
            let num: Vec<f64> = ratios.iter().map(|r| r * den).collect();
            for lanes in num.chunks_exact(4) {
                let lanes: &[f64; 4] = lanes.try_into().unwrap();
                let got = atan_ratio_lanes(lanes, &[den; 4]);
                let unreduced = !lanes.iter().any(|n| n.abs() > bound * den);
                checked[usize::from(unreduced)] += 1;
                for (g, &n) in got.iter().zip(lanes) {
                    let want = atan_ratio(n, den);
                    assert_eq!(g.to_bits(), want.to_bits(), "atan({n:e} / {den:e})");
                }
            }
        }
        assert!(
            checked.iter().all(|&c| c > 0),
            "both forms exercised: {checked:?}"
        );
    }
}
