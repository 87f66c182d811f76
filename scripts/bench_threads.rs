//! The batch on one thread and on two timed in alternation, so both see the same load: per
//! round 65 536 / N advances of the one-thread batch, then as many of the two-thread batch
//! (each a single RK4 step of each of N bb3t sections in the gusts of `benches/batch.rs`;
//! back to back, so the worker's wake-up at a round's start is spread thin), the fastest kernel
//! this CPU runs (`aerodeck::fmi2::lane_kernel`), QSTC-only and the full model, N = 256, 1024
//! and 4096: `cargo run --release --example bench_threads [ROUNDS]` (default 100). Prints
//! per section-step [ns] the median and the minimum on each thread count over the rounds, and
//! the median of the rounds' ratios one thread / two threads (the speed-up). First it prints
//! the host's own ceiling for the speed-up: independent chains of multiplies, which keep a
//! core's floating-point multipliers busy and touch no memory, on one thread and on two.

#[path = "../benches/common/alternate.rs"]
mod alternate;
#[path = "../benches/common/deck.rs"]
mod deck;

use alternate::{alternate, median};
use deck::{deck, MODELS};
use std::time::Instant;

/// `rounds` × 16 independent chains of multiplies (8 SSE2 multiplies a round): no memory
/// traffic, no dependence that the core waits on (8 vectors outrun the multiplier's latency).
fn multiplies(rounds: usize) -> f64 {
    let mut chains = [1.0f64; 16];
    let m = std::hint::black_box(1.000_000_001f64);
    for _ in 0..rounds {
        for c in &mut chains {
            *c *= m;
        }
    }
    chains.iter().sum()
}

/// Median over 40 alternating pairs of (time on one thread) / (time of the same work on each
/// of two threads at once) × 2: the throughput two threads give over one.
fn multiply_ceiling() -> f64 {
    let run = |threads: usize| {
        let clock = Instant::now();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| std::hint::black_box(multiplies(std::hint::black_box(5_000_000))));
            }
        });
        clock.elapsed().as_secs_f64()
    };
    let mut ratios: Vec<f64> = (0..40).map(|_| 2.0 * run(1) / run(2)).collect();
    median(&mut ratios)
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(100, |a| a.parse().expect("ROUNDS: a count"));
    let kernel = aerodeck::fmi2::lane_kernel();
    println!(
        "per section-step [ns], {rounds} alternating rounds, {} kernel",
        kernel.name()
    );
    println!(
        "multiplies only (the host's ceiling): 2 threads {:.2}x the throughput of 1",
        multiply_ceiling()
    );
    for (label, sets) in MODELS {
        for n in [256, 1024, 4096] {
            let decks = [1, 2].map(|threads| deck(sets, n, threads, kernel));
            let t = alternate(decks, rounds, (65536 / n).max(1));
            let ([m1, m2], [min1, min2]) = (t.median, t.min);
            println!(
                "{label:<11} N={n:<5} 1 thread median {m1:6.1} min {min1:6.1} | 2 threads median {m2:6.1} min {min2:6.1} | speed-up median {:.2}x, of minima {:.2}x",
                t.ratio,
                min1 / min2
            );
        }
    }
}
