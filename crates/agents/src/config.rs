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

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{AgentError, Result};
pub use crate::objective::{CimConfig, ClipConfig, KlConfig};

macro_rules! named_enum {
    ($(#[$m:meta])* $name:ident, $what:literal, { $($(#[$vm:meta])* $var:ident => $s:literal),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vm])* #[serde(rename = $s)] $var),+
        }
        impl $name {
            /// Every value, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$var),+];
            /// The lowercase name used on the command line and in files.
            pub fn as_str(self) -> &'static str {
                match self { $($name::$var => $s),+ }
            }
        }
        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result { f.write_str(self.as_str()) }
        }
        impl FromStr for $name {
            type Err = AgentError;
            fn from_str(s: &str) -> Result<Self> {
                match s {
                    $($s => Ok($name::$var),)+
                    other => Err(AgentError::BadValue {
                        key: $what.to_owned(),
                        source_name: "command line".to_owned(),
                        reason: format!(
                            "`{other}` is not one of: {}",
                            [$($s),+].join(", ")
                        ),
                    }),
                }
            }
        }
    };
}

/// The five PPO variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Algo {
    /// Clipped surrogate (Schulman et al. 2017, Eq. 7).
    #[serde(rename = "ppo-clip")]
    PpoClip,
    /// Surrogate − β·KL(π_old‖π) with adaptive β (the paper's Eq. KLso and its β rule).
    #[serde(rename = "ppo-kl")]
    PpoKl,
    /// Surrogate − α·CIM² (the paper's Eq. CIMe).
    #[serde(rename = "ppo-cim")]
    PpoCim,
    /// Surrogate − α·CIM-1² (first-order Taylor form, Eq. CIM1).
    #[serde(rename = "ppo-cim-1")]
    PpoCim1,
    /// Surrogate − α·CIM-2² (second-order Taylor form, Eq. CIM2).
    #[serde(rename = "ppo-cim-2")]
    PpoCim2,
}

impl Algo {
    /// Every algorithm, in the paper's table order.
    pub const ALL: &'static [Algo] = &[
        Algo::PpoClip,
        Algo::PpoKl,
        Algo::PpoCim,
        Algo::PpoCim1,
        Algo::PpoCim2,
    ];

    /// Every algorithm in the row order of the paper's Table 3 (PPO-KL first): the order grids, tables and figures
    /// print. A permutation of [`Algo::ALL`] (`tests/registry.rs` checks it).
    pub const TABLE3_ORDER: [Algo; 5] = [
        Algo::PpoKl,
        Algo::PpoClip,
        Algo::PpoCim,
        Algo::PpoCim1,
        Algo::PpoCim2,
    ];

    /// Every algorithm's name, comma-separated, for help texts and error messages.
    pub fn names() -> String {
        Algo::ALL
            .iter()
            .map(|a| a.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The lowercase name (`ppo-cim-1`, ...).
    pub const fn as_str(self) -> &'static str {
        match self {
            Algo::PpoClip => "ppo-clip",
            Algo::PpoKl => "ppo-kl",
            Algo::PpoCim => "ppo-cim",
            Algo::PpoCim1 => "ppo-cim-1",
            Algo::PpoCim2 => "ppo-cim-2",
        }
    }

    /// True for the three CIM variants (they record `alpha`).
    pub fn is_cim(self) -> bool {
        matches!(self, Algo::PpoCim | Algo::PpoCim1 | Algo::PpoCim2)
    }
}

impl fmt::Display for Algo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algo {
    type Err = AgentError;
    fn from_str(s: &str) -> Result<Self> {
        Algo::ALL
            .iter()
            .copied()
            .find(|a| a.as_str() == s)
            .ok_or_else(|| AgentError::UnknownAlgo { name: s.to_owned() })
    }
}

