//! The diagnostics of one update, on the full batch after its last step: KL both ways (and so ΔD_KL), the
//! Theorem-1 bound, the surrogate, the clip fraction, the entropy and CIM² in both spaces. They are only recorded:
//! nothing here feeds back into training except KL(old‖new), which PPO-KL's β rule and the early stop read.

use divergence::batch::{DiagBatch, OutputsReach, kl_diag_batch, outputs_reach};
use divergence::{DiagGaussian, diag_row, theorem1_bound};

use crate::error::{AgentError, Result};
use crate::objective::Coefficient;
use crate::objective::cim_penalty::{KernelDebug, outputs_cim_squared, params_squared_distance};
use crate::policy::Policy;

use super::OldPolicy;

/// The diagnostics of one update (one `metrics.csv` row without the counters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateStats {
    /// What the full batch measures after the update.
    pub batch: BatchDiagnostics,
    /// The coefficient used in this update.
    pub coefficient: Coefficient,
    /// Mean value loss over the critic steps.
    pub value_loss: f64,
    /// Explained variance of the pre-update values.
    pub explained_variance: f64,
    /// Actor steps taken (less than planned after a KL early stop).
    pub actor_steps: u32,
}

/// What [`UpdateStats`] measures on the full batch after the update's last step, whatever the objective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatchDiagnostics {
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
    /// Mean entropy after the update.
    pub entropy: f64,
    /// Fraction with |r − 1| > ε.
    pub clip_fraction: f64,
    /// Where a CIM penalty in output space stands after the update, under its own kernel: how many output
    /// differences it repels or rewards ([`divergence::batch::outputs_reach`]). `None` for the other objectives.
    /// Not a `metrics.csv` column: `cargo xtask train --reach-trace FILE` writes it.
    pub outputs_reach: Option<OutputsReach>,
}

/// What one update leaves to measure: the batch, the old policy's and the new policy's outputs on it, and both
/// policies' parameters.
#[derive(Clone, Copy)]
pub(super) struct UpdatedBatch<'a> {
    /// n, the action dimensions.
    pub n: usize,
    /// The batch's sampled actions, T × n.
    pub actions: &'a [f64],
    /// The old policy's (μ, log σ) and ln π on the batch.
    pub old: &'a OldPolicy,
    /// The new policy's μ, T × n.
    pub mean: &'a [f64],
    /// The new policy's log σ, T × n.
    pub log_std: &'a [f64],
    /// The batch-normalised advantages, T.
    pub adv_batch_norm: &'a [f64],
    /// The new policy (θ).
    pub policy: &'a Policy,
    /// The old policy (θ_old).
    pub policy_old: &'a Policy,
}

/// How the diagnostics measure, whatever the objective: the clip fraction's threshold ε, CIM² under `kernel`, and
/// the reach of an output-space penalty under its own kernel `penalty_kernel`, where there is one.
#[derive(Clone, Copy)]
pub(super) struct Measures<'a> {
    /// ε of `clip_fraction`.
    pub clip_epsilon: f64,
    /// The kernel of the `cim2_params` and `cim2_outputs` columns.
    pub kernel: &'a dyn KernelDebug,
    /// The objective's output-space kernel ([`crate::objective::Objective::outputs_kernel`]).
    pub penalty_kernel: Option<&'a dyn divergence::Kernel>,
}

