//! One PPO update: the rollout buffer, advantages, the actor and critic steps, and the per-update diagnostics.
//!
//! Files: `rollout` (the buffer [`crate::run`] fills), this module (the [`Agent`] and the phases of
//! [`Agent::update`]), `steps` (one minibatch's actor and critic gradient steps, [`value_loss`]) and `diagnostics`
//! (what one `metrics.csv` row records about the update, [`UpdateStats`]).
//!
//! [`Agent::update`] runs, on a batch of T transitions collected by [`crate::run`]:
//!
//! 1. the old policy's (μ, log σ) and ln π_old(a|s) on the batch (batched forward, so the first actor step starts
//!    at ratio exactly 1), the critic's V(s) and the bootstrap values;
//! 2. advantages and critic targets ([`crate::advantage`]) within each environment's segment of the batch,
//!    explained variance and the optional normalisation over the whole batch;
//! 3. θ_old ← θ;
//! 4. `max(actor_epochs, critic_epochs)` passes over the batch, in minibatches (shuffled with the training RNG) or
//!    full-batch; each pass takes one actor step (while `epoch < actor_epochs`) and one critic step (while
//!    `epoch < critic_epochs`) per minibatch. The actor and critic are separate networks, so interleaving their
//!    steps gives the same result as running them one after the other. Global-norm clipping covers actor and critic
//!    together when both step on the same minibatch (CleanRL's joint loss, value gradient weighted by
//!    `value_coef`); optional KL early stop after each pass;
//! 5. the diagnostics of one `metrics.csv` row on the full batch; then the objective adapts (PPO-KL's β).

use divergence::diag_row;
use nn::{Adam, AdamConfig, ForwardCache};
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::advantage::{self, Transitions};
use crate::config::{CimSpace, Config};
use crate::error::{AgentError, Result};
use crate::objective::Objective;
use crate::objective::cim::kernel_from_name;
use crate::objective::cim_penalty::KernelDebug;
use crate::policy::{Critic, Policy, nn_err};

mod diagnostics;
mod rollout;
mod steps;

pub use diagnostics::{BatchDiagnostics, UpdateStats};
pub use rollout::Rollout;
pub use steps::value_loss;

use diagnostics::{Measures, UpdatedBatch, diagnose, mean_kl};
use steps::Minibatch;

/// The learner: policy, critic, their optimisers, the objective.
#[derive(Debug)]
pub struct Agent {
    pub(crate) config: Config,
    pub(crate) policy: Policy,
    pub(crate) policy_old: Policy,
    pub(crate) critic: Critic,
    pub(crate) actor_adam: Adam,
    pub(crate) log_std_adam: Adam,
    pub(crate) critic_adam: Adam,
    pub(crate) objective: Box<dyn Objective>,
    diag_kernel: Box<dyn KernelDebug>,
    actor_cache: ForwardCache,
    critic_cache: ForwardCache,
    d_raw: Vec<f32>,
    extra_param_grads: [Vec<f32>; 2],
}

fn adam_for(n: usize, eps: f64) -> Result<Adam> {
    let cfg = AdamConfig::new(0.9, 0.999, eps).map_err(nn_err)?;
    Ok(Adam::new(n, cfg))
}

fn non_finite(what: &str, update: u64) -> AgentError {
    AgentError::NonFiniteLoss {
        what: what.to_owned(),
        update,
        last_row: String::new(),
    }
}

impl Agent {
    /// A fresh agent; networks are initialised from `rng` (actor first, then critic).
    pub fn new(
        config: &Config,
        obs_dim: usize,
        low: &[f64],
        high: &[f64],
        rng: &mut ChaCha8Rng,
    ) -> Result<Self> {
        let policy = Policy::new(&config.policy, obs_dim, low, high, rng)?;
        let critic = Critic::new(&config.critic, obs_dim, rng)?;
        let actor_adam = adam_for(policy.net().n_params(), config.optim.adam_eps)?;
        let log_std_adam = adam_for(policy.log_std_param().len(), config.optim.adam_eps)?;
        let critic_adam = adam_for(critic.net().n_params(), config.optim.adam_eps)?;
        Self::from_parts(
            config,
            policy,
            critic,
            actor_adam,
            log_std_adam,
            critic_adam,
        )
    }

