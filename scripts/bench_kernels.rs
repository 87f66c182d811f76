//! The batch's two kernel builds timed in alternation, so both see the same load: per round
//! one advance of the baseline batch, then one of the AVX2 batch (a single RK4 step of each
//! of N bb3t sections in the gusts of `benches/batch.rs`), QSTC-only and the full model,
//! N = 1, 64 and 1024, one thread: `cargo run --release --example bench_kernels [ROUNDS]`
//! (default 2000). Prints per section-step [ns] the median and the minimum of each kernel
//! over the rounds, and the median of the rounds' ratios baseline / AVX2. Needs a CPU with
//! AVX2 (`aerodeck::fmi2::lane_kernel`).

use aerodeck::batch::{LaneKernel, SectionBatch};
use aerodeck::cases;
use aerodeck::section::build_model;
use aerodeck::simulation::{rk4_step, StepSettings};
use aerodeck::wind::WindSample;
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(2000, |a| a.parse().expect("ROUNDS: a count"));
    let avx2 = aerodeck::fmi2::lane_kernel();
    if let LaneKernel::Baseline = avx2 {
        eprintln!("no AVX2 on this CPU: nothing to compare");
        return;
    }
    let qstc_only = vec![
        "aero.rm.self_excited=false".to_string(),
        "aero.rm.buffeting=false".to_string(),
    ];
    println!("per section-step [ns], {rounds} alternating rounds, one thread");
    for (label, sets) in [("qstc_only", qstc_only), ("full_model", vec![])] {
        let cfg = cases::get(cases::DEFAULT_CASE)
            .unwrap()
            .with_overrides(&sets)
            .unwrap();
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let v = cfg.wind.mean_speed;
        let span = rk4_step(&model, settings.max_step, v);
        for n in [1, 64, 1024] {
            let winds: Vec<WindSample> = (0..n)
                .map(|i| WindSample {
                    mean_speed: v,
                    u: 0.5 * (i as f64).sin(),
                    w: 0.4 * (i as f64).cos(),
                })
                .collect();
            let offsets = vec![[0.0, 0.001, 0.001]; n];
            let mut batches: Vec<SectionBatch> = [LaneKernel::Baseline, avx2]
                .into_iter()
                .map(|kernel| {
                    let mut b =
                        SectionBatch::new(model.clone(), settings, 0.0, &winds, true, &offsets)
                            .unwrap();
                    b.set_lane_kernel(kernel);
                    b
                })
                .collect();
            let start = batches[0].snapshot();
            let mut times = [Vec::new(), Vec::new()];
            let reps = (4096 / n).max(1);
            for _ in 0..rounds {
                for (b, t) in batches.iter_mut().zip(&mut times) {
                    let clock = Instant::now();
                    for _ in 0..reps {
                        // QSTC-only flutters at this speed within ~15 s of model time
                        if b.advance_held(span, &winds).is_err() {
                            b.restore(&start).unwrap();
                        }
                    }
                    t.push(clock.elapsed().as_secs_f64() * 1e9 / (reps * n) as f64);
                }
            }
            let mut ratios: Vec<f64> = times[0].iter().zip(&times[1]).map(|(a, b)| a / b).collect();
            let min = |t: &[f64]| t.iter().copied().fold(f64::INFINITY, f64::min);
            let (min0, min1) = (min(&times[0]), min(&times[1]));
            let [m0, m1] = times.each_mut().map(|t| median(t));
            println!(
                "{label:<11} N={n:<5} baseline median {m0:6.1} min {min0:6.1} | avx2 median {m1:6.1} min {min1:6.1} | baseline/avx2 median {:.2}x, of minima {:.2}x",
                median(&mut ratios),
                min0 / min1
            );
        }
    }
}
