//! The checkpoint: its payload ([`RunState`]) and reading it back. The run folder's file names are
//! [`crate::record::files`], beside the schema of the files they name.

use std::path::Path;

use nn::Adam;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use envs::EnvRng;

use crate::error::{AgentError, Result};
use crate::normalizer::{ObsNormalizer, RewardScaler};
use crate::policy::{Critic, Policy};
use crate::record::files;

/// The checkpoint container's kind tag (format of [`RunState`]).
pub const CHECKPOINT_KIND: &str = "agents-run-v1";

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
}

/// The checkpoint at `path`; any failure names it.
pub(super) fn load_state(path: &Path) -> Result<RunState> {
    nn::checkpoint::load::<RunState>(path, CHECKPOINT_KIND).map_err(|e| AgentError::Checkpoint {
        path: path.to_owned(),
        reason: e.to_string(),
    })
}

/// Whether a run folder's checkpoint says training finished.
pub fn checkpoint_finished(run_dir: &Path) -> Result<bool> {
    Ok(load_state(&run_dir.join(files::CHECKPOINT))?.finished)
}
