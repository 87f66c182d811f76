//! Moments of a series and the fit between a measured and a simulated series.

/// Sample statistics of a series, in the units of the series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Arithmetic mean.
    pub mean: f64,
    /// Standard deviation with the unbiased (n − 1) normalisation; 0 for one sample.
    pub std: f64,
    pub min: f64,
    pub max: f64,
}

/// Mean, standard deviation, minimum and maximum of `x`; all NaN for an empty slice.
pub fn stats(x: &[f64]) -> Stats {
    if x.is_empty() {
        return Stats {
            mean: f64::NAN,
            std: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
        };
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    // Two-pass variance: exact for large offsets, unlike Σx² − n·mean².
    let ss: f64 = x.iter().map(|v| (v - mean) * (v - mean)).sum();
    let std = if x.len() > 1 {
        (ss / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let min = x.iter().copied().fold(f64::INFINITY, f64::min);
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Stats {
        mean,
        std,
        min,
        max,
    }
}

/// Normalised-RMSE fit [%] of `simulated` ŷ to `measured` y (Ljung, *System
/// Identification*, 2nd ed. 1999, and MATLAB's `compare`):
/// fit = 100·(1 − ‖y − ŷ‖ / ‖y − mean(y)‖). 100 % is a perfect match, 0 % is no better than
/// the mean of y, and it is negative when worse. NaN when y is constant.
///
/// # Panics
/// If the two series differ in length.
pub fn nrmse_fit_percent(measured: &[f64], simulated: &[f64]) -> f64 {
    assert_eq!(
        measured.len(),
        simulated.len(),
        "nrmse_fit_percent: series lengths differ"
    );
    let mean = measured.iter().sum::<f64>() / measured.len() as f64;
    let err: f64 = measured
        .iter()
        .zip(simulated)
        .map(|(y, s)| (y - s) * (y - s))
        .sum();
    let dev: f64 = measured.iter().map(|y| (y - mean) * (y - mean)).sum();
    if dev == 0.0 {
        return f64::NAN;
    }
    100.0 * (1.0 - (err / dev).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_a_known_series() {
        let s = stats(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!((s.mean, s.min, s.max), (2.5, 1.0, 4.0));
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!(stats(&[]).mean.is_nan());
        assert_eq!(stats(&[7.0]).std, 0.0);
    }

    #[test]
    fn ljung_fit_limits() {
        let y: Vec<f64> = (0..100).map(|i| (i as f64 * 0.1).sin()).collect();
        assert!((nrmse_fit_percent(&y, &y) - 100.0).abs() < 1e-12);
        let m = y.iter().sum::<f64>() / y.len() as f64;
        assert!(nrmse_fit_percent(&y, &vec![m; y.len()]).abs() < 1e-12);
        let half: Vec<f64> = y.iter().map(|v| m + 0.5 * (v - m)).collect();
        assert!((nrmse_fit_percent(&y, &half) - 50.0).abs() < 1e-9);
        assert!(nrmse_fit_percent(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
    }
}
