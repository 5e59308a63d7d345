//! A whole training run in a run folder: collection, updates, CSVs, checkpoints, resume, evaluation.
//!
//! [`train`] is what `cargo xtask train` and `cargo xtask reproduce` call. It writes the run-folder contract
//! (`config.toml`, `metrics.csv`, `episodes.csv`, `checkpoint.bin`, `run.json`, then `eval.json` last) and resumes
//! when the folder holds an unfinished run of the same configuration.
//!
//! **Random streams.** Every stream derives from the run's seed by SplitMix64 with a distinct stream number:
//! network initialisation, the training RNG (action noise, minibatch shuffles; checkpointed), the environment's
//! reset stream (the env's own ChaCha8 RNG, seeded once and checkpointed), and — independent of all of these — the
//! evaluation environment and evaluation action noise. Same seed and config ⇒ identical files (apart from
//! wall-time columns) on the same machine.
//!
//! **Checkpoints and the environment.** Checkpoints are taken right after an update (every
//! `run.checkpoint_every` updates and at the end). Under the episode-triggered profiles that is an episode
//! boundary; under `rollout` batching it can be mid-episode. Rather than serialising simulator state, the
//! checkpoint stores the env RNG as it was *before the current episode's reset* and the actions taken in the
//! episode so far; resuming resets with that RNG and replays the actions, which reproduces the simulator state
//! exactly because the simulators are deterministic. Observation statistics are restored from the checkpoint, not
//! re-updated during the replay.

use std::path::{Path, PathBuf};
use std::time::Instant;

use nn::{Adam, SingleScratch};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use envs::{Env, EnvRng, Task};

use crate::config::{BudgetUnit, Config, Trigger};
use crate::episode_terms::{EpisodeAccumulator, EpisodeTerms};
use crate::error::{AgentError, Result};
use crate::lock::RunLock;
use crate::normalizer::{ObsNormalizer, RewardScaler};
use crate::objective::Coefficient;
use crate::policy::{Critic, Policy};
use crate::profile::TaskFacts;
use crate::record::{
    CsvAppender, EPISODES_HEADER, EpisodeRow, EvalResult, METRICS_HEADER, MetricsRow, RunInfo,
    machine_description, read_json, write_atomic, write_json,
};
use crate::trainer::{Agent, Rollout, sample_action};

/// The checkpoint container's kind tag (format of [`RunState`]).
pub const CHECKPOINT_KIND: &str = "agents-run-v1";

/// Stream numbers of the derived seeds.
mod stream {
    pub const INIT: u64 = 1;
    pub const TRAIN: u64 = 2;
    pub const ENV: u64 = 3;
    pub const EVAL_ENV: u64 = 4;
    pub const EVAL_ACTIONS: u64 = 5;
}

fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The seed of stream `stream` of a run seeded with `seed`.
pub fn stream_seed(seed: u64, stream: u64) -> u64 {
    splitmix64(seed ^ splitmix64(stream.wrapping_mul(0xD1B5_4A32_D192_ED03)))
}

/// What `config.toml` records beside the configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Facts {
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// MuJoCo version string (`none` for Pendulum).
    pub mujoco_version: String,
}

/// Facts about `task` from `envs` (for profile resolution).
pub fn task_facts(task: &str) -> Result<TaskFacts> {
    let t = parse_task(task)?;
    let spec = t.spec();
    Ok(TaskFacts {
        max_episode_steps: spec.max_episode_steps as u32,
        n_actions: spec.act_dim,
    })
}

fn parse_task(task: &str) -> Result<Task> {
    task.parse::<Task>().map_err(|e| AgentError::UnknownTask {
        name: task.to_owned(),
        reason: e.to_string(),
    })
}

fn make_env(config: &Config) -> Result<(Task, Box<dyn Env + Send>)> {
    let task = parse_task(&config.task)?;
    let env = envs::make_with_limit(task, config.run.episode_cap as usize)
        .map_err(|e| AgentError::Env(e.to_string()))?;
    Ok((task, env))
}

/// `config.toml` text: the configuration, then the `[facts]` table.
pub fn config_file_text(config: &Config, facts: &Facts) -> String {
    let mut text = config.to_toml_string();
    let facts_toml = toml::to_string(facts).unwrap_or_default();
    text.push_str("\n[facts]\n");
    text.push_str(&facts_toml);
    text
}

/// Reads a run folder's `config.toml`.
pub fn read_config_file(path: &Path) -> Result<(Config, Option<Facts>)> {
    let text = std::fs::read_to_string(path).map_err(|e| AgentError::io(path, e))?;
    let bad = |reason: String| AgentError::RunFolder {
        path: path.to_owned(),
        reason,
    };
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| bad(e.message().to_owned()))?;
    let facts = match table.remove("facts") {
        Some(v) => Some(v.try_into::<Facts>().map_err(|e| bad(e.to_string()))?),
        None => None,
    };
    let config: Config = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| bad(e.message().to_owned()))?;
    Ok((config, facts))
}

