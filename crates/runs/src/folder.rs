//! The files of a run folder: their names, the per-update metrics CSV, the per-episode CSV, `run.json` and
//! `eval.json`.
//!
//! The column order is part of the contract (see the crate docs):
//! `metrics.csv` has one row per update, `episodes.csv` one row per finished training episode. Rows are written
//! straight to the file (no user-space buffer) so an interrupted run keeps every row it wrote; before a checkpoint
//! the CSVs are fsynced so the checkpoint's row counts never exceed what is on disk. On resume the CSVs are cut back
//! to the checkpoint's row counts ([`truncate_csv`]), so no row is duplicated.
//!
//! Numbers are written with Rust's shortest round-trip formatting, which is deterministic: the same run gives the
//! same bytes. Missing values (no episode finished since the last row; β for a non-KL algorithm) are empty cells.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::key::{RunKey, profile_label};
use crate::write_atomic;

pub use crate::files;

/// The header of `metrics.csv`, in contract order.
pub const METRICS_HEADER: &str = "update,episodes,env_steps,mean_train_return,surrogate,kl_old_new,kl_new_old,\
delta_kl,theorem1_bound,cim2_params,cim2_outputs,beta,alpha,entropy,value_loss,explained_variance,clip_fraction,\
wall_time_s";

/// The header of `episodes.csv`.
pub const EPISODES_HEADER: &str = "episode,env_steps,return,length,terminated";

/// One row of `metrics.csv` (its fields named as the header's columns, so [`read_metrics`] reads it by name).
#[derive(Clone, Debug, PartialEq, Default, Deserialize)]
pub struct MetricsRow {
    /// Update index (0-based).
    pub update: u64,
    /// Training episodes finished so far.
    pub episodes: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Mean return of the episodes finished since the previous row (None if none).
    pub mean_train_return: Option<f64>,
    /// Mean ratio·advantage over the batch after the update (the importance-sampled surrogate).
    pub surrogate: f64,
    /// Batch mean KL(π_old‖π_new).
    pub kl_old_new: f64,
    /// Batch mean KL(π_new‖π_old).
    pub kl_new_old: f64,
    /// kl_old_new − kl_new_old (ΔD_KL, batch mean).
    pub delta_kl: f64,
    /// Batch mean of the Theorem-1 bound B(π_old, π_new).
    pub theorem1_bound: f64,
    /// CIM² between θ_old and θ after the update.
    pub cim2_params: f64,
    /// Element-wise CIM² between (μ, σ) outputs, old vs new.
    pub cim2_outputs: f64,
    /// β used in this update (PPO-KL only).
    pub beta: Option<f64>,
    /// α (CIM variants only).
    pub alpha: Option<f64>,
    /// Mean policy entropy over the batch (after the update).
    pub entropy: f64,
    /// Mean value loss over the critic steps.
    pub value_loss: f64,
    /// Explained variance of the pre-update values w.r.t. the returns.
    pub explained_variance: f64,
    /// Fraction of samples with |ratio − 1| > ε after the update.
    pub clip_fraction: f64,
    /// Wall time of the run so far (seconds, resumes included).
    pub wall_time_s: f64,
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| x.to_string())
}

// The rows are written by hand, not through the `csv` crate's writer: its serialiser formats floats with `ryu`
// (`1.0`, `1e-7`), Rust's `Display` writes `1` and `0.0000001`, and every committed `metrics.csv` and
// `episodes.csv` holds the latter; the files must stay byte for byte what they were.
impl MetricsRow {
    /// The CSV line (without newline).
    pub fn to_csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.update,
            self.episodes,
            self.env_steps,
            opt(self.mean_train_return),
            self.surrogate,
            self.kl_old_new,
            self.kl_new_old,
            self.delta_kl,
            self.theorem1_bound,
            self.cim2_params,
            self.cim2_outputs,
            opt(self.beta),
            opt(self.alpha),
            self.entropy,
            self.value_loss,
            self.explained_variance,
            self.clip_fraction,
            self.wall_time_s
        )
    }
}

/// One row of `episodes.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Episode index (0-based).
    pub episode: u64,
    /// Environment steps so far, this episode included.
    pub env_steps: u64,
    /// Undiscounted, unscaled return (column `return`).
    #[serde(rename = "return")]
    pub ret: f64,
    /// Number of steps.
    pub length: u32,
    /// The environment terminated the episode (false: time limit).
    pub terminated: bool,
}

