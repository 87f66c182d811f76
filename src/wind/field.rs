//! Turbulence u, w at N points along a span with spanwise coherence: the spectral
//! representation of a multivariate process (Shinozuka & Deodatis, Appl. Mech. Rev. 44(4),
//! 1991; Deodatis, J. Eng. Mech. 122(8), 1996).
//!
//! At each line f_k of the [`SpectralGrid`] the cross-spectral matrix of one component is
//! S_ij(f) = S(f)·Coh_ij(f) (the same von Kármán point spectrum S at every point, mean speed
//! uniform), with Davenport's coherence on the cross-spectral amplitude
//! Coh_ij = exp(−f·√((C_x Δx)² + (C_z Δz)²)/V). Coh = L Lᵀ (Cholesky, real: the coherence
//! has no phase) and
//!
//! x_j(t) = Σ_k Σ_{m ≤ j} L_jm(f_k) √(2 S(f_k) Δf) cos(2π f_k t + φ_mk),
//!
//! with independent phases φ_mk uniform on [0, 2π): E[x_i x_j] spectra are S·(L Lᵀ)_ij =
//! S_ij. Point m draws its u phases from ChaCha stream 2m + 1 and its w phases from 2m + 2
//! (seeded by `TurbulenceConfig::seed`), so point 0 alone is exactly [`super::turbulence::generate`].
//! u and w are uncorrelated. Each point's series is one inverse FFT, as in the single-point
//! generator.

use super::turbulence::{von_karman_u, von_karman_w, SpectralGrid};
use super::TurbulenceConfig;
use super::WindError;
use crate::table::{Location, Table};
use nalgebra::{Cholesky, DMatrix};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::TAU;

/// Davenport's exponential coherence decay constants [-] of one component: spanwise
/// (along the deck axis, separation Δx) and vertical (separation Δz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// C along the span [-].
    pub span: f64,
    /// C in the vertical [-].
    pub vertical: f64,
}

/// The coherent field's inputs besides the point spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    /// Point spectra (intensities, length scales), seed and frequency grid.
    pub turbulence: TurbulenceConfig,
    /// Coherence decay of u.
    pub decay_u: Decay,
    /// Coherence decay of w.
    pub decay_w: Decay,
    /// Point positions (x along the span, z vertical) \[m\].
    pub points: Vec<[f64; 2]>,
}

/// The generated field: time and u, w per point.
#[derive(Debug, Clone, PartialEq)]
pub struct CoherentField {
    /// Sample times t_j = j·dt \[s\].
    pub time: Vec<f64>,
    /// `u[point][sample]` [m/s].
    pub u: Vec<Vec<f64>>,
    /// `w[point][sample]` [m/s].
    pub w: Vec<Vec<f64>>,
    /// The frequency grid used.
    pub grid: SpectralGrid,
}

/// The scaled separation √((C_x Δx)² + (C_z Δz)²) \[m\] of points `a`, `b` ((x, z) \[m\]):
/// Davenport's coherence is exp(−f·separation/V).
pub fn scaled_separation(decay: Decay, a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dz) = (decay.span * (a[0] - b[0]), decay.vertical * (a[1] - b[1]));
    dx.hypot(dz)
}

/// Davenport's coherence exp(−f √((C_x Δx)² + (C_z Δz)²)/V) [-] between points `a`, `b`
/// ((x, z) \[m\]) at frequency `f` \[Hz\] and mean speed `v` [m/s].
pub fn coherence(decay: Decay, a: [f64; 2], b: [f64; 2], f: f64, v: f64) -> f64 {
    (-f * scaled_separation(decay, a, b) / v).exp()
}

/// The coherence matrix at `f` [Hz] and its Cholesky factor. At low frequency the matrix
/// tends to all ones (rank one); when round-off makes it indefinite, a diagonal of
/// 1e-12·N, 1e-11·N, … is added (a relative change far below any sampling error).
fn cholesky_factor(
    decay: Decay,
    points: &[[f64; 2]],
    f: f64,
    v: f64,
) -> Result<DMatrix<f64>, WindError> {
    let n = points.len();
    let coh = DMatrix::from_fn(n, n, |i, j| coherence(decay, points[i], points[j], f, v));
    let mut jitter = 0.0;
    for _ in 0..8 {
        let m = &coh + DMatrix::identity(n, n) * jitter;
        if let Some(c) = Cholesky::new(m) {
            return Ok(c.l());
        }
        jitter = if jitter == 0.0 {
            1e-12 * n as f64
        } else {
            jitter * 10.0
        };
    }
    Err(WindError::Turbulence(format!(
        "the coherence matrix of {n} points at {f} Hz is not positive definite"
    )))
}

