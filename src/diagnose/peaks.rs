//! Where each mode's resonance peak sits in a response: the start of the structural
//! frequency fit. With harmonic gusts a lightly damped mode rings at its in-wind frequency
//! (start transient, response to the gusts' sidebands) and the time-domain training
//! residual is a rapidly oscillating function of that frequency: a fit started a few
//! percent off stays there. The measured and simulated peaks tell how far the mode is off:
//! the in-wind stiffness is the structural one plus the aerodynamic one, so
//! f_s,new² = f_s² + f_peak,measured² − f_peak,simulated².

use super::blocks::Band;
use super::spectral::Spectrum;

/// Peak frequency [Hz] of the Hann-windowed power of `x` (sample interval `dt` [s]) in
/// `band`, leaving out the bins `lines` marks (deterministic forcing, whose response sits
/// at the forcing frequency whatever the mode does); refined between bins by a parabola
/// through the log powers of the peak bin and its neighbours (exact for a Gaussian peak,
/// the Hann window's main lobe to a few % of a bin). None when the band has fewer than
/// three usable bins.
pub fn mode_peak(x: &[f64], dt: f64, band: &Band, lines: &[bool]) -> Option<f64> {
    let n = x.len();
    let w: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, v)| v * 0.5 * (1.0 - (std::f64::consts::TAU * k as f64 / n as f64).cos()))
        .collect();
    let s = Spectrum::of(&w, dt);
    let range = s.band(band.f_lo_hz, band.f_hi_hz);
    let free = |k: usize| !lines.get(k).copied().unwrap_or(false);
    let k = range
        .clone()
        .filter(|k| free(*k))
        .max_by(|a, b| s.bins[*a].norm_sqr().total_cmp(&s.bins[*b].norm_sqr()))?;
    if k <= range.start || k + 1 >= range.end || !free(k - 1) || !free(k + 1) {
        return Some(s.freq(k));
    }
    let l = |j: usize| s.bins[j].norm_sqr().max(f64::MIN_POSITIVE).ln();
    let (a, b, c) = (l(k - 1), l(k), l(k + 1));
    let den = a - 2.0 * b + c;
    let shift = if den < 0.0 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Some(s.freq(k) + shift / (n as f64 * dt))
}

/// Start value of a structural frequency `f_s` [Hz] from the measured and simulated peaks
/// [Hz] of its mode (see the module doc); `f_s` when the shifted square is not positive.
pub fn shifted_frequency(f_s: f64, measured_peak: f64, simulated_peak: f64) -> f64 {
    let f2 = f_s * f_s + measured_peak * measured_peak - simulated_peak * simulated_peak;
    if f2 > 0.0 {
        f2.sqrt()
    } else {
        f_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A decaying ring at 2.137 Hz next to a stronger forced line at 1.75 Hz (left out as
    /// a line): the peak is found to well within a bin (0.01 Hz on 100 s).
    #[test]
    fn finds_a_ringing_mode_between_bins_beside_a_line() {
        let (n, dt) = (10_000, 0.01);
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (std::f64::consts::TAU * 2.137 * t).sin() * (-t / 60.0).exp()
                    + 5.0 * (std::f64::consts::TAU * 1.75 * t).sin()
            })
            .collect();
        let mut lines = vec![false; n];
        lines[170..=180].iter_mut().for_each(|l| *l = true);
        let band = Band {
            name: "mode-theta".into(),
            f_lo_hz: 1.6,
            f_hi_hz: 2.5,
            mode_frequency_hz: Some(2.08),
            dof: Some(2),
        };
        let f = mode_peak(&x, dt, &band, &lines).unwrap();
        assert!((f - 2.137).abs() < 0.003, "{f}");
        assert!((shifted_frequency(2.08, 2.15, 2.08) - 2.15).abs() < 1e-12);
    }
}