/// Checks that the run folder `dir`'s recorded `config.toml` is `config`: [`AgentError::ConfigMismatch`] names the
/// first differing dotted key with both values. Returns the recorded facts. Used before training into a folder and
/// before `reproduce` reuses a finished run, so that no result is ever reused under another configuration.
pub fn check_recorded_config(dir: &Path, config: &Config) -> Result<Option<Facts>> {
    let (stored, facts) = read_config_file(&dir.join(files::CONFIG))?;
    match stored.first_difference(config) {
        Some((key, stored, requested)) => Err(AgentError::ConfigMismatch {
            dir: dir.to_owned(),
            key,
            stored,
            requested,
        }),
        None => Ok(facts),
    }
}

/// The in-progress episode, as a checkpoint stores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct EpisodeProgress {
    /// The env RNG before this episode's reset.
    start_rng: EnvRng,
    /// Env actions taken so far (clipped, as passed to `step`), length × n.
    actions: Vec<f64>,
    /// Undiscounted return so far.
    ret: f64,
    /// Steps so far.
    len: u32,
}

/// Everything a resumed run needs (the checkpoint payload).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunState {
    config_toml: String,
    policy: Policy,
    critic: Critic,
    actor_adam: Adam,
    log_std_adam: Adam,
    critic_adam: Adam,
    objective_state: Vec<f64>,
    obs_norm: ObsNormalizer,
    reward_scaler: RewardScaler,
    train_rng: ChaCha8Rng,
    updates: u64,
    episodes: u64,
    env_steps: u64,
    metrics_rows: u64,
    episode_rows: u64,
    wall_time_s: f64,
    episode: EpisodeProgress,
    finished: bool,
}

/// Reported to the progress callback after every update.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Updates done.
    pub updates: u64,
    /// Training episodes finished.
    pub episodes: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Fraction of the budget done, in [0, 1].
    pub fraction: f64,
    /// Return of the most recent finished episode.
    pub last_return: Option<f64>,
    /// Wall time of this process so far (seconds).
    pub elapsed_s: f64,
    /// Training episodes restored from the checkpoint when this process started (0 for a fresh run): a rate or an
    /// ETA counts `episodes - restored_episodes` against `elapsed_s`, so a resumed run does not look faster.
    pub restored_episodes: u64,
    /// Environment steps restored from the checkpoint when this process started (0 for a fresh run).
    pub restored_env_steps: u64,
}

/// What [`train`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// The run folder.
    pub out_dir: PathBuf,
    /// `run.json`'s content.
    pub info: RunInfo,
    /// `eval.json`'s content.
    pub eval: EvalResult,
    /// Whether this call resumed an earlier, interrupted run.
    pub resumed: bool,
    /// Whether the run was already finished (nothing was trained).
    pub already_finished: bool,
}

/// The file names of the run-folder contract.
pub mod files {
    /// Resolved configuration.
    pub const CONFIG: &str = "config.toml";
    /// Run facts and counters.
    pub const RUN: &str = "run.json";
    /// One row per update.
    pub const METRICS: &str = "metrics.csv";
    /// One row per training episode.
    pub const EPISODES: &str = "episodes.csv";
    /// Evaluation, written last.
    pub const EVAL: &str = "eval.json";
    /// Resumable state.
    pub const CHECKPOINT: &str = "checkpoint.bin";
    /// The owner's lock (see [`crate::lock`]).
    pub const LOCK: &str = crate::lock::LOCK_FILE;
}

/// The part of the training loop's state that a checkpoint restores or a fresh start initialises.
struct Start {
    env: Box<dyn Env + Send>,
    agent: Agent,
    obs_norm: ObsNormalizer,
    reward_scaler: RewardScaler,
    train_rng: ChaCha8Rng,
    updates: u64,
    episodes: u64,
    env_steps: u64,
    wall_offset_s: f64,
    episode: EpisodeProgress,
    metrics: CsvAppender,
    episodes_csv: CsvAppender,
}

/// What the run does before its first rollout.
enum FirstStep {
    /// Resume mid-episode: replay the checkpointed episode's actions.
    ReplayEpisode,
    /// Resume of a run checkpointed as finished: nothing to replay.
    Nothing,
    /// A fresh run: reset the environment.
    StartEpisode,
}

/// The training loop's state.
struct Runner {
    config: Config,
    config_toml: String,
    facts: Facts,
    out_dir: PathBuf,
    env: Box<dyn Env + Send>,
    agent: Agent,
    obs_norm: ObsNormalizer,
    reward_scaler: RewardScaler,
    train_rng: ChaCha8Rng,
    updates: u64,
    episodes: u64,
    env_steps: u64,
    wall_offset_s: f64,
    started: Instant,
    episode: EpisodeProgress,
    metrics: CsvAppender,
    episodes_csv: CsvAppender,
    last_row: Option<String>,
    last_return: Option<f64>,
    /// The environment's current (raw) observation.
    obs_raw: Vec<f64>,
    low: Vec<f64>,
    high: Vec<f64>,
}

