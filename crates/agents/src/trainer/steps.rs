//! The gradient steps of one minibatch: the actor's objective and entropy bonus back-propagated into its gradient
//! buffers (with the θ-space penalty's gradient added), the critic's value loss, and the minibatch they read.

use crate::config::ValueLoss;
use crate::error::Result;
use crate::objective::{PolicyBatch, PolicyGrads};
use crate::policy::nn_err;

use super::rollout::Rollout;
use super::{Agent, OldPolicy, non_finite};

impl Agent {
    /// Forward, objective, entropy bonus, backward: leaves dL/dθ in the policy's gradient buffers.
    pub(super) fn actor_backward(&mut self, buf: &Minibatch, b: usize, update: u64) -> Result<()> {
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
        add_entropy_bonus(&mut g_log_std, self.config.optim.entropy_coef, b);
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

    pub(super) fn step_actor(&mut self, lr: f32) -> Result<()> {
        self.policy
            .net_mut()
            .step(&mut self.actor_adam, lr)
            .map_err(nn_err)?;
        self.policy.step_log_std(&mut self.log_std_adam, lr)
    }

    /// Critic forward/backward on a minibatch; returns the (unweighted) value loss.
    pub(super) fn critic_backward(
        &mut self,
        buf: &Minibatch,
        b: usize,
        weight: f64,
    ) -> Result<f64> {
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

/// A gathered minibatch.
#[derive(Debug, Default)]
pub(super) struct Minibatch {
    pub(super) obs: Vec<f32>,
    pub(super) actions: Vec<f64>,
    pub(super) adv: Vec<f64>,
    pub(super) returns: Vec<f64>,
    pub(super) old_mean: Vec<f64>,
    pub(super) old_log_std: Vec<f64>,
    pub(super) old_log_prob: Vec<f64>,
}

impl Minibatch {
    /// Copies `rows` of the batch into the minibatch, in that order.
    pub(super) fn gather(
        &mut self,
        rows: &[usize],
        rollout: &Rollout,
        adv: &[f64],
        returns: &[f64],
        old: &OldPolicy,
    ) {
        self.obs.clear();
        self.actions.clear();
        self.adv.clear();
        self.returns.clear();
        self.old_mean.clear();
        self.old_log_std.clear();
        self.old_log_prob.clear();
        let (obs_dim, n) = (rollout.obs_dim(), rollout.n_actions());
        for &t in rows {
            self.obs
                .extend_from_slice(&rollout.obs[t * obs_dim..(t + 1) * obs_dim]);
            self.actions
                .extend_from_slice(&rollout.actions[t * n..(t + 1) * n]);
            self.old_mean
                .extend_from_slice(&old.mean[t * n..(t + 1) * n]);
            self.old_log_std
                .extend_from_slice(&old.log_std[t * n..(t + 1) * n]);
            self.adv.push(adv[t]);
            self.returns.push(returns[t]);
            self.old_log_prob.push(old.log_prob[t]);
        }
    }
}

/// Adds the entropy bonus's gradient to dL/d log σ of a minibatch of `batch` states: the loss gains
/// −c·(1/B)·Σ_b H(π(·|s_b)), and a diagonal Gaussian's entropy is Σ_i log σ_i + const, so every entry gets −c/B.
fn add_entropy_bonus(g_log_std: &mut [f64], coef: f64, batch: usize) {
    if coef > 0.0 {
        let w = coef / batch as f64;
        for g in g_log_std {
            *g -= w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::add_entropy_bonus;

    // dL/d log σ = −c/B for each of B × n entries: c = 0.5, B = 4 states of n = 2 actions gives −0.125 (exact in
    // binary), added to what the objective left there.
    #[test]
    fn the_entropy_bonus_adds_minus_c_over_b_to_every_log_std_gradient() {
        let mut g = [0.0, 1.0, -1.0, 0.25, 0.0, 0.0, 2.0, 0.5];
        add_entropy_bonus(&mut g, 0.5, 4);
        assert_eq!(
            g,
            [-0.125, 0.875, -1.125, 0.125, -0.125, -0.125, 1.875, 0.375]
        );
        let mut unchanged = [0.5; 4];
        add_entropy_bonus(&mut unchanged, 0.0, 2);
        assert_eq!(unchanged, [0.5; 4]);
    }
}