named_enum!(
    /// What the training budget counts.
    BudgetUnit, "run.budget_unit", {
        /// Finished training episodes (paper: 10,000; released: 2,000).
        Episodes => "episodes",
        /// Environment steps (modern: 1 M).
        EnvSteps => "env-steps",
    }
);

named_enum!(
    /// How the policy's standard deviation is produced.
    StdParam, "policy.std", {
        /// State-dependent: σ(s) = softplus(raw(s)) + σ_min, a second head of the actor (the paper's Section 2.2
        /// "covariance is a network output"; the softplus form is the tutorial layout Table 2 matches — an inference).
        Softplus => "softplus",
        /// State-dependent, as released: σ(s) = softplus(tanh(raw(s))) ∈ (0.31, 1.31).
        SoftplusTanh => "softplus-tanh",
        /// State-independent: σ = exp(log_std), a free parameter vector (SB3/CleanRL).
        StateIndependent => "state-independent",
    }
);

named_enum!(
    /// Weight initialisation of a network.
    Init, "policy.init", {
        /// Xavier/Glorot uniform with gain 1, zero bias (TensorFlow 1's dense-layer default, the tutorial layout).
        Xavier => "xavier",
        /// Xavier/Glorot uniform with the tanh gain 5/3, zero bias (the released code).
        XavierTanh => "xavier-tanh",
        /// Orthogonal: gain √2 hidden, `head_gain` on the output layer, zero bias (SB3/CleanRL).
        Orthogonal => "orthogonal",
    }
);

named_enum!(
    /// The critic's regression loss.
    ValueLoss, "critic.loss", {
        /// ½·(V − R)², mean over the batch.
        Mse => "mse",
        /// Smooth-L1 / Huber with threshold `huber_delta`, mean over the batch (the released code).
        Huber => "huber",
    }
);

named_enum!(
    /// When a batch is complete and an update happens.
    Trigger, "update.trigger", {
        /// Update when `batch_size` transitions are stored or the episode ends (the paper, as protocols.md §1
        /// infers; with ≤ 120-step episodes this is once per episode).
        EpisodeEndOrFull => "episode-end-or-full",
        /// Update at the end of an episode once at least `batch_size` transitions are stored (the released code).
        EpisodeEndAtLeast => "episode-end-at-least",
        /// Update every `batch_size` environment steps, across episode boundaries (SB3/CleanRL rollouts).
        Rollout => "rollout",
    }
);

named_enum!(
    /// How advantages are estimated.
    Estimator, "advantage.estimator", {
        /// Discounted bootstrapped return minus V(s): A_t = Σ_k γ^k r_{t+k} + γ^T V(s_T) − V(s_t).
        Return => "return",
        /// Generalised advantage estimation GAE(λ) (Schulman et al. 2016).
        Gae => "gae",
    }
);

named_enum!(
    /// What happens at a time-limit truncation.
    Truncation, "advantage.truncation", {
        /// Bootstrap with V(s_next) at a truncation, 0 at a termination (correct).
        Bootstrap => "bootstrap",
        /// The released code: the cutoff is not marked done, so the recursion continues into the next episode's
        /// first transition (bootstraps across the episode boundary).
        AcrossEpisodes => "across-episodes",
    }
);

named_enum!(
    /// The adaptive-β rule of PPO-KL (errata §7).
    BetaRule, "kl.rule", {
        /// The paper: β/2 if KL < d_targ/1.5, 1.5·β if KL > 1.5·d_targ.
        Paper => "paper",
        /// Schulman et al. 2017 §4: β/2 if KL < d_targ/1.5, 2·β if KL > 1.5·d_targ.
        Ppo => "ppo",
        /// RLlib: 0.5·β if KL < 0.5·d_targ, 1.5·β if KL > 2·d_targ.
        Rllib => "rllib",
    }
);

