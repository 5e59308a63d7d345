//! A whole training run in a run folder: collection, updates, CSVs, checkpoints, resume, evaluation.
//!
//! One file per job: `streams` (the derived random streams), `config_file` (`config.toml`, resolving a
//! configuration), `folder` (the run-folder file names and the checkpoint payload), `runner` (the training loop over
//! a fresh or restored state), [`tensorboard`] (the event file of the run's scalars) and `eval` (evaluation of a
//! policy or a run folder). This module drives them in
//! [`train_with_env`].
//!
//! [`train`] is what `cargo xtask train` and `cargo xtask reproduce` call. It writes the run-folder contract
//! (`config.toml`, `metrics.csv`, `episodes.csv`, the TensorBoard event file, `checkpoint.bin`, `run.json`, then
//! `eval.json` last) and resumes
//! when the folder holds an unfinished run of the same configuration.
//!
//! **Random streams.** Every stream derives from the run's seed by SplitMix64 with a distinct stream number:
//! network initialisation, the training RNG (action noise, minibatch shuffles; checkpointed), the environment's
//! reset stream (the env's own ChaCha8 RNG, seeded once and checkpointed), and — independent of all of these — the
//! evaluation environment and evaluation action noise. With `run.num_envs` = N > 1 the reset stream is one per env:
//! env i's RNG is seeded `s + i` (wrapping; `envs::pool::env_seed`) where `s` is the one env's stream seed, so env 0
//! starts as a one-env run does. The action noise of all envs comes from the one training RNG, drawn env by env. Same seed and config ⇒ identical files (apart from
//! wall-time columns) on the same machine.
//!
//! **Checkpoints and the environment.** Checkpoints are taken right after an update (every
//! `run.checkpoint_every` updates and at the end). Under the episode-triggered profiles that is an episode
//! boundary; under `rollout` batching it can be mid-episode. Rather than serialising simulator state, the
//! checkpoint stores the env RNG as it was *before the current episode's reset* and the actions taken in the
//! episode so far; resuming resets with that RNG and replays the actions, which reproduces the simulator state
//! exactly because the simulators are deterministic. Observation statistics are restored from the checkpoint, not
//! re-updated during the replay. With several envs the checkpoint (`agents-run-pool-v1`) holds the same per env
//! (its RNG before its running episode's reset, its actions since, and its running return for reward scaling), and
//! `envs::pool::EnvPool::restore` replays them; a one-env run keeps its checkpoint format, byte for byte.
//!
//! **Threads.** [`train_with_threads`] steps a run's N envs on T worker threads. T is not part of the
//! configuration: the pool's results depend on the seed, N and the actions only, and everything else runs on the
//! calling thread in env order, so every file is the same for any T (`tests/training.rs` checks T = 1 and 2).

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use envs::Env;

use crate::config::Config;
use crate::error::{AgentError, Result};
use runs::{EvalResult, RunInfo, RunLock, read_json, write_json};

pub mod baseline;
pub mod committed;
mod config_file;
pub mod cores;
mod cpu_time;
mod eval;
mod folder;
pub mod reach_trace;
mod runner;
mod saved;
mod streams;
pub mod tensorboard;

pub use config_file::{
    Facts, budget_overrides, check_recorded_config, config_file_text, parse_config_file,
    read_config_file, resolve_config,
};
pub use eval::{
    evaluate, evaluate_both, evaluate_run, evaluate_run_both, evaluate_run_terms, load_policy,
};
pub use folder::{CHECKPOINT_KIND, checkpoint_bytes_finished, checkpoint_finished};
pub use runs::files;
pub use saved::{Moment, POLICY_KIND, PolicySource, SavedPolicy};
pub use streams::stream_seed;

pub use cpu_time::{ThreadCpuClock, thread_cpu_seconds};
use eval::evaluate_both_in;
use folder::load_state;
use runner::{FirstStep, LoopState, Runner, TrainingEnvs};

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
    /// The update's [`crate::trainer::BatchDiagnostics::outputs_reach`] (`None` without an output-space CIM
    /// penalty), for a caller that traces it; no run file keeps it.
    pub outputs_reach: Option<divergence::batch::OutputsReach>,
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
    train_with_threads(config, out_dir, 1, progress)
}