impl Runner {
    fn wall_time(&self) -> f64 {
        self.wall_offset_s + self.started.elapsed().as_secs_f64()
    }

    fn budget_done(&self) -> u64 {
        match self.config.run.budget_unit {
            BudgetUnit::Episodes => self.episodes,
            BudgetUnit::EnvSteps => self.env_steps,
        }
    }

    fn finished(&self) -> bool {
        self.budget_done() >= self.config.run.budget
    }

    fn fraction(&self) -> f64 {
        (self.budget_done() as f64 / self.config.run.budget as f64).min(1.0)
    }

    /// Starts an episode: remember the RNG, reset, count the first observation.
    fn start_episode(&mut self) {
        self.episode = EpisodeProgress {
            start_rng: self.env.rng().clone(),
            actions: Vec::new(),
            ret: 0.0,
            len: 0,
        };
        let obs = self.env.reset(None);
        self.obs_raw.clear();
        self.obs_raw.extend_from_slice(obs);
        self.obs_norm.update(&self.obs_raw);
    }

    /// Restores the env to the checkpointed point of the current episode (reset with the saved RNG, replay).
    fn replay_episode(&mut self) -> Result<()> {
        self.env.set_rng(self.episode.start_rng.clone());
        let obs = self.env.reset(None);
        self.obs_raw.clear();
        self.obs_raw.extend_from_slice(obs);
        let n = self.low.len();
        let actions = std::mem::take(&mut self.episode.actions);
        for (i, a) in actions.chunks(n).enumerate() {
            let step = self
                .env
                .step(a)
                .map_err(|e| AgentError::Env(e.to_string()))?;
            if step.terminated || step.truncated {
                return Err(AgentError::Checkpoint {
                    path: self.out_dir.join(files::CHECKPOINT),
                    reason: format!(
                        "replaying the current episode ended it at step {i}: the env is not deterministic"
                    ),
                });
            }
            self.obs_raw.clear();
            self.obs_raw.extend_from_slice(step.obs);
        }
        self.episode.actions = actions;
        Ok(())
    }