fn check(spec: &FieldSpec, mean_speed: f64) -> Result<(), WindError> {
    let bad = |m: String| Err(WindError::Turbulence(m));
    if !(mean_speed.is_finite() && mean_speed > 0.0) {
        return bad(format!("mean speed {mean_speed} m/s must be positive"));
    }
    if spec.points.is_empty() {
        return bad("the coherent field needs at least one point".into());
    }
    let t = &spec.turbulence;
    for (name, value) in [
        ("intensity_u", t.intensity_u),
        ("intensity_w", t.intensity_w),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return bad(format!("{name} = {value} must be non-negative"));
        }
    }
    for (name, value) in [
        ("length_scale_u", t.length_scale_u),
        ("length_scale_w", t.length_scale_w),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return bad(format!("{name} = {value} m must be positive"));
        }
    }
    for (name, d) in [("u", spec.decay_u), ("w", spec.decay_w)] {
        if !(d.span.is_finite() && d.span >= 0.0 && d.vertical.is_finite() && d.vertical >= 0.0) {
            return bad(format!("coherence decay of {name} must be non-negative"));
        }
    }
    if let Some(p) = spec
        .points
        .iter()
        .find(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return bad(format!("point ({}, {}) m is not finite", p[0], p[1]));
    }
    Ok(())
}

/// Fourier coefficients c[point][line] of one component: L(f_k)·(√(2SΔf) e^{iφ_mk}),
/// times `filter(f_k)` (1 for the wind itself).
fn coefficients(
    spec: &FieldSpec,
    grid: &SpectralGrid,
    mean_speed: f64,
    component: usize,
    filter: &dyn Fn(f64) -> f64,
) -> Result<Vec<Vec<Complex<f64>>>, WindError> {
    let t = &spec.turbulence;
    let v = mean_speed;
    let n = spec.points.len();
    let (decay, spectrum): (Decay, Box<dyn Fn(f64) -> f64>) = if component == 0 {
        let (s, l) = (t.intensity_u * v, t.length_scale_u);
        (spec.decay_u, Box::new(move |f| von_karman_u(f, s, l, v)))
    } else {
        let (s, l) = (t.intensity_w * v, t.length_scale_w);
        (spec.decay_w, Box::new(move |f| von_karman_w(f, s, l, v)))
    };
    let phases: Vec<Vec<f64>> = (0..n)
        .map(|m| {
            let mut rng = ChaCha8Rng::seed_from_u64(t.seed);
            rng.set_stream(2 * m as u64 + 1 + component as u64);
            (0..grid.lines).map(|_| TAU * rng.gen::<f64>()).collect()
        })
        .collect();
    let mut c = vec![vec![Complex::new(0.0, 0.0); grid.lines]; n];
    for (k, f) in grid.frequencies().enumerate() {
        let amplitude = (2.0 * spectrum(f) * grid.df).sqrt() * filter(f);
        if amplitude == 0.0 {
            continue;
        }
        let l = cholesky_factor(decay, &spec.points, f, v)?;
        let z: Vec<Complex<f64>> = (0..n)
            .map(|m| Complex::from_polar(amplitude, phases[m][k]))
            .collect();
        for (j, cj) in c.iter_mut().enumerate() {
            cj[k] = (0..=j).map(|m| z[m] * l[(j, m)]).sum();
        }
    }
    Ok(c)
}

/// Generate u, w at every point of `spec` over [0, duration] \[s\] at step `dt` \[s\] for the
/// uniform mean speed `mean_speed` [m/s].
pub fn generate(
    spec: &FieldSpec,
    mean_speed: f64,
    duration: f64,
    dt: f64,
) -> Result<CoherentField, WindError> {
    generate_filtered(spec, mean_speed, duration, dt, &|_| 1.0)
}

