//! The complete configuration of one training run, and how it is overridden.
//!
//! A [`Config`] is built from a named profile ([`crate::profile`]), then optionally overridden by a TOML file
//! ([`Config::apply_toml_file`]) and by `--set key=value` pairs with dotted keys ([`Config::apply_set`]), then
//! checked ([`Config::validate`]). The resolved value is what `config.toml` in a run folder records: every
//! hyperparameter, the kernel width σ included, so a result can always be traced to what produced it.
//!
//! Switches are written as a `bool` beside their value (`grad_clip = true`, `max_grad_norm = 0.5`) rather than as
//! optional values, so that the recorded file states every setting explicitly, including the ones that are off.
//!
//! Overrides work on the TOML form of the configuration: the config is serialised to a TOML table, the key is set,
//! and the table is deserialised again with `deny_unknown_fields`, so a misspelt key or a value of the wrong type is
//! a typed error naming the key, never silently ignored.
//!
//! Files: this module (the sections and [`Config`], serialisation), `options` (the option enums no objective reads),
//! `overrides` (`--set`, TOML overrides, [`Config::first_difference`]) and `validate` ([`Config::validate`] and its
//! bounds). The algorithm is [`crate::algo::Algo`]; each objective's section and options live beside the objective
//! ([`crate::objective`]) and are re-exported here: the arrow points from the configuration to the objectives only.

use serde::{Deserialize, Serialize};

mod env;
use crate::error::Result;
use crate::objective::{Objective, Sections};

mod options;
mod overrides;
pub mod sweep;
mod validate;

pub use crate::algo::Algo;
pub use crate::objective::{
    BetaRule, CimConfig, CimForm, CimSpace, ClipConfig, KernelName, KlConfig,
};
pub use env::EnvConfig;
pub use envs::Task;
pub use options::{BudgetUnit, Estimator, Init, StdParam, Trigger, Truncation, ValueLoss};
pub use overrides::{
    OPTIONAL_BOOL_KEYS, OPTIONAL_FLOAT_KEYS, OPTIONAL_INTEGER_KEYS, RUN_TIME_KEYS,
};
pub use validate::{MAX_BATCH_SIZE, MAX_NETWORK_PARAMS, MAX_NUM_ENVS, is_folder_safe_name};

/// Run length, episode cap, checkpoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// What `budget` counts: `episodes` or `env-steps`.
    pub budget_unit: BudgetUnit,
    /// Training stops at the first update boundary at which this many episodes (or env steps) are done.
    pub budget: u64,
    /// Time limit: an episode is truncated after this many steps (paper 120, released 100, modern = Gymnasium's
    /// max_episode_steps of the task).
    pub episode_cap: u32,
    /// Save `checkpoint.bin` every this many updates (and at the end). 0 = only at the end.
    pub checkpoint_every: u64,
    /// Environments collected from at once (an [`envs::pool::EnvPool`], one batched policy forward per step).
    /// Under `update.trigger = rollout` a batch is `num_envs × update.batch_size` transitions, `update.batch_size`
    /// per env (CleanRL's `--num-envs`, SB3's `n_envs`); the episode-end triggers refuse more than one
    /// ([`Config::validate`], docs/PROTOCOLS.md). Default 1, and then not written, so that adding the key changed
    /// no recorded configuration; it changes results, unlike the number of threads, which is a run-time choice.
    #[serde(default = "one_env", skip_serializing_if = "is_one_env")]
    pub num_envs: u32,
    /// Write TensorBoard event files of the run's per-update scalars into the run folder (`crate::run`'s
    /// `tensorboard` module says what they hold). Default on. Not part of the run's identity: it changes no
    /// result, so, like the number of threads, `config.toml` never records it and [`Config::first_difference`]
    /// ignores it ([`Config::identity`], [`RUN_TIME_KEYS`]); in the configuration's own TOML form it is skipped
    /// when on, so that `--set` round-trips it.
    #[serde(default = "on", skip_serializing_if = "is_on")]
    pub tensorboard: bool,
}

fn on() -> bool {
    true
}

fn is_on(b: &bool) -> bool {
    *b
}

