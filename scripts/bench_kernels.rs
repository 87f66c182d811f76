//! The batch's two kernel builds timed in alternation, so both see the same load: per round
//! one advance of the baseline batch, then one of the AVX2 batch (a single RK4 step of each
//! of N bb3t sections in the gusts of `benches/batch.rs`), QSTC-only and the full model,
//! N = 1, 64 and 1024, one thread: `cargo run --release --example bench_kernels [ROUNDS]`
//! (default 2000). Prints per section-step [ns] the median and the minimum of each kernel
//! over the rounds, and the median of the rounds' ratios baseline / AVX2. Needs a CPU with
//! AVX2 (`aerodeck::fmi2::lane_kernel`).

#[path = "../benches/common/deck.rs"]
mod deck;

use aerodeck::batch::LaneKernel;
use deck::{deck, Deck, MODELS};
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
    println!("per section-step [ns], {rounds} alternating rounds, one thread");
    for (label, sets) in MODELS {
        for n in [1, 64, 1024] {
            let decks: Vec<Deck> = [LaneKernel::Baseline, avx2]
                .into_iter()
                .map(|kernel| deck(sets, n, 1, kernel))
                .collect();
            let (winds, span) = (decks[0].winds.clone(), decks[0].span);
            let mut batches: Vec<_> = decks.into_iter().map(|d| d.batch).collect();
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