/// As [`generate`], each Fourier line scaled by the real, zero-phase `filter(f)` [-] (e.g. an
/// aerodynamic admittance on the force amplitude: the "effective" wind a quasi-steady force
/// model turns into the filtered buffeting force).
pub fn generate_filtered(
    spec: &FieldSpec,
    mean_speed: f64,
    duration: f64,
    dt: f64,
    filter: &dyn Fn(f64) -> f64,
) -> Result<CoherentField, WindError> {
    check(spec, mean_speed)?;
    let grid = SpectralGrid::new(&spec.turbulence, duration, dt)?;
    let ifft = FftPlanner::new().plan_fft_inverse(grid.fft_len);
    let mut series = |c: Vec<Complex<f64>>| -> Vec<f64> {
        let mut buf = vec![Complex::new(0.0, 0.0); grid.fft_len];
        buf[1..=c.len()].copy_from_slice(&c);
        // Unnormalised inverse FFT: Σ_k c_k e^{+2πi k j/M}; its real part is the cosine sum.
        ifft.process(&mut buf);
        (0..=grid.intervals)
            .map(|j| buf[j % grid.fft_len].re)
            .collect()
    };
    let cu = coefficients(spec, &grid, mean_speed, 0, filter)?;
    let cw = coefficients(spec, &grid, mean_speed, 1, filter)?;
    let u = cu.into_iter().map(&mut series).collect();
    let w = cw.into_iter().map(&mut series).collect();
    Ok(CoherentField {
        time: (0..=grid.intervals).map(|j| j as f64 * dt).collect(),
        u,
        w,
        grid,
    })
}

impl CoherentField {
    /// CSV text: `time,u_1,w_1,u_2,w_2,…` (points numbered from 1) [s, m/s], one row per
    /// sample: the file a co-simulation master reads, one column pair per section.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("time");
        for p in 1..=self.u.len() {
            out.push_str(&format!(",u_{p},w_{p}"));
        }
        out.push('\n');
        for (j, t) in self.time.iter().enumerate() {
            out.push_str(&format!("{t}"));
            for (u, w) in self.u.iter().zip(&self.w) {
                out.push_str(&format!(",{:e},{:e}", u[j], w[j]));
            }
            out.push('\n');
        }
        out
    }
}

/// A coherent field read back from the CSV of [`CoherentField::to_csv`].
#[derive(Debug, Clone, PartialEq)]
pub struct FieldRecord {
    /// Sample times \[s\], strictly increasing.
    pub time: Vec<f64>,
    /// `u[point][sample]` [m/s].
    pub u: Vec<Vec<f64>>,
    /// `w[point][sample]` [m/s].
    pub w: Vec<Vec<f64>>,
}

impl FieldRecord {
    /// Parse `time,u_1,w_1,…,u_N,w_N` text (`file` names it in errors) with `points` column
    /// pairs; errors name the file, line and column.
    pub fn parse(text: &str, file: &str, points: usize) -> Result<Self, WindError> {
        let table = Table::parse(text, file).map_err(WindError::Table)?;
        let column = |name: String| table.require(&name).map_err(WindError::Table);
        let time = table
            .numbers(column("time".into())?)
            .map_err(WindError::Table)?;
        if let Some(pair) = time.windows(2).position(|p| p[1] <= p[0]) {
            let row = &table.rows[pair + 1];
            return Err(WindError::NonMonotonicTime {
                at: Location::cell(file, row.line, "time"),
                time: time[pair + 1],
            });
        }
        let series = |c: &str| -> Result<Vec<Vec<f64>>, WindError> {
            (1..=points)
                .map(|p| {
                    let index = column(format!("{c}_{p}"))?;
                    table.numbers(index).map_err(WindError::Table)
                })
                .collect()
        };
        Ok(Self {
            u: series("u")?,
            w: series("w")?,
            time,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_csv_reads_back_what_to_csv_wrote() {
        let field = CoherentField {
            time: vec![0.0, 0.5, 1.0],
            u: vec![vec![1.0, -2.5e-3, 3.0], vec![0.25, 0.0, -1e10]],
            w: vec![vec![-1.0, 2.0, 1e-300], vec![4.0, 5.0, 6.0]],
            grid: SpectralGrid::new(&TurbulenceConfig::default(), 1.0, 0.5).unwrap(),
        };
        let read = FieldRecord::parse(&field.to_csv(), "f.csv", 2).unwrap();
        assert_eq!((read.time, read.u, read.w), (field.time, field.u, field.w));
    }

    #[test]
    fn field_csv_errors_name_the_column_and_line() {
        let missing = FieldRecord::parse("time,u_1,w_1\n0,1,2\n", "f.csv", 2).unwrap_err();
        assert!(missing.to_string().contains("`u_2`"), "{missing}");
        let bad = FieldRecord::parse("time,u_1,w_1\n0,1,2\n1,x,2\n", "f.csv", 1).unwrap_err();
        assert!(bad.to_string().starts_with("f.csv:3"), "{bad}");
        assert!(bad.to_string().contains("u_1"), "{bad}");
        let back = FieldRecord::parse("time,u_1,w_1\n0,1,2\n0,1,2\n", "f.csv", 1).unwrap_err();
        assert!(back.to_string().starts_with("f.csv:3"), "{back}");
    }
}
