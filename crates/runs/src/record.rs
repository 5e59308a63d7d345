//! The compact, versioned record of a run (`record.json`): everything `cargo xtask report` needs, in tens of kB.
//!
//! A raw run folder holds one CSV row per update and per episode (megabytes for a `paper` run); a record holds the
//! same run's `run.json`, `config.toml` (with its `[facts]`), `eval.json` (both modes), and the two logs binned to at
//! most [`MAX_BINS`] consecutive bins, each with its mean and its number of values, plus whole-run summaries
//! computed from every row (so that statistics over all updates, such as Figure 4's mean share of ΔD_KL, are exact,
//! not averages of bin means). The report reads records and raw folders through the same type: a raw folder is turned
//! into its record in memory, so a report from records equals the report from the raw folders they came from.
//!
//! Bin layout: `width = max(1, ⌈rows / MAX_BINS⌉)` consecutive rows per bin, the last bin possibly shorter. A column's
//! `n` (values per bin) is stored only where it differs from that layout (empty cells), which keeps the file small.
//!
//! The record is written last, after `eval.json`; it is derived data, so a missing record is never a lost result
//! (`cargo xtask record` writes it from the raw folder).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::folder::{EvalResult, RunInfo, files, mode_name, parse_json, read_json};
use crate::key::{RunKey, profile_label};
use crate::toml_diff::toml_first_difference;
use crate::write_atomic;

/// The record's file name, in a run folder or a records tree (`<root>/<profile>/<task>/<algo>/seed-<n>/`, see
/// [`RunKey::dir`]).
pub const RECORD_FILE: &str = crate::files::RECORD;
/// The `format` tag of a record.
pub const RECORD_FORMAT: &str = "ppo-cim-run-record";
/// The newest record version this code writes and reads. Version 2: `code_version` is the commit the training binary
/// was built from, and `recorded_by` names a converter. Version 1 named the checkout's `HEAD` when the record was
/// written, which is not necessarily the code that ran; a version-1 record's `code_version` is no evidence.
pub const RECORD_VERSION: u32 = 2;
/// At most this many bins per logged series: 200 points draw a learning curve as finely as a page shows it.
pub const MAX_BINS: usize = 200;
/// Per-update KL (either direction) above this counts as a trust-region failure (the report's health flags).
///
/// Part of the record's schema, not only a report setting: [`UpdateCounts::kl_above_limit`] is counted at this
/// threshold when the record is made, from every row of `metrics.csv`, which the record does not keep. Another
/// threshold would need the raw logs, or a new record version with the counts it names.
pub const KL_LIMIT: f64 = 1.0;
/// ΔD_KL's share above this is the paper's Figure 4 claim ("over 90 %").
///
/// Part of the record's schema for the same reason as [`KL_LIMIT`]: [`UpdateCounts::share_above_claim`] is counted
/// at it.
pub const SHARE_CLAIM: f64 = 0.9;

/// The code version of a record whose training code is not known.
pub const UNKNOWN_CODE_VERSION: &str = "unknown";

static CODE_VERSION: OnceLock<String> = OnceLock::new();

/// Sets the code version (git commit) recorded by every record this process writes; the first call wins. `xtask`
/// calls it at start-up with the commit it was built from.
pub fn set_code_version(version: String) {
    let _ = CODE_VERSION.set(version);
}

/// The code version set by [`set_code_version`], or `unknown`.
pub fn code_version() -> String {
    CODE_VERSION
        .get()
        .cloned()
        .unwrap_or_else(|| UNKNOWN_CODE_VERSION.to_owned())
}

/// Count, mean, minimum and maximum of every non-empty value of a column (not of bins).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Non-empty values.
    pub n: u64,
    /// Their mean (sum in row order / n).
    pub mean: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// One column binned by the series' layout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Column {
    /// Mean of each bin's non-empty values (`None`: the bin has none).
    pub mean: Vec<Option<f64>>,
    /// Non-empty values per bin, when they differ from the layout (a column with empty cells).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<Vec<u32>>,
    /// Over every row.
    pub summary: Summary,
}

/// A log (one row per update or per episode) binned: the layout and one [`Column`] per numeric column.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Rows in the log.
    pub rows: u64,
    /// Rows per bin.
    pub width: u64,
    /// Columns by name (a column without a single value is left out).
    pub columns: BTreeMap<String, Column>,
}

