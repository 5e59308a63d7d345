//! One PPO update: the rollout buffer, advantages, the actor and critic steps, and the per-update diagnostics.
//!
//! [`Agent::update`] runs, on a batch of T transitions collected by [`crate::run`]:
//!
//! 1. the old policy's (μ, log σ) and ln π_old(a|s) on the batch (batched forward, so the first actor step starts
//!    at ratio exactly 1), the critic's V(s) and the bootstrap values;
//! 2. advantages and critic targets ([`crate::advantage`]), explained variance, optional normalisation;
//! 3. θ_old ← θ;
//! 4. `max(actor_epochs, critic_epochs)` passes over the batch, in minibatches (shuffled with the training RNG) or
//!    full-batch; each pass takes one actor step (while `epoch < actor_epochs`) and one critic step (while
//!    `epoch < critic_epochs`) per minibatch. The actor and critic are separate networks, so interleaving their
//!    steps gives the same result as running them one after the other. Global-norm clipping covers actor and critic
//!    together when both step on the same minibatch (CleanRL's joint loss, value gradient weighted by
//!    `value_coef`); optional KL early stop after each pass;
//! 5. the diagnostics of one `metrics.csv` row on the full batch; then the objective adapts (PPO-KL's β).

use divergence::batch::{DiagBatch, kl_diag_batch};
use divergence::{DiagGaussian, theorem1_bound};
use nn::{Adam, AdamConfig, ForwardCache};
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::advantage::{self, Transitions};
use crate::config::{CimSpace, Config, ValueLoss};
use crate::error::{AgentError, Result};
use crate::objective::cim::kernel_from_name;
use crate::objective::cim_penalty::{KernelDebug, outputs_cim_squared, params_squared_distance};
use crate::objective::{self, Coefficient, Objective, PolicyBatch, PolicyGrads};
use crate::policy::{Critic, Policy, entropy, log_prob, nn_err};

/// Transitions collected since the last update, in order.
#[derive(Clone, Debug, Default)]
pub struct Rollout {
    obs_dim: usize,
    n_actions: usize,
    /// Normalised observations as the actor saw them, T × obs_dim.
    pub obs: Vec<f32>,
    /// Sampled (unclipped) actions, T × n.
    pub actions: Vec<f64>,
    /// Rewards (scaled when reward scaling is on), T.
    pub rewards: Vec<f64>,
    /// Episode terminated at t.
    pub terminated: Vec<bool>,
    /// Episode truncated at t.
    pub truncated: Vec<bool>,
    /// Rows that need V(s_{t+1}): truncations and an unfinished last row.
    pub bootstrap_rows: Vec<usize>,
    /// Their normalised next observations, one row each.
    pub bootstrap_obs: Vec<f32>,
}

impl Rollout {
    /// An empty buffer.
    pub fn new(obs_dim: usize, n_actions: usize) -> Self {
        Self {
            obs_dim,
            n_actions,
            ..Self::default()
        }
    }

    /// T.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// T = 0.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Appends one transition.
    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f64],
        reward: f64,
        terminated: bool,
        truncated: bool,
    ) {
        self.obs.extend_from_slice(obs);
        self.actions.extend_from_slice(action);
        self.rewards.push(reward);
        self.terminated.push(terminated);
        self.truncated.push(truncated);
    }

    /// Records V(next_obs) as the bootstrap of the last pushed row.
    pub fn push_bootstrap(&mut self, next_obs: &[f32]) {
        self.bootstrap_rows.push(self.len() - 1);
        self.bootstrap_obs.extend_from_slice(next_obs);
    }

    /// Empties the buffer, keeping its memory.
    pub fn clear(&mut self) {
        self.obs.clear();
        self.actions.clear();
        self.rewards.clear();
        self.terminated.clear();
        self.truncated.clear();
        self.bootstrap_rows.clear();
        self.bootstrap_obs.clear();
    }

    /// Whether the last row still needs a bootstrap entry.
    pub fn last_has_bootstrap(&self) -> bool {
        self.bootstrap_rows.last() == Some(&(self.len().wrapping_sub(1)))
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }
}