named_enum!(
    /// Kernel of the CIM penalty (all from `divergence::kernel`).
    KernelName, "cim.kernel", {
        /// Gaussian with the standard constant 1/(√(2π)σ).
        Gaussian => "gaussian",
        /// Gaussian with the paper's printed constant 1/√(2πσ) (Eq. gkernel; errata §3).
        PaperGaussian => "paper-gaussian",
        /// Laplacian exp(−‖Δ‖/σ).
        Laplacian => "laplacian",
        /// Cauchy 1/(1 + ‖Δ‖²/σ²).
        Cauchy => "cauchy",
        /// Inverse multiquadric 1/√(‖Δ‖² + σ²).
        InverseMultiquadric => "inverse-multiquadric",
    }
);

named_enum!(
    /// Where the CIM penalty is measured.
    CimSpace, "cim.space", {
        /// On the actor's flat parameter vector θ vs θ_old (the paper, Eq. CIMe).
        Params => "params",
        /// Element-wise on the policy outputs (μ(s), σ(s)) vs the old ones, mean over batch × 2·n_actions
        /// (the released code).
        Outputs => "outputs",
    }
);

named_enum!(
    /// Which formula the CIM variants use.
    CimForm, "cim.form", {
        /// The correct forms: CIM² = κ(0) − κ(d²), and the κ(0)-scaled Taylor terms of the Gaussian kernel.
        Correct => "correct",
        /// The released code's terms with x = δ²/2: CIM-1 = x (no kernel constant), CIM-2 = κ0·(x − x²/2),
        /// CIM = κ0·exp(−x/σ²) — the kernel value itself, which *rewards* moving away. Reproduction only.
        AsReleased => "as-released",
    }
);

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
    /// states its choice and why (`profile.rs`, "Table-3 evaluation mode").
    pub deterministic: bool,
}

/// The complete configuration of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Profile the defaults came from (`paper`, `released`, `modern`).
    pub profile: String,
    /// Task name as in `envs` (`hopper`, `pendulum`, ...).
    pub task: String,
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
    /// The variant of the profile this run belongs to (`cargo xtask reproduce --variant NAME`, results under
    /// `<profile>@<NAME>/`); absent for the profile itself, and then not written, so that adding the field changed
    /// no recorded configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
}

/// Keys that a configuration may lack: they are written to `config.toml` only when set, so that adding them changed
/// no existing run's recorded configuration. `--set` accepts them although the serialised table has no such entry.
pub const OPTIONAL_FLOAT_KEYS: &[&str] = &["kl.beta_min", "kl.beta_max"];

fn parse_set_value(raw: &str) -> toml::Value {
    // A bare word such as `gaussian` is not valid TOML; treat anything unparsable as a string.
    let doc = format!("v = {raw}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(raw.to_owned())),
        Err(_) => toml::Value::String(raw.to_owned()),
    }
}

fn first_difference(
    a: &toml::Value,
    b: &toml::Value,
    prefix: &str,
) -> Option<(String, String, String)> {
    match (a, b) {
        (toml::Value::Table(ta), toml::Value::Table(tb)) => {
            let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match (ta.get(k), tb.get(k)) {
                    (Some(x), Some(y)) => {
                        if let Some(d) = first_difference(x, y, &key) {
                            return Some(d);
                        }
                    }
                    (x, y) => {
                        let show = |v: Option<&toml::Value>| {
                            v.map_or("<absent>".to_owned(), |v| v.to_string())
                        };
                        return Some((key, show(x), show(y)));
                    }
                }
            }
            None
        }
        _ if a == b => None,
        _ => Some((prefix.to_owned(), a.to_string(), b.to_string())),
    }
}

/// Largest network [`Config::validate`] accepts: 2²⁴ ≈ 16.8 M parameters, ≈ 335 MB at 20 bytes each (f32 value,
/// gradient, two Adam moments, and θ_old for the policy). Continuous-control PPO uses 10³–10⁵ (the paper's 128-128
/// actor on Humanoid: ≈ 80 k), so the bound only stops inputs that would abort on allocation.
pub const MAX_NETWORK_PARAMS: u128 = 1 << 24;