    /// Reassembles an agent (from a checkpoint).
    pub(crate) fn from_parts(
        config: &Config,
        policy: Policy,
        critic: Critic,
        actor_adam: Adam,
        log_std_adam: Adam,
        critic_adam: Adam,
    ) -> Result<Self> {
        let objective = config.build_objective()?;
        let diag_kernel = kernel_from_name(config.cim.kernel, config.cim.sigma)?;
        let extra_param_grads = [
            vec![0.0; policy.net().n_params()],
            vec![0.0; policy.log_std_param().len()],
        ];
        Ok(Self {
            config: config.clone(),
            policy_old: policy.clone(),
            policy,
            critic,
            actor_adam,
            log_std_adam,
            critic_adam,
            objective,
            diag_kernel,
            actor_cache: ForwardCache::new(),
            critic_cache: ForwardCache::new(),
            d_raw: Vec::new(),
            extra_param_grads,
        })
    }

    /// The policy.
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// The critic.
    pub fn critic(&self) -> &Critic {
        &self.critic
    }

    /// The objective.
    pub fn objective(&self) -> &dyn Objective {
        &*self.objective
    }

    fn penalty_in_params(&self) -> bool {
        self.config.algo.is_cim() && self.config.cim.space == CimSpace::Params
    }

    /// One update on `rollout` (T ≥ 1). `lr_frac` ∈ [0, 1] scales both learning rates (annealing). `update` is the
    /// 0-based update index, for error messages.
    pub fn update(
        &mut self,
        rollout: &Rollout,
        rng: &mut ChaCha8Rng,
        lr_frac: f64,
        update: u64,
    ) -> Result<UpdateStats> {
        if rollout.is_empty() {
            return Err(AgentError::Shape {
                what: "Agent::update rollout (empty)".into(),
                expected: 1,
                got: 0,
            });
        }
        rollout.check_bootstraps()?;
        // 1.–2. The old policy's outputs and the advantages and critic targets from the pre-update values.
        let old = self.old_policy(rollout)?;
        let targets = self.targets(rollout)?;
        // 3. θ_old ← θ.
        self.policy_old.copy_params_from(&self.policy)?;
        let coefficient = self.objective.coefficient();
        // 4. The epochs of actor and critic steps.
        let epochs = self.epochs(rollout, &old, &targets, rng, lr_frac, update)?;
        // 5. Diagnostics on the full batch, then the objective adapts.
        let (mean, log_std) = self.full_batch_outputs(rollout)?;
        if mean.iter().chain(&log_std).any(|v| !v.is_finite()) {
            return Err(non_finite("policy output", update));
        }
        let updated = UpdatedBatch {
            n: self.policy.n_actions(),
            actions: &rollout.actions,
            old: &old,
            mean: &mean,
            log_std: &log_std,
            adv_batch_norm: &targets.adv_batch_norm,
            policy: &self.policy,
            policy_old: &self.policy_old,
        };
        let measures = Measures {
            clip_epsilon: self.config.clip.epsilon,
            kernel: &*self.diag_kernel,
            penalty_kernel: self.objective.outputs_kernel(),
        };
        let batch = diagnose(&updated, &measures)?;
        self.objective.end_update(batch.kl_old_new);
        Ok(UpdateStats {
            batch,
            coefficient,
            value_loss: epochs.mean_value_loss(),
            explained_variance: targets.explained_variance,
            actor_steps: epochs.actor_steps,
        })
    }

    /// The policy's (μ, log σ) and ln π(a|s) on the batch before any step (batched, so the first actor step starts
    /// at ratio exactly 1).
    fn old_policy(&mut self, rollout: &Rollout) -> Result<OldPolicy> {
        let n = self.policy.n_actions();
        let (mean, log_std) = self.full_batch_outputs(rollout)?;
        let log_prob = (0..rollout.len())
            .map(|t| {
                let r = t * n..(t + 1) * n;
                diag_row::log_prob(&rollout.actions[r.clone()], &mean[r.clone()], &log_std[r])
            })
            .collect::<std::result::Result<Vec<f64>, _>>()?;
        Ok(OldPolicy {
            mean,
            log_std,
            log_prob,
        })
    }

