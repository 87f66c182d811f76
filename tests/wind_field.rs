//! The coherent wind field along a span (src/wind/field.rs) against its targets: point
//! spectra and Davenport coherence, on the IABSE 2a deck nodes and on other layouts.
//!
//! Estimator and band. Over exactly one period M·dt of the record, the FFT of point j's
//! series at line k is X_jk = (M/2) c_jk, so ĉ_jk = 2X_jk/(M a_k), a_k = √(2S(f_k)Δf),
//! is Σ_m L_jm(f_k) e^{iφ_mk}, with independent uniform phases per line. Then, for
//! unit-normalised Cholesky rows (Σ_m L_jm² = 1, γ = Σ_m L_im L_jm):
//! - E|ĉ_j|² = 1, Var|ĉ_j|² = 1 − Σ_m L_jm⁴ ≤ 1;
//! - E Re(ĉ_i ĉ_j*) = γ_ij(f_k), Var = ½(1 + γ² − 2Σ_m L_im² L_jm²) ≤ ½(1 + γ²).
//!
//! Averages over n lines of a band are sums of independent terms (the phases of different
//! lines are independent), so their standard errors are at most 1/√n and √((1 + γ̄²)/(2n)).
//! Every band must fall within 4.5 of these bounds (two-sided Gaussian tail 7e-6 per check;
//! a few hundred checks here).

use aerodeck::config::TurbulenceConfig;
use aerodeck::wind::field::{coherence, generate, Decay, FieldSpec};
use aerodeck::wind::turbulence;
use rustfft::{num_complex::Complex, FftPlanner};

const Z: f64 = 4.5;
const BAND: usize = 64;

fn turbulence(seed: u64, max_frequency: f64) -> TurbulenceConfig {
    TurbulenceConfig {
        intensity_u: 0.10,
        intensity_w: 0.05,
        length_scale_u: 200.0,
        length_scale_w: 20.0,
        seed,
        max_frequency: Some(max_frequency),
        frequency_lines: 1,
    }
}

/// The 71 deck nodes (x, z) of the IABSE 2a bridge (data/iabse-2a/nodes.csv).
fn iabse_nodes() -> Vec<[f64; 2]> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/iabse-2a/nodes.csv"
    ))
    .unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            [c[1], c[3]]
        })
        .collect()
}

fn spec(points: Vec<[f64; 2]>, seed: u64, max_frequency: f64) -> FieldSpec {
    FieldSpec {
        turbulence: turbulence(seed, max_frequency),
        decay_u: Decay {
            span: 10.0,
            vertical: 10.0,
        },
        decay_w: Decay {
            span: 6.5,
            vertical: 3.0,
        },
        points,
    }
}

/// Normalised line coefficients ĉ[line] of one series over its first full period.
fn normalised_lines(
    x: &[f64],
    fft_len: usize,
    lines: usize,
    amplitude: impl Fn(usize) -> f64,
) -> Vec<Complex<f64>> {
    let mut buf: Vec<Complex<f64>> = x[..fft_len].iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new()
        .plan_fft_forward(fft_len)
        .process(&mut buf);
    (1..=lines)
        .map(|k| buf[k] * (2.0 / (fft_len as f64 * amplitude(k))))
        .collect()
}

/// Check point spectra and coherence of both components in bands of `BAND` lines for the
/// pairs `pairs`; returns the number of checks.
fn check_field(spec: &FieldSpec, v: f64, dt: f64, pairs: &[(usize, usize)]) -> usize {
    let t = &spec.turbulence;
    // duration = one FFT period exactly (4096 steps)
    let duration = 4096.0 * dt;
    let field = generate(spec, v, duration, dt).unwrap();
    let g = field.grid;
    assert_eq!(g.fft_len, g.intervals, "one full period");
    let mut checks = 0;
    for (component, series, decay) in [(0, &field.u, spec.decay_u), (1, &field.w, spec.decay_w)] {
        let s = |f: f64| {
            if component == 0 {
                turbulence::von_karman_u(f, t.intensity_u * v, t.length_scale_u, v)
            } else {
                turbulence::von_karman_w(f, t.intensity_w * v, t.length_scale_w, v)
            }
        };
        let amp = |k: usize| (2.0 * s(k as f64 * g.df) * g.df).sqrt();
        let c: Vec<Vec<Complex<f64>>> = series
            .iter()
            .map(|x| normalised_lines(x, g.fft_len, g.lines, amp))
            .collect();
        for band in 0..g.lines / BAND {
            let ks = band * BAND..(band + 1) * BAND;
            let n = BAND as f64;
            for (j, cj) in c.iter().enumerate() {
                let p: f64 = ks.clone().map(|k| cj[k].norm_sqr()).sum::<f64>() / n;
                assert!(
                    (p - 1.0).abs() < Z / n.sqrt(),
                    "component {component} point {j} band {band}: S/S_target = {p}"
                );
                checks += 1;
            }
            for &(i, j) in pairs {
                let est: f64 = ks
                    .clone()
                    .map(|k| (c[i][k] * c[j][k].conj()).re)
                    .sum::<f64>()
                    / n;
                let target: f64 = ks
                    .clone()
                    .map(|k| {
                        coherence(
                            decay,
                            spec.points[i],
                            spec.points[j],
                            (k + 1) as f64 * g.df,
                            v,
                        )
                    })
                    .sum::<f64>()
                    / n;
                let se = ((1.0 + target * target) / (2.0 * n)).sqrt();
                assert!(
                    (est - target).abs() < Z * se,
                    "component {component} pair ({i}, {j}) band {band} at V = {v} m/s: coherence {est:.4} vs {target:.4} (SE {se:.4})"
                );
                checks += 1;
            }
        }
    }
    checks
}

