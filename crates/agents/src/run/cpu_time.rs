//! The CPU time of the calling thread, which is one run's: a run trains on the thread that calls `train`, so its
//! thread CPU time is its cost however many runs share the machine (its wall time is not, under contention).
//!
//! Read from Linux's `/proc/thread-self/schedstat` (first field: nanoseconds on a CPU), which needs no `unsafe` and
//! no dependency; elsewhere, or if the file is unreadable, the time is unknown and nothing claims otherwise. The
//! kernel brings that counter up to date only at scheduler events, so a thread that has run alone on its core since
//! the last one reads a stale value (measured here: unchanged across 20 M loop iterations); a `sched_yield` first
//! is such an event, and costs one system call per reading (a reading is taken per checkpoint, not per step).

/// Seconds the calling thread has run on a CPU, or none where the platform does not say.
pub fn thread_cpu_seconds() -> Option<f64> {
    std::thread::yield_now();
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    parse_schedstat(&text)
}

/// A stopwatch of the calling thread's CPU time: started where a piece of work begins, read on the same thread.
#[derive(Debug, Clone, Copy)]
pub struct ThreadCpuClock {
    started: Option<f64>,
}

impl ThreadCpuClock {
    /// Starts the clock on the calling thread.
    pub fn start() -> Self {
        Self {
            started: thread_cpu_seconds(),
        }
    }

    /// CPU seconds the calling thread has run since [`ThreadCpuClock::start`], or none where the platform does not
    /// say.
    pub fn elapsed_s(&self) -> Option<f64> {
        Some(thread_cpu_seconds()? - self.started?)
    }
}

fn parse_schedstat(text: &str) -> Option<f64> {
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedstat_is_read_in_nanoseconds_and_garbage_is_unknown() {
        // Format per the kernel's Documentation/scheduler/sched-stats.rst: run time (ns), wait time (ns), slices.
        assert_eq!(
            parse_schedstat("962744856 80496643 83\n"),
            Some(0.962744856)
        );
        assert_eq!(parse_schedstat(""), None);
        assert_eq!(parse_schedstat("x 1 2"), None);
    }

    fn busy(iterations: u64) {
        let mut x = 0u64;
        for i in 0..iterations {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
        }
        std::hint::black_box(x);
    }

    /// A stopwatch started after some work reads only the CPU time since its start: positive, and at most the
    /// thread's time between a reading before the start and one after (cargo-mutants: adding the start reading
    /// instead of subtracting it survived).
    #[test]
    fn the_stopwatch_reads_the_time_since_its_start() {
        busy(5_000_000);
        let before = thread_cpu_seconds();
        let clock = ThreadCpuClock::start();
        busy(5_000_000);
        let (Some(elapsed), Some(after), Some(before)) =
            (clock.elapsed_s(), thread_cpu_seconds(), before)
        else {
            return; // the platform does not say
        };
        assert!(
            elapsed > 0.0 && elapsed <= after - before,
            "{elapsed} s of {before} → {after} s"
        );
    }

    #[test]
    fn a_busy_thread_accumulates_cpu_time() {
        let before = thread_cpu_seconds();
        // Where the kernel gives the counter, the time is known (cargo-mutants: `thread_cpu_seconds` → `None`
        // survived the early return); elsewhere it is unknown, which the caller records as such.
        if std::fs::read_to_string("/proc/thread-self/schedstat").is_ok() {
            assert!(before.is_some(), "/proc/thread-self/schedstat is readable");
        }
        let Some(before) = before else {
            return;
        };
        busy(20_000_000);
        let after = thread_cpu_seconds().expect("still readable");
        assert!(after > before, "{before} → {after}");
    }
}