/// The diagnostics of `batch` (the new policy's outputs against the old policy's), measured as `measures` says.
pub(super) fn diagnose(
    batch: &UpdatedBatch<'_>,
    measures: &Measures<'_>,
) -> Result<BatchDiagnostics> {
    let UpdatedBatch {
        n,
        actions,
        old,
        mean,
        log_std,
        adv_batch_norm,
        policy,
        policy_old,
    } = *batch;
    let Measures {
        clip_epsilon,
        kernel,
        penalty_kernel,
    } = *measures;
    let t_len = adv_batch_norm.len();
    let kl_old_new = mean_kl(n, &old.mean, &old.log_std, mean, log_std)?;
    let kl_new_old = mean_kl(n, mean, log_std, &old.mean, &old.log_std)?;
    let mut bound_sum = 0.0;
    let mut surrogate = 0.0;
    let mut clipped = 0usize;
    let mut entropy_sum = 0.0;
    for (t, (&old_log_prob, &adv)) in old.log_prob.iter().zip(adv_batch_norm).enumerate() {
        let r = t * n..(t + 1) * n;
        let p = DiagGaussian::from_mean_log_std(
            old.mean[r.clone()].to_vec(),
            old.log_std[r.clone()].to_vec(),
        )?;
        let q =
            DiagGaussian::from_mean_log_std(mean[r.clone()].to_vec(), log_std[r.clone()].to_vec())?;
        bound_sum += theorem1_bound(&p, &q);
        let lp = diag_row::log_prob(&actions[r.clone()], &mean[r.clone()], &log_std[r.clone()])?;
        let ratio = (lp - old_log_prob).exp();
        surrogate += ratio * adv;
        if (ratio - 1.0).abs() > clip_epsilon {
            clipped += 1;
        }
        entropy_sum += diag_row::entropy(&log_std[r]);
    }
    let tf = t_len as f64;
    let d2 = params_squared_distance(&policy.param_parts(), &policy_old.param_parts())?;
    let cim2_params = kernel.cim_squared_at(d2);
    let cim2_outputs = outputs_cim_squared(kernel, mean, log_std, &old.mean, &old.log_std);
    let outputs_reach = penalty_kernel
        .map(|k| {
            let new = DiagBatch::new(n, mean, log_std)?;
            let old = DiagBatch::new(n, &old.mean, &old.log_std)?;
            outputs_reach(k, &new, &old).map_err(AgentError::from)
        })
        .transpose()?;
    Ok(BatchDiagnostics {
        surrogate: surrogate / tf,
        kl_old_new,
        kl_new_old,
        theorem1_bound: bound_sum / tf,
        cim2_params,
        cim2_outputs,
        entropy: entropy_sum / tf,
        clip_fraction: clipped as f64 / tf,
        outputs_reach,
    })
}

/// Batch mean of KL(p‖q) over rows of n action dimensions.
pub(super) fn mean_kl(
    n: usize,
    p_mean: &[f64],
    p_log_std: &[f64],
    q_mean: &[f64],
    q_log_std: &[f64],
) -> Result<f64> {
    let p = DiagBatch::new(n, p_mean, p_log_std)?;
    let q = DiagBatch::new(n, q_mean, q_log_std)?;
    let mut kl = vec![0.0; p.batch_size()];
    kl_diag_batch(&p, &q, &mut kl)?;
    Ok(kl.iter().sum::<f64>() / kl.len() as f64)
}

#[cfg(test)]
mod tests {
    use divergence::kernel::Gaussian;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::config::Algo;

    // The clip fraction counts |r − 1| > ε strictly, as CleanRL's `clipfracs` does: a ratio exactly at the edge is
    // not clipped. The edge is built from the very operations `diagnose` performs (ln π from `diag_row::log_prob`,
    // r = exp(ln π − ln π_old)), so row 0 sits on it bit for bit; row 1 is beyond it and row 2 has r = 1.
    #[test]
    fn the_clip_fraction_counts_ratios_beyond_epsilon_strictly() {
        let config = crate::profile::paper(envs::Task::Pendulum, Algo::PPO_CLIP, 0);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let policy = Policy::new(&config.policy, 3, &[-1.0], &[1.0], &mut rng).unwrap();
        let (actions, mean, log_std) = ([0.3, -0.2, 0.1], [0.0; 3], [0.0; 3]);
        let lp: Vec<f64> = (0..3)
            .map(|t| diag_row::log_prob(&actions[t..=t], &mean[t..=t], &log_std[t..=t]).unwrap())
            .collect();
        let old = OldPolicy {
            mean: mean.to_vec(),
            log_std: log_std.to_vec(),
            log_prob: vec![lp[0] + 0.5, lp[1] + 1.0, lp[2]],
        };
        let edge = ((lp[0] - old.log_prob[0]).exp() - 1.0).abs();
        assert!(((lp[1] - old.log_prob[1]).exp() - 1.0).abs() > edge);
        let kernel = Gaussian::new(1.0).unwrap();
        let batch = UpdatedBatch {
            n: 1,
            actions: &actions,
            old: &old,
            mean: &mean,
            log_std: &log_std,
            adv_batch_norm: &[0.0; 3],
            policy: &policy,
            policy_old: &policy,
        };
        let clip_fraction = |clip_epsilon| {
            let measures = Measures {
                clip_epsilon,
                kernel: &kernel,
                penalty_kernel: None,
            };
            diagnose(&batch, &measures).unwrap().clip_fraction
        };
        // Exact: counts over T = 3.
        assert_eq!(clip_fraction(edge), 1.0 / 3.0);
        assert_eq!(clip_fraction(edge.next_down()), 2.0 / 3.0);
    }
}