/// Largest `update.batch_size` [`Config::validate`] accepts: 2²⁰ transitions. A rollout of that many Humanoid
/// transitions already holds ≈ 1.6 GB of observations; PPO batches are 10²–10⁴.
pub const MAX_BATCH_SIZE: usize = 1 << 20;

/// Parameters of a dense network `inputs → hidden… → outputs` (weights and biases), without overflow.
fn network_params(inputs: usize, hidden: &[usize], outputs: usize) -> u128 {
    let mut total: u128 = 0;
    let mut fan_in = inputs as u128;
    for &width in hidden.iter().chain(std::iter::once(&outputs)) {
        let width = width as u128;
        total = total.saturating_add(fan_in.saturating_mul(width).saturating_add(width));
        fan_in = width;
    }
    total
}

/// Whether `name` can name a variant: 1–64 characters from `[A-Za-z0-9._-]`, not starting with `.`.
pub fn is_folder_safe_name(name: &str) -> bool {
    (1..=64).contains(&name.len())
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

impl Config {
    /// The configuration as a TOML table.
    pub fn to_table(&self) -> toml::Table {
        match toml::Table::try_from(self) {
            Ok(t) => t,
            // Every field is a plain number, string, bool or array of them: serialisation cannot fail.
            Err(e) => unreachable!("Config always serialises to TOML: {e}"),
        }
    }

    fn from_table(table: toml::Table, key: &str, source_name: &str) -> Result<Self> {
        let text = toml::to_string(&table).map_err(|e| AgentError::BadValue {
            key: key.to_owned(),
            source_name: source_name.to_owned(),
            reason: e.to_string(),
        })?;
        toml::from_str::<Config>(&text).map_err(|e| {
            let reason = e.message().to_owned();
            if reason.contains("unknown field") {
                AgentError::UnknownKey {
                    key: key.to_owned(),
                    source_name: source_name.to_owned(),
                    reason,
                }
            } else {
                AgentError::BadValue {
                    key: key.to_owned(),
                    source_name: source_name.to_owned(),
                    reason,
                }
            }
        })
    }

    /// Sets one dotted key (`cim.sigma`, `optim.actor_lr`, `run.budget`) from its textual value.
    ///
    /// The value is read as a TOML value (`0.5`, `true`, `[64, 64]`), or as a string when it is not one
    /// (`gaussian`). An integer given for a float field is accepted.
    pub fn apply_set(&mut self, key: &str, raw_value: &str) -> Result<()> {
        let mut table = self.to_table();
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(AgentError::UnknownKey {
                key: key.to_owned(),
                source_name: "--set".to_owned(),
                reason: "empty key segment".to_owned(),
            });
        }
        let mut node = &mut table;
        for part in &parts[..parts.len() - 1] {
            match node.get_mut(*part) {
                Some(toml::Value::Table(t)) => node = t,
                _ => {
                    return Err(AgentError::UnknownKey {
                        key: key.to_owned(),
                        source_name: "--set".to_owned(),
                        reason: format!("`{part}` is not a configuration section"),
                    });
                }
            }
        }
        let leaf = parts[parts.len() - 1];
        let mut value = parse_set_value(raw_value);
        match node.get(leaf) {
            None if OPTIONAL_FLOAT_KEYS.contains(&key) => {
                if let toml::Value::Integer(i) = value {
                    value = toml::Value::Float(i as f64);
                }
            }
            None => {
                return Err(AgentError::UnknownKey {
                    key: key.to_owned(),
                    source_name: "--set".to_owned(),
                    reason: format!("no field `{leaf}` here; fields: {}", {
                        let mut k: Vec<&str> = node.keys().map(String::as_str).collect();
                        k.sort_unstable();
                        k.join(", ")
                    }),
                });
            }
            Some(toml::Value::Table(_)) => {
                return Err(AgentError::BadValue {
                    key: key.to_owned(),
                    source_name: "--set".to_owned(),
                    reason: "this is a section; set one of its fields".to_owned(),
                });
            }
            // Keep float fields floats so the recorded file reads `sigma = 1.0`.
            Some(toml::Value::Float(_)) => {
                if let toml::Value::Integer(i) = value {
                    value = toml::Value::Float(i as f64);
                }
            }
            // A numeric-looking value for a string field (`task = 1`) stays a string.
            Some(toml::Value::String(_)) => {
                if !matches!(value, toml::Value::String(_)) {
                    value = toml::Value::String(raw_value.to_owned());
                }
            }
            Some(_) => {}
        }
        node.insert(leaf.to_owned(), value);
        *self = Self::from_table(table, key, "--set")?;
        Ok(())
    }

    /// Overrides fields from a TOML document: any subset of the config's keys, nested as in `config.toml`.
    pub fn apply_toml_str(&mut self, text: &str, source_name: &str) -> Result<()> {
        let overrides: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| AgentError::BadValue {
                    key: "<file>".to_owned(),
                    source_name: source_name.to_owned(),
                    reason: e.message().to_owned(),
                })?;
        fn merge(
            base: &mut toml::Table,
            over: toml::Table,
            prefix: &str,
            first_key: &mut Option<String>,
        ) {
            for (k, v) in over {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                first_key.get_or_insert_with(|| key.clone());
                match (base.get_mut(&k), v) {
                    (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                        merge(b, o, &key, first_key)
                    }
                    (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => {
                        base.insert(k, toml::Value::Float(i as f64));
                    }
                    (_, v) => {
                        base.insert(k, v);
                    }
                }
            }
        }
        let mut table = self.to_table();
        let mut first = None;
        merge(&mut table, overrides, "", &mut first);
        *self = Self::from_table(table, first.as_deref().unwrap_or("<file>"), source_name)?;
        Ok(())
    }

    /// [`Config::apply_toml_str`] on a file.
    pub fn apply_toml_file(&mut self, path: &Path) -> Result<()> {
        let text = std::fs::read_to_string(path).map_err(|e| AgentError::io(path, e))?;
        self.apply_toml_str(&text, &path.display().to_string())
    }

    /// The config as TOML text (what `config.toml` holds, without the recorded facts).
    pub fn to_toml_string(&self) -> String {
        match toml::to_string(self) {
            Ok(s) => s,
            Err(e) => unreachable!("Config always serialises to TOML: {e}"),
        }
    }

    /// The first key whose value differs between two configs: `(key, self's value, other's value)`.
    pub fn first_difference(&self, other: &Config) -> Option<(String, String, String)> {
        first_difference(
            &toml::Value::Table(self.to_table()),
            &toml::Value::Table(other.to_table()),
            "",
        )
    }

    /// Checks every value's domain; the error names the key and the value.
    pub fn validate(&self) -> Result<()> {
        fn positive(key: &str, v: f64) -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(AgentError::out_of_range(key, v, "a finite value > 0"))
            }
        }
        fn non_negative(key: &str, v: f64) -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(AgentError::out_of_range(key, v, "a finite value ≥ 0"))
            }
        }
        fn nonzero(key: &str, v: u64) -> Result<()> {
            if v > 0 {
                Ok(())
            } else {
                Err(AgentError::out_of_range(key, v, "an integer ≥ 1"))
            }
        }
        let task = self
            .task
            .parse::<envs::Task>()
            .map_err(|e| AgentError::UnknownTask {
                name: self.task.clone(),
                reason: e.to_string(),
            })?;
        if let Some(name) = &self.variant
            && !is_folder_safe_name(name)
        {
            return Err(AgentError::out_of_range(
                "variant",
                format!("`{name}`"),
                "1 to 64 characters from A-Z, a-z, 0-9, `-`, `_`, `.` (it names a results folder)",
            ));
        }
        nonzero("run.budget", self.run.budget)?;
        nonzero("run.episode_cap", u64::from(self.run.episode_cap))?;
        for (key, hidden) in [
            ("policy.hidden", &self.policy.hidden),
            ("critic.hidden", &self.critic.hidden),
        ] {
            if hidden.contains(&0) {
                return Err(AgentError::out_of_range(
                    key,
                    format!("{hidden:?}"),
                    "widths ≥ 1",
                ));
            }
        }
        let spec = task.spec();
        let policy_outputs = match self.policy.std {
            StdParam::StateIndependent => spec.act_dim,
            StdParam::Softplus | StdParam::SoftplusTanh => 2 * spec.act_dim,
        };
        for (key, hidden, outputs) in [
            ("policy.hidden", &self.policy.hidden, policy_outputs),
            ("critic.hidden", &self.critic.hidden, 1),
        ] {
            let params = network_params(spec.obs_dim, hidden, outputs);
            if params > MAX_NETWORK_PARAMS {
                return Err(AgentError::out_of_range(
                    key,
                    format!("{hidden:?} ({params} parameters on {})", self.task),
                    &format!(
                        "at most {MAX_NETWORK_PARAMS} parameters per network (each takes 20 bytes: value, \
                         gradient, two Adam moments, θ_old)"
                    ),
                ));
            }
        }
        if self.update.batch_size > MAX_BATCH_SIZE {
            return Err(AgentError::out_of_range(
                "update.batch_size",
                self.update.batch_size,
                &format!(
                    "at most {MAX_BATCH_SIZE} transitions (a rollout keeps every observation, action and its \
                     per-state statistics in memory)"
                ),
            ));
        }
        non_negative("policy.sigma_min", self.policy.sigma_min)?;
        if !self.policy.log_std_init.is_finite() {
            return Err(AgentError::out_of_range(
                "policy.log_std_init",
                self.policy.log_std_init,
                "a finite value",
            ));
        }
        positive("policy.head_gain", self.policy.head_gain)?;
        positive("critic.huber_delta", self.critic.huber_delta)?;
        nonzero("update.batch_size", self.update.batch_size as u64)?;
        nonzero("update.actor_epochs", u64::from(self.update.actor_epochs))?;
        if self.update.minibatch_size > self.update.batch_size
            && self.update.trigger == Trigger::Rollout
        {
            return Err(AgentError::out_of_range(
                "update.minibatch_size",
                self.update.minibatch_size,
                &format!(
                    "0 (full batch) or ≤ update.batch_size = {}",
                    self.update.batch_size
                ),
            ));
        }
        let g = self.advantage.gamma;
        if !(g > 0.0 && g <= 1.0) {
            return Err(AgentError::out_of_range("advantage.gamma", g, "(0, 1]"));
        }
        let l = self.advantage.lambda;
        if !(0.0..=1.0).contains(&l) {
            return Err(AgentError::out_of_range("advantage.lambda", l, "[0, 1]"));
        }
        positive("optim.actor_lr", self.optim.actor_lr)?;
        positive("optim.critic_lr", self.optim.critic_lr)?;
        positive("optim.adam_eps", self.optim.adam_eps)?;
        positive("optim.max_grad_norm", self.optim.max_grad_norm)?;
        positive("optim.value_coef", self.optim.value_coef)?;
        non_negative("optim.entropy_coef", self.optim.entropy_coef)?;
        positive("optim.target_kl", self.optim.target_kl)?;
        positive("normalize.obs_clip", self.normalize.obs_clip)?;
        positive("normalize.reward_clip", self.normalize.reward_clip)?;
        let e = self.clip.epsilon;
        if !(e > 0.0 && e < 1.0) {
            return Err(AgentError::out_of_range("clip.epsilon", e, "(0, 1)"));
        }
        self.kl.validate()?;
        positive("cim.alpha", self.cim.alpha)?;
        positive("cim.sigma", self.cim.sigma)?;
        nonzero("eval.episodes", u64::from(self.eval.episodes))?;
        Ok(())
    }
}
