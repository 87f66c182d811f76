//! The batched section engine: one RK4 step of N bb3t sections (each in its own gusts),
//! QSTC-only and full model, N = 1, 64, 1024, 4096, on 1 thread and on 2 (the calling thread
//! and one worker of the batch's pool) at N = 1024 and 4096. Each
//! benchmark advances by exactly one RK4 step per section, so time / N is the cost of a
//! section-step; `scripts/bench-deck` prints it with the NumPy peer's. A batch that
//! diverges (QSTC-only flutters at 13.3 m/s) restarts from its initial snapshot.
//! `batch_qstc_only_avx2` is QSTC-only with the lane kernel of `aerodeck::fmi2::lane_kernel`
//! (AVX2 when the CPU has it; not run otherwise), timed in the same run as the baseline
//! kernel's `batch_qstc_only`. The full model advances one section at a time (no lanes): its
//! kernel does not matter.

use aerodeck::batch::{LaneKernel, SectionBatch};
use aerodeck::cases;
use aerodeck::section::build_model;
use aerodeck::simulation::{rk4_step, StepSettings};
use aerodeck::wind::WindSample;
use criterion::{criterion_group, criterion_main, Criterion};

fn batch_step(c: &mut Criterion) {
    let qstc_only = vec![
        "aero.rm.self_excited=false".to_string(),
        "aero.rm.buffeting=false".to_string(),
    ];
    let detected = aerodeck::fmi2::lane_kernel();
    let mut runs = vec![
        ("qstc_only", qstc_only.clone(), LaneKernel::Baseline),
        ("full_model", vec![], LaneKernel::Baseline),
    ];
    if let LaneKernel::Avx2(..) = detected {
        runs.insert(1, ("qstc_only_avx2", qstc_only, detected));
        runs.push(("full_model_avx2", vec![], detected));
    } else {
        eprintln!("no AVX2 on this CPU: batch_qstc_only_avx2 not run");
    }
    for (label, sets, kernel) in runs {
        let cfg = cases::get(cases::DEFAULT_CASE)
            .unwrap()
            .with_overrides(&sets)
            .unwrap();
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let v = cfg.wind.mean_speed;
        let span = rk4_step(&model, settings.max_step, v);
        for (n, threads) in [(1, 1), (64, 1), (1024, 1), (1024, 2), (4096, 1), (4096, 2)] {
            let winds: Vec<WindSample> = (0..n)
                .map(|i| WindSample {
                    mean_speed: v,
                    u: 0.5 * (i as f64).sin(),
                    w: 0.4 * (i as f64).cos(),
                })
                .collect();
            let offsets = vec![[0.0, 0.001, 0.001]; n];
            let mut batch =
                SectionBatch::new(model.clone(), settings, 0.0, &winds, true, &offsets).unwrap();
            batch.set_threads(threads);
            batch.set_lane_kernel(kernel);
            let start = batch.snapshot();
            let name = format!("batch_{label}/N={n}/threads={threads}");
            c.bench_function(&name, |b| {
                // QSTC-only flutters at this speed within ~15 s of model time: start again
                b.iter(|| {
                    if batch.advance_held(span, &winds).is_err() {
                        batch.restore(&start).unwrap();
                    }
                })
            });
        }
    }
}

criterion_group!(benches, batch_step);
criterion_main!(benches);
