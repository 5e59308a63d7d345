//! The options of the configuration that no objective reads: budget unit, σ parametrisation, initialisation, value
//! loss, batch trigger, advantage estimator, truncation handling. (An objective's own options live beside it:
//! `kl.rule` in [`crate::objective::kl`], the kernel, space and form of the CIM penalty in
//! [`crate::objective::cim_penalty`].)

use crate::named_enum::named_enum;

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
        /// Update when `batch_size` transitions are stored or the episode ends (the paper, as docs/PROTOCOLS.md §1.2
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