impl EpisodeRow {
    /// The CSV line (without newline).
    pub fn to_csv(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.episode, self.env_steps, self.ret, self.length, self.terminated
        )
    }
}

/// The rows of `metrics.csv` at `path`, as [`MetricsRow`]s (the exact floats written: Rust's shortest round-trip
/// `Display` parses back to the same `f64`).
pub fn read_metrics(path: &Path) -> Result<Vec<MetricsRow>> {
    read_rows(path, METRICS_HEADER)
}

/// The rows of `episodes.csv` at `path`, as [`EpisodeRow`]s.
pub fn read_episodes(path: &Path) -> Result<Vec<EpisodeRow>> {
    read_rows(path, EPISODES_HEADER)
}

/// A log's rows through the `csv` crate's serde reader; another header, or a cell that is not its column's type,
/// is an error naming the file and line.
fn read_rows<T: serde::de::DeserializeOwned>(path: &Path, header: &str) -> Result<Vec<T>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
    let first = text.lines().next().unwrap_or("");
    if first.trim_end() != header {
        return Err(Error::malformed(
            path,
            format!("unexpected header `{}`", first.trim_end()),
        ));
    }
    csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .map(|row| {
            row.map_err(|e| {
                let line = e.position().map_or(0, csv::Position::line);
                Error::malformed(path, format!("line {line}: {e}"))
            })
        })
        .collect()
}

/// An append-only CSV file with a header, one unbuffered write per row.
#[derive(Debug)]
pub struct CsvAppender {
    path: PathBuf,
    file: File,
    rows: u64,
}

impl CsvAppender {
    /// Opens `path` for appending after cutting it to `keep_rows` data rows (creating it with `header` when it does
    /// not exist and `keep_rows` is 0). A file with fewer rows than `keep_rows` or another header is an error.
    pub fn open(path: &Path, header: &str, keep_rows: u64) -> Result<Self> {
        truncate_csv(path, header, keep_rows)?;
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, "open for appending", e))?;
        Ok(Self {
            path: path.to_owned(),
            file,
            rows: keep_rows,
        })
    }

    /// Appends one line.
    pub fn push(&mut self, line: &str) -> Result<()> {
        let mut buf = String::with_capacity(line.len() + 1);
        buf.push_str(line);
        buf.push('\n');
        self.file
            .write_all(buf.as_bytes())
            .map_err(|e| Error::io(&self.path, "append a row", e))?;
        self.rows += 1;
        Ok(())
    }

    /// Data rows in the file.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Makes the rows durable (called before a checkpoint).
    pub fn sync(&self) -> Result<()> {
        self.file
            .sync_data()
            .map_err(|e| Error::io(&self.path, "fsync", e))
    }
}

/// Cuts a CSV file to its header and first `keep_rows` data rows (creating it with just the header if absent and
/// `keep_rows` = 0).
pub fn truncate_csv(path: &Path, header: &str, keep_rows: u64) -> Result<()> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if keep_rows > 0 {
                return Err(Error::malformed(
                    path,
                    format!("missing, but the checkpoint expects {keep_rows} rows"),
                ));
            }
            return write_atomic(path, format!("{header}\n").as_bytes());
        }
        Err(e) => return Err(Error::io(path, "read", e)),
    };
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or("");
    if first.trim_end() != header {
        return Err(Error::malformed(
            path,
            format!("unexpected header `{}`", first.trim_end()),
        ));
    }
    let mut out = String::with_capacity(text.len());
    out.push_str(first);
    let mut kept = 0u64;
    for line in lines {
        if kept == keep_rows {
            break;
        }
        if !line.ends_with('\n') {
            break; // a row cut by a crash mid-write
        }
        out.push_str(line);
        kept += 1;
    }
    if kept < keep_rows {
        return Err(Error::malformed(
            path,
            format!("has {kept} complete rows, the checkpoint expects {keep_rows}"),
        ));
    }
    if out.len() != text.len() {
        write_atomic(path, out.as_bytes())?;
    }
    Ok(())
}