    /// The critic's V(s) and bootstrap values on the batch, and from them the advantages and critic targets.
    fn targets(&mut self, rollout: &Rollout) -> Result<Targets> {
        let cfg = &self.config;
        let t_len = rollout.len();
        let mut values = vec![0.0; t_len];
        self.critic
            .forward(&rollout.obs, t_len, &mut self.critic_cache, &mut values)?;
        let mut bootstrap_values = vec![0.0; t_len];
        if !rollout.bootstrap_rows.is_empty() {
            let k = rollout.bootstrap_rows.len();
            let mut v = vec![0.0; k];
            self.critic
                .forward(&rollout.bootstrap_obs, k, &mut self.critic_cache, &mut v)?;
            for (&row, &value) in rollout.bootstrap_rows.iter().zip(&v) {
                bootstrap_values[row] = value;
            }
        }
        let mut advantages = vec![0.0; t_len];
        let mut returns = vec![0.0; t_len];
        // One chain of estimates per environment: a segment's last row bootstraps from its own env's next state.
        for r in rollout.segments() {
            advantage::estimate(
                Transitions {
                    rewards: &rollout.rewards[r.clone()],
                    values: &values[r.clone()],
                    terminated: &rollout.terminated[r.clone()],
                    truncated: &rollout.truncated[r.clone()],
                    bootstrap_values: &bootstrap_values[r.clone()],
                },
                cfg.advantage.estimator,
                cfg.advantage.gamma,
                cfg.advantage.lambda,
                cfg.advantage.truncation,
                &mut advantages[r.clone()],
                &mut returns[r],
            )?;
        }
        let explained_variance = advantage::explained_variance(&values, &returns);
        let mut adv_batch_norm = advantages.clone();
        if cfg.advantage.normalize {
            advantage::normalize(&mut adv_batch_norm);
        }
        Ok(Targets {
            advantages,
            adv_batch_norm,
            returns,
            explained_variance,
            per_minibatch_norm: cfg.advantage.normalize && cfg.advantage.normalize_per_minibatch,
        })
    }

    /// `max(actor_epochs, critic_epochs)` passes over the batch in minibatches (see the module docs), with the
    /// optional KL early stop after each pass.
    fn epochs(
        &mut self,
        rollout: &Rollout,
        old: &OldPolicy,
        targets: &Targets,
        rng: &mut ChaCha8Rng,
        lr_frac: f64,
        update: u64,
    ) -> Result<EpochTotals> {
        let cfg = self.config.clone();
        let t_len = rollout.len();
        let n = self.policy.n_actions();
        let mb = match cfg.update.minibatch_size {
            0 => t_len,
            m => m.min(t_len),
        };
        let epochs = cfg.update.actor_epochs.max(cfg.update.critic_epochs);
        let lr_actor = actor_lr(&cfg, lr_frac);
        let lr_critic = (cfg.optim.critic_lr * lr_frac) as f32;
        let adv_for_steps = targets.for_steps();
        let mut indices: Vec<usize> = (0..t_len).collect();
        let mut buf = Minibatch::default();
        let mut totals = EpochTotals::default();
        'epochs: for epoch in 0..epochs {
            if mb < t_len {
                indices.shuffle(rng);
            }
            let actor_step = epoch < cfg.update.actor_epochs;
            let critic_step = epoch < cfg.update.critic_epochs;
            for chunk in indices.chunks(mb) {
                buf.gather(chunk, rollout, adv_for_steps, &targets.returns, old);
                if targets.per_minibatch_norm {
                    advantage::normalize(&mut buf.adv);
                }
                if actor_step {
                    self.actor_backward(&buf, chunk.len(), update)?;
                }
                if critic_step {
                    let joint = actor_step && cfg.optim.grad_clip;
                    let vl = self.critic_backward(
                        &buf,
                        chunk.len(),
                        if joint { cfg.optim.value_coef } else { 1.0 },
                    )?;
                    if !vl.is_finite() {
                        return Err(non_finite("value loss", update));
                    }
                    totals.value_loss_sum += vl;
                    totals.value_loss_count += 1;
                }
                if cfg.optim.grad_clip {
                    let max = cfg.optim.max_grad_norm as f32;
                    let [a, s] = self.policy.grad_parts_mut();
                    let c = self.critic.net_mut().grads_mut();
                    let result = match (actor_step, critic_step) {
                        (true, true) => nn::clip_grad_norm_many(&mut [a, s, c], max),
                        (true, false) => nn::clip_grad_norm_many(&mut [a, s], max),
                        (false, true) => nn::clip_grad_norm_many(&mut [c], max),
                        (false, false) => Ok(0.0),
                    };
                    result.map_err(|_| non_finite("gradient", update))?;
                }
                if actor_step {
                    self.step_actor(lr_actor)
                        .map_err(|_| non_finite("actor gradient", update))?;
                    totals.actor_steps += 1;
                }
                if critic_step {
                    self.critic
                        .net_mut()
                        .step(&mut self.critic_adam, lr_critic)
                        .map_err(|_| non_finite("critic gradient", update))?;
                }
            }
            if cfg.optim.kl_early_stop && actor_step {
                let (mean, log_std) = self.full_batch_outputs(rollout)?;
                let kl = mean_kl(n, &old.mean, &old.log_std, &mean, &log_std)?;
                if kl > cfg.optim.target_kl {
                    break 'epochs;
                }
            }
        }
        Ok(totals)
    }

    /// The policy's (μ, log σ) on the whole batch, T × n each.
    fn full_batch_outputs(&mut self, rollout: &Rollout) -> Result<(Vec<f64>, Vec<f64>)> {
        let t_len = rollout.len();
        let n = self.policy.n_actions();
        let mut mean = vec![0.0; t_len * n];
        let mut log_std = vec![0.0; t_len * n];
        self.policy.forward(
            &rollout.obs,
            t_len,
            &mut self.actor_cache,
            &mut mean,
            &mut log_std,
        )?;
        Ok((mean, log_std))
    }
}