/// [`train`] with the run's environments (`run.num_envs`) stepped by `threads` worker threads (≥ 1; more than
/// `run.num_envs` are not used). The number of threads is not part of the configuration: every file of the run is
/// the same for any `threads`, only the wall time differs.
pub fn train_with_threads(
    config: &Config,
    out_dir: &Path,
    threads: usize,
    mut progress: impl FnMut(&Progress),
) -> Result<RunSummary> {
    train_interruptible(config, out_dir, threads, |p| {
        progress(p);
        ControlFlow::Continue(())
    })
}

/// [`train_with_threads`] whose progress callback can stop the run: returning `ControlFlow::Break(())` after an
/// update checkpoints it and returns [`AgentError::Interrupted`] (unless that update spent the budget; then the run
/// finishes). Calling again on the same folder resumes, and the finished run's files are those of an uninterrupted
/// one. For callers that cannot end the process on Ctrl-C, such as the Python package.
pub fn train_interruptible(
    config: &Config,
    out_dir: &Path,
    threads: usize,
    progress: impl FnMut(&Progress) -> ControlFlow<()>,
) -> Result<RunSummary> {
    train_with_env_threads(config, out_dir, &|| default_env(config), threads, progress)
}

/// The run folder `cargo xtask train` uses when it is given none: `results/<profile>/<task>/<algo>/seed-<seed>`,
/// relative to the working directory.
pub fn default_out_dir(config: &Config) -> PathBuf {
    runs::RunKey::new(
        &config.profile,
        config.task.name(),
        config.algo.as_str(),
        config.seed,
    )
    .dir(std::path::Path::new("results"))
}

/// An environment factory: called once for training and once per evaluation mode.
pub type EnvFactory<'a> = dyn Fn() -> Result<Box<dyn Env + Send>> + 'a;

/// [`train`] with environments from `make_env` instead of `envs::make_with_limit(config.task, episode_cap)`, e.g. a
/// wrapped or custom task. The factory must build the same (deterministic) environment each time; `config.task`
/// still names the run.
pub fn train_with_env(
    config: &Config,
    out_dir: &Path,
    make_env: &EnvFactory<'_>,
    mut progress: impl FnMut(&Progress),
) -> Result<RunSummary> {
    train_with_env_threads(config, out_dir, make_env, 1, |p| {
        progress(p);
        ControlFlow::Continue(())
    })
}

/// [`train_with_env`] on `threads` worker threads, with a progress callback that can stop the run, as
/// [`train_with_threads`]; with `run.num_envs` > 1 the factory is called once more per env.
pub fn train_with_env_threads(
    config: &Config,
    out_dir: &Path,
    make_env: &EnvFactory<'_>,
    threads: usize,
    progress: impl FnMut(&Progress) -> ControlFlow<()>,
) -> Result<RunSummary> {
    config.validate()?;
    if threads == 0 {
        return Err(AgentError::out_of_range("threads", 0, "at least 1"));
    }
    let env = make_env()?;
    let facts = Facts {
        obs_dim: env.observation_space().dim(),
        act_dim: env.action_space().dim(),
        mujoco_version: envs::mujoco_version(config.task),
    };
    std::fs::create_dir_all(out_dir).map_err(|e| AgentError::io(out_dir, e))?;
    // Held until this function returns: a second process on the folder would replace the CSVs under this one.
    let _lock = RunLock::acquire(out_dir)?;
    if let Some(finished) = finished_run(out_dir, config, &facts)? {
        return Ok(finished);
    }
    let config_toml = config_file_text(config, &facts);
    let checkpoint_path = out_dir.join(files::CHECKPOINT);
    let resumed = checkpoint_path.exists();
    let pool = match config.run.num_envs {
        1 => None,
        n => {
            let envs = (0..n).map(|_| make_env()).collect::<Result<Vec<_>>>()?;
            Some(
                envs::pool::EnvPool::from_envs(envs, threads)
                    .map_err(|e| AgentError::Env(e.to_string()))?,
            )
        }
    };
    let (state, first_step) = if resumed {
        let checkpoint = load_state(&checkpoint_path)?;
        LoopState::resume(
            checkpoint,
            &checkpoint_path,
            config,
            &config_toml,
            &facts,
            out_dir,
            TrainingEnvs { env, pool },
        )?
    } else {
        let state = LoopState::fresh(
            config,
            &config_toml,
            &facts,
            out_dir,
            TrainingEnvs { env, pool },
        )?;
        (state, FirstStep::StartEpisode)
    };
    let mut runner = Runner::new(config, config_toml, &facts, out_dir, state, first_step)?;
    runner.train(progress)?;
    let info = runner.finish()?;
    write_json(&out_dir.join(files::RUN), &info)?;
    let eval = evaluate_both_in(
        config,
        make_env,
        runner.policy(),
        runner.obs_norm(),
        config.eval.episodes,
        None,
    )?;
    write_json(&out_dir.join(files::EVAL), &eval)?;
    // After eval.json: a crash in between leaves a finished run without a record, which `cargo xtask record`
    // writes later from the same files.
    runs::RunRecord::from_run_dir(out_dir, None)?.write(out_dir)?;
    Ok(RunSummary {
        out_dir: out_dir.to_owned(),
        info,
        eval,
        resumed,
        already_finished: false,
    })
}

