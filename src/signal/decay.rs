//! Frequency and damping of a free decay x(t) = x₀ + A e^{−ξω_n t} cos(ω_d t + φ), the
//! logarithmic-decrement method generalised to a least-squares fit over all half-cycles
//! (e.g. Chopra, *Dynamics of Structures*, §2.2.4, for the single-cycle decrement).

/// Result of [`free_decay`].
#[derive(Debug, Clone, PartialEq)]
pub struct DecayFit {
    /// Damped natural frequency f_d = ω_d/2π \[Hz\], from the spacing of the extrema.
    pub frequency_hz: f64,
    /// Damping ratio ξ [-] (negative for a growing oscillation).
    pub damping_ratio: f64,
    /// The extrema used, alternating maxima and minima: (time \[s\], value [unit of x]),
    /// refined between samples by a parabola through the three samples around each.
    pub peaks: Vec<(f64, f64)>,
}

/// Fit a damped sinusoid to the free decay `x` sampled at times `t` \[s\].
///
/// Method: the half-cycles are delimited by the crossings of the record mean; in each the
/// extremum is located and refined by a parabola. Consecutive extrema give the
/// peak-to-peak amplitude of each half-cycle, (|x_j − x_{j+1}|)/2, which does not depend on
/// the offset x₀ and decays as e^{−σt}, σ = ξω_n; σ is the least-squares slope of its
/// logarithm against time. The half period T_d/2 is the least-squares slope of the extremum
/// times against their index. Then ω_d = 2π/T_d and ξ = σ/sqrt(σ² + ω_d²).
///
/// Intended for clean (simulated or filtered) records: noise that crosses the mean adds
/// spurious half-cycles. Returns None with fewer than four extrema or if `t` and `x`
/// differ in length.
pub fn free_decay(t: &[f64], x: &[f64]) -> Option<DecayFit> {
    if t.len() != x.len() || x.len() < 3 {
        return None;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let sign = |v: f64| v > mean;
    // Half-cycle boundaries: first sample of each run of one sign.
    let mut bounds = Vec::new();
    for i in 1..x.len() {
        if sign(x[i]) != sign(x[i - 1]) {
            bounds.push(i);
        }
    }
    let mut peaks = Vec::new();
    for pair in bounds.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let i = (a..b).max_by(|&i, &j| (x[i] - mean).abs().total_cmp(&(x[j] - mean).abs()))?;
        if i == 0 || i + 1 >= x.len() {
            continue;
        }
        peaks.push(parabola_vertex(
            (t[i - 1], x[i - 1]),
            (t[i], x[i]),
            (t[i + 1], x[i + 1]),
        ));
    }
    if peaks.len() < 4 {
        return None;
    }
    // Half period from the extremum times: t_j = t_0 + j·T_d/2.
    let index: Vec<f64> = (0..peaks.len()).map(|j| j as f64).collect();
    let times: Vec<f64> = peaks.iter().map(|p| p.0).collect();
    let half_period = slope(&index, &times);
    // Decay rate from the half-cycle amplitudes.
    let (mid, log_amp): (Vec<f64>, Vec<f64>) = peaks
        .windows(2)
        .map(|p| {
            (
                0.5 * (p[0].0 + p[1].0),
                (0.5 * (p[0].1 - p[1].1).abs()).ln(),
            )
        })
        .unzip();
    let sigma = -slope(&mid, &log_amp);
    let omega_d = std::f64::consts::PI / half_period;
    let damping_ratio = sigma / (sigma * sigma + omega_d * omega_d).sqrt();
    Some(DecayFit {
        frequency_hz: 0.5 / half_period,
        damping_ratio,
        peaks,
    })
}

/// Vertex of the parabola through three points (time, value).
fn parabola_vertex(p0: (f64, f64), p1: (f64, f64), p2: (f64, f64)) -> (f64, f64) {
    let (h0, h2) = (p0.0 - p1.0, p2.0 - p1.0);
    let (d0, d2) = (p0.1 - p1.1, p2.1 - p1.1);
    // y − y1 = b·h + c·h², through (h0, d0) and (h2, d2).
    let det = h0 * h2 * (h2 - h0);
    let c = (d2 * h0 - d0 * h2) / det;
    let b = (d0 * h2 * h2 - d2 * h0 * h0) / det;
    if c == 0.0 {
        return p1;
    }
    let h = -b / (2.0 * c);
    (p1.0 + h, p1.1 + b * h + c * h * h)
}

/// Least-squares slope of y against x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn decay(
        fn_hz: f64,
        xi: f64,
        fs: f64,
        duration: f64,
        offset: f64,
    ) -> (Vec<f64>, Vec<f64>, f64) {
        let wn = TAU * fn_hz;
        let wd = wn * (1.0 - xi * xi).sqrt();
        let t: Vec<f64> = (0..(duration * fs) as usize)
            .map(|i| i as f64 / fs)
            .collect();
        let x = t
            .iter()
            .map(|&t| offset + 0.05 * (-xi * wn * t).exp() * (wd * t + 0.7).cos())
            .collect();
        (t, x, wd / TAU)
    }

    #[test]
    fn recovers_frequency_and_damping_of_analytic_decay() {
        // ξ = 0.4 %, 1.3 Hz, 100 Hz sampling (≈ 77 samples per cycle), 60 s, static offset.
        let (xi, f) = (0.004, 1.3);
        let (t, x, fd) = decay(f, xi, 100.0, 60.0, 0.02);
        let fit = free_decay(&t, &x).unwrap();
        let ef = fit.frequency_hz / fd - 1.0;
        let ex = fit.damping_ratio / xi - 1.0;
        assert!(ef.abs() < 1e-3, "frequency error {ef}");
        assert!(ex.abs() < 1e-2, "damping error {ex}");
        assert!(fit.peaks.len() > 100);
    }

    #[test]
    fn growing_oscillation_gives_negative_damping() {
        let (t, x, fd) = decay(0.8, -0.01, 50.0, 30.0, 0.0);
        let fit = free_decay(&t, &x).unwrap();
        assert!(
            (fit.damping_ratio / -0.01 - 1.0).abs() < 1e-2,
            "{}",
            fit.damping_ratio
        );
        assert!((fit.frequency_hz / fd - 1.0).abs() < 1e-3);
    }

    #[test]
    fn too_short_or_mismatched_records_give_none() {
        let (t, x, _) = decay(1.0, 0.01, 100.0, 1.0, 0.0);
        assert!(free_decay(&t, &x).is_none());
        assert!(free_decay(&t[..10], &x).is_none());
    }
}