fn one_env() -> u32 {
    1
}

fn is_one_env(n: &u32) -> bool {
    *n == 1
}

/// The actor and its Gaussian head.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyConfig {
    /// Hidden layer widths (tanh). Paper [128, 128]; released [128, 64]; modern [64, 64].
    pub hidden: Vec<usize>,
    /// How σ is produced (see [`StdParam`]).
    pub std: StdParam,
    /// Floor added to σ in the `softplus` parametrisation (numerical safety; an inference).
    pub sigma_min: f64,
    /// Initial log σ of the `state-independent` parametrisation (CleanRL: 0).
    pub log_std_init: f64,
    /// μ = max_action·tanh(raw) when true (paper, released); μ = raw when false (modern).
    pub mean_tanh: bool,
    /// Weight initialisation.
    pub init: Init,
    /// Gain of the output layer under orthogonal init (CleanRL: 0.01 for the policy head).
    pub head_gain: f64,
    /// Clip the sampled action to the action box before `env.step` (SB3's convention). The log-probability always
    /// uses the unclipped sample.
    pub clip_actions: bool,
}

/// The value network.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriticConfig {
    /// Hidden layer widths (tanh).
    pub hidden: Vec<usize>,
    /// Regression loss.
    pub loss: ValueLoss,
    /// Threshold of the Huber loss (PyTorch's smooth_l1_loss: 1).
    pub huber_delta: f64,
    /// Squash V(s) into [−1, 1] with tanh (the released code; it cannot fit returns beyond ±1).
    pub tanh_output: bool,
    /// Weight initialisation (orthogonal uses gain 1 on the output layer).
    pub init: Init,
}

/// Batching and the number of gradient steps per update.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpdateConfig {
    /// When a batch is complete.
    pub trigger: Trigger,
    /// Transitions per batch (paper/released 256; modern 2048).
    pub batch_size: usize,
    /// Passes of the actor over the batch (paper/released: 10 full-batch steps; modern: 10 epochs).
    pub actor_epochs: u32,
    /// Passes of the critic over the batch (paper 10; released 1; modern 10).
    pub critic_epochs: u32,
    /// Minibatch size within an epoch; 0 = the full batch (paper, released). Modern: 64.
    pub minibatch_size: usize,
}

/// Advantage estimation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdvantageConfig {
    /// `return` (discounted bootstrapped return − V) or `gae`.
    pub estimator: Estimator,
    /// Discount γ ∈ (0, 1].
    pub gamma: f64,
    /// GAE λ ∈ [0, 1] (ignored by `return`).
    pub lambda: f64,
    /// Normalise advantages to zero mean, unit std over the batch (or minibatch under `normalize_per_minibatch`).
    pub normalize: bool,
    /// Normalise per minibatch (CleanRL) instead of once per batch (released code). Only matters with minibatches.
    pub normalize_per_minibatch: bool,
    /// Truncation handling.
    pub truncation: Truncation,
}

/// Optimisers and the extra loss terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimConfig {
    /// Actor Adam learning rate (paper 1e-4; modern 3e-4).
    pub actor_lr: f64,
    /// Critic Adam learning rate (paper 1e-4; modern 3e-4).
    pub critic_lr: f64,
    /// Adam ε (PyTorch 1e-8; CleanRL 1e-5).
    pub adam_eps: f64,
    /// Anneal both learning rates linearly to 0 over the budget.
    pub anneal_lr: bool,
    /// Clip the global gradient norm (of actor and critic together when they step on the same minibatch).
    pub grad_clip: bool,
    /// The norm bound of `grad_clip` (modern 0.5).
    pub max_grad_norm: f64,
    /// Weight of the value loss in the joint gradient (CleanRL 0.5); only matters for joint clipping.
    pub value_coef: f64,
    /// Entropy bonus coefficient c: the actor loss gets −c·mean entropy (0 = off).
    pub entropy_coef: f64,
    /// Stop the update's epochs early when the batch-mean KL(old‖new) exceeds `target_kl`.
    pub kl_early_stop: bool,
    /// Threshold of `kl_early_stop`.
    pub target_kl: f64,
}