/// The summary of `out_dir` when it holds a finished run of `config` (its `eval.json` exists), `None` when there is
/// nothing or an unfinished run of `config`; an error when its `config.toml` or facts are another run's.
fn finished_run(out_dir: &Path, config: &Config, facts: &Facts) -> Result<Option<RunSummary>> {
    if !out_dir.join(files::CONFIG).exists() {
        return Ok(None);
    }
    let stored_facts = check_recorded_config(out_dir, config)?;
    if let Some(sf) = stored_facts
        && &sf != facts
    {
        return Err(AgentError::ConfigMismatch {
            dir: out_dir.to_owned(),
            key: "facts".into(),
            stored: format!("{sf:?}"),
            requested: format!("{facts:?}"),
        });
    }
    let eval_path = out_dir.join(files::EVAL);
    if !eval_path.exists() {
        return Ok(None);
    }
    let info: RunInfo = read_json(&out_dir.join(files::RUN))?;
    let eval: EvalResult = read_json(&eval_path)?;
    Ok(Some(RunSummary {
        out_dir: out_dir.to_owned(),
        info,
        eval,
        resumed: false,
        already_finished: true,
    }))
}

/// The environment [`train`] and the evaluation functions use: the registered task under the run's episode cap.
fn default_env(config: &Config) -> Result<Box<dyn Env + Send>> {
    envs::make_with_options(
        config.env.task_options(config.task)?,
        config.run.episode_cap as usize,
    )
    .map_err(|e| AgentError::Env(e.to_string()))
}

/// A fresh path for one unit test under `run`: `agents-<name>-<pid>` in the system's temporary directory, with
/// whatever an earlier test process left there removed.
#[cfg(test)]
pub(crate) fn scratch(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("agents-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    path
}

/// The configuration of `profile` for `task`, `algo` and `seed` with `--set` pairs, for one unit test under `run`
/// (unwrapped: a test's configuration is valid).
#[cfg(test)]
pub(crate) fn test_config(
    profile: &str,
    task: &str,
    algo: crate::config::Algo,
    seed: u64,
    sets: &[(&str, &str)],
) -> Config {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|&(k, v)| (k.to_owned(), v.to_owned()))
        .collect();
    resolve_config(profile, task, algo, seed, None, &sets).unwrap()
}

#[cfg(test)]
mod tests {
    use crate::config::Algo;

    /// `cargo xtask train` without `--out` writes to `results/<profile>/<task>/<algo>/seed-<seed>` (cargo-mutants:
    /// an empty path survived).
    #[test]
    fn the_default_run_folder_is_under_results() {
        let config = super::test_config("quick", "hopper", Algo::PPO_KL, 3, &[]);
        assert_eq!(
            super::default_out_dir(&config),
            std::path::Path::new("results/quick/hopper/ppo-kl/seed-3")
        );
    }
}