/// `run.json`, for its writers (training, baselines) and its readers (resume, records, the report) alike.
///
/// Only the run's key is required. Every other field is optional so that files of older writers and baselines
/// still load (a missing count means "not recorded", which the report treats differently from zero); every writer
/// (`agents`' training, xtask's baselines) fills all of them, and `Some(x)` is written exactly as `x` was before the fields became
/// optional, so files are byte-for-byte what they were.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Profile name.
    pub profile: String,
    /// Task name.
    pub task: String,
    /// Algorithm name.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// Observation size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obs_dim: Option<usize>,
    /// Action size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub act_dim: Option<usize>,
    /// MuJoCo version string (`none` for Pendulum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mujoco_version: Option<String>,
    /// Episode cap (time limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episode_cap: Option<u32>,
    /// Training episodes finished.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train_episodes: Option<u64>,
    /// Wall time of training (seconds, resumes included).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_time_s: Option<f64>,
    /// CPU time of training (seconds, resumes included; the training thread's, so other runs sharing the machine
    /// do not inflate it); none when unknown (another platform, or a run resumed from a checkpoint older than it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu_time_s: Option<f64>,
    /// Environment steps done.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub env_steps: Option<u64>,
    /// Updates done.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub updates: Option<u64>,
    /// Training finished (the budget was reached).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finished: Option<bool>,
    /// Machine description (`nproc` × CPU model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<String>,
    /// The profile variant (`reproduce --variant NAME`), absent for the profile itself: the run belongs to profile
    /// `<profile>@<NAME>`, as records label it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
}

impl RunInfo {
    /// The run's key: its profile labelled with its variant (`<profile>@<variant>`), task, algorithm and seed.
    pub fn key(&self) -> RunKey {
        RunKey::new(
            profile_label(&self.profile, self.variant.as_deref()),
            &self.task,
            &self.algo,
            self.seed,
        )
    }
}

/// `eval.json`.
///
/// The top-level fields are the evaluation in the profile's Table-3 mode (`eval.deterministic`), exactly as before
/// evaluation in both modes existed, so older readers and older files keep working. `other_mode` holds the same
/// test episodes (same environment reset stream) in the other mode; files written before it existed lack it, and
/// `cargo xtask record` fills it in from the final checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalResult {
    /// Number of test episodes.
    pub episodes: u32,
    /// Mean action (true) or sampled actions. Files written before the field existed were deterministic.
    #[serde(default = "written_before_modes")]
    pub deterministic: bool,
    /// Mean return.
    pub mean: f64,
    /// Population standard deviation of the returns.
    pub std: f64,
    /// Every episode's return (absent in some older files).
    #[serde(default)]
    pub returns: Vec<f64>,
    /// Share of the action components, over every step of every test episode, at an action bound (within
    /// [`SATURATION_TOLERANCE`] of the range, or beyond it before clipping). Absent in older files and baselines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturated: Option<f64>,
    /// The evaluation in the other mode (its own `other_mode` is always absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub other_mode: Option<Box<EvalResult>>,
}

/// An action component within this fraction of its range `high − low` of a bound counts as saturated. 10⁻³ is far
/// below any exploration noise the profiles use (σ ≥ 10⁻³ of a range of 2) and above `tanh`'s rounding to ±1 in f64.
pub const SATURATION_TOLERANCE: f64 = 1e-3;

/// Which components of an action are saturated, for one action space: component k is when it lies at or below
/// `low[k] + t[k]` or at or above `high[k] − t[k]`, with t[k] = [`SATURATION_TOLERANCE`] × (high[k] − low[k]) (so
/// also beyond a bound, before clipping). The one definition the evaluation and the baselines count with.
#[derive(Debug, Clone, PartialEq)]
pub struct Saturation {
    /// low[k] + t[k].
    lower_edge: Vec<f64>,
    /// high[k] − t[k].
    upper_edge: Vec<f64>,
}

impl Saturation {
    /// The edges of the box [`low`, `high`] (one entry per action component; the shorter slice sets the size).
    pub fn new(low: &[f64], high: &[f64]) -> Self {
        let (lower_edge, upper_edge) = low
            .iter()
            .zip(high)
            .map(|(l, h)| {
                let t = SATURATION_TOLERANCE * (h - l);
                (l + t, h - t)
            })
            .unzip();
        Self {
            lower_edge,
            upper_edge,
        }
    }