impl Series {
    /// Bins `columns` (each as long as `rows`) into at most [`MAX_BINS`] bins.
    pub fn bin(rows: usize, columns: &[(&str, Vec<Option<f64>>)]) -> Self {
        let width = rows.div_ceil(MAX_BINS).max(1);
        let mut out = BTreeMap::new();
        for (name, values) in columns {
            let present: Vec<f64> = values.iter().flatten().copied().collect();
            if present.is_empty() {
                continue;
            }
            let summary = Summary {
                n: present.len() as u64,
                mean: present.iter().sum::<f64>() / present.len() as f64,
                min: present.iter().copied().fold(f64::INFINITY, f64::min),
                max: present.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            };
            let mut means = Vec::new();
            let mut counts = Vec::new();
            let mut full = true;
            for chunk in values.chunks(width) {
                let vals: Vec<f64> = chunk.iter().flatten().copied().collect();
                full &= vals.len() == chunk.len();
                counts.push(vals.len() as u32);
                means
                    .push((!vals.is_empty()).then(|| vals.iter().sum::<f64>() / vals.len() as f64));
            }
            out.insert(
                (*name).to_owned(),
                Column {
                    mean: means,
                    n: (!full).then_some(counts),
                    summary,
                },
            );
        }
        Self {
            rows: rows as u64,
            width: width as u64,
            columns: out,
        }
    }

    /// Values per bin of `column` (from `n`, or the layout).
    pub fn counts(&self, column: &Column) -> Vec<u32> {
        match &column.n {
            Some(n) => n.clone(),
            None => (0..column.mean.len() as u64)
                .map(|i| (self.rows - i * self.width).min(self.width) as u32)
                .collect(),
        }
    }
}

/// Whole-run counts from `metrics.csv` that bins cannot give.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateCounts {
    /// Updates whose KL(old‖new) or KL(new‖old) exceeds [`KL_LIMIT`].
    pub kl_above_limit: u64,
    /// Updates whose ΔD_KL share (see [`delta_kl_share`]) exceeds [`SHARE_CLAIM`].
    pub share_above_claim: u64,
}

/// One run, compactly (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// [`RECORD_FORMAT`].
    pub format: String,
    /// The record version (≤ [`RECORD_VERSION`]).
    pub version: u32,
    /// A label that sets this run apart from the profile's own runs (an ablation's reading), or none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// Git commit the binary that trained the run was built from (`-dirty` when that checkout had changes), or
    /// `unknown`. A run resumed from a checkpoint names the build that finished it; the golden-result test
    /// (`crates/agents/tests/golden_results.rs`) is what shows that builds between two commits train identically.
    pub code_version: String,
    /// The commit of the converter (`cargo xtask record`) when it, not the trainer, wrote this record; none when
    /// the trainer did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recorded_by: Option<String>,
    /// `run.json`.
    pub info: RunInfo,
    /// `config.toml` verbatim (configuration and `[facts]`); none for baselines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config_toml: Option<String>,
    /// `eval.json` (both modes when the run has them); none for an unfinished run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval: Option<EvalResult>,
    /// `episodes.csv` binned: `return`, `length`, `terminated` (0/1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episodes: Option<Series>,
    /// `metrics.csv` binned: every column but `update` and `wall_time_s`, plus `delta_kl_share`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Series>,
    /// Whole-run counts over every update.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub update_counts: Option<UpdateCounts>,
}

/// ΔD_KL's share of one update, |ΔD_KL| / (|surrogate| + |ΔD_KL|) (Figure 4); none when both are zero.
pub fn delta_kl_share(surrogate: f64, delta_kl: f64) -> Option<f64> {
    let (s, d) = (surrogate.abs(), delta_kl.abs());
    (s + d > 0.0).then(|| d / (s + d))
}

/// A header-indexed CSV of numbers, booleans (as 0/1) and empty cells.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<Option<f64>>>,
}

/// Reads a log through the `csv` crate (which splits fields, skips empty lines and refuses a row of another width
/// than the header, naming its line); the cells are the contract's numbers, `true`/`false` and empty cells.
fn parse_csv(path: &Path, text: &str) -> Result<Table> {
    let bad = |line: u64, reason: String| Error::malformed(path, format!("line {line}: {reason}"));
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = match reader.headers() {
        Ok(h) if !h.is_empty() => h.iter().map(str::to_owned).collect(),
        Ok(_) => return Err(bad(1, "no header".into())),
        Err(e) => return Err(bad(1, e.to_string())),
    };
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, csv::Position::line);
            match e.kind() {
                csv::ErrorKind::UnequalLengths { len, .. } => bad(
                    line,
                    format!("{len} fields, the header has {}", header.len()),
                ),
                _ => bad(line, e.to_string()),
            }
        })?;
        let line = record.position().map_or(0, csv::Position::line);
        let row = record
            .iter()
            .zip(&header)
            .map(|(f, h)| match f {
                "" => Ok(None),
                "true" => Ok(Some(1.0)),
                "false" => Ok(Some(0.0)),
                text => text
                    .parse::<f64>()
                    .map(Some)
                    .map_err(|e| bad(line, format!("column `{h}`: cannot parse {text:?}: {e}"))),
            })
            .collect::<Result<Vec<_>>>()?;
        rows.push(row);
    }
    Ok(Table { header, rows })
}

