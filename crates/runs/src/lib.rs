//! The run-folder contract: where a run lives, which files it has, what they hold, and how they are written.
//!
//! Training (`agents`), the xtask's baselines, `cargo xtask record` and the report all read and write run folders
//! through this crate, so the report can read results without `agents`, `nn` or MuJoCo. It depends on no workspace
//! crate and knows no registry: task, algorithm and profile names are strings here.
//!
//! # Layout
//!
//! A run of profile `p` (labelled `p@v` for a variant `v`), task `t`, algorithm `a` and seed `n` lives in
//! `<root>/p/t/a/seed-n/` ([`RunKey::dir`]; [`RunKey::from_path`] reads a key back from such a path, and its
//! `Display` is the relative path `p/t/a/seed-n`). Results roots and records trees share this layout.
//!
//! # The files of a run folder ([`files`])
//!
//! - `config.toml`: the resolved configuration and a `[facts]` table (written by `agents` before the first update).
//! - `metrics.csv`: one row per update, [`METRICS_HEADER`] in this order ([`MetricsRow`]).
//! - `episodes.csv`: one row per finished training episode, [`EPISODES_HEADER`] ([`EpisodeRow`]).
//! - `checkpoint.bin`: the resumable state (`nn`'s checksummed container), after updates.
//! - `run.json`: run facts and counters ([`RunInfo`]); counts equal the CSVs' row counts.
//! - `eval.json`: the test episodes in both evaluation modes ([`EvalResult`]), written last: its presence means
//!   the run is finished ([`RunKey::is_finished`]).
//! - `record.json`: the compact record ([`record::RunRecord`]): `run.json`, `config.toml`, `eval.json` and both logs
//!   binned. It is **derived data**: written after `eval.json`, rebuilt from the files above by `cargo xtask
//!   record`, so a missing record is never a lost result. A records tree holds records alone.
//! - `run.lock`: the owner's lock ([`RunLock`]); the OS lock, not the file, is what counts.
//! - `events.out.tfevents.<unix seconds>.ppo-cim` ([`files::EVENTS_PREFIX`]): TensorBoard's event file of the
//!   run's per-update scalars (unless `run.tensorboard = false`), **derived data** like the record: every value is
//!   one of `metrics.csv`'s, or computed from its row, `episodes.csv` and `config.toml`; `agents` writes it and
//!   says which tag holds which column. A resume rewrites it from the two CSVs, so the folder holds one event
//!   file, with every update once.
//!
//! The CSVs are appended one unbuffered row at a time ([`CsvAppender`]) and fsynced before each checkpoint; a resume
//! cuts them back to the checkpoint's row counts ([`truncate_csv`]). Numbers are written with Rust's shortest
//! round-trip `Display`, so the same run gives the same bytes; an empty cell is a missing value.
//!
//! # The atomic-write rule
//!
//! Every file other than the two appended CSVs is replaced whole through [`write_atomic`] (temporary file in the
//! same folder, fsync, rename, fsync of the folder): a crash leaves the old file or the new one, never a mix. It is
//! the workspace's one atomic write, `durable::write_atomic` (a crate of its own, which `nn`'s checkpoint save calls
//! too; its docs say why it is hand-written).
//!
//! # Crates used instead of hand-written code
//!
//! The logs are read with the `csv` crate (fields, empty lines, row widths and line positions), not a hand-written
//! splitter. They are still *written* by hand: the `csv` crate formats floats with `ryu` (`1.0`, `1e-7`) where the
//! contract's files hold Rust's `Display` (`1`, `0.0000001`), and committed files must stay byte for byte the same.
//! JSON and TOML go through `serde_json` (with `float_roundtrip`, so a record gives back the exact floats) and
//! `toml`.
//!
//! # Errors
//!
//! One typed [`Error`]; every variant names the file or folder.

#![deny(missing_docs)]

pub mod committed;
mod error;
pub mod files;
pub mod folder;
pub mod key;
pub mod lock;
pub mod record;
mod toml_diff;
pub mod tree;

pub use error::{Error, Result};
pub use folder::{
    CsvAppender, EPISODES_HEADER, EpisodeRow, EvalResult, METRICS_HEADER, MetricsRow, RunInfo,
    SATURATION_TOLERANCE, Saturation, machine_description, mode_name, parse_json, read_episodes,
    read_json, read_metrics, truncate_csv, write_json,
};
pub use key::RunKey;
pub use lock::RunLock;
pub use record::RunRecord;
pub use toml_diff::toml_first_difference;

/// Writes `bytes` to `path` atomically and durably through the workspace's one atomic write,
/// [`durable::write_atomic`] (temporary file in the same folder, fsync, rename, fsync of the folder); a crash leaves
/// the old file or the new one, never a mix. Only the error type is this crate's.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    durable::write_atomic(path, bytes).map_err(|e| Error::Io {
        path: e.path,
        action: e.action,
        source: e.source,
    })
}
