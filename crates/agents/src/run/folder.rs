//! The checkpoint: its payload ([`RunState`]) and reading it back. The run folder's file names are
//! [`runs::files`], beside the schema of the files they name.

use std::path::Path;

use nn::Adam;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use envs::EnvRng;

use crate::error::{AgentError, Result};
use crate::normalizer::{ObsNormalizer, RewardScaler};
use crate::policy::{Critic, Policy};
use runs::files;

/// The checkpoint container's kind tag: [`RunState`] followed by the run's CPU time so far (`Option<f64>`).
pub const CHECKPOINT_KIND: &str = "agents-run-v2";
/// The kind tag of checkpoints written before the CPU time was kept: [`RunState`] alone. They still resume; the
/// run's CPU time is then unknown.
pub const CHECKPOINT_KIND_V1: &str = "agents-run-v1";
/// The kind tag of a run over several environments (`run.num_envs` > 1): [`RunState`], its CPU time, then every
/// environment's [`EnvProgress`]. A one-env run keeps writing [`CHECKPOINT_KIND`], so its checkpoint bytes did not
/// change when several environments became possible.
pub const CHECKPOINT_KIND_POOL: &str = "agents-run-pool-v1";

/// One environment of a pool, as a checkpoint stores it: its running episode and its running discounted return for
/// reward scaling (the scaling statistics themselves are shared: [`RunState::reward_scaler`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct EnvProgress {
    /// The running episode: the RNG before its reset, the actions since, its return and length.
    pub(super) episode: EpisodeProgress,
    /// This env's running discounted return (Gymnasium's `NormalizeReward` keeps one per env).
    pub(super) reward_return: f64,
}

/// The in-progress episode, as a checkpoint stores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct EpisodeProgress {
    /// The env RNG before this episode's reset.
    pub(super) start_rng: EnvRng,
    /// Env actions taken so far (clipped, as passed to `step`), length × n.
    pub(super) actions: Vec<f64>,
    /// Undiscounted return so far.
    pub(super) ret: f64,
    /// Steps so far.
    pub(super) len: u32,
}

/// Everything a resumed run needs (the checkpoint payload). bincode encodes fields by position, so the field order
/// is the checkpoint format (`CHECKPOINT_KIND`): reordering or inserting a field breaks every existing checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct RunState {
    pub(super) config_toml: String,
    pub(super) policy: Policy,
    pub(super) critic: Critic,
    pub(super) actor_adam: Adam,
    pub(super) log_std_adam: Adam,
    pub(super) critic_adam: Adam,
    pub(super) objective_state: Vec<f64>,
    pub(super) obs_norm: ObsNormalizer,
    pub(super) reward_scaler: RewardScaler,
    pub(super) train_rng: ChaCha8Rng,
    pub(super) updates: u64,
    pub(super) episodes: u64,
    pub(super) env_steps: u64,
    pub(super) metrics_rows: u64,
    pub(super) episode_rows: u64,
    pub(super) wall_time_s: f64,
    pub(super) episode: EpisodeProgress,
    pub(super) finished: bool,
    /// CPU time of training so far (seconds, resumes included), none when part of it is unknown. Not a field of
    /// the encoding: it follows the payload under [`CHECKPOINT_KIND`], so version-1 checkpoints decode unchanged.
    #[serde(skip)]
    pub(super) cpu_time_s: Option<f64>,
    /// Every environment's progress when the run has several (`run.num_envs` > 1; `episode` above is then env 0's
    /// copy), none for one. Not a field of the encoding: it follows the CPU time under [`CHECKPOINT_KIND_POOL`].
    #[serde(skip)]
    pub(super) pool_envs: Option<Vec<EnvProgress>>,
}

