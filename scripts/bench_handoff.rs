//! The cost of one hand-off of the batch's worker pool (`src/batch/pool.rs`) against
//! `std::thread::scope` spawning a thread per advance, 2 threads, the calling one doing the
//! first of 2 equal chunks: `cargo run --release --example bench_handoff [WORK]`. WORK
//! (default 0: empty chunks, the pure hand-off) is the repetitions of a 64-value loop per
//! chunk (100 ≈ 47 µs on the 2-core host). The pool path is the pool's: rayon-core's
//! `in_place_scope` and `spawn_broadcast`, the chunk in a mutex slot, a done counter, the
//! caller spinning and yielding up to 100 µs. Prints the median per call [µs] of 10 runs of
//! 2000 calls.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

fn work(n: usize, v: &mut [f64]) {
    for _ in 0..n {
        for x in v.iter_mut() {
            *x = (*x * 1.000_000_1).sin() + 0.1;
        }
    }
}

fn wait_briefly(done: &AtomicUsize, n: usize) {
    let start = Instant::now();
    loop {
        for _ in 0..32 {
            if done.load(Ordering::Acquire) >= n {
                return;
            }
            std::hint::spin_loop();
        }
        if start.elapsed() > Duration::from_micros(100) {
            return;
        }
        std::thread::yield_now();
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

struct Done<'a>(&'a AtomicUsize);

impl Drop for Done<'_> {
    fn drop(&mut self) {
        self.0.fetch_add(1, Ordering::Release);
    }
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
    let pool = rayon_core::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("one worker");
    let pooled = timed(|| {
        let done = AtomicUsize::new(0);
        let slot = Mutex::new(Some(&mut b));
        pool.in_place_scope(|scope| {
            scope.spawn_broadcast(|_, _| {
                let _done = Done(&done);
                if let Some(b) = slot.lock().expect("slot").take() {
                    work(reps, b);
                }
            });
            work(reps, &mut a);
            wait_briefly(&done, 1);
        });
    });
    println!(
        "WORK {reps}: 1 thread {one:.2} µs, 2 threads by std::thread::scope {scoped:.2} µs, \
         by the pool {pooled:.2} µs per call"
    );
}