/// The diagnostics of one update (one `metrics.csv` row without the counters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateStats {
    /// Mean r·A over the batch after the update.
    pub surrogate: f64,
    /// Batch mean KL(old‖new).
    pub kl_old_new: f64,
    /// Batch mean KL(new‖old).
    pub kl_new_old: f64,
    /// Batch mean Theorem-1 bound B(old, new).
    pub theorem1_bound: f64,
    /// CIM² between θ_old and θ.
    pub cim2_params: f64,
    /// Element-wise CIM² on (μ, σ).
    pub cim2_outputs: f64,
    /// The coefficient used in this update.
    pub coefficient: Coefficient,
    /// Mean entropy after the update.
    pub entropy: f64,
    /// Mean value loss over the critic steps.
    pub value_loss: f64,
    /// Explained variance of the pre-update values.
    pub explained_variance: f64,
    /// Fraction with |r − 1| > ε.
    pub clip_fraction: f64,
    /// Actor steps taken (less than planned after a KL early stop).
    pub actor_steps: u32,
}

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
        let objective = objective::build(config)?;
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
        let cfg = self.config.clone();
        let t_len = rollout.len();
        let n = self.policy.n_actions();
        let od = rollout.obs_dim();
        if t_len == 0 {
            return Err(AgentError::Shape {
                what: "Agent::update rollout (empty)".into(),
                expected: 1,
                got: 0,
            });
        }

        // 1. Old policy outputs, values, bootstrap values.
        let mut old_mean = vec![0.0; t_len * n];
        let mut old_log_std = vec![0.0; t_len * n];
        self.policy.forward(
            &rollout.obs,
            t_len,
            &mut self.actor_cache,
            &mut old_mean,
            &mut old_log_std,
        )?;
        let old_log_prob: Vec<f64> = (0..t_len)
            .map(|t| {
                let r = t * n..(t + 1) * n;
                log_prob(
                    &rollout.actions[r.clone()],
                    &old_mean[r.clone()],
                    &old_log_std[r],
                )
            })
            .collect();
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

        // 2. Advantages.
        let mut advantages = vec![0.0; t_len];
        let mut returns = vec![0.0; t_len];
        advantage::estimate(
            Transitions {
                rewards: &rollout.rewards,
                values: &values,
                terminated: &rollout.terminated,
                truncated: &rollout.truncated,
                bootstrap_values: &bootstrap_values,
            },
            cfg.advantage.estimator,
            cfg.advantage.gamma,
            cfg.advantage.lambda,
            cfg.advantage.truncation,
            &mut advantages,
            &mut returns,
        )?;
        let explained_variance = advantage::explained_variance(&values, &returns);
        let mut adv_batch_norm = advantages.clone();
        if cfg.advantage.normalize {
            advantage::normalize(&mut adv_batch_norm);
        }
        let per_minibatch_norm = cfg.advantage.normalize && cfg.advantage.normalize_per_minibatch;
        let adv_for_steps = if per_minibatch_norm {
            &advantages
        } else {
            &adv_batch_norm
        };

        // 3. θ_old ← θ.
        self.policy_old.copy_params_from(&self.policy)?;

        // 4. Epochs.
        let mb = match cfg.update.minibatch_size {
            0 => t_len,
            m => m.min(t_len),
        };
        let epochs = cfg.update.actor_epochs.max(cfg.update.critic_epochs);
        let lr_actor = (cfg.optim.actor_lr * lr_frac) as f32;
        let lr_critic = (cfg.optim.critic_lr * lr_frac) as f32;
        let mut indices: Vec<usize> = (0..t_len).collect();
        let mut buf = Minibatch::default();
        let mut value_loss_sum = 0.0;
        let mut value_loss_count = 0u64;
        let mut actor_steps = 0u32;
        let coefficient_used = self.objective.coefficient();
        'epochs: for epoch in 0..epochs {
            if mb < t_len {
                indices.shuffle(rng);
            }
            let actor_step = epoch < cfg.update.actor_epochs;
            let critic_step = epoch < cfg.update.critic_epochs;
            for chunk in indices.chunks(mb) {
                buf.gather(
                    chunk,
                    od,
                    n,
                    rollout,
                    adv_for_steps,
                    &returns,
                    &old_mean,
                    &old_log_std,
                    &old_log_prob,
                );
                if per_minibatch_norm {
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
                    value_loss_sum += vl;
                    value_loss_count += 1;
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
                    actor_steps += 1;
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
                let kl = mean_kl(n, &old_mean, &old_log_std, &mean, &log_std)?;
                if kl > cfg.optim.target_kl {
                    break 'epochs;
                }
            }
        }

        // 5. Diagnostics on the full batch.
        let (mean, log_std) = self.full_batch_outputs(rollout)?;
        if mean.iter().chain(&log_std).any(|v| !v.is_finite()) {
            return Err(non_finite("policy output", update));
        }
        let kl_old_new = mean_kl(n, &old_mean, &old_log_std, &mean, &log_std)?;
        let kl_new_old = mean_kl(n, &mean, &log_std, &old_mean, &old_log_std)?;
        let mut bound_sum = 0.0;
        let mut surrogate = 0.0;
        let mut clipped = 0usize;
        let mut entropy_sum = 0.0;
        let eps = cfg.clip.epsilon;
        for t in 0..t_len {
            let r = t * n..(t + 1) * n;
            let div = |e: divergence::Error| AgentError::Divergence(e.to_string());
            let p = DiagGaussian::from_mean_log_std(
                old_mean[r.clone()].to_vec(),
                old_log_std[r.clone()].to_vec(),
            )
            .map_err(div)?;
            let q = DiagGaussian::from_mean_log_std(
                mean[r.clone()].to_vec(),
                log_std[r.clone()].to_vec(),
            )
            .map_err(div)?;
            bound_sum += theorem1_bound(&p, &q);
            let lp = log_prob(
                &rollout.actions[r.clone()],
                &mean[r.clone()],
                &log_std[r.clone()],
            );
            let ratio = (lp - old_log_prob[t]).exp();
            surrogate += ratio * adv_batch_norm[t];
            if (ratio - 1.0).abs() > eps {
                clipped += 1;
            }
            entropy_sum += entropy(&log_std[r]);
        }
        let tf = t_len as f64;
        let d2 =
            params_squared_distance(&self.policy.param_parts(), &self.policy_old.param_parts())?;
        let cim2_params = self.diag_kernel.cim_squared_at(d2);
        let cim2_outputs =
            outputs_cim_squared(&*self.diag_kernel, &mean, &log_std, &old_mean, &old_log_std);
        self.objective.end_update(kl_old_new);
        Ok(UpdateStats {
            surrogate: surrogate / tf,
            kl_old_new,
            kl_new_old,
            theorem1_bound: bound_sum / tf,
            cim2_params,
            cim2_outputs,
            coefficient: coefficient_used,
            entropy: entropy_sum / tf,
            value_loss: if value_loss_count > 0 {
                value_loss_sum / value_loss_count as f64
            } else {
                f64::NAN
            },
            explained_variance,
            clip_fraction: clipped as f64 / tf,
            actor_steps,
        })
    }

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

    /// Forward, objective, entropy bonus, backward: leaves dL/dθ in the policy's gradient buffers.
    fn actor_backward(&mut self, buf: &Minibatch, b: usize, update: u64) -> Result<()> {
        let n = self.policy.n_actions();
        let mut mean = vec![0.0; b * n];
        let mut log_std = vec![0.0; b * n];
        self.policy
            .forward(&buf.obs, b, &mut self.actor_cache, &mut mean, &mut log_std)?;
        let mut g_mean = vec![0.0; b * n];
        let mut g_log_std = vec![0.0; b * n];
        let in_params = self.penalty_in_params();
        if in_params {
            for g in &mut self.extra_param_grads {
                g.fill(0.0);
            }
        }
        let value = {
            let [e0, e1] = &mut self.extra_param_grads;
            let batch = PolicyBatch {
                n_actions: n,
                actions: &buf.actions,
                advantages: &buf.adv,
                old_log_prob: &buf.old_log_prob,
                old_mean: &buf.old_mean,
                old_log_std: &buf.old_log_std,
                mean: &mean,
                log_std: &log_std,
                params: self.policy.param_parts(),
                params_old: self.policy_old.param_parts(),
            };
            let mut grads = PolicyGrads {
                mean: &mut g_mean,
                log_std: &mut g_log_std,
                params: [e0.as_mut_slice(), e1.as_mut_slice()],
            };
            self.objective.loss_and_grad(&batch, &mut grads)?
        };
        if !value.loss.is_finite() {
            return Err(non_finite("actor loss", update));
        }
        let c = self.config.optim.entropy_coef;
        if c > 0.0 {
            let w = c / b as f64;
            for g in &mut g_log_std {
                *g -= w;
            }
        }
        self.policy.zero_grads();
        self.policy
            .backward(&mut self.actor_cache, &g_mean, &g_log_std, &mut self.d_raw)?;
        if in_params {
            let extra = &self.extra_param_grads;
            for (part, g) in self.policy.grad_parts_mut().into_iter().enumerate() {
                for (x, e) in g.iter_mut().zip(&extra[part]) {
                    *x += e;
                }
            }
        }
        Ok(())
    }

    fn step_actor(&mut self, lr: f32) -> Result<()> {
        self.policy
            .net_mut()
            .step(&mut self.actor_adam, lr)
            .map_err(nn_err)?;
        self.policy.step_log_std(&mut self.log_std_adam, lr)
    }

    /// Critic forward/backward on a minibatch; returns the (unweighted) value loss.
    fn critic_backward(&mut self, buf: &Minibatch, b: usize, weight: f64) -> Result<f64> {
        let mut v = vec![0.0; b];
        self.critic
            .forward(&buf.obs, b, &mut self.critic_cache, &mut v)?;
        let inv_b = 1.0 / b as f64;
        let delta = self.config.critic.huber_delta;
        let mut loss = 0.0;
        let d: Vec<f32> = v
            .iter()
            .zip(&buf.returns)
            .map(|(&v, &r)| {
                let (l, g) = value_loss(self.config.critic.loss, delta, v, r);
                loss += l;
                (g * inv_b * weight) as f32
            })
            .collect();
        let net = self.critic.net_mut();
        net.zero_grads();
        net.backward(&mut self.critic_cache, &d).map_err(nn_err)?;
        Ok(loss * inv_b)
    }
}

