//! TensorBoard event files: the run's per-update scalars, in the run folder, for `tensorboard --logdir`.
//!
//! Every run writes one event file into its folder, `events.out.tfevents.<unix seconds>.ppo-cim`
//! ([`runs::files::EVENTS_PREFIX`]), unless `run.tensorboard = false`. TensorBoard names a run after the folder
//! that holds its file, so `tensorboard --logdir results/` shows a grid as runs named by their keys
//! (`modern/hopper/ppo-clip/seed-0`). The format is the `tfevents` crate's.
//!
//! # What it holds
//!
//! One event per update, at step = the env steps done (`metrics.csv`'s `env_steps`), with these scalars. Every
//! value is a `metrics.csv` cell of that update's row, or computed from the row, the update's rows of
//! `episodes.csv` and `config.toml` as the table says; none is measured anew. CleanRL's names are used where
//! CleanRL logs the quantity.
//!
//! | tag | value | why this column |
//! |---|---|---|
//! | `charts/episodic_return` | `mean_train_return` | CleanRL logs each finished episode's return at its step; one point per update is the mean over the episodes that ended in the update's rollout; no point when none did |
//! | `charts/episodic_length` | mean `length` of those episodes (`episodes.csv`) | as above; `metrics.csv` has no length column |
//! | `charts/SPS` | `env_steps / wall_time_s` | CleanRL's `global_step / (time − start)`; our wall time counts the run's own time over resumes |
//! | `charts/learning_rate` | `optim.actor_lr × (1 − fraction of the budget done before the update)` under `optim.anneal_lr`, else `optim.actor_lr`, as the `f32` Adam used | CleanRL has one optimiser; ours are two, and this is the actor's (the critic's is `optim.critic_lr` scaled alike) |
//! | `losses/value_loss` | `value_loss` | the critic's loss, here the mean over the critic steps (CleanRL: the last minibatch's) |
//! | `losses/policy_loss` | `−surrogate` | CleanRL's `pg_loss` is the negated clipped surrogate of the last minibatch; ours is the negated importance-sampled surrogate of the whole batch after the update |
//! | `losses/entropy` | `entropy` | |
//! | `losses/approx_kl` | `kl_old_new` | CleanRL estimates KL(π_old‖π_new) from samples (`(r − 1) − ln r`); ours is the exact Gaussian KL, batch mean |
//! | `losses/clipfrac` | `clip_fraction` | share of the batch with \|r − 1\| > ε after the update (CleanRL: averaged over the minibatches) |
//! | `losses/explained_variance` | `explained_variance` | |
//! | `ppo_cim/kl_old_new` | `kl_old_new` | KL(π_old‖π_new), as in the paper's figures |
//! | `ppo_cim/kl_new_old` | `kl_new_old` | |
//! | `ppo_cim/delta_kl` | `delta_kl` | ΔD_KL = KL(old‖new) − KL(new‖old) |
//! | `ppo_cim/theorem1_bound` | `theorem1_bound` | |
//! | `ppo_cim/cim2_params` | `cim2_params` | the CIM penalty's CIM² between θ_old and θ (what PPO-CIM under `paper` penalises) |
//! | `ppo_cim/cim2_outputs` | `cim2_outputs` | the CIM penalty's CIM² between the (μ, σ) outputs (what `released` penalises) |
//! | `ppo_cim/alpha` | `alpha` | the penalty's weight α (CIM variants only) |
//! | `ppo_cim/beta` | `beta` | PPO-KL's β (PPO-KL only) |
//! | `ppo_cim/sigma` | `exp(entropy / n − h₁)` | the policy's σ: its geometric mean over the batch's states and the n action dimensions, since a diagonal Gaussian's entropy is Σₖ (ln σₖ + h₁) with h₁ = ½ ln 2πe, the entropy of N(0, 1) |
//!
//! The event's wall time is the Unix time at which the run's `wall_time_s` was 0 plus the row's `wall_time_s`, so
//! TensorBoard's "relative" axis is `metrics.csv`'s wall time.
//!
//! # Interruptions
//!
//! Events are appended one unbuffered write per update, after the update's `metrics.csv` row, and the file is
//! fsynced with the CSVs before each checkpoint. A resume rewrites the event file from the two CSVs as the
//! checkpoint cuts them back (under a new name, through the atomic write, then removes the older files), so a
//! killed and resumed run ends with one event file holding every update once, and a TensorBoard left running
//! reads the new file as a restart of the run. The values do not depend on how often the run was interrupted,
//! only the wall times (and so `charts/SPS`) do, as `metrics.csv`'s do. A fresh start removes the event files of
//! an earlier attempt. With `run.tensorboard = false` no event is written; a resume still cuts an existing file
//! back to the checkpoint, so that whatever file is there agrees with `metrics.csv`.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use runs::{EpisodeRow, MetricsRow, files, read_episodes, read_metrics, write_atomic};
use tfevents::{Event, EventWriter, Value};

