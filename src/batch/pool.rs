//! The batch's persistent worker pool: threads started once (by `set_threads`, or by a
//! clone's first parallel advance), each handed the same chunk of sections at every
//! advance, joined when the pool is dropped.
//!
//! Why rayon-core rather than a hand-written pool of std threads: an advance lends the
//! workers borrowed data (the sections' blocks, the inputs, the model behind
//! [`super::BatchSystem`]), and a thread that outlives the call can run a borrowing closure
//! only if something guarantees the borrow outlives the run. A hand-written pool needs
//! `unsafe` for that (the crate denies it outside `src/fmi2`), or owned copies of the model
//! and the inputs at every advance. rayon-core's `in_place_scope` gives the guarantee without
//! `unsafe` in this crate: the scope returns, or unwinds, only after every job spawned into
//! it has finished. Its `spawn_broadcast` runs one job on each pool thread with that thread's
//! fixed index, so worker `i` always advances chunk `i + 1` and its sections stay in its
//! core's cache; the calling thread advances chunk 0 meanwhile.
//!
//! Joined on drop: a dropped rayon `ThreadPool` only tells its threads to stop. This pool
//! spawns them itself (`spawn_handler`), keeps their [`JoinHandle`]s and joins every one
//! after dropping the `ThreadPool`, so once a [`Pool`] is dropped none of its threads runs any
//! more: the strip FMU's library is unloaded (dlclose) right after `fmi2FreeInstance`.
//!
//! Panics: rayon catches a panic in a job, lets the scope's other jobs finish and resumes
//! the panic on the calling thread (where the FMI layer catches it); the worker lives on.
//!
//! Hand-off: the calling thread, its own chunk done, yields its core until the workers are
//! done (the chunks hold equal work) for at most [`SPIN`], then waits in rayon's blocking
//! wait. A worker, its chunk done, stays awake for up to [`KEEP_AWAKE`] until the next run
//! starts (a broadcast job that spins on the run count), then idles in rayon's loop (about
//! 32 yields) before it sleeps on a condition variable. One hand-off and wait costs 1 µs with
//! empty chunks back to back and 3 µs after a 0.2 ms pause, against 32–37 µs after that
//! pause with a worker gone to sleep and 46–60 µs for a scoped thread spawned and joined per
//! advance (`cargo run --release --example bench_handoff`, this 2-vCPU host, 2026-12-25);
//! see [`super::MIN_SECTIONS_PER_THREAD`].

use rayon_core::{ThreadPool, ThreadPoolBuildError, ThreadPoolBuilder};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Longest time the calling thread yields its core waiting for the workers before it blocks
/// [s]: longer than the imbalance of equal chunks plus a sleeping worker's wake-up, far
/// shorter than a chunk of a large batch (~80 µs for 512 QSTC-only sections).
pub(crate) const SPIN: Duration = Duration::from_micros(100);

/// How long a worker stays awake after its chunk, waiting for the next advance [s]. A
/// worker that has gone to sleep takes 32–37 µs to wake on this 2-vCPU host (`cargo run
/// --release --example bench_handoff`), as long as a chunk of ~400 QSTC-only sections; an
/// FMU master's own work between two steps (its set and get calls) takes tens of µs. Like
/// an OpenMP runtime's spin before it blocks (GNU libgomp's default is 300 000 spins), at
/// the price of a core busy for up to this long after each advance.
pub(crate) const KEEP_AWAKE: Duration = Duration::from_micros(1000);

/// Worker threads besides the calling one.
#[derive(Debug)]
pub struct Pool {
    /// Always `Some` until the pool is dropped.
    pool: Option<ThreadPool>,
    handles: Vec<JoinHandle<()>>,
    /// Held by each thread while it runs: the strong count is 1 + the threads still running
    /// (read by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    alive: Arc<()>,
    /// Counts the runs: a worker kept awake after one run stops waiting when the next starts.
    runs: Arc<AtomicU64>,
}

impl Pool {
    /// A pool of `workers` threads (≥ 1).
    pub fn new(workers: usize) -> Result<Self, ThreadPoolBuildError> {
        let alive = Arc::new(());
        let mut handles = Vec::with_capacity(workers);
        let built = ThreadPoolBuilder::new()
            .num_threads(workers.max(1))
            .thread_name(|i| format!("aerodeck-batch-{}", i + 1))
            .spawn_handler(|thread| {
                let mut b = std::thread::Builder::new();
                if let Some(name) = thread.name() {
                    b = b.name(name.to_owned());
                }
                let token = Arc::clone(&alive);
                handles.push(b.spawn(move || {
                    let _token = token;
                    thread.run()
                })?);
                Ok(())
            })
            .build();
        match built {
            Ok(pool) => Ok(Self {
                pool: Some(pool),
                handles,
                alive,
                runs: Arc::new(AtomicU64::new(0)),
            }),
            Err(e) => {
                // rayon has told the threads it did start to stop: wait for them
                for h in handles {
                    let _ = h.join();
                }
                Err(e)
            }
        }
    }

    /// Number of worker threads.
    pub fn workers(&self) -> usize {
        self.handles.len()
    }

    /// A handle that is dead once every thread of the pool has ended.
    #[cfg(test)]
    pub(crate) fn liveness(&self) -> std::sync::Weak<()> {
        Arc::downgrade(&self.alive)
    }