    fn check_obs(&self, obs: &[f64]) -> Result<()> {
        if let Some((i, &v)) = obs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AgentError::NonFiniteEnv {
                what: format!("observation[{i}]"),
                value: v,
                env_step: self.env_steps,
                episode: self.episodes,
            });
        }
        Ok(())
    }

    /// Collects transitions until the batch trigger fires. Returns the mean-return list of finished episodes.
    fn collect(&mut self, rollout: &mut Rollout, finished_returns: &mut Vec<f64>) -> Result<()> {
        let n = self.low.len();
        let obs_dim = self.obs_raw.len();
        let mut obs_f32 = vec![0.0f32; obs_dim];
        let mut next_f32 = vec![0.0f32; obs_dim];
        let mut mean = vec![0.0; n];
        let mut log_std = vec![0.0; n];
        let mut action = vec![0.0; n];
        let mut env_action = vec![0.0; n];
        let mut scratch = SingleScratch::for_network(self.agent.policy().net());
        let batch_size = self.config.update.batch_size;
        let trigger = self.config.update.trigger;
        loop {
            self.obs_norm.apply(&self.obs_raw, &mut obs_f32);
            self.agent
                .policy()
                .act(&obs_f32, &mut scratch, &mut mean, &mut log_std)?;
            sample_action(&mut self.train_rng, &mean, &log_std, &mut action);
            env_action.copy_from_slice(&action);
            if self.config.policy.clip_actions {
                clip_to_box(&mut env_action, &self.low, &self.high);
            }
            let (reward, terminated, truncated) = {
                let step = self
                    .env
                    .step(&env_action)
                    .map_err(|e| AgentError::Env(e.to_string()))?;
                self.obs_raw.clear();
                self.obs_raw.extend_from_slice(step.obs);
                (step.reward, step.terminated, step.truncated)
            };
            if !reward.is_finite() {
                return Err(AgentError::NonFiniteEnv {
                    what: "reward".into(),
                    value: reward,
                    env_step: self.env_steps,
                    episode: self.episodes,
                });
            }
            self.check_obs(&self.obs_raw)?;
            self.obs_norm.update(&self.obs_raw);
            let ended = terminated || truncated;
            let scaled = self.reward_scaler.scale(reward, ended);
            rollout.push(&obs_f32, &action, scaled, terminated, truncated);
            self.episode.actions.extend_from_slice(&env_action);
            self.episode.ret += reward;
            self.episode.len += 1;
            self.env_steps += 1;
            if truncated && !terminated {
                self.obs_norm.apply(&self.obs_raw, &mut next_f32);
                rollout.push_bootstrap(&next_f32);
            }
            if ended {
                let row = EpisodeRow {
                    episode: self.episodes,
                    env_steps: self.env_steps,
                    ret: self.episode.ret,
                    length: self.episode.len,
                    terminated,
                };
                self.episodes_csv.push(&row.to_csv())?;
                finished_returns.push(self.episode.ret);
                self.last_return = Some(self.episode.ret);
                self.episodes += 1;
            }
            let budget_hit = self.finished();
            let fire = budget_hit
                || match trigger {
                    Trigger::Rollout => rollout.len() >= batch_size,
                    Trigger::EpisodeEndOrFull => ended || rollout.len() >= batch_size,
                    Trigger::EpisodeEndAtLeast => ended && rollout.len() >= batch_size,
                };
            if fire && !ended {
                self.obs_norm.apply(&self.obs_raw, &mut next_f32);
                rollout.push_bootstrap(&next_f32);
            }
            if ended && !budget_hit {
                self.start_episode();
            }
            if fire {
                return Ok(());
            }
        }
    }

    fn row(&self, stats: &crate::trainer::UpdateStats, finished_returns: &[f64]) -> MetricsRow {
        let (beta, alpha) = match stats.coefficient {
            Coefficient::None => (None, None),
            Coefficient::Beta(b) => (Some(b), None),
            Coefficient::Alpha(a) => (None, Some(a)),
        };
        MetricsRow {
            update: self.updates,
            episodes: self.episodes,
            env_steps: self.env_steps,
            mean_train_return: (!finished_returns.is_empty())
                .then(|| finished_returns.iter().sum::<f64>() / finished_returns.len() as f64),
            surrogate: stats.surrogate,
            kl_old_new: stats.kl_old_new,
            kl_new_old: stats.kl_new_old,
            delta_kl: stats.kl_old_new - stats.kl_new_old,
            theorem1_bound: stats.theorem1_bound,
            cim2_params: stats.cim2_params,
            cim2_outputs: stats.cim2_outputs,
            beta,
            alpha,
            entropy: stats.entropy,
            value_loss: stats.value_loss,
            explained_variance: stats.explained_variance,
            clip_fraction: stats.clip_fraction,
            wall_time_s: self.wall_time(),
        }
    }

    fn state(&self, finished: bool) -> RunState {
        RunState {
            config_toml: self.config_toml.clone(),
            policy: self.agent.policy.clone(),
            critic: self.agent.critic.clone(),
            actor_adam: self.agent.actor_adam.clone(),
            log_std_adam: self.agent.log_std_adam.clone(),
            critic_adam: self.agent.critic_adam.clone(),
            objective_state: self.agent.objective.state(),
            obs_norm: self.obs_norm.clone(),
            reward_scaler: self.reward_scaler.clone(),
            train_rng: self.train_rng.clone(),
            updates: self.updates,
            episodes: self.episodes,
            env_steps: self.env_steps,
            metrics_rows: self.metrics.rows(),
            episode_rows: self.episodes_csv.rows(),
            wall_time_s: self.wall_time(),
            episode: self.episode.clone(),
            finished,
        }
    }

    fn checkpoint(&self, finished: bool) -> Result<()> {
        self.metrics.sync()?;
        self.episodes_csv.sync()?;
        let path = self.out_dir.join(files::CHECKPOINT);
        let state = self.state(finished);
        if crate::fault::is_next(crate::fault::Point::Checkpoint) {
            // What a kill inside nn's atomic write leaves: a partial temporary file beside the intact old checkpoint.
            if let Ok(bytes) = nn::checkpoint::encode_to_vec(CHECKPOINT_KIND, &state) {
                let partial = self.out_dir.join(".checkpoint.bin.tmp.fault");
                let _ = std::fs::write(partial, &bytes[..bytes.len() / 2]);
            }
        }
        crate::fault::reached(crate::fault::Point::Checkpoint);
        nn::checkpoint::save_atomic(&path, CHECKPOINT_KIND, &state).map_err(|e| {
            AgentError::Checkpoint {
                path: path.clone(),
                reason: e.to_string(),
            }
        })
    }

    fn run_info(&self, finished: bool) -> RunInfo {
        RunInfo {
            profile: self.config.profile.clone(),
            task: self.config.task.clone(),
            algo: self.config.algo.to_string(),
            seed: self.config.seed,
            obs_dim: Some(self.facts.obs_dim),
            act_dim: Some(self.facts.act_dim),
            mujoco_version: Some(self.facts.mujoco_version.clone()),
            episode_cap: Some(self.config.run.episode_cap),
            train_episodes: Some(self.episodes),
            wall_time_s: Some(self.wall_time()),
            env_steps: Some(self.env_steps),
            updates: Some(self.updates),
            finished: Some(finished),
            machine: Some(machine_description()),
            variant: self.config.variant.clone(),
        }
    }
}

/// SB3's convention: the env receives the sample clipped to the action box.
fn clip_to_box(action: &mut [f64], low: &[f64], high: &[f64]) {
    for ((a, &l), &h) in action.iter_mut().zip(low).zip(high) {
        *a = a.clamp(l, h);
    }
}

fn load_state(path: &Path) -> Result<RunState> {
    nn::checkpoint::load::<RunState>(path, CHECKPOINT_KIND).map_err(|e| AgentError::Checkpoint {
        path: path.to_owned(),
        reason: e.to_string(),
    })
}