use crate::config::{BudgetUnit, Config};
use crate::error::{AgentError, Result};

/// `charts/episodic_return`.
pub const EPISODIC_RETURN: &str = "charts/episodic_return";
/// `charts/episodic_length`.
pub const EPISODIC_LENGTH: &str = "charts/episodic_length";
/// `charts/SPS`.
pub const SPS: &str = "charts/SPS";
/// `charts/learning_rate`.
pub const LEARNING_RATE: &str = "charts/learning_rate";

/// Every tag an event file can hold, in the order of the module's table (and of each event's values).
pub const TAGS: [&str; 19] = [
    EPISODIC_RETURN,
    EPISODIC_LENGTH,
    SPS,
    LEARNING_RATE,
    "losses/value_loss",
    "losses/policy_loss",
    "losses/entropy",
    "losses/approx_kl",
    "losses/clipfrac",
    "losses/explained_variance",
    "ppo_cim/kl_old_new",
    "ppo_cim/kl_new_old",
    "ppo_cim/delta_kl",
    "ppo_cim/theorem1_bound",
    "ppo_cim/cim2_params",
    "ppo_cim/cim2_outputs",
    "ppo_cim/alpha",
    "ppo_cim/beta",
    "ppo_cim/sigma",
];

/// One update as its event sees it.
#[derive(Clone, Copy, Debug)]
pub struct UpdatePoint<'a> {
    /// The update's `metrics.csv` row.
    pub row: &'a MetricsRow,
    /// The fraction the learning rates were scaled by in the update ([`lr_fraction`]).
    pub lr_frac: f64,
    /// Lengths of the episodes that ended in the update's rollout (its `episodes.csv` rows).
    pub episode_lengths: &'a [u32],
}

/// The learning rates' scale for an update that starts with `budget_done` episodes or env steps done (the budget's
/// unit): `1 − done / budget` (at least 0) under `optim.anneal_lr`, else 1. The trainer and the event file both
/// take it from here.
pub fn lr_fraction(config: &Config, budget_done: u64) -> f64 {
    if config.optim.anneal_lr {
        1.0 - (budget_done as f64 / config.run.budget as f64).min(1.0)
    } else {
        1.0
    }
}

/// What `budget_done` counts in `row`: its episodes or its env steps.
fn budget_done(config: &Config, row: &MetricsRow) -> u64 {
    match config.run.budget_unit {
        BudgetUnit::Episodes => row.episodes,
        BudgetUnit::EnvSteps => row.env_steps,
    }
}

/// The scalars of one update of a run with `act_dim` action dimensions, as (tag, value) in [`TAGS`] order; a value
/// the row lacks (no episode ended, no β, no α) is left out.
pub fn scalars(
    config: &Config,
    act_dim: usize,
    point: &UpdatePoint<'_>,
) -> Vec<(&'static str, f64)> {
    let row = point.row;
    let lengths = point.episode_lengths;
    let mean_length = (!lengths.is_empty())
        .then(|| lengths.iter().map(|&l| f64::from(l)).sum::<f64>() / lengths.len() as f64);
    let learning_rate = f64::from(crate::trainer::actor_lr(config, point.lr_frac));
    let unit_entropy = divergence::diag_row::entropy(&[0.0]);
    let sigma = (row.entropy / act_dim as f64 - unit_entropy).exp();
    let values = [
        row.mean_train_return,
        mean_length,
        Some(row.env_steps as f64 / row.wall_time_s),
        Some(learning_rate),
        Some(row.value_loss),
        Some(-row.surrogate),
        Some(row.entropy),
        Some(row.kl_old_new),
        Some(row.clip_fraction),
        Some(row.explained_variance),
        Some(row.kl_old_new),
        Some(row.kl_new_old),
        Some(row.delta_kl),
        Some(row.theorem1_bound),
        Some(row.cim2_params),
        Some(row.cim2_outputs),
        row.alpha,
        row.beta,
        Some(sigma),
    ];
    TAGS.into_iter()
        .zip(values)
        .filter_map(|(tag, v)| Some((tag, v?)))
        .collect()
}

/// The event files in `dir` (by name: [`runs::files::EVENTS_PREFIX`]), sorted.
pub fn event_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(found),
        Err(e) => return Err(AgentError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| AgentError::io(dir, e))?;
        let name = entry.file_name();
        if name.to_string_lossy().starts_with(files::EVENTS_PREFIX) {
            found.push(entry.path());
        }
    }
    found.sort();
    Ok(found)
}

fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The event file being appended to during training.
#[derive(Debug)]
pub(super) struct EventLog {
    writer: EventWriter,
    series: Series,
}

/// What turns updates into events.
#[derive(Debug)]
struct Series {
    config: Config,
    act_dim: usize,
    /// Unix time at which the run's wall time was 0.
    epoch_s: f64,
    /// Tags whose metadata the file holds already.
    described: HashSet<&'static str>,
}

impl EventLog {
    /// The event log of a run in `out_dir` that has `wall_offset_s` of wall time behind it: for a fresh run
    /// (`resumed` false), the event files of an earlier attempt removed and a new one started; for a resumed run,
    /// the file rewritten from `metrics.csv` and `episodes.csv`, which must already be cut back to the checkpoint.
    /// `None` when `run.tensorboard` is off.
    pub(super) fn open(
        config: &Config,
        act_dim: usize,
        out_dir: &Path,
        wall_offset_s: f64,
        resumed: bool,
    ) -> Result<Option<Self>> {
        let earlier = event_files(out_dir)?;
        let on = config.run.tensorboard;
        if !on && (!resumed || earlier.is_empty()) {
            remove_all(&earlier)?;
            return Ok(None);
        }
        let now = unix_now();
        let path = out_dir.join(format!(
            "{}{}.ppo-cim",
            files::EVENTS_PREFIX,
            now.floor() as u64
        ));
        let mut series = Series {
            config: config.clone(),
            act_dim,
            epoch_s: now - wall_offset_s,
            described: HashSet::new(),
        };
        let writer = if resumed {
            let events = series.events_from_logs(out_dir)?;
            write_atomic(&path, &tfevents::encode_file(now, &events))?;
            EventWriter::append_to(&path)?
        } else {
            EventWriter::create(&path, now)?
        };
        remove_all(earlier.iter().filter(|p| **p != path))?;
        Ok(on.then_some(Self { writer, series }))
    }

    /// Appends the event of one update.
    pub(super) fn push(&mut self, point: &UpdatePoint<'_>) -> Result<()> {
        let bytes = EventWriter::encode(&self.series.event(point));
        if crate::fault::is_next(crate::fault::Point::Event) {
            // What a kill inside the write leaves: part of the record.
            self.writer.write_bytes(crate::fault::torn(&bytes))?;
        }
        crate::fault::reached(crate::fault::Point::Event);
        self.writer.write_bytes(&bytes)?;
        Ok(())
    }

    /// Makes the events written so far durable (before a checkpoint).
    pub(super) fn sync(&self) -> Result<()> {
        Ok(self.writer.sync()?)
    }
}

impl Series {
    /// One event per row of the folder's (cut back) `metrics.csv`, as the updates wrote them.
    fn events_from_logs(&mut self, out_dir: &Path) -> Result<Vec<Event>> {
        let metrics_path = out_dir.join(files::METRICS);
        let rows = read_metrics(&metrics_path)?;
        let episodes = read_episodes(&out_dir.join(files::EPISODES))?;
        let mut events = Vec::with_capacity(rows.len());
        let mut before: Option<&MetricsRow> = None;
        for row in &rows {
            let first = before.map_or(0, |b| b.episodes) as usize;
            let ended: Option<&[EpisodeRow]> = episodes.get(first..row.episodes as usize);
            let Some(ended) = ended else {
                return Err(AgentError::RunFolder {
                    path: metrics_path,
                    reason: format!(
                        "update {} counts {} episodes, episodes.csv has {} rows",
                        row.update,
                        row.episodes,
                        episodes.len()
                    ),
                });
            };
            let lengths: Vec<u32> = ended.iter().map(|e| e.length).collect();
            let done = before.map_or(0, |b| budget_done(&self.config, b));
            events.push(self.event(&UpdatePoint {
                row,
                lr_frac: lr_fraction(&self.config, done),
                episode_lengths: &lengths,
            }));
            before = Some(row);
        }
        Ok(events)
    }

    /// The event of one update; a tag's first value in the file carries its metadata.
    fn event(&mut self, point: &UpdatePoint<'_>) -> Event {
        let values = scalars(&self.config, self.act_dim, point)
            .into_iter()
            .map(|(tag, v)| Value::scalar(tag, v, self.described.insert(tag)))
            .collect();
        Event::summary(
            point.row.env_steps as i64,
            self.epoch_s + point.row.wall_time_s,
            values,
        )
    }
}

fn remove_all<'a>(paths: impl IntoIterator<Item = &'a PathBuf>) -> Result<()> {
    for path in paths {
        std::fs::remove_file(path).map_err(|e| AgentError::io(path, e))?;
    }
    Ok(())
}
