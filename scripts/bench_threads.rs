//! The batch on one thread and on two timed in alternation, so both see the same load: per
//! round one advance of the one-thread batch, then one of the two-thread batch (a single RK4
//! step of each of N bb3t sections in the gusts of `benches/batch.rs`), the fastest kernel
//! this CPU runs (`aerodeck::fmi2::lane_kernel`), QSTC-only and the full model, N = 256, 1024
//! and 4096: `cargo run --release --example bench_threads [ROUNDS]` (default 1000). Prints
//! per section-step [ns] the median and the minimum on each thread count over the rounds, and
//! the median of the rounds' ratios one thread / two threads (the speed-up).

#[path = "../benches/common/deck.rs"]
mod deck;

use deck::{deck, Deck, MODELS};
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(1000, |a| a.parse().expect("ROUNDS: a count"));
    let kernel = aerodeck::fmi2::lane_kernel();
    println!(
        "per section-step [ns], {rounds} alternating rounds, {} kernel",
        kernel.name()
    );
    for (label, sets) in MODELS {
        for n in [256, 1024, 4096] {
            let decks: Vec<Deck> = [1, 2].map(|threads| deck(sets, n, threads, kernel)).into();
            let (winds, span) = (decks[0].winds.clone(), decks[0].span);
            let mut batches: Vec<_> = decks.into_iter().map(|d| d.batch).collect();
            let start = batches[0].snapshot();
            let mut times = [Vec::new(), Vec::new()];
            let reps = (16384 / n).max(1);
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
            let (min1, min2) = (min(&times[0]), min(&times[1]));
            let [m1, m2] = times.each_mut().map(|t| median(t));
            println!(
                "{label:<11} N={n:<5} 1 thread median {m1:6.1} min {min1:6.1} | 2 threads median {m2:6.1} min {min2:6.1} | speed-up median {:.2}x, of minima {:.2}x",
                median(&mut ratios),
                min1 / min2
            );
        }
    }
}