impl Table {
    fn column(&self, name: &str) -> Option<Vec<Option<f64>>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

fn read_optional(path: &Path) -> Result<Option<String>> {
    match std::fs::read_to_string(path) {
        Ok(t) => Ok(Some(t)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::io(path, "read", e)),
    }
}

/// Bins `episodes.csv`'s text.
pub fn bin_episodes(path: &Path, text: &str) -> Result<Series> {
    let table = parse_csv(path, text)?;
    let columns: Vec<(&str, Vec<Option<f64>>)> = ["return", "length", "terminated"]
        .into_iter()
        .filter_map(|c| Some((c, table.column(c)?)))
        .collect();
    Ok(Series::bin(table.rows.len(), &columns))
}

/// Bins `metrics.csv`'s text and counts what bins cannot show.
pub fn bin_metrics(path: &Path, text: &str) -> Result<(Series, UpdateCounts)> {
    let table = parse_csv(path, text)?;
    let mut columns: Vec<(&str, Vec<Option<f64>>)> = table
        .header
        .iter()
        .filter(|h| !matches!(h.as_str(), "update" | "wall_time_s"))
        .filter_map(|h| Some((h.as_str(), table.column(h)?)))
        .collect();
    let rows = table.rows.len();
    let get = |name: &str| table.column(name).unwrap_or_else(|| vec![None; rows]);
    let share: Vec<Option<f64>> = get("surrogate")
        .into_iter()
        .zip(get("delta_kl"))
        .map(|(s, d)| delta_kl_share(s?, d?))
        .collect();
    let kl_above_limit = get("kl_old_new")
        .into_iter()
        .zip(get("kl_new_old"))
        .filter(|(a, b)| a.is_some_and(|v| v > KL_LIMIT) || b.is_some_and(|v| v > KL_LIMIT))
        .count() as u64;
    let counts = UpdateCounts {
        kl_above_limit,
        share_above_claim: share.iter().flatten().filter(|s| **s > SHARE_CLAIM).count() as u64,
    };
    columns.push(("delta_kl_share", share));
    Ok((Series::bin(rows, &columns), counts))
}

impl RunRecord {
    /// The record of a run folder (`run.json` required; `config.toml`, `eval.json` and the two CSVs when present),
    /// labelled `variant` (default: `run.json`'s), with this process's [`code_version`]: the record its trainer writes.
    /// A converter of a folder trained by another process sets [`RunRecord::code_version`] and
    /// [`RunRecord::recorded_by`] afterwards (`cargo xtask record`).
    pub fn from_run_dir(dir: &Path, variant: Option<String>) -> Result<Self> {
        let info: RunInfo = read_json(&dir.join(files::RUN))?;
        let eval_path = dir.join(files::EVAL);
        let eval = if eval_path.is_file() {
            Some(read_json::<EvalResult>(&eval_path)?)
        } else {
            None
        };
        let config_toml = read_optional(&dir.join(files::CONFIG))?;
        let episodes_path = dir.join(files::EPISODES);
        let episodes = read_optional(&episodes_path)?
            .map(|t| bin_episodes(&episodes_path, &t))
            .transpose()?;
        let metrics_path = dir.join(files::METRICS);
        let (metrics, update_counts) = match read_optional(&metrics_path)? {
            Some(t) => {
                let (s, c) = bin_metrics(&metrics_path, &t)?;
                (Some(s), Some(c))
            }
            None => (None, None),
        };
        Ok(Self {
            format: RECORD_FORMAT.to_owned(),
            version: RECORD_VERSION,
            // A run trained as a `reproduce --variant` records its variant in run.json; that is its label unless the
            // caller gives another.
            variant: variant.or_else(|| info.variant.clone()),
            code_version: code_version(),
            recorded_by: None,
            info,
            config_toml,
            eval,
            episodes,
            metrics,
            update_counts,
        })
    }

    /// Reads a record file, refusing another format or a newer version by name.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
        Self::parse(path, &text)
    }