/// Trains the run `config` describes in `out_dir` (created if needed), calling `progress` after every update.
///
/// - A folder with `eval.json` and the same configuration is a finished run: nothing is trained, its summary is
///   returned.
/// - A folder with `checkpoint.bin` and the same configuration is resumed; the CSVs are cut back to the checkpoint's
///   row counts so no row is duplicated.
/// - A folder whose `config.toml` differs from `config` is refused with [`AgentError::ConfigMismatch`].
/// - A NaN loss stops the run with [`AgentError::NonFiniteLoss`] (update index, last metrics row); the last good
///   checkpoint is kept.
pub fn train(
    config: &Config,
    out_dir: &Path,
    progress: impl FnMut(&Progress),
) -> Result<RunSummary> {
    train_with_env(config, out_dir, &|| Ok(make_env(config)?.1), progress)
}

/// An environment factory: called once for training and once for evaluation.
pub type EnvFactory<'a> = dyn Fn() -> Result<Box<dyn Env + Send>> + 'a;

/// [`train`] with environments from `make_env` instead of `envs::make_with_limit(config.task, episode_cap)`, e.g. a
/// wrapped or custom task. The factory must build the same (deterministic) environment each time; `config.task`
/// still names the run and must be a registered task.
pub fn train_with_env(
    config: &Config,
    out_dir: &Path,
    make_env: &EnvFactory<'_>,
    mut progress: impl FnMut(&Progress),
) -> Result<RunSummary> {
    config.validate()?;
    let task = parse_task(&config.task)?;
    let env = make_env()?;
    let low = env.action_space().low().to_vec();
    let high = env.action_space().high().to_vec();
    let facts = Facts {
        obs_dim: env.observation_space().dim(),
        act_dim: env.action_space().dim(),
        mujoco_version: task.mujoco_version(),
    };
    std::fs::create_dir_all(out_dir).map_err(|e| AgentError::io(out_dir, e))?;
    // Held until this function returns: a second process on the folder would replace the CSVs under this one.
    let _lock = RunLock::acquire(out_dir)?;
    let config_path = out_dir.join(files::CONFIG);
    let config_toml = config_file_text(config, &facts);
    if config_path.exists() {
        let stored_facts = check_recorded_config(out_dir, config)?;
        if let Some(sf) = stored_facts
            && sf != facts
        {
            return Err(AgentError::ConfigMismatch {
                dir: out_dir.to_owned(),
                key: "facts".into(),
                stored: format!("{sf:?}"),
                requested: format!("{facts:?}"),
            });
        }
        let eval_path = out_dir.join(files::EVAL);
        if eval_path.exists() {
            let info: RunInfo = read_json(&out_dir.join(files::RUN))?;
            let eval: EvalResult = read_json(&eval_path)?;
            return Ok(RunSummary {
                out_dir: out_dir.to_owned(),
                info,
                eval,
                resumed: false,
                already_finished: true,
            });
        }
    }
    let checkpoint_path = out_dir.join(files::CHECKPOINT);
    let resume = if checkpoint_path.exists() {
        Some(load_state(&checkpoint_path)?)
    } else {
        None
    };
    let resumed = resume.is_some();

    // Only what a checkpoint restores differs between a resume and a fresh start; the Runner is built once from it.
    let (start, first_step) = match resume {
        Some(state) => {
            if state.config_toml != config_toml {
                return Err(AgentError::Checkpoint {
                    path: checkpoint_path,
                    reason: "written by another configuration (its recorded config.toml differs)"
                        .into(),
                });
            }
            let restored = |reason: String| AgentError::Checkpoint {
                path: checkpoint_path.clone(),
                reason,
            };
            state.obs_norm.check(facts.obs_dim).map_err(restored)?;
            state.reward_scaler.check().map_err(restored)?;
            let mut policy = state.policy;
            policy.after_load();
            let mut agent = Agent::from_parts(
                config,
                policy,
                state.critic,
                state.actor_adam,
                state.log_std_adam,
                state.critic_adam,
            )?;
            agent
                .objective
                .set_state(&state.objective_state)
                .map_err(|e| match e {
                    AgentError::Checkpoint { reason, .. } => restored(reason),
                    other => other,
                })?;
            let metrics = CsvAppender::open(
                &out_dir.join(files::METRICS),
                METRICS_HEADER,
                state.metrics_rows,
            )?;
            let episodes_csv = CsvAppender::open(
                &out_dir.join(files::EPISODES),
                EPISODES_HEADER,
                state.episode_rows,
            )?;
            let start = Start {
                env,
                agent,
                obs_norm: state.obs_norm,
                reward_scaler: state.reward_scaler,
                train_rng: state.train_rng,
                updates: state.updates,
                episodes: state.episodes,
                env_steps: state.env_steps,
                wall_offset_s: state.wall_time_s,
                episode: state.episode,
                metrics,
                episodes_csv,
            };
            let first_step = if state.finished {
                FirstStep::Nothing
            } else {
                FirstStep::ReplayEpisode
            };
            (start, first_step)
        }
        None => {
            write_atomic(&config_path, config_toml.as_bytes())?;
            let mut init_rng = ChaCha8Rng::seed_from_u64(stream_seed(config.seed, stream::INIT));
            let agent = Agent::new(config, facts.obs_dim, &low, &high, &mut init_rng)?;
            let metrics = CsvAppender::open(&out_dir.join(files::METRICS), METRICS_HEADER, 0)?;
            let episodes_csv =
                CsvAppender::open(&out_dir.join(files::EPISODES), EPISODES_HEADER, 0)?;
            // A crash before the first checkpoint leaves rows behind: start the CSVs again from their headers.
            crate::record::truncate_csv(&out_dir.join(files::METRICS), METRICS_HEADER, 0)?;
            crate::record::truncate_csv(&out_dir.join(files::EPISODES), EPISODES_HEADER, 0)?;
            let mut env = env;
            env.set_rng(EnvRng::from_seed(stream_seed(config.seed, stream::ENV)));
            let start = Start {
                env,
                agent,
                obs_norm: ObsNormalizer::new(
                    facts.obs_dim,
                    config.normalize.obs,
                    config.normalize.obs_clip,
                ),
                reward_scaler: RewardScaler::new(
                    config.normalize.reward_scale,
                    config.advantage.gamma,
                    config.normalize.reward_clip,
                ),
                train_rng: ChaCha8Rng::seed_from_u64(stream_seed(config.seed, stream::TRAIN)),
                updates: 0,
                episodes: 0,
                env_steps: 0,
                wall_offset_s: 0.0,
                episode: EpisodeProgress {
                    start_rng: EnvRng::from_seed(0),
                    actions: Vec::new(),
                    ret: 0.0,
                    len: 0,
                },
                metrics,
                episodes_csv,
            };
            (start, FirstStep::StartEpisode)
        }
    };
    let mut runner = Runner {
        config: config.clone(),
        config_toml,
        facts: facts.clone(),
        out_dir: out_dir.to_owned(),
        env: start.env,
        agent: start.agent,
        obs_norm: start.obs_norm,
        reward_scaler: start.reward_scaler,
        train_rng: start.train_rng,
        updates: start.updates,
        episodes: start.episodes,
        env_steps: start.env_steps,
        wall_offset_s: start.wall_offset_s,
        started: Instant::now(),
        episode: start.episode,
        metrics: start.metrics,
        episodes_csv: start.episodes_csv,
        last_row: None,
        last_return: None,
        obs_raw: Vec::new(),
        low,
        high,
    };
    match first_step {
        FirstStep::ReplayEpisode => runner.replay_episode()?,
        FirstStep::StartEpisode => runner.start_episode(),
        FirstStep::Nothing => {}
    }

    let (restored_episodes, restored_env_steps) = (runner.episodes, runner.env_steps);
    let mut rollout = Rollout::new(facts.obs_dim, facts.act_dim);
    let mut finished_returns = Vec::new();
    while !runner.finished() {
        let lr_frac = if config.optim.anneal_lr {
            1.0 - runner.fraction()
        } else {
            1.0
        };
        rollout.clear();
        finished_returns.clear();
        runner.collect(&mut rollout, &mut finished_returns)?;
        let stats = runner
            .agent
            .update(&rollout, &mut runner.train_rng, lr_frac, runner.updates)
            .map_err(|e| match e {
                AgentError::NonFiniteLoss { what, update, .. } => AgentError::NonFiniteLoss {
                    what,
                    update,
                    last_row: runner.last_row.clone().unwrap_or_else(|| "none".into()),
                },
                other => other,
            })?;
        let row = runner.row(&stats, &finished_returns).to_csv();
        runner.metrics.push(&row)?;
        crate::fault::reached(crate::fault::Point::Update);
        runner.last_row = Some(row);
        runner.updates += 1;
        let every = config.run.checkpoint_every;
        if every > 0 && runner.updates.is_multiple_of(every) && !runner.finished() {
            runner.checkpoint(false)?;
        }
        progress(&Progress {
            updates: runner.updates,
            episodes: runner.episodes,
            env_steps: runner.env_steps,
            fraction: runner.fraction(),
            last_return: runner.last_return,
            elapsed_s: runner.started.elapsed().as_secs_f64(),
            restored_episodes,
            restored_env_steps,
        });
    }
    runner.checkpoint(true)?;
    let info = runner.run_info(true);
    write_json(&out_dir.join(files::RUN), &info)?;
    let eval = evaluate_both_in(
        config,
        make_env,
        runner.agent.policy(),
        &runner.obs_norm,
        config.eval.episodes,
        None,
    )?;
    write_json(&out_dir.join(files::EVAL), &eval)?;
    // After eval.json: a crash in between leaves a finished run without a record, which `cargo xtask record`
    // writes later from the same files.
    crate::run_record::RunRecord::from_run_dir(out_dir, None)?.write(out_dir)?;
    Ok(RunSummary {
        out_dir: out_dir.to_owned(),
        info,
        eval,
        resumed,
        already_finished: false,
    })
}

