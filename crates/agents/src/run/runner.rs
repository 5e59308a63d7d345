//! The training loop: collecting transitions until the batch trigger fires, one update per batch, a metrics row
//! and a checkpoint after updates, over a state that is either freshly initialised or restored from a checkpoint.
//! One environment is stepped here; several (`run.num_envs` > 1) are a pool (`batched`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use nn::SingleScratch;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use envs::pool::EnvPool;
use envs::{Env, EnvRng};

use crate::config::{BudgetUnit, Config, Trigger};
use crate::error::{AgentError, Result};
use crate::normalizer::{ObsNormalizer, RewardScaler};
use crate::objective::Coefficient;
use crate::policy::Policy;
use crate::trainer::{Agent, Rollout, UpdateStats, sample_action};
use runs::{
    CsvAppender, EPISODES_HEADER, EpisodeRow, METRICS_HEADER, MetricsRow, RunInfo, files,
    machine_description, truncate_csv, write_atomic,
};

use super::config_file::Facts;
use super::cpu_time::ThreadCpuClock;
use super::folder::{EpisodeProgress, RunState, encode_state, save_state};
use super::tensorboard::{EventLog, UpdatePoint, lr_fraction};
use super::{Progress, streams};

mod batched;

pub(super) use batched::PoolRun;

/// The part of the training loop's state that a checkpoint restores or a fresh start initialises.
pub(super) struct LoopState {
    /// The training env (with several envs, only its spaces are read: the pool steps its own).
    env: Box<dyn Env + Send>,
    /// The envs of a run with `run.num_envs` > 1.
    pool: Option<PoolRun>,
    agent: Agent,
    obs_norm: ObsNormalizer,
    reward_scaler: RewardScaler,
    train_rng: ChaCha8Rng,
    updates: u64,
    episodes: u64,
    env_steps: u64,
    wall_offset_s: f64,
    /// CPU time of the training before this process (none when a version-1 checkpoint left it unknown).
    cpu_offset_s: Option<f64>,
    episode: EpisodeProgress,
    metrics: CsvAppender,
    episodes_csv: EpisodeLog,
    /// The TensorBoard event file (none under `run.tensorboard = false`).
    events: Option<EventLog>,
}

/// `episodes.csv`, and the lengths of the episodes written since the update's collection began (the event file's
/// `charts/episodic_length`).
pub(super) struct EpisodeLog {
    csv: CsvAppender,
    lengths: Vec<u32>,
}

impl EpisodeLog {
    fn new(csv: CsvAppender) -> Self {
        Self {
            csv,
            lengths: Vec::new(),
        }
    }

    /// Appends one episode's row.
    pub(super) fn push(&mut self, row: &EpisodeRow) -> Result<()> {
        self.csv.push(&row.to_csv())?;
        self.lengths.push(row.length);
        Ok(())
    }
}

/// The training environments: the one env, and the pool when `run.num_envs` > 1 (then the env only gives the
/// spaces).
pub(super) struct TrainingEnvs {
    /// The one env (built for the run's facts in any case).
    pub(super) env: Box<dyn Env + Send>,
    /// The pool of `run.num_envs` > 1 envs, not yet reset.
    pub(super) pool: Option<EnvPool>,
}

/// What the run does before its first rollout.
pub(super) enum FirstStep {
    /// Resume mid-episode: replay the checkpointed episode's actions.
    ReplayEpisode,
    /// Resume of a run checkpointed as finished: nothing to replay.
    Nothing,
    /// A fresh run: reset the environment.
    StartEpisode,
}