/// The IABSE 2a deck: adjacent nodes (24 m), midspan–quarter span (400 m), across the tower
/// links (0.1 m) and a side span against the main span, at the benchmark speeds and beyond.
#[test]
fn iabse_deck_spectra_and_coherence_within_their_bands() {
    let nodes = iabse_nodes();
    let pairs = [
        (35, 36),
        (35, 37),
        (35, 25),
        (14, 15),
        (20, 28),
        (5, 50),
        (0, 70),
    ];
    let mut checks = 0;
    for (v, seed) in [(15.0, 1), (45.0, 2), (60.0, 3)] {
        checks += check_field(&spec(nodes.clone(), seed, 1.0), v, 0.25, &pairs);
    }
    assert!(checks > 1000, "{checks}");
}

/// Other layouts and speeds the generator was not written for: three irregular points with
/// vertical offsets, a dense cluster (coherence near 1: the near-singular Cholesky), and a
/// light wind of 0.1 m/s.
#[test]
fn other_layouts_and_speeds_within_their_bands() {
    let irregular = vec![[0.0, 0.0], [7.0, 3.0], [150.0, -20.0]];
    check_field(
        &spec(irregular.clone(), 11, 2.0),
        30.0,
        0.2,
        &[(0, 1), (0, 2), (1, 2)],
    );
    let cluster: Vec<[f64; 2]> = (0..12).map(|i| [0.5 * i as f64, 0.0]).collect();
    check_field(
        &spec(cluster, 5, 1.0),
        25.0,
        0.25,
        &[(0, 1), (0, 11), (5, 6)],
    );
    check_field(&spec(irregular, 7, 0.05), 0.1, 5.0, &[(0, 1), (1, 2)]);
}

/// One point alone is exactly the single-point generator (same seed, same phases), and the
/// field is reproducible from its seed and changes with it.
#[test]
fn one_point_is_the_single_point_generator_and_seeds_reproduce() {
    let s = spec(vec![[3.0, 1.0]], 9, 2.0);
    let field = generate(&s, 30.0, 200.0, 0.1).unwrap();
    let single = turbulence::generate(&s.turbulence, 30.0, 200.0, 0.1).unwrap();
    assert_eq!(field.u[0], single.u);
    assert_eq!(field.w[0], single.w);
    let nodes: Vec<[f64; 2]> = iabse_nodes().into_iter().take(10).collect();
    let a = generate(&spec(nodes.clone(), 4, 1.0), 30.0, 100.0, 0.25).unwrap();
    let b = generate(&spec(nodes.clone(), 4, 1.0), 30.0, 100.0, 0.25).unwrap();
    let c = generate(&spec(nodes, 5, 1.0), 30.0, 100.0, 0.25).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.u[3], c.u[3]);
}

#[test]
fn bad_inputs_are_refused_with_a_message() {
    let ok = spec(vec![[0.0, 0.0], [10.0, 0.0]], 1, 1.0);
    let msg = |s: &FieldSpec, v: f64| generate(s, v, 100.0, 0.25).unwrap_err().to_string();
    assert!(msg(&ok, 0.0).contains("mean speed"));
    assert!(msg(
        &FieldSpec {
            points: vec![],
            ..ok.clone()
        },
        30.0
    )
    .contains("at least one point"));
    let nan_point = FieldSpec {
        points: vec![[0.0, f64::NAN]],
        ..ok.clone()
    };
    assert!(msg(&nan_point, 30.0).contains("not finite"));
    let negative = FieldSpec {
        decay_w: Decay {
            span: -1.0,
            vertical: 0.0,
        },
        ..ok.clone()
    };
    assert!(msg(&negative, 30.0).contains("coherence decay of w"));
}