    /// Parses record text as [`RunRecord::read`] parses a file's; `path` names the source in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self> {
        let value: serde_json::Value = parse_json(path, text)?;
        let bad = |reason: String| Error::malformed(path, reason);
        match value.get("format").and_then(|f| f.as_str()) {
            Some(RECORD_FORMAT) => {}
            other => {
                return Err(bad(format!(
                    "`format` is {other:?}, not \"{RECORD_FORMAT}\": not a run record"
                )));
            }
        }
        let version = value.get("version").and_then(|v| v.as_u64()).unwrap_or(0);
        if version == 0 || version > u64::from(RECORD_VERSION) {
            return Err(bad(format!(
                "record version {version}; this code reads versions 1 to {RECORD_VERSION}"
            )));
        }
        serde_json::from_value(value).map_err(|e| bad(format!("bad record: {e}")))
    }

    /// The record as compact JSON (one line, newline-terminated).
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Writes `record.json` into `dir` atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create folder", e))?;
        write_atomic(&dir.join(RECORD_FILE), self.to_json().as_bytes())
    }

    /// The run's key, its profile labelled with the record's variant: how reports and trees keep variants apart.
    pub fn key(&self) -> RunKey {
        RunKey::new(
            self.profile_label(),
            &self.info.task,
            &self.info.algo,
            self.info.seed,
        )
    }

    /// Where this record lives in a records tree: `<root>/<profile>[@<variant>]/<task>/<algo>/seed-<n>/`.
    pub fn tree_dir(&self, root: &Path) -> std::path::PathBuf {
        self.key().dir(root)
    }

    /// The profile, with `@<variant>` when the record has one.
    pub fn profile_label(&self) -> String {
        profile_label(&self.info.profile, self.variant.as_deref())
    }

    /// The first part in which two records of the same run disagree, or `None`.
    ///
    /// Compared: identity and variant, the configuration (key by key), the evaluation (the Table-3 mode always; the
    /// other mode when both have it, since an older `eval.json` lacks it), both binned logs and the update counts.
    /// Not compared: the code version, and the wall time and machine, which a copy made elsewhere may not share.
    pub fn disagreement(&self, other: &RunRecord) -> Option<String> {
        let id = |r: &RunRecord| {
            (
                r.info.profile.clone(),
                r.info.task.clone(),
                r.info.algo.clone(),
                r.info.seed,
                r.variant.clone(),
            )
        };
        if id(self) != id(other) {
            return Some(format!("identity {:?} vs {:?}", id(self), id(other)));
        }
        if let Some(d) =
            config_difference(self.config_toml.as_deref(), other.config_toml.as_deref())
        {
            return Some(d);
        }
        match (&self.eval, &other.eval) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                if a.deterministic != b.deterministic {
                    return Some(format!(
                        "evaluation: {} vs {} mode",
                        mode_name(a.deterministic),
                        mode_name(b.deterministic)
                    ));
                }
                if let Some(d) = returns_difference(&a.returns, &b.returns) {
                    return Some(format!(
                        "evaluation ({} mode): {d} (means {:?} vs {:?})",
                        mode_name(a.deterministic),
                        a.mean,
                        b.mean
                    ));
                }
                if let (Some(x), Some(y)) = (&a.other_mode, &b.other_mode)
                    && let Some(d) = returns_difference(&x.returns, &y.returns)
                {
                    return Some(format!(
                        "evaluation (other mode): {d} (means {:?} vs {:?})",
                        x.mean, y.mean
                    ));
                }
            }
            _ => return Some("evaluation: one is finished, the other is not".into()),
        }
        if self.episodes != other.episodes {
            return Some("learning curve (episodes)".into());
        }
        if self.metrics != other.metrics || self.update_counts != other.update_counts {
            return Some("per-update diagnostics (metrics)".into());
        }
        let counters = |r: &RunRecord| {
            (
                r.info.train_episodes,
                r.info.env_steps,
                r.info.updates,
                r.info.finished,
            )
        };
        if counters(self) != counters(other) {
            return Some(format!(
                "run.json counters {:?} vs {:?}",
                counters(self),
                counters(other)
            ));
        }
        None
    }
}

/// Where two evaluations' returns first differ, or `None` when they are equal: named by episode and value, since a
/// difference in the last digits of one episode can leave the printed means equal.
fn returns_difference(a: &[f64], b: &[f64]) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} vs {} episodes", a.len(), b.len()));
    }
    let (episode, (x, y)) = a.iter().zip(b).enumerate().find(|(_, (x, y))| x != y)?;
    Some(format!("episode {episode} returned {x:?} vs {y:?}"))
}