/// A checkpoint failure at `path`, as the run reports it.
fn checkpoint_error(path: &Path) -> impl Fn(nn::checkpoint::CheckpointError) -> AgentError + '_ {
    move |e| AgentError::Checkpoint {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// The checkpoint at `path`, of any version; any failure names it.
pub(super) fn load_state(path: &Path) -> Result<RunState> {
    state_of(
        nn::checkpoint::load::<(RunState, Option<f64>)>(path, CHECKPOINT_KIND),
        || nn::checkpoint::load::<RunState>(path, CHECKPOINT_KIND_V1),
        || nn::checkpoint::load::<PoolPayload>(path, CHECKPOINT_KIND_POOL),
        path,
    )
}

/// The state from checkpoint file bytes in memory, of either version, as [`load_state`] reads a file's.
fn state_from_slice(bytes: &[u8]) -> Result<RunState> {
    state_of(
        nn::checkpoint::decode_from_slice::<(RunState, Option<f64>)>(bytes, CHECKPOINT_KIND),
        || nn::checkpoint::decode_from_slice::<RunState>(bytes, CHECKPOINT_KIND_V1),
        || nn::checkpoint::decode_from_slice::<PoolPayload>(bytes, CHECKPOINT_KIND_POOL),
        Path::new("<memory>"),
    )
}

/// What [`CHECKPOINT_KIND_POOL`] holds: the state, its CPU time and every env's progress.
type PoolPayload = (RunState, Option<f64>, Vec<EnvProgress>);

/// The state from the current version's decoding, or from `v1`'s or `pool`'s when the bytes are tagged with their
/// kind.
fn state_of(
    current: std::result::Result<(RunState, Option<f64>), nn::checkpoint::CheckpointError>,
    v1: impl FnOnce() -> std::result::Result<RunState, nn::checkpoint::CheckpointError>,
    pool: impl FnOnce() -> std::result::Result<PoolPayload, nn::checkpoint::CheckpointError>,
    path: &Path,
) -> Result<RunState> {
    let failed = checkpoint_error(path);
    match current {
        Ok((mut state, cpu_time_s)) => {
            state.cpu_time_s = cpu_time_s;
            Ok(state)
        }
        Err(nn::checkpoint::CheckpointError::WrongKind { found, .. })
            if found == CHECKPOINT_KIND_V1 =>
        {
            v1().map_err(failed)
        }
        Err(nn::checkpoint::CheckpointError::WrongKind { found, .. })
            if found == CHECKPOINT_KIND_POOL =>
        {
            let (mut state, cpu_time_s, envs) = pool().map_err(failed)?;
            state.cpu_time_s = cpu_time_s;
            state.pool_envs = Some(envs);
            Ok(state)
        }
        Err(e) => Err(failed(e)),
    }
}

/// The checkpoint of `state` as [`load_state`] reads it back.
pub(super) fn save_state(path: &Path, state: &RunState) -> Result<()> {
    match &state.pool_envs {
        None => nn::checkpoint::save_atomic(path, CHECKPOINT_KIND, &(state, state.cpu_time_s)),
        Some(envs) => nn::checkpoint::save_atomic(
            path,
            CHECKPOINT_KIND_POOL,
            &(state, state.cpu_time_s, envs),
        ),
    }
    .map_err(checkpoint_error(path))
}

/// The bytes [`save_state`] writes for `state`: [`CHECKPOINT_KIND`] (the state, then its CPU time) for one env,
/// [`CHECKPOINT_KIND_POOL`] (then every env's progress) for several.
pub(super) fn encode_state(state: &RunState) -> Result<Vec<u8>, nn::checkpoint::CheckpointError> {
    match &state.pool_envs {
        None => nn::checkpoint::encode_to_vec(CHECKPOINT_KIND, &(state, state.cpu_time_s)),
        Some(envs) => {
            nn::checkpoint::encode_to_vec(CHECKPOINT_KIND_POOL, &(state, state.cpu_time_s, envs))
        }
    }
}

/// Whether a run folder's checkpoint says training finished.
pub fn checkpoint_finished(run_dir: &Path) -> Result<bool> {
    Ok(load_state(&run_dir.join(files::CHECKPOINT))?.finished)
}

/// [`checkpoint_finished`] of checkpoint file bytes in memory: whether they decode as a run checkpoint (either
/// version) that says training finished.
pub fn checkpoint_bytes_finished(bytes: &[u8]) -> Result<bool> {
    Ok(state_from_slice(bytes)?.finished)
}

#[cfg(test)]
mod tests {
    use std::panic::{AssertUnwindSafe, catch_unwind};

    use super::*;
    use crate::config::Algo;
    use crate::run::{scratch, test_config, train};

    /// A fresh run records its training CPU time (positive, and at most its wall time: one thread cannot run longer
    /// than the clock, 10 ms allowed for the two clocks' granularity). A run interrupted and resumed from a
    /// checkpoint written before the CPU time was kept (`agents-run-v1`) resumes to the same files and records no
    /// CPU time rather than a part of it. Fails before version 2: run.json had no CPU time, and a v1 reader is what
    /// keeps the grids under way resumable.
    #[test]
    fn cpu_time_is_recorded_and_version_1_checkpoints_still_resume() {
        let config = test_config(
            "paper",
            "pendulum",
            Algo::PPO_CLIP,
            0,
            &[
                ("run.budget", "6"),
                ("run.checkpoint_every", "2"),
                ("eval.episodes", "2"),
            ],
        );

        let straight = scratch("folder-straight");
        let clock = std::time::Instant::now();
        let summary = train(&config, &straight, |_| {}).unwrap();
        let elapsed = clock.elapsed().as_secs_f64();
        let (cpu, wall) = (summary.info.cpu_time_s, summary.info.wall_time_s.unwrap());
        // The run's wall time is measured inside the call (cargo-mutants: a constant 1 s survived; this run takes
        // about 0.1 s).
        assert!(
            wall > 0.0 && wall <= elapsed,
            "wall {wall} s, call {elapsed} s"
        );
        if super::super::thread_cpu_seconds().is_some() {
            let cpu = cpu.expect("CPU time recorded where the platform gives it");
            assert!(
                cpu > 0.0 && cpu <= wall + 0.01,
                "cpu {cpu} s, wall {wall} s"
            );
        }

        let resumed = scratch("folder-resumed");
        let crashed = catch_unwind(AssertUnwindSafe(|| {
            train(&config, &resumed, |p| {
                assert!(p.updates != 3, "simulated crash")
            })
        }));
        assert!(crashed.is_err(), "the run crashed after update 3");
        // Rewrite the checkpoint as the code before CPU time wrote it: the bare state under the version-1 tag.
        let path = resumed.join(files::CHECKPOINT);
        let state = load_state(&path).unwrap();
        assert!(
            encode_state(&state).unwrap() == std::fs::read(&path).unwrap(),
            "encode_state gives the bytes save_state wrote (one env)"
        );
        assert!(state.cpu_time_s.is_some() || super::super::thread_cpu_seconds().is_none());
        nn::checkpoint::save_atomic(&path, CHECKPOINT_KIND_V1, &state).unwrap();
        assert_eq!(load_state(&path).unwrap().cpu_time_s, None);

        let again = train(&config, &resumed, |_| {}).unwrap();
        assert!(again.resumed);
        assert_eq!(
            again.info.cpu_time_s, None,
            "part of the CPU time is unknown"
        );
        for file in [files::EPISODES, files::EVAL] {
            assert_eq!(
                std::fs::read(straight.join(file)).unwrap(),
                std::fs::read(resumed.join(file)).unwrap(),
                "{file}"
            );
        }
        // Another kind of checkpoint is still refused by name.
        nn::checkpoint::save_atomic(&path, "something-else", &state).unwrap();
        let err = load_state(&path).unwrap_err().to_string();
        assert!(
            err.contains("something-else") && err.contains("checkpoint.bin"),
            "{err}"
        );
        // It is read as the current kind (cargo-mutants: reading any other kind as a pool's survived).
        assert!(
            err.contains(&format!("expected {CHECKPOINT_KIND:?}")),
            "{err}"
        );
        std::fs::remove_dir_all(straight).unwrap();
        std::fs::remove_dir_all(resumed).unwrap();
    }
}