/// The policy before the update on the batch: per-state (μ, log σ), T × n each, and ln π_old(a|s), T.
pub(super) struct OldPolicy {
    pub(super) mean: Vec<f64>,
    pub(super) log_std: Vec<f64>,
    pub(super) log_prob: Vec<f64>,
}

/// The advantages and critic targets of one batch.
struct Targets {
    /// As estimated.
    advantages: Vec<f64>,
    /// Normalised over the whole batch when `advantage.normalize` (else as estimated): the diagnostics' surrogate.
    adv_batch_norm: Vec<f64>,
    /// The critic's targets.
    returns: Vec<f64>,
    /// Of the pre-update values.
    explained_variance: f64,
    /// Normalise per minibatch instead of over the batch.
    per_minibatch_norm: bool,
}

impl Targets {
    /// The advantages the actor steps gather: raw when each minibatch normalises its own.
    fn for_steps(&self) -> &[f64] {
        if self.per_minibatch_norm {
            &self.advantages
        } else {
            &self.adv_batch_norm
        }
    }
}

/// What the epochs count.
#[derive(Default)]
struct EpochTotals {
    value_loss_sum: f64,
    value_loss_count: u64,
    actor_steps: u32,
}

impl EpochTotals {
    /// Mean value loss over the critic steps (NaN when none ran).
    fn mean_value_loss(&self) -> f64 {
        if self.value_loss_count > 0 {
            self.value_loss_sum / self.value_loss_count as f64
        } else {
            f64::NAN
        }
    }
}

/// The actor's learning rate in an update whose rates are scaled by `lr_frac`, as Adam receives it (`f32`).
pub fn actor_lr(config: &Config, lr_frac: f64) -> f32 {
    (config.optim.actor_lr * lr_frac) as f32
}

/// Draws ε ~ N(0, 1) for each action dimension and writes a = μ + σ·ε ([`divergence::diag_row::sample_into`]:
/// one standard-normal draw per dimension, in order).
///
/// # Errors
/// [`AgentError::Divergence`] if `log_std` or `out` is not as long as `mean` (then nothing is drawn).
pub fn sample_action(
    rng: &mut impl Rng,
    mean: &[f64],
    log_std: &[f64],
    out: &mut [f64],
) -> Result<()> {
    diag_row::sample_into(rng, mean, log_std, out).map_err(AgentError::from)
}

#[cfg(test)]
mod tests {
    use super::EpochTotals;

    // With no critic step (`update.critic_epochs = 0`) the value loss is `f64::NAN`, the positive quiet NaN that
    // `"NaN".parse()` gives: a live event file and one rewritten from `metrics.csv` on resume then hold the same
    // bits. 0.0 / 0.0 computed at run time is the negative default NaN on x86-64 (`black_box` keeps the compiler
    // from folding it to the positive one, as it would for constants).
    #[test]
    fn the_value_loss_of_an_update_without_critic_steps_is_the_parsed_nan() {
        let none = std::hint::black_box(EpochTotals::default()).mean_value_loss();
        assert_eq!(none.to_bits(), "NaN".parse::<f64>().unwrap().to_bits());
        let two = EpochTotals {
            value_loss_sum: 3.0,
            value_loss_count: 2,
            actor_steps: 0,
        };
        assert_eq!(two.mean_value_loss(), 1.5);
    }
}