/// Runs `episodes` test episodes of `policy` (frozen observation statistics), with the evaluation seed streams of
/// `config.seed` (independent of training). Deterministic: the mean action; otherwise sampled actions. Actions are
/// clipped to the box as in training when `policy.clip_actions`.
pub fn evaluate(
    config: &Config,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    deterministic: bool,
) -> Result<EvalResult> {
    evaluate_in(
        config,
        make_env(config)?.1,
        policy,
        obs_norm,
        episodes,
        deterministic,
        None,
    )
}

/// [`evaluate`] in the Table-3 mode `config.eval.deterministic` (the top level of the result, bit-identical to an
/// evaluation in that mode alone) and then in the other mode (`other_mode`). Both modes reset a fresh environment
/// from the same evaluation stream, so they face the same initial states; the stochastic mode draws its action noise
/// from the evaluation-actions stream, which the deterministic mode never touches.
pub fn evaluate_both(
    config: &Config,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
) -> Result<EvalResult> {
    evaluate_both_in(
        config,
        &|| Ok(make_env(config)?.1),
        policy,
        obs_norm,
        episodes,
        None,
    )
}

fn evaluate_both_in(
    config: &Config,
    make_env: &EnvFactory<'_>,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    mut terms: Option<&mut Vec<EpisodeTerms>>,
) -> Result<EvalResult> {
    let primary = config.eval.deterministic;
    let mut eval = evaluate_in(
        config,
        make_env()?,
        policy,
        obs_norm,
        episodes,
        primary,
        terms.as_deref_mut(),
    )?;
    let other = evaluate_in(
        config,
        make_env()?,
        policy,
        obs_norm,
        episodes,
        !primary,
        terms,
    )?;
    eval.other_mode = Some(Box::new(other));
    Ok(eval)
}