impl LoopState {
    /// A fresh run in `out_dir`: writes `config.toml`, initialises the networks from the init stream and starts both
    /// CSVs again from their headers (a crash before the first checkpoint leaves rows behind). With a `pool`
    /// (`run.num_envs` > 1), env i's reset stream is `EnvRng::new(env.rng, env_seed(s, i))` where `s` is the one env's
    /// stream seed ([`envs::pool::env_seed`]: `s + i`), so env 0 starts as a one-env run would.
    pub(super) fn fresh(
        config: &Config,
        config_toml: &str,
        facts: &Facts,
        out_dir: &Path,
        envs: TrainingEnvs,
    ) -> Result<Self> {
        let TrainingEnvs { mut env, pool } = envs;
        write_atomic(&out_dir.join(files::CONFIG), config_toml.as_bytes())?;
        let (low, high) = (env.action_space().low(), env.action_space().high());
        let mut init_rng =
            ChaCha8Rng::seed_from_u64(streams::stream_seed(config.seed, streams::INIT));
        let agent = Agent::new(config, facts.obs_dim, low, high, &mut init_rng)?;
        let metrics = CsvAppender::open(&out_dir.join(files::METRICS), METRICS_HEADER, 0)?;
        let episodes_csv = CsvAppender::open(&out_dir.join(files::EPISODES), EPISODES_HEADER, 0)?;
        truncate_csv(&out_dir.join(files::METRICS), METRICS_HEADER, 0)?;
        truncate_csv(&out_dir.join(files::EPISODES), EPISODES_HEADER, 0)?;
        let events = EventLog::open(config, facts.act_dim, out_dir, 0.0, false)?;
        let env_seed = streams::stream_seed(config.seed, streams::ENV);
        env.set_rng(EnvRng::new(config.env.rng, env_seed));
        let pool = match pool {
            Some(pool) => {
                let seeds = (0..pool.num_envs()).map(|i| envs::pool::env_seed(env_seed, i));
                Some(PoolRun::new(
                    pool,
                    PoolRun::fresh_progress(config.env.rng, seeds),
                )?)
            }
            None => None,
        };
        Ok(Self {
            env,
            pool,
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
            train_rng: ChaCha8Rng::seed_from_u64(streams::stream_seed(config.seed, streams::TRAIN)),
            updates: 0,
            episodes: 0,
            env_steps: 0,
            wall_offset_s: 0.0,
            cpu_offset_s: Some(0.0),
            // Overwritten by the first `start_episode`.
            episode: EpisodeProgress {
                start_rng: EnvRng::from_seed(0),
                actions: Vec::new(),
                ret: 0.0,
                len: 0,
            },
            metrics,
            episodes_csv: EpisodeLog::new(episodes_csv),
            events,
        })
    }

    /// The state `checkpoint` (read from `checkpoint_path`) restores, after checking that it was written by this
    /// configuration and holds nothing an update cannot produce; the CSVs are cut back to its row counts.
    pub(super) fn resume(
        checkpoint: RunState,
        checkpoint_path: &Path,
        config: &Config,
        config_toml: &str,
        facts: &Facts,
        out_dir: &Path,
        envs: TrainingEnvs,
    ) -> Result<(Self, FirstStep)> {
        let TrainingEnvs { env, pool } = envs;
        if checkpoint.config_toml != config_toml {
            return Err(AgentError::Checkpoint {
                path: checkpoint_path.to_owned(),
                reason: "written by another configuration (its recorded config.toml differs)"
                    .into(),
            });
        }
        let restored = |reason: String| AgentError::Checkpoint {
            path: checkpoint_path.to_owned(),
            reason,
        };
        checkpoint.obs_norm.check(facts.obs_dim).map_err(restored)?;
        let pool = match (pool, checkpoint.pool_envs) {
            (None, None) => None,
            (Some(pool), Some(envs)) if envs.len() == pool.num_envs() => {
                Some(PoolRun::new(pool, envs)?)
            }
            (pool, envs) => {
                return Err(restored(format!(
                    "it holds {} environments' progress, the run has {}",
                    envs.map_or(1, |e| e.len()),
                    pool.map_or(1, |p| p.num_envs())
                )));
            }
        };
        checkpoint.reward_scaler.check().map_err(restored)?;
        let mut policy = checkpoint.policy;
        policy.after_load();
        let mut agent = Agent::from_parts(
            config,
            policy,
            checkpoint.critic,
            checkpoint.actor_adam,
            checkpoint.log_std_adam,
            checkpoint.critic_adam,
        )?;
        agent
            .objective
            .set_state(&checkpoint.objective_state)
            .map_err(|e| match e {
                AgentError::Checkpoint { reason, .. } => restored(reason),
                other => other,
            })?;
        let metrics = CsvAppender::open(
            &out_dir.join(files::METRICS),
            METRICS_HEADER,
            checkpoint.metrics_rows,
        )?;
        let episodes_csv = CsvAppender::open(
            &out_dir.join(files::EPISODES),
            EPISODES_HEADER,
            checkpoint.episode_rows,
        )?;
        // After the CSVs are cut back: the event file is rewritten from them.
        let events = EventLog::open(config, facts.act_dim, out_dir, checkpoint.wall_time_s, true)?;
        let first_step = if checkpoint.finished {
            FirstStep::Nothing
        } else {
            FirstStep::ReplayEpisode
        };
        let state = Self {
            env,
            pool,
            agent,
            obs_norm: checkpoint.obs_norm,
            reward_scaler: checkpoint.reward_scaler,
            train_rng: checkpoint.train_rng,
            updates: checkpoint.updates,
            episodes: checkpoint.episodes,
            env_steps: checkpoint.env_steps,
            wall_offset_s: checkpoint.wall_time_s,
            cpu_offset_s: checkpoint.cpu_time_s,
            episode: checkpoint.episode,
            metrics,
            episodes_csv: EpisodeLog::new(episodes_csv),
            events,
        };
        Ok((state, first_step))
    }
}

