//! The batch's two kernel builds timed in alternation, so both see the same load: per round
//! one advance of the baseline batch, then one of the AVX2 batch (a single RK4 step of each
//! of N bb3t sections in the gusts of `benches/batch.rs`), QSTC-only and the full model,
//! N = 1, 64 and 1024, one thread: `cargo run --release --example bench_kernels [ROUNDS]`
//! (default 2000). Prints per section-step [ns] the median and the minimum of each kernel
//! over the rounds, and the median of the rounds' ratios baseline / AVX2. Needs a CPU with
//! AVX2 (`aerodeck::fmi2::lane_kernel`).

#[path = "../benches/common/alternate.rs"]
mod alternate;
#[path = "../benches/common/deck.rs"]
mod deck;

use aerodeck::batch::LaneKernel;
use alternate::alternate;
use deck::{deck, MODELS};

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
            let decks = [LaneKernel::Baseline, avx2].map(|kernel| deck(sets, n, 1, kernel));
            let t = alternate(decks, rounds, (4096 / n).max(1));
            let ([m0, m1], [min0, min1]) = (t.median, t.min);
            println!(
                "{label:<11} N={n:<5} baseline median {m0:6.1} min {min0:6.1} | avx2 median {m1:6.1} min {min1:6.1} | baseline/avx2 median {:.2}x, of minima {:.2}x",
                t.ratio,
                min0 / min1
            );
        }
    }
}
