//! Two decks timed in alternation, so both see the same load (`scripts/bench_kernels.rs`,
//! `scripts/bench_threads.rs`): per round `reps` advances of the first, then of the second.

use super::deck::Deck;
use std::time::Instant;

/// Median and minimum per section-step [ns] of each deck, and the median of the rounds'
/// ratios first / second.
pub struct Alternation {
    pub median: [f64; 2],
    pub min: [f64; 2],
    pub ratio: f64,
}

pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `rounds` rounds of `reps` single-step advances of each of the two decks (of the same model,
/// winds and size), a deck that diverges restored to its start.
pub fn alternate(decks: [Deck; 2], rounds: usize, reps: usize) -> Alternation {
    let (winds, span) = (decks[0].winds.clone(), decks[0].span);
    let n = winds.len();
    let mut batches = decks.map(|d| d.batch);
    let start = batches[0].snapshot();
    let mut times = [Vec::new(), Vec::new()];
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
    let min = times
        .each_ref()
        .map(|t| t.iter().copied().fold(f64::INFINITY, f64::min));
    Alternation {
        median: times.each_mut().map(|t| median(t)),
        min,
        ratio: median(&mut ratios),
    }
}