/// The training loop's state.
pub(super) struct Runner {
    config: Config,
    config_toml: String,
    facts: Facts,
    out_dir: PathBuf,
    state: LoopState,
    started: Instant,
    /// The training thread's CPU time since this process took the run over.
    cpu_clock: ThreadCpuClock,
    last_row: Option<String>,
    last_return: Option<f64>,
    /// The environment's current (raw) observation.
    obs_raw: Vec<f64>,
    low: Vec<f64>,
    high: Vec<f64>,
}

impl Runner {
    /// The runner over `state`, its environment brought to where the first rollout starts.
    pub(super) fn new(
        config: &Config,
        config_toml: String,
        facts: &Facts,
        out_dir: &Path,
        state: LoopState,
        first_step: FirstStep,
    ) -> Result<Self> {
        let low = state.env.action_space().low().to_vec();
        let high = state.env.action_space().high().to_vec();
        let mut runner = Self {
            config: config.clone(),
            config_toml,
            facts: facts.clone(),
            out_dir: out_dir.to_owned(),
            state,
            started: Instant::now(),
            cpu_clock: ThreadCpuClock::start(),
            last_row: None,
            last_return: None,
            obs_raw: Vec::new(),
            low,
            high,
        };
        let pooled = runner.state.pool.is_some();
        match first_step {
            FirstStep::ReplayEpisode if pooled => runner.replay_pool()?,
            FirstStep::StartEpisode if pooled => runner.start_pool()?,
            FirstStep::ReplayEpisode => runner.replay_episode()?,
            FirstStep::StartEpisode => runner.start_episode(),
            FirstStep::Nothing => {}
        }
        Ok(runner)
    }

