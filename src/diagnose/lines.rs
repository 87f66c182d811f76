//! Evidence on line spectra (harmonic gusts): the response to a gust lives on a few lines,
//! where phase-randomised surrogates keep each bin's amplitude and so cannot test it.
//! These statistics compare the residual at a line with the fitted sensor-noise power at
//! that frequency ([`super::floor::NoiseModel`]); under the null "the residual is noise",
//! the residual's DFT at a bin is complex Gaussian with E|R|² = the noise bin power, so the
//! in-phase and quadrature parts are N(0, E/2) and the sum of m sideband powers over E is
//! Γ(m, 1). Valid with and without turbulence (turbulence only adds to the null's power
//! where the model has response, which makes these tests conservative there).
//!
//! - per excitation line and channel: amplitude error |Ŷ+R|/|Ŷ| − 1 (tested on the
//!   in-phase part of R) and phase error arg((Ŷ+R)/Ŷ) (tested on the quadrature part);
//! - per fast line: the residual power at f_fast ± f_slow, f_fast ± 2 f_slow over the noise
//!   power → the high-frequency response modulated at the slow gust frequency, the
//!   signature of `aoa-dependent-unsteady-forces`.

use super::floor::NoiseModel;
use super::signature::{two_sided_p, ChannelData, Evidence};
use super::Effect;

/// Line centres (bins) of the runs of `lines` (the wind's line mask), at the largest
/// simulated power of each run.
pub fn line_centres(lines: &[bool], wind_power: &[f64]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut k = 1;
    while k < lines.len() {
        if lines[k] {
            let start = k;
            while k < lines.len() && lines[k] {
                k += 1;
            }
            let c = (start..k)
                .max_by(|a, b| wind_power[*a].total_cmp(&wind_power[*b]))
                .expect("non-empty run");
            out.push(c);
        } else {
            k += 1;
        }
    }
    out
}

/// Upper tail P(X ≥ x) of Γ(m, 1), m ≥ 1 integer.
fn gamma_tail(m: usize, x: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    for j in 1..m {
        term *= x / j as f64;
        sum += term;
    }
    ((-x).exp() * sum).min(1.0)
}

#[allow(clippy::too_many_arguments)]
fn evidence(
    d: &ChannelData,
    effect: Option<Effect>,
    statistic: &'static str,
    meaning: &'static str,
    band: String,
    f: (f64, f64),
    value: (f64, &'static str),
    z: f64,
    p: f64,
) -> Evidence {
    Evidence {
        effect: effect.map(Effect::name),
        statistic,
        meaning,
        record: d.record_name.clone(),
        channel: d.channel.clone(),
        band,
        f_lo_hz: f.0,
        f_hi_hz: f.1,
        value: value.0,
        value_unit: value.1,
        z,
        p_value: p,
        surrogates: 0,
        surrogates_as_extreme: 0,
        alpha_per_test: 0.0,
        significant: false,
        gap_window_s: [d.t0, d.t0 + d.r.len() as f64 * d.r.dt],
        gap_energy_fraction_in_window: 1.0,
    }
}

/// Line statistics of channel `d` with its training-block noise model, the wind's line
/// centres `centres` and the low band's upper edge `f_slow_max` [Hz] (lines below it are
/// slow gusts). Significance is set later with the round's Bonferroni level.
pub fn line_tests(
    d: &ChannelData,
    noise: &NoiseModel,
    centres: &[usize],
    f_slow_max: f64,
) -> Vec<Evidence> {
    let n = d.r.len();
    let e = |k: usize| noise.bin_power(d.y.freq(k), n).max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for &k in centres {
        let (y, r) = (d.y.bins[k], d.r.bins[k]);
        // a line the model barely answers carries no ratio
        if y.norm_sqr() < 10.0 * e(k) {
            continue;
        }
        let unit = y / y.norm();
        let proj = r * unit.conj(); // in-phase (re) and quadrature (im) parts of R
        let sd = (e(k) / 2.0).sqrt();
        let f = d.y.freq(k);
        let band = format!("line-{f:.3}-Hz");
        let ratio = (y + r) / y;
        let z_a = proj.re / sd;
        out.push(evidence(
            d,
            None,
            "line-amplitude-error",
            "|Ŷ+R|/|Ŷ| − 1 at an excitation line: the measured response to the gust line is larger (> 0) or smaller than the simulated one (z: in-phase part of the residual over the noise at that frequency)",
            band.clone(),
            (f, f),
            (ratio.norm() - 1.0, "-"),
            z_a,
            two_sided_p(z_a),
        ));
        let z_p = proj.im / sd;
        out.push(evidence(
            d,
            None,
            "line-phase-error",
            "arg((Ŷ+R)/Ŷ) at an excitation line: the measured response to the gust line leads (> 0) or lags the simulated one (z: quadrature part of the residual over the noise)",
            band,
            (f, f),
            (ratio.arg().to_degrees(), "deg"),
            z_p,
            two_sided_p(z_p),
        ));
    }
    let slow: Vec<usize> = centres
        .iter()
        .copied()
        .filter(|k| d.y.freq(*k) < f_slow_max)
        .collect();
    let half = n.div_ceil(2);
    for &h in centres.iter().filter(|k| d.y.freq(**k) >= f_slow_max) {
        let mut bins = Vec::new();
        for &s in &slow {
            for m in [1, 2] {
                for b in [h + m * s, h.saturating_sub(m * s)] {
                    if b > 0 && b < half && !centres.contains(&b) && !bins.contains(&b) {
                        bins.push(b);
                    }
                }
            }
        }
        if bins.is_empty() || d.y.bins[h].norm_sqr() < 10.0 * e(h) {
            continue;
        }
        let x: f64 = bins.iter().map(|b| d.r.bins[*b].norm_sqr() / e(*b)).sum();
        let depth = bins
            .iter()
            .map(|b| d.r.bins[*b].norm_sqr())
            .sum::<f64>()
            .sqrt()
            / d.y.bins[h].norm();
        let m = bins.len();
        let p = gamma_tail(m, x);
        let f = d.y.freq(h);
        out.push(evidence(
            d,
            Some(Effect::AoaDependentUnsteadyForces),
            "envelope-sideband-power",
            "residual at the fast line ± 1 and 2 slow lines over the noise there: the high-frequency response is modulated at the slow gust frequency (value: modulation depth, residual sideband amplitude over the simulated fast-line amplitude; z: (Σ|R|²/E − m)/√m)",
            format!("sidebands-{f:.3}-Hz"),
            (f - 2.0 * f_slow_max, f + 2.0 * f_slow_max),
            (depth, "-"),
            (x - m as f64) / (m as f64).sqrt(),
            p,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::gamma_tail;

    #[test]
    fn gamma_tail_matches_exponential_and_erlang() {
        assert!((gamma_tail(1, 2.0) - (-2.0f64).exp()).abs() < 1e-15);
        // Erlang(2): e^{-x}(1 + x)
        assert!((gamma_tail(2, 3.0) - (-3.0f64).exp() * 4.0).abs() < 1e-15);
    }
}