    /// How many components of `action` are saturated (`action` has one entry per component of the box).
    pub fn count(&self, action: &[f64]) -> u64 {
        debug_assert_eq!(action.len(), self.lower_edge.len());
        action
            .iter()
            .zip(self.lower_edge.iter().zip(&self.upper_edge))
            .map(|(a, (lo, hi))| u64::from(a <= lo || a >= hi))
            .sum()
    }
}

/// The name of an evaluation mode as the project's files and messages spell it: `deterministic` (the mean action)
/// or `stochastic` (sampled actions).
pub fn mode_name(deterministic: bool) -> &'static str {
    if deterministic {
        "deterministic"
    } else {
        "stochastic"
    }
}

/// Every writer before `deterministic` existed evaluated the mean action.
fn written_before_modes() -> bool {
    true
}

impl EvalResult {
    /// The evaluation of the episode returns `returns`: their mean and population standard deviation (numpy's
    /// default, which the paper's Table 3 uses).
    pub fn from_returns(returns: Vec<f64>, deterministic: bool) -> Self {
        let n = returns.len().max(1) as f64;
        let mean = returns.iter().sum::<f64>() / n;
        let var = returns.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / n;
        Self {
            episodes: u32::try_from(returns.len()).unwrap_or(u32::MAX),
            deterministic,
            mean,
            std: var.sqrt(),
            returns,
            saturated: None,
            other_mode: None,
        }
    }

    /// The evaluation in the given mode: this one or `other_mode`, if it was run.
    pub fn mode(&self, deterministic: bool) -> Option<&EvalResult> {
        if self.deterministic == deterministic {
            Some(self)
        } else {
            self.other_mode
                .as_deref()
                .filter(|o| o.deterministic == deterministic)
        }
    }
}

/// Writes a value as pretty JSON, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text =
        serde_json::to_string_pretty(value).map_err(|e| Error::malformed(path, e.to_string()))?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Reads a JSON file.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
    parse_json(path, &text)
}

/// Parses JSON text as [`read_json`] parses a file's; `path` names the source in errors.
pub fn parse_json<T: for<'de> Deserialize<'de>>(path: &Path, text: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| Error::malformed(path, format!("bad JSON: {e}")))
}