    /// Collects and updates until the budget is spent, calling `progress` after every update; checkpoints every
    /// `run.checkpoint_every` updates (the final checkpoint is [`Runner::finish`]'s).
    ///
    /// A callback that returns `Break` stops the loop before the next update: unless the budget is spent (then the
    /// run finishes as usual), the state is checkpointed and [`AgentError::Interrupted`] returned. The checkpoint is
    /// the one `run.checkpoint_every` would have written here, so a resumed run's files are those of a run never
    /// stopped.
    pub(super) fn train(
        &mut self,
        mut progress: impl FnMut(&Progress) -> std::ops::ControlFlow<()>,
    ) -> Result<()> {
        let (restored_episodes, restored_env_steps) = (self.state.episodes, self.state.env_steps);
        let mut rollout = Rollout::new(self.facts.obs_dim, self.facts.act_dim);
        let mut finished_returns = Vec::new();
        while !self.finished() {
            let lr_frac = lr_fraction(&self.config, self.budget_done());
            rollout.clear();
            finished_returns.clear();
            self.state.episodes_csv.lengths.clear();
            if self.state.pool.is_some() {
                self.collect_pool(&mut rollout, &mut finished_returns)?;
            } else {
                self.collect(&mut rollout, &mut finished_returns)?;
            }
            let stats = self
                .state
                .agent
                .update(
                    &rollout,
                    &mut self.state.train_rng,
                    lr_frac,
                    self.state.updates,
                )
                .map_err(|e| match e {
                    AgentError::NonFiniteLoss { what, update, .. } => AgentError::NonFiniteLoss {
                        what,
                        update,
                        last_row: self.last_row.clone().unwrap_or_else(|| "none".into()),
                    },
                    other => other,
                })?;
            let metrics_row = self.row(&stats, &finished_returns);
            let row = metrics_row.to_csv();
            self.state.metrics.push(&row)?;
            if let Some(events) = &mut self.state.events {
                events.push(&UpdatePoint {
                    row: &metrics_row,
                    lr_frac,
                    episode_lengths: &self.state.episodes_csv.lengths,
                })?;
            }
            crate::fault::reached(crate::fault::Point::Update);
            self.last_row = Some(row);
            self.state.updates += 1;
            let every = self.config.run.checkpoint_every;
            if every > 0 && self.state.updates.is_multiple_of(every) && !self.finished() {
                self.checkpoint(false)?;
            }
            let flow = progress(&Progress {
                updates: self.state.updates,
                episodes: self.state.episodes,
                env_steps: self.state.env_steps,
                fraction: self.fraction(),
                last_return: self.last_return,
                elapsed_s: self.started.elapsed().as_secs_f64(),
                restored_episodes,
                restored_env_steps,
                outputs_reach: stats.batch.outputs_reach,
            });
            if flow.is_break() && !self.finished() {
                self.checkpoint(false)?;
                return Err(AgentError::Interrupted {
                    dir: self.out_dir.to_owned(),
                    updates: self.state.updates,
                });
            }
        }
        Ok(())
    }

    /// The final checkpoint, marked finished; returns `run.json`'s content.
    pub(super) fn finish(&self) -> Result<RunInfo> {
        self.checkpoint(true)?;
        Ok(self.run_info(true))
    }

    /// The policy as trained so far.
    pub(super) fn policy(&self) -> &Policy {
        self.state.agent.policy()
    }

    /// The observation statistics as collected so far (evaluation freezes them).
    pub(super) fn obs_norm(&self) -> &ObsNormalizer {
        &self.state.obs_norm
    }

    fn wall_time(&self) -> f64 {
        self.state.wall_offset_s + self.started.elapsed().as_secs_f64()
    }

    /// This run's training CPU time so far, resumes included; none when any part of it is unknown.
    fn cpu_time(&self) -> Option<f64> {
        Some(self.state.cpu_offset_s? + self.cpu_clock.elapsed_s()?)
    }

