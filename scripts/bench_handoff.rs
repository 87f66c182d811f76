//! The cost of one hand-off of the batch's worker pool (`src/batch/pool.rs`) against
//! `std::thread::scope` spawning a thread per advance, 2 threads, the calling one doing the
//! first of 2 equal chunks: `cargo run --release --example bench_handoff [WORK]`. WORK
//! (default 0: empty chunks, the pure hand-off) is the repetitions of a 64-value loop per
//! chunk (100 ≈ 47 µs on the 2-core host). The pool is the batch's own
//! (`aerodeck::batch::pool::Pool::run`, one worker). Prints the median per call [µs] of 10 runs of
//! 2000 calls, and of 500 calls each after a pause of 0.2 ms and of 5 ms (a master's own
//! work between two steps; after 5 ms the worker has gone to sleep).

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
    // a master's own work between two steps: 0.2 ms (the worker kept awake,
    // `batch::pool::KEEP_AWAKE`) and 5 ms (it has gone to sleep)
    let mut after = |pause_us: u64| {
        let mut t: Vec<f64> = (0..500)
            .map(|_| {
                std::thread::sleep(std::time::Duration::from_micros(pause_us));
                let clock = Instant::now();
                pool.run(vec![&mut a, &mut b], |_, v| work(reps, v));
                clock.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let (short, long) = (after(200), after(5000));
    println!(
        "WORK {reps}: 1 thread {one:.2} µs, 2 threads by std::thread::scope {scoped:.2} µs, \
         by the pool {pooled:.2} µs per call; by the pool after a pause of 0.2 ms {short:.2} µs, \
         of 5 ms {long:.2} µs"
    );
}