/// The critic's per-sample loss ℓ(e) at e = value − target, and dℓ/d(value).
///
/// MSE is ½e² (Algorithm 1's (V − R̂)² up to the factor the learning rate absorbs); Huber is PyTorch's
/// `smooth_l1_loss` with `beta = huber_delta`: ½e²/δ for |e| < δ, |e| − ½δ beyond (both branches and
/// their derivatives agree at |e| = δ).
pub fn value_loss(loss: ValueLoss, huber_delta: f64, value: f64, target: f64) -> (f64, f64) {
    let e = value - target;
    match loss {
        ValueLoss::Mse => (0.5 * e * e, e),
        ValueLoss::Huber => {
            if e.abs() < huber_delta {
                (0.5 * e * e / huber_delta, e / huber_delta)
            } else {
                (e.abs() - 0.5 * huber_delta, e.signum())
            }
        }
    }
}

fn mean_kl(
    n: usize,
    p_mean: &[f64],
    p_log_std: &[f64],
    q_mean: &[f64],
    q_log_std: &[f64],
) -> Result<f64> {
    let div = |e: divergence::Error| AgentError::Divergence(e.to_string());
    let p = DiagBatch::new(n, p_mean, p_log_std).map_err(div)?;
    let q = DiagBatch::new(n, q_mean, q_log_std).map_err(div)?;
    let mut kl = vec![0.0; p.batch_size()];
    kl_diag_batch(&p, &q, &mut kl).map_err(div)?;
    Ok(kl.iter().sum::<f64>() / kl.len() as f64)
}