    /// `job(c, item)` for each item `c` of `items` (at most [`Self::workers`] + 1), item 0 on
    /// the calling thread and item `c` on worker `c - 1`, every time; the results in item
    /// order. A panic in any job resumes on the calling thread once all jobs have ended.
    pub fn run<T: Send, R: Send>(
        &self,
        items: Vec<T>,
        job: impl Fn(usize, T) -> R + Sync,
    ) -> Vec<R> {
        let pool = self
            .pool
            .as_ref()
            .expect("a pool has its threads until dropped");
        let workers = self.workers();
        assert!(items.len() <= workers + 1, "more chunks than threads");
        // the workers kept awake after the last run stop waiting and take this one's jobs
        let run = self.runs.fetch_add(1, Ordering::AcqRel) + 1;
        let mut items = items.into_iter();
        let first = items.next();
        let rest: Vec<Mutex<Option<T>>> = items.map(|i| Mutex::new(Some(i))).collect();
        let results: Vec<Mutex<Option<R>>> = rest.iter().map(|_| Mutex::new(None)).collect();
        let done = AtomicUsize::new(0);
        let here = pool.in_place_scope(|scope| {
            if !rest.is_empty() {
                scope.spawn_broadcast(|_, ctx| {
                    let _done = Done(&done);
                    let c = ctx.index();
                    let Some(item) = rest.get(c).and_then(|slot| lock(slot).take()) else {
                        return;
                    };
                    let r = job(c + 1, item);
                    *lock(&results[c]) = Some(r);
                });
            }
            let here = first.map(|item| job(0, item));
            if !rest.is_empty() {
                wait_briefly(&done, workers);
            }
            here
        });
        if !rest.is_empty() {
            self.keep_awake(run);
        }
        here.into_iter()
            .chain(results.into_iter().map(|r| {
                r.into_inner()
                    .unwrap_or_else(PoisonError::into_inner)
                    .expect("the scope ended after every job")
            }))
            .collect()
    }

    /// Each worker waits awake, for at most [`KEEP_AWAKE`], until a run after `run` starts.
    fn keep_awake(&self, run: u64) {
        let Some(pool) = &self.pool else { return };
        let runs = Arc::clone(&self.runs);
        pool.spawn_broadcast(move |_| {
            let start = Instant::now();
            while runs.load(Ordering::Acquire) == run && start.elapsed() < KEEP_AWAKE {
                for _ in 0..64 {
                    std::hint::spin_loop();
                }
            }
        });
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        // tell the threads to stop, then wait until each has ended
        drop(self.pool.take());
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

/// Counts a worker's job as done when dropped: on return and on unwinding alike.
struct Done<'a>(&'a AtomicUsize);

impl Drop for Done<'_> {
    fn drop(&mut self) {
        self.0.fetch_add(1, Ordering::Release);
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Yield the core until `n` jobs are done or [`SPIN`] has passed.
fn wait_briefly(done: &AtomicUsize, n: usize) {
    let start = Instant::now();
    loop {
        for _ in 0..32 {
            if done.load(Ordering::Acquire) >= n {
                return;
            }
            std::hint::spin_loop();
        }
        if start.elapsed() > SPIN {
            return;
        }
        std::thread::yield_now();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_worker_gets_its_chunk_every_time() {
        let pool = Pool::new(2).unwrap();
        let mut names = Vec::new();
        for _ in 0..50 {
            let got = pool.run(vec![10, 20, 30], |c, x| {
                (c, x + 1, std::thread::current().name().map(str::to_owned))
            });
            assert_eq!(
                got.iter().map(|g| (g.0, g.1)).collect::<Vec<_>>(),
                [(0, 11), (1, 21), (2, 31)]
            );
            assert_eq!(got[0].2, std::thread::current().name().map(str::to_owned));
            names.push((got[1].2.clone(), got[2].2.clone()));
        }
        assert!(names.iter().all(|n| n == &names[0]), "{names:?}");
        assert_ne!(names[0].0, names[0].1);
        // fewer chunks than threads: the idle worker's job returns at once
        assert_eq!(pool.run(vec![1, 2], |_, x| 2 * x), [2, 4]);
        assert_eq!(pool.run(Vec::<i32>::new(), |_, x| x), Vec::<i32>::new());
    }

    #[test]
    fn dropping_the_pool_joins_its_threads() {
        for workers in [1, 3] {
            let pool = Pool::new(workers).unwrap();
            assert_eq!(pool.workers(), workers);
            pool.run(vec![(); workers + 1], |_, ()| ());
            let alive = pool.liveness();
            assert_eq!(alive.strong_count(), 1 + workers);
            drop(pool);
            // no wait: every thread has ended before drop returns
            assert_eq!(alive.strong_count(), 0);
        }
    }

    #[test]
    fn a_panic_in_a_worker_resumes_on_the_caller_and_the_pool_lives_on() {
        let pool = Pool::new(2).unwrap();
        for bad in [0, 1, 2] {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                pool.run(vec![0, 1, 2], |c, x| {
                    assert_ne!(c, bad, "chunk {c} fails");
                    x
                })
            }));
            let e = r.unwrap_err();
            let msg = e.downcast_ref::<String>().cloned().unwrap_or_default();
            assert!(msg.contains(&format!("chunk {bad} fails")), "{msg}");
            assert_eq!(pool.run(vec![0, 1, 2], |_, x| x), [0, 1, 2]);
        }
    }
}
