//! The cost of one hand-off of the batch's worker pool (`src/batch/pool.rs`) against
//! `std::thread::scope` spawning a thread per advance, 2 threads, the calling one doing the
//! first of 2 equal chunks: `cargo run --release --example bench_handoff [WORK]`. WORK
//! (default 0: empty chunks, the pure hand-off) is the repetitions of a 64-value loop per
//! chunk (100 ≈ 47 µs on the 2-core host). The pool is the batch's own
//! (`aerodeck::batch::pool::Pool::run`, one worker). Prints the median per call [µs] of 10 runs of
//! 2000 calls.

use aerodeck::batch::pool::Pool;
use std::time::Instant;

fn work(n: usize, v: &mut [f64]) {
    for _ in 0..n {
        for x in v.iter_mut() {
            *x = (*x * 1.000_000_1).sin() + 0.1;
        }
    }
}

/// Median time per call of `f` [µs].
fn timed(mut f: impl FnMut()) -> f64 {
    let mut per: Vec<f64> = (0..10)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..2000 {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / 2000.0
        })
        .collect();
    per.sort_by(f64::total_cmp);
    per[per.len() / 2]
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("WORK: a whole number"))
        .unwrap_or(0);
    let mut a = vec![0.1; 64];
    let mut b = vec![0.2; 64];
    let one = timed(|| {
        work(reps, &mut a);
        work(reps, &mut b);
    });
    let scoped = timed(|| {
        std::thread::scope(|s| {
            s.spawn(|| work(reps, &mut b));
            work(reps, &mut a);
        })
    });
    let pool = Pool::new(1).expect("one worker");
    let pooled = timed(|| {
        pool.run(vec![&mut a, &mut b], |_, v| work(reps, v));
    });
    println!(
        "WORK {reps}: 1 thread {one:.2} µs, 2 threads by std::thread::scope {scoped:.2} µs, \
         by the pool {pooled:.2} µs per call"
    );
}
