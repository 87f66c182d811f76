//! Progress bars of the long commands (`simulate`, `identify`, `flutter`, `modal`): drawn
//! to stderr, never to stdout (whose output scripts read), and only when stderr is a
//! terminal, `--quiet` is not given, and the run's estimated wall time is at least
//! [`LONG_RUN`]: a short run prints nothing extra.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::Cell;
use std::time::{Duration, Instant};

/// Estimated wall time from which a run shows its bar [s].
pub const LONG_RUN: f64 = 10.0;

/// Wall time before the first estimate [s]: earlier ones are dominated by set-up.
const FIRST_ESTIMATE: f64 = 0.5;

/// A bar hidden until the run proves long (see the module doc).
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    /// Whether the bar may still be switched on (not `--quiet`, not yet shown).
    pending: Cell<bool>,
}

impl Progress {
    /// A bar for `len` units of work with the indicatif `template` (`{msg}` is `message`).
    pub fn new(quiet: bool, len: u64, template: &str, message: String) -> Self {
        let bar = ProgressBar::hidden();
        bar.set_length(len.max(1));
        bar.set_style(ProgressStyle::with_template(template).expect("static template"));
        bar.set_message(message);
        Self {
            bar,
            started: Instant::now(),
            pending: Cell::new(!quiet),
        }
    }

    /// `done` of `len` units finished (`len` may grow as the work is discovered).
    pub fn update(&self, done: u64, len: u64) {
        self.bar.set_length(len.max(1));
        self.bar.set_position(done.min(len));
        if self.pending.get() && is_long(self.started.elapsed(), done as f64 / len.max(1) as f64) {
            self.pending.set(false);
            // indicatif draws nothing when stderr is not a terminal
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.bar.enable_steady_tick(Duration::from_millis(500));
        }
    }

    /// Remove the bar (it leaves no line behind).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Whether a run that has done `fraction` of its work in `elapsed` will take at least
/// [`LONG_RUN`] in all (no work done yet: once `elapsed` itself reaches it).
fn is_long(elapsed: Duration, fraction: f64) -> bool {
    let t = elapsed.as_secs_f64();
    if t < FIRST_ESTIMATE {
        return false;
    }
    if fraction > 0.0 && fraction.is_finite() {
        fraction < 1.0 && t / fraction >= LONG_RUN
    } else {
        t >= LONG_RUN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bar_shows_only_for_a_run_estimated_long() {
        let s = Duration::from_secs_f64;
        // set-up time gives no estimate
        assert!(!is_long(s(0.1), 0.001));
        // 1 s for 5 %: 20 s in all
        assert!(is_long(s(1.0), 0.05));
        // 1 s for 50 %: 2 s in all
        assert!(!is_long(s(1.0), 0.5));
        // finished work needs no bar
        assert!(!is_long(s(30.0), 1.0));
        // no unit done yet: shown once the wait itself is long
        assert!(!is_long(s(5.0), 0.0));
        assert!(is_long(s(LONG_RUN), 0.0));
    }

    #[test]
    fn a_quiet_bar_stays_hidden() {
        let p = Progress::new(true, 10, "{msg} {pos}/{len}", "test".into());
        p.update(1, 10);
        assert!(p.bar.is_hidden());
        p.finish();
    }
}
