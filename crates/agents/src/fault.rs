//! Test-only fault injection: deterministic kill points for the interruption tests.
//!
//! Setting `PPO_CIM_FAULT=<point>:<n>` makes the process SIGKILL itself the `n`-th time (1-based, counted over the
//! whole process) it reaches `<point>`:
//!
//! | point | where |
//! |---|---|
//! | `update` | right after an update's `metrics.csv` row is written, before the checkpoint that may follow it |
//! | `checkpoint` | inside a checkpoint write: half of the new checkpoint is in its temporary file, not yet renamed |
//! | `event` | inside an update's TensorBoard event write: half of the record is in the event file |
//! | `eval` | after an evaluation episode, before `eval.json` is written |
//!
//! The variable is read once. Unset (always, outside the tests), every hook is one relaxed atomic load; a value that
//! does not parse is reported on stderr once and ignored. SIGKILL, not a panic: nothing unwinds, no destructor runs,
//! no buffer is flushed, and the OS releases the run folder's lock — exactly what `kill -9` or an out-of-memory kill
//! does to a grid. The tests that use it are in `xtask/tests/reproduce.rs`; `docs/REPRODUCTION.md` gives the longer
//! run.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// The environment variable naming the kill point.
pub const ENV_VAR: &str = "PPO_CIM_FAULT";

/// A place where the process can be made to kill itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Point {
    /// After an update's metrics row.
    Update,
    /// Inside a checkpoint write.
    Checkpoint,
    /// After an evaluation episode.
    Eval,
    /// Inside the write of an update's TensorBoard event.
    Event,
}

impl Point {
    const ALL: [Point; 4] = [Point::Update, Point::Checkpoint, Point::Eval, Point::Event];

    fn name(self) -> &'static str {
        match self {
            Point::Update => "update",
            Point::Checkpoint => "checkpoint",
            Point::Eval => "eval",
            Point::Event => "event",
        }
    }
}

static TARGET: OnceLock<Option<(Point, u64)>> = OnceLock::new();
static COUNTS: [AtomicU64; 4] = [
    AtomicU64::new(0),
    AtomicU64::new(0),
    AtomicU64::new(0),
    AtomicU64::new(0),
];

fn parse(text: &str) -> Option<(Point, u64)> {
    let (name, count) = text.split_once(':')?;
    let point = Point::ALL.into_iter().find(|p| p.name() == name.trim())?;
    let count: u64 = count.trim().parse().ok().filter(|&n| n >= 1)?;
    Some((point, count))
}

fn target() -> Option<(Point, u64)> {
    *TARGET.get_or_init(|| {
        let text = std::env::var(ENV_VAR).ok()?;
        let parsed = parse(&text);
        if parsed.is_none() {
            eprintln!(
                "{ENV_VAR}=`{text}` ignored: expected <point>:<n> with point update, checkpoint, eval or event and n ≥ 1"
            );
        }
        parsed
    })
}

/// Counts a visit of `point`; kills the process when it is the configured one.
pub fn reached(point: Point) {
    let Some((wanted, count)) = target() else {
        return;
    };
    if wanted != point {
        return;
    }
    let index = Point::ALL.iter().position(|&p| p == point).unwrap_or(0);
    if COUNTS[index].fetch_add(1, Ordering::Relaxed) + 1 == count {
        kill_self();
    }
}

/// Whether the next visit of `point` kills the process (the checkpoint hook writes half a file first).
pub fn is_next(point: Point) -> bool {
    let index = Point::ALL.iter().position(|&p| p == point).unwrap_or(0);
    target().is_some_and(|(p, n)| p == point && COUNTS[index].load(Ordering::Relaxed) + 1 == n)
}

/// What a kill inside a write leaves of `bytes`: their first half (the `checkpoint` and `event` points write it
/// before the kill).
pub fn torn(bytes: &[u8]) -> &[u8] {
    &bytes[..bytes.len() / 2]
}

fn kill_self() -> ! {
    // std has no kill(2) and this crate has no unsafe code: ask kill(1). Should that fail, abort is the next
    // closest thing (SIGABRT: no unwinding either).
    let _ = std::process::Command::new("kill")
        .args(["-KILL", &std::process::id().to_string()])
        .status();
    std::process::abort()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_variable_names_a_point_and_a_count() {
        assert_eq!(parse("update:3"), Some((Point::Update, 3)));
        assert_eq!(parse("checkpoint:1"), Some((Point::Checkpoint, 1)));
        assert_eq!(parse(" eval : 2 "), Some((Point::Eval, 2)));
        assert_eq!(parse("event:4"), Some((Point::Event, 4)));
        for bad in ["update", "update:0", "update:x", "collect:1", ""] {
            assert_eq!(parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_torn_write_keeps_the_first_half() {
        assert_eq!(torn(b"0123456789"), b"01234");
        assert_eq!(torn(b"012"), b"0");
        assert_eq!(torn(b"0"), b"");
        assert_eq!(torn(b""), b"");
    }
}
