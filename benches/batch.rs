//! The batched section engine: one RK4 step of N bb3t sections (each in its own gusts),
//! QSTC-only and full model, N = 1, 64, 1024, 4096, on 1 thread and on 2 (the calling thread
//! and one worker of the batch's pool) at N = 1024 and 4096. Each
//! benchmark advances by exactly one RK4 step per section, so time / N is the cost of a
//! section-step; `scripts/bench-deck` prints it with the NumPy peer's. A batch that
//! diverges (QSTC-only flutters at 13.3 m/s) restarts from its initial snapshot.
//! `batch_qstc_only_avx2` and `batch_full_model_avx2` run the kernels of
//! `aerodeck::fmi2::lane_kernel` (the AVX2 builds when the CPU has AVX2; not run otherwise),
//! timed in the same run as the baseline kernels (the full model's sections advance one at a
//! time, on the AVX2 build of the one-section right-hand side).

#[path = "common/deck.rs"]
mod deck;

use aerodeck::batch::LaneKernel;
use criterion::{criterion_group, criterion_main, Criterion};
use deck::{deck, MODELS};

fn batch_step(c: &mut Criterion) {
    let detected = aerodeck::fmi2::lane_kernel();
    let mut runs: Vec<(String, &[&str], LaneKernel)> = Vec::new();
    for (label, sets) in MODELS {
        runs.push((label.to_string(), sets, LaneKernel::Baseline));
        if let LaneKernel::Avx2(..) = detected {
            runs.push((format!("{label}_avx2"), sets, detected));
        }
    }
    if let LaneKernel::Baseline = detected {
        eprintln!("no AVX2 on this CPU: the _avx2 benchmarks not run");
    }
    for (label, sets, kernel) in runs {
        for (n, threads) in [(1, 1), (64, 1), (1024, 1), (1024, 2), (4096, 1), (4096, 2)] {
            let deck::Deck {
                mut batch,
                winds,
                span,
            } = deck(sets, n, threads, kernel);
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