/// Observation and reward normalisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalizeConfig {
    /// Running mean/std normalisation of observations (updated while collecting, frozen in evaluation).
    pub obs: bool,
    /// Clip normalised observations to ±obs_clip (SB3: 10).
    pub obs_clip: f64,
    /// Scale rewards by the running std of the discounted return (Gymnasium's NormalizeReward).
    pub reward_scale: bool,
    /// Clip scaled rewards to ±reward_clip (SB3: 10).
    pub reward_clip: f64,
}

/// Evaluation after training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalConfig {
    /// Number of test episodes (paper Table 3: 100).
    pub episodes: u32,
    /// The mode Table 3 prints and `eval.json` holds at its top level: the mean action (true) or sampled actions
    /// (false). Every run is evaluated in both modes; the other one goes to `eval.json`'s `other_mode`. Each profile
    /// states its choice and why (`profile/mod.rs`, "Table-3 evaluation mode").
    pub deterministic: bool,
}

/// The complete configuration of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Profile the defaults came from (`paper`, `released`, `modern`).
    pub profile: String,
    /// The task, recorded by its registered name (`hopper`, `pendulum`, ...).
    pub task: Task,
    /// Algorithm.
    pub algo: Algo,
    /// Seed of every random stream of the run (training, env resets, evaluation).
    pub seed: u64,
    /// Length and checkpoints.
    pub run: RunConfig,
    /// Actor.
    pub policy: PolicyConfig,
    /// Critic.
    pub critic: CriticConfig,
    /// Batching.
    pub update: UpdateConfig,
    /// Advantages.
    pub advantage: AdvantageConfig,
    /// Optimisers and extra loss terms.
    pub optim: OptimConfig,
    /// Normalisation.
    pub normalize: NormalizeConfig,
    /// PPO-Clip.
    pub clip: ClipConfig,
    /// PPO-KL.
    pub kl: KlConfig,
    /// CIM variants.
    pub cim: CimConfig,
    /// Evaluation.
    pub eval: EvalConfig,
    /// The environment's random stream and the task's Gymnasium keyword arguments ([`EnvConfig`]); written only
    /// when something is set, so that adding it changed no recorded configuration.
    #[serde(default, skip_serializing_if = "EnvConfig::is_default")]
    pub env: EnvConfig,
    /// The variant of the profile this run belongs to (`cargo xtask reproduce --variant NAME`, results under
    /// `<profile>@<NAME>/`); absent for the profile itself, and then not written, so that adding the field changed
    /// no recorded configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// The keys a sweep point set (`cargo xtask sweep --grid`), `key=value` as the grid wrote them, in its order
    /// ([`sweep::Point::apply`]); empty outside a sweep, and then not written, so that adding the field changed no
    /// recorded configuration.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sweep: Vec<String>,
}

impl Config {
    /// The objective of [`Config::algo`], built from this configuration's sections (each variant reads its own).
    pub fn build_objective(&self) -> Result<Box<dyn Objective>> {
        self.algo.spec().objective(&Sections {
            clip: &self.clip,
            kl: &self.kl,
            cim: &self.cim,
        })
    }

    /// The configuration as a TOML table.
    pub fn to_table(&self) -> toml::Table {
        match toml::Table::try_from(self) {
            Ok(t) => t,
            // Every field is a plain number, string, bool or array of them: serialisation cannot fail.
            Err(e) => unreachable!("Config always serialises to TOML: {e}"),
        }
    }

    /// The config as TOML text (what `config.toml` holds, without the recorded facts): its [`Config::identity`].
    pub fn to_toml_string(&self) -> String {
        match toml::to_string(&self.identity()) {
            Ok(s) => s,
            Err(e) => unreachable!("Config always serialises to TOML: {e}"),
        }
    }

    /// What makes the run: this configuration with the switches that change no result ([`RUN_TIME_KEYS`]) at
    /// their defaults, where its TOML form skips them. `config.toml` records this, and
    /// [`Config::first_difference`] compares it.
    pub fn identity(&self) -> Config {
        let mut identity = self.clone();
        identity.run.tensorboard = on();
        identity
    }
}