fn evaluate_in(
    config: &Config,
    mut env: Box<dyn Env + Send>,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    deterministic: bool,
    mut terms: Option<&mut Vec<EpisodeTerms>>,
) -> Result<EvalResult> {
    env.set_rng(EnvRng::from_seed(stream_seed(
        config.seed,
        stream::EVAL_ENV,
    )));
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(config.seed, stream::EVAL_ACTIONS));
    let n = policy.n_actions();
    let (low, high) = (
        env.action_space().low().to_vec(),
        env.action_space().high().to_vec(),
    );
    let mut scratch = SingleScratch::for_network(policy.net());
    let mut obs_raw = Vec::new();
    let mut obs = vec![0.0f32; env.observation_space().dim()];
    let (mut mean, mut log_std, mut action) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // Capacity capped: `episodes` is user input, and a huge count must fail as slowly as it runs, not abort here.
    let mut returns = Vec::with_capacity((episodes as usize).min(1 << 16));
    let (mut saturated, mut components) = (0u64, 0u64);
    let tolerance: Vec<f64> = low
        .iter()
        .zip(&high)
        .map(|(l, h)| crate::record::SATURATION_TOLERANCE * (h - l))
        .collect();
    for episode in 0..episodes {
        obs_raw.clear();
        obs_raw.extend_from_slice(env.reset(None));
        let mut ret = 0.0;
        let mut detail = terms
            .is_some()
            .then(|| EpisodeAccumulator::new(deterministic, episode));
        loop {
            obs_norm.apply(&obs_raw, &mut obs);
            policy.act(&obs, &mut scratch, &mut mean, &mut log_std)?;
            if let Some(d) = detail.as_mut() {
                d.add_log_std(&log_std);
            }
            if deterministic {
                action.copy_from_slice(&mean);
            } else {
                sample_action(&mut rng, &mean, &log_std, &mut action);
            }
            let mut saturated_now = 0;
            for (((a, l), h), t) in action.iter().zip(&low).zip(&high).zip(&tolerance) {
                saturated_now += u64::from(*a <= l + t || *a >= h - t);
            }
            saturated += saturated_now;
            components += n as u64;
            if let Some(d) = detail.as_mut() {
                d.add_saturation(saturated_now, n as u64);
            }
            if config.policy.clip_actions {
                clip_to_box(&mut action, &low, &high);
            }
            let step = env
                .step(&action)
                .map_err(|e| AgentError::Env(e.to_string()))?;
            if !step.reward.is_finite() {
                return Err(AgentError::NonFiniteEnv {
                    what: "reward (evaluation)".into(),
                    value: step.reward,
                    env_step: 0,
                    episode: u64::from(episode),
                });
            }
            ret += step.reward;
            if let Some(d) = detail.as_mut() {
                d.add_step(&step);
            }
            obs_raw.clear();
            obs_raw.extend_from_slice(step.obs);
            if step.terminated || step.truncated {
                break;
            }
        }
        returns.push(ret);
        if let (Some(sink), Some(d)) = (terms.as_deref_mut(), detail) {
            sink.push(d.finish());
        }
        crate::fault::reached(crate::fault::Point::Eval);
    }
    let mut result = EvalResult::from_returns(returns, deterministic);
    result.saturated = Some(saturated as f64 / components.max(1) as f64);
    Ok(result)
}