/// A gathered minibatch.
#[derive(Debug, Default)]
struct Minibatch {
    obs: Vec<f32>,
    actions: Vec<f64>,
    adv: Vec<f64>,
    returns: Vec<f64>,
    old_mean: Vec<f64>,
    old_log_std: Vec<f64>,
    old_log_prob: Vec<f64>,
}

impl Minibatch {
    #[allow(clippy::too_many_arguments)]
    fn gather(
        &mut self,
        rows: &[usize],
        obs_dim: usize,
        n: usize,
        rollout: &Rollout,
        adv: &[f64],
        returns: &[f64],
        old_mean: &[f64],
        old_log_std: &[f64],
        old_log_prob: &[f64],
    ) {
        self.obs.clear();
        self.actions.clear();
        self.adv.clear();
        self.returns.clear();
        self.old_mean.clear();
        self.old_log_std.clear();
        self.old_log_prob.clear();
        for &t in rows {
            self.obs
                .extend_from_slice(&rollout.obs[t * obs_dim..(t + 1) * obs_dim]);
            self.actions
                .extend_from_slice(&rollout.actions[t * n..(t + 1) * n]);
            self.old_mean
                .extend_from_slice(&old_mean[t * n..(t + 1) * n]);
            self.old_log_std
                .extend_from_slice(&old_log_std[t * n..(t + 1) * n]);
            self.adv.push(adv[t]);
            self.returns.push(returns[t]);
            self.old_log_prob.push(old_log_prob[t]);
        }
    }
}

/// Draws ε ~ N(0, 1) for each action dimension and writes a = μ + σ·ε.
pub fn sample_action(rng: &mut impl Rng, mean: &[f64], log_std: &[f64], out: &mut [f64]) {
    for ((o, &m), &ls) in out.iter_mut().zip(mean).zip(log_std) {
        let eps: f64 = rng.sample(rand_distr::StandardNormal);
        *o = m + ls.exp() * eps;
    }
}