/// The first configuration key that differs between two `config.toml` texts, named.
fn config_difference(a: Option<&str>, b: Option<&str>) -> Option<String> {
    match (a, b) {
        (None, None) => None,
        (Some(a), Some(b)) => {
            let parse = |t: &str| t.parse::<toml::Table>().ok();
            match (parse(a), parse(b)) {
                (Some(x), Some(y)) => {
                    toml_first_difference(&toml::Value::Table(x), &toml::Value::Table(y), "")
                        .map(|(key, a, b)| format!("config key `{key}`: {a} vs {b}"))
                }
                _ => (a != b).then(|| "config.toml (unparsable)".to_owned()),
            }
        }
        _ => Some("config.toml: present in one only".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_means_and_counts_and_summaries_are_exact() {
        // 450 rows → width ⌈450/200⌉ = 3, 150 bins, the last full; a column with empty cells stores its counts.
        let values: Vec<Option<f64>> = (0..450).map(|i| Some(i as f64)).collect();
        let sparse: Vec<Option<f64>> = (0..450).map(|i| (i % 2 == 0).then_some(1.0)).collect();
        let s = Series::bin(
            450,
            &[("x", values), ("y", sparse), ("none", vec![None; 450])],
        );
        assert_eq!((s.rows, s.width), (450, 3));
        let x = &s.columns["x"];
        assert_eq!(x.mean.len(), 150);
        assert_eq!(x.mean[0], Some(1.0)); // (0 + 1 + 2) / 3
        assert_eq!(x.n, None);
        assert_eq!(s.counts(x)[149], 3);
        assert_eq!(
            x.summary,
            Summary {
                n: 450,
                mean: 224.5,
                min: 0.0,
                max: 449.0
            }
        );
        let y = &s.columns["y"];
        assert_eq!(y.n.as_ref().unwrap()[..2], [2, 1]); // rows 0,2 | 4
        assert!(!s.columns.contains_key("none"));
        // A short last bin: 7 rows, width 1 → 7 bins; 401 rows → width 3, last bin of 2.
        let s = Series::bin(401, &[("x", vec![Some(1.0); 401])]);
        assert_eq!(s.counts(&s.columns["x"]).last(), Some(&2));
    }

    #[test]
    fn share_and_kl_counts() {
        let text = "update,surrogate,delta_kl,kl_old_new,kl_new_old,wall_time_s\n0,1,3,0.5,2,0.1\n1,0,0,0.1,0.1,0.2\n2,1,1,,,0.3\n";
        let (s, c) = bin_metrics(Path::new("m.csv"), text).unwrap();
        assert_eq!(
            c,
            UpdateCounts {
                kl_above_limit: 1,
                share_above_claim: 0
            }
        );
        let share = &s.columns["delta_kl_share"];
        assert_eq!(share.summary.n, 2); // the all-zero update has no share
        assert_eq!(share.summary.mean, (0.75 + 0.5) / 2.0);
        assert!(!s.columns.contains_key("wall_time_s"));
        let err = bin_metrics(Path::new("m.csv"), "a,b\n1,x\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("m.csv") && err.contains("line 2") && err.contains("`b`"),
            "{err}"
        );
    }

    /// The `csv` reader keeps the hand-written one's rules: empty lines are skipped, cells are trimmed, `true`/`false`
    /// are 1/0, an empty cell is missing; a row of another width is refused with its line (values written by hand).
    #[test]
    fn logs_read_through_the_csv_crate() {
        let text = "episode, return ,terminated\n\n0,1.5,true\n1, -2 ,false\n2,,true\n";
        let s = bin_episodes(Path::new("e.csv"), text).unwrap();
        assert_eq!(s.rows, 3);
        assert_eq!(s.columns["return"].mean, [Some(1.5), Some(-2.0), None]);
        assert_eq!(s.columns["terminated"].summary.mean, 2.0 / 3.0);
        let err = bin_episodes(Path::new("e.csv"), "return,length\n1,2\n3\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("e.csv")
                && err.contains("line 3")
                && err.contains("1 fields, the header has 2"),
            "{err}"
        );
        let empty = bin_episodes(Path::new("e.csv"), "")
            .unwrap_err()
            .to_string();
        assert!(empty.contains("no header"), "{empty}");
    }

    #[test]
    fn config_differences_are_named() {
        let a = "seed = 1\n[eval]\nepisodes = 100\n";
        let b = "seed = 1\n[eval]\nepisodes = 20\n";
        assert_eq!(
            config_difference(Some(a), Some(b)).unwrap(),
            "config key `eval.episodes`: 100 vs 20"
        );
        assert_eq!(config_difference(Some(a), Some(a)), None);
    }
}
