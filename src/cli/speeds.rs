//! The `--speeds A:STEP:B` argument of `modal` and `flutter`, parsed by clap so that an
//! error names the flag.

/// Speeds A, A+STEP, …, ≤ B [m/s] of a range `A:STEP:B`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedRange(pub Vec<f64>);

/// At most this many speeds in a range: a sweep point costs an eigen-analysis, and a typo
/// such as `0:0.0001:100` would otherwise run for hours.
const MAX_SPEEDS: usize = 100_000;

impl std::str::FromStr for SpeedRange {
    type Err = String;

    fn from_str(spec: &str) -> Result<Self, String> {
        let bad = |why: &str| {
            format!("speed range `{spec}`: {why} (expected A:STEP:B in m/s, e.g. 0:0.5:20)")
        };
        let parts: Vec<f64> = spec
            .split(':')
            .map(|p| {
                p.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(&format!("`{p}` is not a number")))
            })
            .collect::<Result<_, _>>()?;
        let [a, step, b] = parts[..] else {
            return Err(bad("three fields needed"));
        };
        if !(a.is_finite() && b.is_finite() && step.is_finite()) || a < 0.0 || step <= 0.0 || b < a
        {
            return Err(bad("need 0 <= A <= B and STEP > 0"));
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        if n >= MAX_SPEEDS {
            return Err(bad(&format!("more than {MAX_SPEEDS} speeds")));
        }
        Ok(Self((0..=n).map(|k| a + k as f64 * step).collect()))
    }
}

#[cfg(test)]
mod tests {
    use super::SpeedRange;

    #[test]
    fn a_range_includes_both_ends_within_rounding() {
        let r: SpeedRange = "0.1:0.1:0.3".parse().unwrap();
        assert_eq!(r.0.len(), 3);
        assert!((r.0[2] - 0.3).abs() < 1e-12);
        assert_eq!("5:1:5".parse::<SpeedRange>().unwrap().0, vec![5.0]);
    }

    #[test]
    fn bad_ranges_say_why() {
        for (spec, why) in [
            ("1:2", "three fields"),
            ("1:x:2", "`x` is not a number"),
            ("-4:1:2", "0 <= A <= B"),
            ("4:1:2", "0 <= A <= B"),
            ("0:0:2", "STEP > 0"),
            ("0:1e-9:1", "more than 100000"),
        ] {
            let e = spec.parse::<SpeedRange>().unwrap_err();
            assert!(e.contains(spec) && e.contains(why), "{spec}: {e}");
        }
    }
}