    fn budget_done(&self) -> u64 {
        match self.config.run.budget_unit {
            BudgetUnit::Episodes => self.state.episodes,
            BudgetUnit::EnvSteps => self.state.env_steps,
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
        self.state.episode = EpisodeProgress {
            start_rng: self.state.env.rng().clone(),
            actions: Vec::new(),
            ret: 0.0,
            len: 0,
        };
        let obs = self.state.env.reset(None);
        self.obs_raw.clear();
        self.obs_raw.extend_from_slice(obs);
        self.state.obs_norm.update(&self.obs_raw);
    }

    /// Restores the env to the checkpointed point of the current episode (reset with the saved RNG, replay).
    fn replay_episode(&mut self) -> Result<()> {
        self.state.env.set_rng(self.state.episode.start_rng.clone());
        let obs = self.state.env.reset(None);
        self.obs_raw.clear();
        self.obs_raw.extend_from_slice(obs);
        let n = self.low.len();
        let actions = std::mem::take(&mut self.state.episode.actions);
        for (i, a) in actions.chunks(n).enumerate() {
            let step = self
                .state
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
        self.state.episode.actions = actions;
        Ok(())
    }

    /// A non-finite reward is the env's fault and ends the run with the step and episode it came at.
    fn check_reward(&self, reward: f64) -> Result<()> {
        if !reward.is_finite() {
            return Err(AgentError::NonFiniteEnv {
                what: "reward".into(),
                value: reward,
                env_step: self.state.env_steps,
                episode: self.state.episodes,
            });
        }
        Ok(())
    }

    fn check_obs(&self, obs: &[f64]) -> Result<()> {
        if let Some((i, &v)) = obs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AgentError::NonFiniteEnv {
                what: format!("observation[{i}]"),
                value: v,
                env_step: self.state.env_steps,
                episode: self.state.episodes,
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
        let mut scratch = SingleScratch::for_network(self.state.agent.policy().net());
        let batch_size = self.config.update.batch_size;
        let trigger = self.config.update.trigger;
        loop {
            self.state.obs_norm.apply(&self.obs_raw, &mut obs_f32);
            self.state
                .agent
                .policy()
                .act(&obs_f32, &mut scratch, &mut mean, &mut log_std)?;
            sample_action(&mut self.state.train_rng, &mean, &log_std, &mut action)?;
            env_action.copy_from_slice(&action);
            if self.config.policy.clip_actions {
                clip_to_box(&mut env_action, &self.low, &self.high);
            }
            let (reward, terminated, truncated) = {
                let step = self
                    .state
                    .env
                    .step(&env_action)
                    .map_err(|e| AgentError::Env(e.to_string()))?;
                self.obs_raw.clear();
                self.obs_raw.extend_from_slice(step.obs);
                (step.reward, step.terminated, step.truncated)
            };
            self.check_reward(reward)?;
            self.check_obs(&self.obs_raw)?;
            self.state.obs_norm.update(&self.obs_raw);
            let ended = terminated || truncated;
            let scaled = self.state.reward_scaler.scale(reward, ended);
            rollout.push(&obs_f32, &action, scaled, terminated, truncated);
            self.state.episode.actions.extend_from_slice(&env_action);
            self.state.episode.ret += reward;
            self.state.episode.len += 1;
            self.state.env_steps += 1;
            if truncated && !terminated {
                self.state.obs_norm.apply(&self.obs_raw, &mut next_f32);
                rollout.push_bootstrap(&next_f32);
            }
            if ended {
                let row = EpisodeRow {
                    episode: self.state.episodes,
                    env_steps: self.state.env_steps,
                    ret: self.state.episode.ret,
                    length: self.state.episode.len,
                    terminated,
                };
                self.state.episodes_csv.push(&row)?;
                finished_returns.push(self.state.episode.ret);
                self.last_return = Some(self.state.episode.ret);
                self.state.episodes += 1;
            }
            let budget_hit = self.finished();
            let fire = budget_hit
                || match trigger {
                    Trigger::Rollout => rollout.len() >= batch_size,
                    Trigger::EpisodeEndOrFull => ended || rollout.len() >= batch_size,
                    Trigger::EpisodeEndAtLeast => ended && rollout.len() >= batch_size,
                };
            if fire && !ended {
                self.state.obs_norm.apply(&self.obs_raw, &mut next_f32);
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

    fn row(&self, stats: &UpdateStats, finished_returns: &[f64]) -> MetricsRow {
        let (beta, alpha) = match stats.coefficient {
            Coefficient::None => (None, None),
            Coefficient::Beta(b) => (Some(b), None),
            Coefficient::Alpha(a) => (None, Some(a)),
        };
        MetricsRow {
            update: self.state.updates,
            episodes: self.state.episodes,
            env_steps: self.state.env_steps,
            mean_train_return: (!finished_returns.is_empty())
                .then(|| finished_returns.iter().sum::<f64>() / finished_returns.len() as f64),
            surrogate: stats.batch.surrogate,
            kl_old_new: stats.batch.kl_old_new,
            kl_new_old: stats.batch.kl_new_old,
            delta_kl: stats.batch.kl_old_new - stats.batch.kl_new_old,
            theorem1_bound: stats.batch.theorem1_bound,
            cim2_params: stats.batch.cim2_params,
            cim2_outputs: stats.batch.cim2_outputs,
            beta,
            alpha,
            entropy: stats.batch.entropy,
            value_loss: stats.value_loss,
            explained_variance: stats.explained_variance,
            clip_fraction: stats.batch.clip_fraction,
            wall_time_s: self.wall_time(),
        }
    }

    fn snapshot(&self, finished: bool) -> RunState {
        RunState {
            config_toml: self.config_toml.clone(),
            policy: self.state.agent.policy.clone(),
            critic: self.state.agent.critic.clone(),
            actor_adam: self.state.agent.actor_adam.clone(),
            log_std_adam: self.state.agent.log_std_adam.clone(),
            critic_adam: self.state.agent.critic_adam.clone(),
            objective_state: self.state.agent.objective.state(),
            obs_norm: self.state.obs_norm.clone(),
            reward_scaler: self.state.reward_scaler.clone(),
            train_rng: self.state.train_rng.clone(),
            updates: self.state.updates,
            episodes: self.state.episodes,
            env_steps: self.state.env_steps,
            metrics_rows: self.state.metrics.rows(),
            episode_rows: self.state.episodes_csv.csv.rows(),
            wall_time_s: self.wall_time(),
            episode: match &self.state.pool {
                Some(run) => run.envs[0].episode.clone(),
                None => self.state.episode.clone(),
            },
            finished,
            cpu_time_s: self.cpu_time(),
            pool_envs: self.state.pool.as_ref().map(|run| run.envs.clone()),
        }
    }

    fn checkpoint(&self, finished: bool) -> Result<()> {
        self.state.metrics.sync()?;
        self.state.episodes_csv.csv.sync()?;
        if let Some(events) = &self.state.events {
            events.sync()?;
        }
        let path = self.out_dir.join(files::CHECKPOINT);
        let state = self.snapshot(finished);
        if crate::fault::is_next(crate::fault::Point::Checkpoint) {
            // What a kill inside nn's atomic write leaves: a partial temporary file beside the intact old checkpoint.
            if let Ok(bytes) = encode_state(&state) {
                let partial = self.out_dir.join(".checkpoint.bin.tmp.fault");
                let _ = std::fs::write(partial, crate::fault::torn(&bytes));
            }
        }
        crate::fault::reached(crate::fault::Point::Checkpoint);
        save_state(&path, &state)
    }

    fn run_info(&self, finished: bool) -> RunInfo {
        RunInfo {
            profile: self.config.profile.clone(),
            task: self.config.task.name().to_owned(),
            algo: self.config.algo.to_string(),
            seed: self.config.seed,
            obs_dim: Some(self.facts.obs_dim),
            act_dim: Some(self.facts.act_dim),
            mujoco_version: Some(self.facts.mujoco_version.clone()),
            episode_cap: Some(self.config.run.episode_cap),
            train_episodes: Some(self.state.episodes),
            wall_time_s: Some(self.wall_time()),
            cpu_time_s: self.cpu_time(),
            env_steps: Some(self.state.env_steps),
            updates: Some(self.state.updates),
            finished: Some(finished),
            machine: Some(machine_description()),
            variant: self.config.variant.clone(),
        }
    }
}

/// SB3's convention: the env receives the sample clipped to the action box.
pub(super) fn clip_to_box(action: &mut [f64], low: &[f64], high: &[f64]) {
    for ((a, &l), &h) in action.iter_mut().zip(low).zip(high) {
        *a = a.clamp(l, h);
    }
}