/// Evaluates the policy saved in a run folder (its final `checkpoint.bin`) over `episodes` test episodes.
pub fn evaluate_run(run_dir: &Path, episodes: u32, deterministic: bool) -> Result<EvalResult> {
    let (config, _) = read_config_file(&run_dir.join(files::CONFIG))?;
    // A run being trained has a checkpoint that is replaced under us; refuse rather than evaluate a moving target.
    let _lock = RunLock::acquire(run_dir)?;
    let state = load_state(&run_dir.join(files::CHECKPOINT))?;
    if episodes == 0 {
        return Err(AgentError::out_of_range("--episodes", 0, "an integer ≥ 1"));
    }
    let mut policy = state.policy;
    policy.after_load();
    evaluate(&config, &policy, &state.obs_norm, episodes, deterministic)
}

/// [`evaluate_run`] in both modes with the run's own test-episode count: what `eval.json` holds for a run trained
/// with evaluation in both modes (the top level in the Table-3 mode, bit-identical to the one written after
/// training).
/// `episodes` overrides the count (`None`: the run's `eval.episodes`).
pub fn evaluate_run_both(run_dir: &Path, episodes: Option<u32>) -> Result<EvalResult> {
    let (config, _) = read_config_file(&run_dir.join(files::CONFIG))?;
    let _lock = RunLock::acquire(run_dir)?;
    let state = load_state(&run_dir.join(files::CHECKPOINT))?;
    if episodes == Some(0) {
        return Err(AgentError::out_of_range("--episodes", 0, "an integer ≥ 1"));
    }
    let mut policy = state.policy;
    policy.after_load();
    let episodes = episodes.unwrap_or(config.eval.episodes);
    evaluate_both(&config, &policy, &state.obs_norm, episodes)
}

/// [`evaluate_run_both`], also returning every test episode of both modes broken down (Table-3 mode first): the
/// returns are those of [`evaluate_run_both`], bit for bit.
pub fn evaluate_run_terms(
    run_dir: &Path,
    episodes: Option<u32>,
) -> Result<(EvalResult, Vec<EpisodeTerms>)> {
    let (config, _) = read_config_file(&run_dir.join(files::CONFIG))?;
    let state = load_state(&run_dir.join(files::CHECKPOINT))?;
    if episodes == Some(0) {
        return Err(AgentError::out_of_range("--episodes", 0, "an integer ≥ 1"));
    }
    let mut policy = state.policy;
    policy.after_load();
    let episodes = episodes.unwrap_or(config.eval.episodes);
    let mut terms = Vec::with_capacity(2 * episodes as usize);
    let eval = evaluate_both_in(
        &config,
        &|| Ok(make_env(&config)?.1),
        &policy,
        &state.obs_norm,
        episodes,
        Some(&mut terms),
    )?;
    Ok((eval, terms))
}

/// The final actor parameters of a run folder (its checkpoint), for inspection and tests.
pub fn load_policy(run_dir: &Path) -> Result<Policy> {
    let mut p = load_state(&run_dir.join(files::CHECKPOINT))?.policy;
    p.after_load();
    Ok(p)
}

/// Whether a run folder's checkpoint says training finished.
pub fn checkpoint_finished(run_dir: &Path) -> Result<bool> {
    Ok(load_state(&run_dir.join(files::CHECKPOINT))?.finished)
}

/// Resolves a profile for a task and algorithm, applies a TOML file and `--set` overrides in that order, and
/// validates the result: the configuration `cargo xtask train` runs.
pub fn resolve_config(
    profile: &str,
    task: &str,
    algo: crate::config::Algo,
    seed: u64,
    config_file: Option<&Path>,
    sets: &[(String, String)],
) -> Result<Config> {
    let facts = task_facts(task)?;
    let mut config = crate::profile::resolve(profile, task, algo, seed, facts)?;
    // An override of what the flags name would train one run under another's name (and folder).
    let contradiction = |config: &Config, source_name: &str| -> Result<()> {
        let checks = [
            ("task", config.task.clone(), "--task", task.to_owned()),
            ("algo", config.algo.to_string(), "--algo", algo.to_string()),
            ("seed", config.seed.to_string(), "--seed", seed.to_string()),
            (
                "profile",
                config.profile.clone(),
                "--profile",
                profile.to_owned(),
            ),
        ];
        match checks.into_iter().find(|(_, set, _, given)| set != given) {
            Some((key, overridden, flag, given)) => Err(AgentError::Contradiction {
                key: key.to_owned(),
                overridden,
                source_name: source_name.to_owned(),
                flag: flag.to_owned(),
                given,
            }),
            None => Ok(()),
        }
    };
    if let Some(path) = config_file {
        config.apply_toml_file(path)?;
        contradiction(&config, &path.display().to_string())?;
    }
    for (k, v) in sets {
        config.apply_set(k, v)?;
        contradiction(&config, "--set")?;
    }
    config.validate()?;
    Ok(config)
}