/// `"<nproc> × <CPU model>"` from /proc/cpuinfo (or `unknown`).
pub fn machine_description() -> String {
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".to_owned());
    format!("{cpus} x {model}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edges are inclusive and sit 10⁻³ of the range inside each bound: on [-2, 2] (t = 0.004) -1.996 and 1.996
    /// count, -1.992 and 1.992 (2t inside) do not, and so do actions beyond the bounds; per component, on a box of
    /// two ranges (t = 0.004 and 0.01 for [0, 10]).
    #[test]
    fn an_action_is_saturated_within_its_tolerance_of_either_bound() {
        let pendulum = Saturation::new(&[-2.0], &[2.0]);
        let (lower, upper) = (-2.0 + 1e-3 * 4.0, 2.0 - 1e-3 * 4.0);
        for (a, counted) in [
            (lower, 1),
            (upper, 1),
            (-2.0 + 2.0 * 4e-3, 0),
            (2.0 - 2.0 * 4e-3, 0),
            (0.0, 0),
            (-2.0, 1),
            (2.0, 1),
            (-3.0, 1),
            (3.0, 1),
        ] {
            assert_eq!(pendulum.count(&[a]), counted, "{a}");
        }
        let two = Saturation::new(&[-2.0, 0.0], &[2.0, 10.0]);
        assert_eq!(two.count(&[0.0, 5.0]), 0);
        assert_eq!(two.count(&[upper, 9.99]), 2);
        assert_eq!(two.count(&[lower, 9.98]), 1);
        assert_eq!(two.count(&[0.0, 0.01]), 1);
    }

    /// One schema for writer and reader: files that lack what older writers and baselines did not write load (the
    /// former writer-side types refused them: fails before this change), and a full `run.json` is written exactly as
    /// before the fields became optional (the expected text is what serde_json printed for this value with the
    /// non-optional fields of main e1ecaf8; compared exactly).
    #[test]
    fn run_and_eval_json_read_older_files_and_write_the_same_bytes() {
        let old: RunInfo = serde_json::from_str(
            r#"{"profile": "paper", "task": "hopper", "algo": "ppo-clip", "seed": 2}"#,
        )
        .unwrap();
        assert_eq!((old.updates, old.finished, old.variant), (None, None, None));
        let eval: EvalResult =
            serde_json::from_str(r#"{"episodes": 3, "mean": 1.5, "std": 0.5, "extra": 1}"#)
                .unwrap();
        assert!(eval.deterministic && eval.returns.is_empty());
        assert_eq!(eval.mode(true).map(|e| e.mean), Some(1.5));
        assert!(eval.mode(false).is_none());

        let full = RunInfo {
            profile: "paper".into(),
            task: "pendulum".into(),
            algo: "ppo-cim".into(),
            seed: 7,
            obs_dim: Some(3),
            act_dim: Some(1),
            mujoco_version: Some("none".into()),
            episode_cap: Some(200),
            train_episodes: Some(12),
            wall_time_s: Some(1.25),
            cpu_time_s: Some(1.0),
            env_steps: Some(2400),
            updates: Some(3),
            finished: Some(true),
            machine: Some("2 × test".into()),
            variant: None,
        };
        let expected = "{\n  \"profile\": \"paper\",\n  \"task\": \"pendulum\",\n  \"algo\": \"ppo-cim\",\n  \"seed\": 7,\n  \
            \"obs_dim\": 3,\n  \"act_dim\": 1,\n  \"mujoco_version\": \"none\",\n  \"episode_cap\": 200,\n  \
            \"train_episodes\": 12,\n  \"wall_time_s\": 1.25,\n  \"cpu_time_s\": 1.0,\n  \"env_steps\": 2400,\n  \"updates\": 3,\n  \
            \"finished\": true,\n  \"machine\": \"2 × test\"\n}";
        assert_eq!(serde_json::to_string_pretty(&full).unwrap(), expected);
    }

    /// A variant's `run.json` keys its run under the label `<profile>@<variant>`, as records and trees do.
    #[test]
    fn a_run_json_names_its_key_with_the_variant() {
        let info: RunInfo = serde_json::from_str(
            r#"{"profile": "paper", "task": "hopper", "algo": "ppo-kl", "seed": 4, "variant": "batch"}"#,
        )
        .unwrap();
        assert_eq!(info.key().to_string(), "paper@batch/hopper/ppo-kl/seed-4");
        let plain = RunInfo {
            variant: None,
            ..info
        };
        assert_eq!(plain.key().to_string(), "paper/hopper/ppo-kl/seed-4");
    }

    #[test]
    fn truncate_keeps_header_and_rows() {
        let dir = std::env::temp_dir().join(format!("runs-folder-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("m.csv");
        std::fs::write(&p, "a,b\n1,2\n3,4\n5,").unwrap();
        truncate_csv(&p, "a,b", 1).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "a,b\n1,2\n");
        assert!(truncate_csv(&p, "a,b", 3).is_err());
        assert!(truncate_csv(&p, "x,y", 0).is_err());
        let mut app = CsvAppender::open(&p, "a,b", 1).unwrap();
        app.push("7,8").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "a,b\n1,2\n7,8\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_eval_json_from_before_both_modes_reads() {
        let old = r#"{"episodes": 2, "deterministic": true, "mean": 1.5, "std": 0.5, "returns": [1.0, 2.0]}"#;
        let eval: EvalResult = serde_json::from_str(old).unwrap();
        assert_eq!(eval, EvalResult::from_returns(vec![1.0, 2.0], true));
        assert_eq!(eval.mode(true), Some(&eval));
        assert_eq!(eval.mode(false), None);
        // Written back, it has the same fields as before (the new ones are left out when absent).
        assert_eq!(
            serde_json::to_string(&eval).unwrap(),
            r#"{"episodes":2,"deterministic":true,"mean":1.5,"std":0.5,"returns":[1.0,2.0]}"#
        );
    }

    #[test]
    fn metrics_row_has_every_column() {
        let row = MetricsRow::default();
        assert_eq!(
            row.to_csv().split(',').count(),
            METRICS_HEADER.split(',').count()
        );
    }
}
