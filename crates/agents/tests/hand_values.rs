//! Hand-valued checks of the pieces whose errors would bend every result without breaking a run: the
//! clipped surrogate in all four cases sign(A) × side of the clip and at its boundary, β's update as the
//! trainer wires it, GAE at an intermediate λ, the reward scaler, and the critic losses' gradients.
//!
//! Expected values are computed by hand (or with exact fractions, as noted) from the formulas cited at
//! each test, never by calling the code under test a second time.

use agents::advantage::{Transitions, estimate};
use agents::config::{Algo, BetaRule, Config, Estimator, Init, Truncation, ValueLoss};
use agents::normalizer::RewardScaler;
use agents::objective::clip::PpoClip;
use agents::objective::kl::adapt_beta;
use agents::objective::{ClipConfig, Coefficient, Objective, PolicyBatch, PolicyGrads};
use agents::policy::Critic;
use agents::profile;
use agents::trainer::{Agent, Rollout, UpdateStats, value_loss};
use divergence::batch::{DiagBatch, kl_diag_batch};
use divergence::diag_row::log_prob;
use nn::ForwardCache;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------------------------
// The clipped surrogate, s = min(r·A, clip(r, 1 − ε, 1 + ε)·A) (Schulman et al. 2017, Eq. 7).

const EPS: f64 = 0.2;
/// One action dimension, μ = 0, log σ = 0, a = 0.5: z = 0.5, so ∂ln π/∂μ = z/σ = 0.5 and
/// ∂ln π/∂ln σ = z² − 1 = −0.75.
const ACTION: f64 = 0.5;
const DLOGP_DMU: f64 = 0.5;
const DLOGP_DLOGSTD: f64 = -0.75;

/// ln π_old chosen so that the code's ratio `exp(ln π − ln π_old)` is exactly `ratio` when one of
/// the few f64 neighbours of ln π − ln r gives it (exp is monotone and its output spacing at r ≈ 1 is
/// wider than its input spacing, so one does); otherwise the nearest value.
fn old_log_prob_for(ratio: f64) -> f64 {
    let lp = log_prob(&[ACTION], &[0.0], &[0.0]).unwrap();
    let start = lp - ratio.ln();
    (0..200i64)
        .flat_map(|k| [k, -k])
        .map(|k| f64::from_bits((start.to_bits() as i64 + k) as u64))
        .find(|olp| (lp - olp).exp() == ratio)
        .unwrap_or(start)
}

/// (ratio, surrogate, dL/dμ, dL/d log σ) of PPO-Clip on one row with ln π_old `old_log_prob` and
/// advantage `adv`.
fn clip_row(old_log_prob: f64, adv: f64) -> (f64, f64, f64, f64) {
    let mut objective = PpoClip::new(&ClipConfig { epsilon: EPS }).unwrap();
    let old_log_prob = [old_log_prob];
    let ratio = (log_prob(&[ACTION], &[0.0], &[0.0]).unwrap() - old_log_prob[0]).exp();
    let batch = PolicyBatch {
        n_actions: 1,
        actions: &[ACTION],
        advantages: &[adv],
        old_log_prob: &old_log_prob,
        old_mean: &[0.0],
        old_log_std: &[0.0],
        mean: &[0.0],
        log_std: &[0.0],
        params: [&[], &[]],
        params_old: [&[], &[]],
    };
    let (mut g_mean, mut g_log_std) = ([0.0], [0.0]);
    let value = objective
        .loss_and_grad(
            &batch,
            &mut PolicyGrads {
                mean: &mut g_mean,
                log_std: &mut g_log_std,
                params: [&mut [], &mut []],
            },
        )
        .unwrap();
    assert_eq!(value.loss, -value.surrogate);
    assert_eq!(value.penalty, 0.0);
    (ratio, value.surrogate, g_mean[0], g_log_std[0])
}

/// The row with ratio exactly `ratio`.
fn clip_row_at(ratio: f64, adv: f64) -> (f64, f64, f64) {
    let (r, s, gm, gs) = clip_row(old_log_prob_for(ratio), adv);
    assert_eq!(r, ratio, "could not place r = {ratio} exactly");
    (s, gm, gs)
}

/// Asserts the unclipped branch: s = r·A and dL/dθ = −r·A·∂ln π/∂θ (B = 1).
fn assert_unclipped(ratio: f64, adv: f64) {
    let (s, gm, gs) = clip_row_at(ratio, adv);
    let tol = 1e-15 * (ratio * adv).abs().max(1.0);
    assert!(
        (s - ratio * adv).abs() <= tol,
        "r = {ratio}, A = {adv}: s = {s}"
    );
    assert!((gm + ratio * adv * DLOGP_DMU).abs() <= tol, "dL/dμ = {gm}");
    assert!(
        (gs + ratio * adv * DLOGP_DLOGSTD).abs() <= tol,
        "dL/dlogσ = {gs}"
    );
}

/// Asserts the clipped branch: s = bound·A and no gradient at all.
fn assert_clipped(ratio: f64, adv: f64, bound: f64) {
    let (s, gm, gs) = clip_row_at(ratio, adv);
    assert_clipped_row(ratio, s, gm, gs, adv, bound);
}

fn assert_clipped_row(ratio: f64, s: f64, gm: f64, gs: f64, adv: f64, bound: f64) {
    assert!(
        (s - bound * adv).abs() <= 1e-15 * adv.abs(),
        "r = {ratio}, A = {adv}: s = {s}"
    );
    assert_eq!(
        (gm, gs),
        (0.0, 0.0),
        "r = {ratio}: a clipped row must not move the policy"
    );
}

/// The row with the ratio nearest to `bound` strictly beyond it (above for `up`): ln π − ln π_old
/// rounds to a grid coarser than the ratio's ulp, so "one ulp beyond" is not always reachable.
fn clip_row_just_beyond(bound: f64, up: bool, adv: f64) -> (f64, f64, f64, f64) {
    let start = old_log_prob_for(bound).to_bits() as i64;
    (1..200i64)
        .flat_map(|k| [k, -k])
        .map(|k| clip_row(f64::from_bits((start + k) as u64), adv))
        .filter(|row| if up { row.0 > bound } else { row.0 < bound })
        .min_by(|a, b| (a.0 - bound).abs().total_cmp(&(b.0 - bound).abs()))
        .expect("a ratio beyond the bound within 200 ulps of ln π_old")
}

#[test]
fn clip_positive_advantage_above_the_clip_is_clipped() {
    assert_clipped(1.5, 2.0, 1.0 + EPS);
}

#[test]
fn clip_positive_advantage_below_the_clip_keeps_the_ratio() {
    // min(0.5·A, 0.8·A) = 0.5·A for A > 0: the pessimistic bound keeps the unclipped term.
    assert_unclipped(0.5, 2.0);
}

#[test]
fn clip_negative_advantage_above_the_clip_keeps_the_ratio() {
    // min(1.5·A, 1.2·A) = 1.5·A for A < 0.
    assert_unclipped(1.5, -2.0);
}

#[test]
fn clip_negative_advantage_below_the_clip_is_clipped() {
    assert_clipped(0.5, -2.0, 1.0 - EPS);
}

#[test]
fn clip_inside_the_band_keeps_the_ratio() {
    assert_unclipped(1.1, 2.0);
    assert_unclipped(0.9, -2.0);
}

#[test]
fn clip_at_the_boundary_keeps_the_unclipped_gradient_and_just_beyond_drops_it() {
    // At r = 1 ± ε exactly both terms are equal. PyTorch's `clamp` passes the gradient at its bounds
    // (min ≤ x ≤ max), so both arguments of `min` carry r·A·∂ln π and the loss has the unclipped
    // gradient there; one ulp beyond, the clipped term alone is the minimum.
    let upper = 1.0 + EPS;
    let lower = 1.0 - EPS;
    assert_unclipped(upper, 2.0);
    assert_unclipped(lower, -2.0);
    for (bound, up, adv) in [(upper, true, 2.0), (lower, false, -2.0)] {
        let (r, s, gm, gs) = clip_row_just_beyond(bound, up, adv);
        assert!((r - bound).abs() < 1e-15, "{r} is not next to {bound}");
        assert_clipped_row(r, s, gm, gs, adv, bound);
    }
}

#[test]
fn clip_averages_over_the_batch() {
    // Two rows, one clipped (A > 0, r = 1.5) and one not (A < 0, r = 1.5): s = (1.2·2 + 1.5·(−1))/2
    // and only the second row has a gradient, −r·A/B·∂ln π.
    let mut objective = PpoClip::new(&ClipConfig { epsilon: EPS }).unwrap();
    let olp = old_log_prob_for(1.5);
    let batch = PolicyBatch {
        n_actions: 1,
        actions: &[ACTION, ACTION],
        advantages: &[2.0, -1.0],
        old_log_prob: &[olp, olp],
        old_mean: &[0.0, 0.0],
        old_log_std: &[0.0, 0.0],
        mean: &[0.0, 0.0],
        log_std: &[0.0, 0.0],
        params: [&[], &[]],
        params_old: [&[], &[]],
    };
    let (mut gm, mut gs) = ([0.0; 2], [0.0; 2]);
    let value = objective
        .loss_and_grad(
            &batch,
            &mut PolicyGrads {
                mean: &mut gm,
                log_std: &mut gs,
                params: [&mut [], &mut []],
            },
        )
        .unwrap();
    assert!((value.surrogate - (1.2 * 2.0 - 1.5) / 2.0).abs() < 1e-15);
    assert_eq!(gm[0], 0.0);
    assert!((gm[1] - 1.5 * 0.5 * DLOGP_DMU).abs() < 1e-15, "{gm:?}");
    assert!((gs[1] - 1.5 * 0.5 * DLOGP_DLOGSTD).abs() < 1e-15, "{gs:?}");
}

// ---------------------------------------------------------------------------------------------
// β's rule at its band edges, and its wiring in the trainer.

#[test]
fn beta_band_edges_of_each_rule() {
    // d_targ = 1.5 puts every edge on an exact binary value: d_targ/1.5 = 1, 1.5·d_targ = 2.25,
    // 0.5·d_targ = 0.75, 2·d_targ = 3. The band is closed: β changes only strictly outside it.
    let d = 1.5;
    let below = |x: f64| f64::from_bits(x.to_bits() - 1);
    let above = |x: f64| f64::from_bits(x.to_bits() + 1);
    for (rule, lower, upper, down, up) in [
        (BetaRule::Paper, 1.0, 2.25, 0.5, 1.5), // Section 2.2 as printed
        (BetaRule::Ppo, 1.0, 2.25, 0.5, 2.0),   // Schulman et al. 2017 §4
        (BetaRule::Rllib, 0.75, 3.0, 0.5, 1.5), // RLlib's KL coefficient update
    ] {
        let beta = 0.8;
        assert_eq!(
            adapt_beta(rule, beta, lower, d),
            beta,
            "{rule:?} at lower edge"
        );
        assert_eq!(
            adapt_beta(rule, beta, upper, d),
            beta,
            "{rule:?} at upper edge"
        );
        assert_eq!(
            adapt_beta(rule, beta, below(lower), d),
            beta * down,
            "{rule:?} below"
        );
        assert_eq!(
            adapt_beta(rule, beta, above(upper), d),
            beta * up,
            "{rule:?} above"
        );
        assert_eq!(
            adapt_beta(rule, beta, 0.0, d),
            beta * down,
            "{rule:?} at KL 0"
        );
    }
}

const OBS: usize = 3;
const ACTS: usize = 2;
const T: usize = 24;

/// A PPO-KL agent on a small network and one fixed rollout.
fn kl_agent(d_targ: f64, rule: BetaRule) -> (Agent, Rollout, ChaCha8Rng) {
    let mut config = profile::paper(envs::Task::Pendulum, Algo::PPO_KL, 0);
    config.policy.hidden = vec![8];
    config.critic.hidden = vec![8];
    config.optim.actor_lr = 3e-2; // large steps, so the two KL directions differ clearly
    config.kl.d_targ = d_targ;
    config.kl.rule = rule;
    config.kl.beta_init = 0.7;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let agent = Agent::new(&config, OBS, &[-2.0; ACTS], &[2.0; ACTS], &mut rng).unwrap();
    let mut rollout = Rollout::new(OBS, ACTS);
    for t in 0..T {
        let obs: Vec<f32> = (0..OBS).map(|_| rng.random_range(-1.0..1.0f32)).collect();
        let action: Vec<f64> = (0..ACTS).map(|_| rng.random_range(-2.0..2.0)).collect();
        rollout.push(
            &obs,
            &action,
            rng.random_range(-1.0..1.0),
            false,
            t + 1 == T,
        );
    }
    let next: Vec<f32> = vec![0.1; OBS];
    rollout.push_bootstrap(&next);
    (agent, rollout, rng)
}

fn beta_of(agent: &Agent) -> f64 {
    match agent.objective().coefficient() {
        Coefficient::Beta(b) => b,
        other => panic!("not PPO-KL: {other:?}"),
    }
}

/// Batch-mean KL(p‖q) over the rollout's states, from the two policies' outputs.
fn mean_kl(p: &agents::policy::Policy, q: &agents::policy::Policy, rollout: &Rollout) -> f64 {
    let outputs = |policy: &agents::policy::Policy| {
        let (mut m, mut s) = (vec![0.0; T * ACTS], vec![0.0; T * ACTS]);
        policy
            .forward(&rollout.obs, T, &mut ForwardCache::new(), &mut m, &mut s)
            .unwrap();
        (m, s)
    };
    let ((pm, ps), (qm, qs)) = (outputs(p), outputs(q));
    let mut kl = vec![0.0; T];
    kl_diag_batch(
        &DiagBatch::new(ACTS, &pm, &ps).unwrap(),
        &DiagBatch::new(ACTS, &qm, &qs).unwrap(),
        &mut kl,
    )
    .unwrap();
    kl.iter().sum::<f64>() / T as f64
}

#[test]
fn trainer_adapts_beta_from_kl_old_new_after_the_last_epoch() {
    let (mut agent, rollout, mut rng) = kl_agent(0.1, BetaRule::Paper);
    let before = agent.policy().clone();
    let beta_before = beta_of(&agent);
    let stats = agent.update(&rollout, &mut rng, 1.0, 0).unwrap();
    // The KL recorded is KL(old‖new) between the policy before the update and after all its epochs.
    let kl_on = mean_kl(&before, agent.policy(), &rollout);
    let kl_no = mean_kl(agent.policy(), &before, &rollout);
    assert!(
        (stats.batch.kl_old_new - kl_on).abs() <= 1e-12 * kl_on,
        "{} vs {kl_on}",
        stats.batch.kl_old_new
    );
    assert_eq!(
        stats.coefficient,
        Coefficient::Beta(beta_before),
        "the β used, not the next one"
    );
    assert!(
        (kl_on - kl_no).abs() > 0.05 * kl_on,
        "the two directions must differ for the next test to tell them apart: {kl_on} vs {kl_no}"
    );
    assert_eq!(
        beta_of(&agent),
        adapt_beta(BetaRule::Paper, beta_before, kl_on, 0.1)
    );
}

#[test]
fn trainer_beta_band_edge_between_the_two_kl_directions() {
    // Measure both KL directions of this deterministic update, then put a band edge between them:
    // β must follow KL(old‖new) and not KL(new‖old) (nor a KL taken after an earlier epoch, which
    // lies on the same side only by accident — the first check pins the value itself).
    let (mut probe, rollout, mut rng) = kl_agent(0.1, BetaRule::Ppo);
    let before = probe.policy().clone();
    let stats = probe.update(&rollout, &mut rng, 1.0, 0).unwrap();
    let kl_on = stats.batch.kl_old_new;
    let kl_no = stats.batch.kl_new_old;
    let edge = 0.5 * (kl_on + kl_no);
    let old_new_above_edge = kl_on > edge;
    // Upper edge of the PPO rule at the midpoint: 1.5·d_targ = edge.
    let d_targ = edge / 1.5;
    let (mut agent, rollout2, mut rng2) = kl_agent(d_targ, BetaRule::Ppo);
    assert_eq!(agent.policy(), &before, "same seed, same start");
    let stats2 = agent.update(&rollout2, &mut rng2, 1.0, 0).unwrap();
    assert_eq!(
        stats2.batch.kl_old_new, kl_on,
        "d_targ must not change the update itself"
    );
    // Above the upper edge the PPO rule doubles β; the lower edge (edge/2.25) is far below both KLs.
    let expected = if old_new_above_edge { 0.7 * 2.0 } else { 0.7 };
    assert_eq!(
        beta_of(&agent),
        expected,
        "KL(old‖new) {kl_on}, KL(new‖old) {kl_no}"
    );
}

// ---------------------------------------------------------------------------------------------
// GAE(λ) at λ = 0.5 (Schulman et al. 2016, Eq. 16), γ = 0.9.

/// Rows: 0, 1 (truncated, V(s') = 10), 2, 3 (terminated), 4 (last, V(s') = 3).
fn gae(truncation: Truncation) -> Vec<f64> {
    let (mut adv, mut ret) = (vec![0.0; 5], vec![0.0; 5]);
    let values = [0.5, 1.0, 1.5, 2.0, 2.5];
    estimate(
        Transitions {
            rewards: &[1.0, 2.0, 3.0, 4.0, 5.0],
            values: &values,
            terminated: &[false, false, false, true, false],
            truncated: &[false, true, false, false, false],
            bootstrap_values: &[0.0, 10.0, 0.0, 0.0, 3.0],
        },
        Estimator::Gae,
        0.9,
        0.5,
        truncation,
        &mut adv,
        &mut ret,
    )
    .unwrap();
    for t in 0..5 {
        assert!(
            (ret[t] - adv[t] - values[t]).abs() < 1e-14,
            "returns = A + V"
        );
    }
    adv
}

fn assert_close(got: &[f64], expected: &[f64]) {
    assert_eq!(got.len(), expected.len(), "{got:?} vs {expected:?}");
    for (t, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!((g - e).abs() < 1e-14, "row {t}: {g} vs {e} (all: {got:?})");
    }
}

#[test]
fn gae_at_intermediate_lambda_bootstrapping_at_truncation() {
    // δ4 = 5 + 0.9·3 − 2.5 = 5.2, A4 = 5.2 (last row).
    // δ3 = 4 − 2 = 2, A3 = 2 (terminated: no bootstrap, chain cut).
    // δ2 = 3 + 0.9·2 − 1.5 = 3.3, A2 = 3.3 + 0.45·2 = 4.2.
    // δ1 = 2 + 0.9·10 − 1 = 10, A1 = 10 (truncated: V(s') bootstrapped, chain cut).
    // δ0 = 1 + 0.9·1 − 0.5 = 1.4, A0 = 1.4 + 0.45·10 = 5.9.
    // (Also checked with Python's fractions.Fraction: 59/10, 10, 21/5, 2, 26/5.)
    assert_close(&gae(Truncation::Bootstrap), &[5.9, 10.0, 4.2, 2.0, 5.2]);
}

#[test]
fn gae_at_intermediate_lambda_across_episodes() {
    // The released code's unmarked cutoff: row 1 continues into row 2.
    // δ1 = 2 + 0.9·1.5 − 1 = 2.35, A1 = 2.35 + 0.45·4.2 = 4.24; A0 = 1.4 + 0.45·4.24 = 3.308.
    // (Fractions: 827/250, 106/25, 21/5, 2, 26/5.)
    assert_close(
        &gae(Truncation::AcrossEpisodes),
        &[3.308, 4.24, 4.2, 2.0, 5.2],
    );
}

// ---------------------------------------------------------------------------------------------
// The reward scaler: r / √(Var[R] + 1e-8), R the running discounted return, clipped to ±c.

/// The running variance as a closed form: the prior is a pseudo-sample of weight 1e-4 at mean 0 with
/// variance 1 (SB3's RunningMeanStd), merged exactly with the samples (Chan et al.'s pooled moments).
fn prior_weighted_var(samples: &[f64]) -> f64 {
    let c = 1e-4;
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / (c + n);
    let m2 = c * (1.0 + mean * mean) + samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    m2 / (c + n)
}

#[test]
fn reward_scaler_divides_by_the_running_return_std_and_resets_after_the_episode() {
    // Rewards 1, 2 (episode ends), 3 with γ = 0.9: returns R = 1, 0.9·1 + 2 = 2.9, then 3 (reset after
    // the end). This is Stable-Baselines3's VecNormalize (returns = returns·γ + r; update; zero the
    // finished envs' returns). Gymnasium 0.29's NormalizeReward differs at the boundary: it computes
    // returns·γ·(1 − terminated) + r, dropping the old return *at* the terminating step and never
    // resetting on truncation.
    // The clip is set out of reach (the first scaled reward is ≈ 70).
    let mut scaler = RewardScaler::new(true, 0.9, 1e6);
    let mut returns = Vec::new();
    for (reward, end, ret) in [(1.0, false, 1.0), (2.0, true, 2.9), (3.0, false, 3.0)] {
        returns.push(ret);
        let expected = reward / (prior_weighted_var(&returns) + 1e-8).sqrt();
        let got = scaler.scale(reward, end);
        assert!(
            (got - expected).abs() <= 1e-12 * expected,
            "{got} vs {expected} after {returns:?}"
        );
    }
}

#[test]
fn reward_scaler_clips_and_disabled_is_the_identity() {
    // After one reward of 1 the variance is ≈ 2e-4, so 1 scales to ≈ 70 and is clipped to 5.
    let mut scaler = RewardScaler::new(true, 0.99, 5.0);
    assert_eq!(scaler.scale(1.0, false), 5.0);
    assert_eq!(RewardScaler::new(true, 0.99, 5.0).scale(-1.0, false), -5.0);
    let mut off = RewardScaler::new(false, 0.99, 5.0);
    assert_eq!(off.scale(123.0, false), 123.0);
}

// ---------------------------------------------------------------------------------------------
// The critic losses' gradients: value_loss's derivative, and through a tanh-output critic.

#[test]
fn value_loss_hand_values_and_derivative() {
    // MSE: ½e². Huber (δ = 2): ½e²/δ inside, |e| − ½δ outside.
    assert_eq!(value_loss(ValueLoss::Mse, 1.0, 3.0, 1.0), (2.0, 2.0));
    assert_eq!(value_loss(ValueLoss::Huber, 2.0, 2.0, 1.0), (0.25, 0.5));
    assert_eq!(value_loss(ValueLoss::Huber, 2.0, -4.0, 1.0), (4.0, -1.0));
    // At the kink both branches agree: ½δ²/δ = δ − ½δ, slope 1.
    assert_eq!(value_loss(ValueLoss::Huber, 2.0, 3.0, 1.0), (1.0, 1.0));
    // Central differences with h = 1e-6 (truncation error h²·ℓ'''/6 = 0 for these piecewise
    // quadratics away from the kink; rounding ~1e-16/h ≈ 1e-10): tolerance 1e-8.
    let h = 1e-6;
    for loss in [ValueLoss::Mse, ValueLoss::Huber] {
        for e in [-3.7, -0.9, -0.2, 0.3, 1.1, 2.5] {
            let (_, g) = value_loss(loss, 1.0, e, 0.0);
            let fd = (value_loss(loss, 1.0, e + h, 0.0).0 - value_loss(loss, 1.0, e - h, 0.0).0)
                / (2.0 * h);
            assert!((fd - g).abs() < 1e-8, "{loss:?} at e = {e}: {fd} vs {g}");
        }
    }
}

#[test]
fn critic_loss_gradient_through_a_tanh_output_critic_matches_finite_differences() {
    // The released critic: V = tanh(·) and a Huber loss; also the paper's identity output with MSE.
    // Parameters are f32; the quotient uses
    // the actually perturbed values, and with h = 1e-2 the f32 forward noise (~1e-7·|L|) contributes
    // ≤ ~1e-5 while the truncation error is ~h² ≈ 1e-4 of the curvature: tolerance 2e-3·‖g‖∞ + 1e-4.
    for (tanh_output, loss) in [
        (true, ValueLoss::Huber),
        (true, ValueLoss::Mse),
        (false, ValueLoss::Mse),
    ] {
        let mut config = profile::released(envs::Task::Hopper, Algo::PPO_CIM, 0).critic;
        config.hidden = vec![6];
        config.tanh_output = tanh_output;
        config.loss = loss;
        config.init = Init::XavierTanh;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut critic = Critic::new(&config, OBS, &mut rng).unwrap();
        let b = 8;
        let obs: Vec<f32> = (0..b * OBS)
            .map(|_| rng.random_range(-1.0..1.0f32))
            .collect();
        // Targets at fixed offsets from the initial values: four rows on Huber's quadratic branch and four
        // on its linear one, each ≥ 0.2 from the kink at |e| = δ so no finite difference straddles it.
        let mut initial = vec![0.0; b];
        critic
            .forward(&obs, b, &mut ForwardCache::new(), &mut initial)
            .unwrap();
        let offsets = [0.1, -0.2, 0.3, -0.05, 1.5, -2.0, 1.8, -1.2];
        assert_eq!((initial.len(), offsets.len()), (b, b));
        let targets: Vec<f64> = initial.iter().zip(offsets).map(|(v, o)| v - o).collect();
        let delta = 0.5;
        let total = |critic: &Critic| -> (f64, Vec<f64>) {
            let mut v = vec![0.0; b];
            critic
                .forward(&obs, b, &mut ForwardCache::new(), &mut v)
                .unwrap();
            let pairs: Vec<(f64, f64)> = v
                .iter()
                .zip(&targets)
                .map(|(&v, &r)| value_loss(loss, delta, v, r))
                .collect();
            (
                pairs.iter().map(|p| p.0).sum::<f64>() / b as f64,
                pairs.iter().map(|p| p.1 / b as f64).collect(),
            )
        };
        let mut cache = ForwardCache::new();
        let mut v = vec![0.0; b];
        critic.forward(&obs, b, &mut cache, &mut v).unwrap();
        let (_, d) = total(&critic);
        let d: Vec<f32> = d.iter().map(|&g| g as f32).collect();
        critic.net_mut().zero_grads();
        critic.net_mut().backward(&mut cache, &d).unwrap();
        let analytic: Vec<f64> = critic.net().grads().iter().map(|&g| f64::from(g)).collect();
        let g_inf = analytic.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        assert!(g_inf > 1e-3, "vacuous gradient");
        for (j, &an) in analytic.iter().enumerate() {
            let theta = critic.net().params()[j];
            let (mut plus, mut minus) = (critic.clone(), critic.clone());
            plus.net_mut().params_mut()[j] = theta + 1e-2;
            minus.net_mut().params_mut()[j] = theta - 1e-2;
            let step = f64::from(plus.net().params()[j]) - f64::from(minus.net().params()[j]);
            let fd = (total(&plus).0 - total(&minus).0) / step;
            assert!(
                (fd - an).abs() <= 2e-3 * g_inf + 1e-4,
                "tanh {tanh_output} {loss:?} parameter {j}: fd {fd} vs analytic {an}"
            );
        }
    }
}

/// An update reports the actor steps it took: actor epochs × minibatches per epoch (24 transitions in minibatches
/// of 10 are 3 steps an epoch), or one epoch's worth when a KL early stop with an unreachable target ends it after
/// the first epoch. Nothing else reads the count (cargo-mutants: `actor_steps += 1` → `-= 1` survived).
#[test]
fn an_update_counts_its_actor_steps_and_stops_counting_at_a_kl_early_stop() {
    let steps_of = |configure: &dyn Fn(&mut Config)| {
        small_minibatch_update(&|c| {
            c.update.actor_epochs = 4;
            c.update.critic_epochs = 2;
            configure(c);
        })
        .actor_steps
    };
    assert_eq!(steps_of(&|_| {}), 4 * 3);
    let stopped = steps_of(&|c| {
        c.optim.kl_early_stop = true;
        c.optim.target_kl = 1e-12;
    });
    assert_eq!(stopped, 3);
}

/// The early stop fires when KL(old‖new) exceeds the target, strictly (SB3 compares with `>` too). A
/// one-epoch update measures the KL the stop reads after the first epoch: `kl_old_new` is computed by the same
/// `mean_kl` on the same full-batch outputs, and the first epoch is the same in both updates. At a target equal to
/// that KL the update goes on past the first epoch; one ulp below, it stops there (3 actor steps). cargo-mutants:
/// `kl > target_kl` → `>=` survived.
#[test]
fn a_kl_early_stop_needs_the_kl_to_exceed_the_target() {
    let first_epoch_kl = small_minibatch_update(&|c| c.update.actor_epochs = 1)
        .batch
        .kl_old_new;
    assert!(first_epoch_kl > 0.0);
    let steps_at = |target_kl: f64| {
        small_minibatch_update(&|c| {
            c.update.actor_epochs = 4;
            c.optim.kl_early_stop = true;
            c.optim.target_kl = target_kl;
        })
        .actor_steps
    };
    assert!(steps_at(first_epoch_kl) > 3);
    assert_eq!(steps_at(first_epoch_kl.next_down()), 3);
}

/// The critic takes its own epochs: with 4 actor epochs and 2 critic epochs its parameters end exactly where 2 and 2
/// leave them (`paper` clips no gradients, so nothing couples the two networks, and the first two epochs shuffle the
/// minibatches alike), while a third critic epoch moves them. cargo-mutants: `epoch < critic_epochs` → `<=` survived.
#[test]
fn the_critic_takes_its_own_epochs_only() {
    let critic_after = |actor_epochs: u32, critic_epochs: u32| {
        let (agent, _) = small_minibatch_agent(&|c| {
            c.update.actor_epochs = actor_epochs;
            c.update.critic_epochs = critic_epochs;
        });
        agent.critic().net().params().to_vec()
    };
    let two_two = critic_after(2, 2);
    let four_two = critic_after(4, 2);
    assert_eq!(two_two.len(), four_two.len());
    assert_eq!(two_two, four_two);
    assert_ne!(critic_after(4, 3), two_two);
}

/// One update of a fresh PPO-KL agent (`paper`, hidden layers of 8) on `kl_agent`'s rollout of 24 transitions in
/// minibatches of 10, after `configure`.
fn small_minibatch_update(configure: &dyn Fn(&mut Config)) -> UpdateStats {
    small_minibatch_agent(configure).1
}

/// [`small_minibatch_update`], with the agent after it.
fn small_minibatch_agent(configure: &dyn Fn(&mut Config)) -> (Agent, UpdateStats) {
    let mut config = profile::paper(envs::Task::Pendulum, Algo::PPO_KL, 0);
    config.policy.hidden = vec![8];
    config.critic.hidden = vec![8];
    config.update.minibatch_size = 10;
    configure(&mut config);
    let (_, rollout, mut rng) = kl_agent(0.1, BetaRule::Paper);
    let mut agent = Agent::new(&config, OBS, &[-2.0; ACTS], &[2.0; ACTS], &mut rng).unwrap();
    let stats = agent.update(&rollout, &mut rng, 1.0, 0).unwrap();
    (agent, stats)
}

/// An empty rollout is refused before anything is computed, by name (not by whichever buffer check first meets it).
#[test]
fn an_update_on_an_empty_rollout_is_a_shape_error_naming_it() {
    let (mut agent, _, mut rng) = kl_agent(0.1, BetaRule::Paper);
    let e = agent
        .update(&Rollout::new(OBS, ACTS), &mut rng, 1.0, 0)
        .unwrap_err();
    assert!(
        matches!(&e, agents::AgentError::Shape { what, expected: 1, got: 0 } if what == "Agent::update rollout (empty)"),
        "{e}"
    );
}

/// A rollout whose truncated last row lost its bootstrap is refused by name before anything is computed, and the
/// agent is left as it was (the same rollout with its bootstrap then updates it).
#[test]
fn an_update_on_a_rollout_missing_a_bootstrap_is_refused_naming_the_row() {
    let (mut agent, rollout, mut rng) = kl_agent(0.1, BetaRule::Paper);
    let mut missing = rollout.clone();
    missing.bootstrap_rows.clear();
    missing.bootstrap_obs.clear();
    let e = agent.update(&missing, &mut rng, 1.0, 0).unwrap_err();
    assert!(
        matches!(&e, agents::AgentError::RolloutBootstrap { row, .. } if *row == T - 1),
        "{e}"
    );
    assert!(
        e.to_string().starts_with(&format!("rollout row {}", T - 1)),
        "{e}"
    );
    agent.update(&rollout, &mut rng, 1.0, 0).unwrap();
}

/// `advantage.normalize_per_minibatch` only chooses where normalisation happens: without `advantage.normalize` it
/// changes nothing, and with it (over minibatches of 10 of 24 transitions) it changes the update.
#[test]
fn per_minibatch_normalisation_acts_only_when_normalisation_is_on() {
    let update_with = |normalize: bool, per_minibatch: bool| {
        small_minibatch_update(&|c| {
            c.advantage.normalize = normalize;
            c.advantage.normalize_per_minibatch = per_minibatch;
        })
    };
    assert_eq!(update_with(false, true), update_with(false, false));
    assert_ne!(update_with(true, true), update_with(true, false));
}

/// The statistics count every sample on top of the 1e-4 prior count (SB3's `RunningMeanStd(epsilon=1e-4)`).
#[test]
fn running_statistics_count_their_samples_after_the_prior() {
    let mut stats = agents::normalizer::RunningMeanStd::new(2);
    assert_eq!(stats.count(), 1e-4);
    for x in [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]] {
        stats.update(&x);
    }
    assert!((stats.count() - 3.0001).abs() < 1e-12, "{}", stats.count());
}

// ---------------------------------------------------------------------------------------------
// The state-dependent σ heads at raw outputs on both sides of softplus's and sigmoid's switches at 0, and far
// beyond them, where ln(1 + eᵛ) evaluated naively would overflow (v = 800, a finite f32) or σ would underflow
// to the floor (v = −800).

/// (log σ, ∂log σ/∂v) of a one-action policy whose std head outputs `v`: every weight and bias is 0 except that
/// head's bias, so the raw output is `v` exactly for any observation, and ∂log σ/∂v is the gradient of that bias
/// under dL/dlog σ = 1, dL/dμ = 0.
fn std_head_at(config: &agents::config::PolicyConfig, v: f32) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut policy = agents::policy::Policy::new(config, 3, &[-2.0], &[2.0], &mut rng).unwrap();
    policy.net_mut().params_mut().fill(0.0);
    let bias = policy.net().layers().last().unwrap().bias();
    assert_eq!(bias.len(), 2, "a mean row and a std row");
    policy.net_mut().params_mut()[bias.clone()][1] = v;
    let (mut cache, mut mean, mut log_std) = (ForwardCache::new(), [0.0], [0.0]);
    policy
        .forward(&[0.3, -0.2, 0.1], 1, &mut cache, &mut mean, &mut log_std)
        .unwrap();
    assert_eq!(mean, [0.0], "the box's centre");
    policy.zero_grads();
    policy
        .backward(&mut cache, &[0.0], &[1.0], &mut Vec::new())
        .unwrap();
    (log_std[0], f64::from(policy.net().grads()[bias][1]))
}

/// σ = softplus(v) + σ_min (the paper profile, σ_min = 1e-3): ln σ and ∂ln σ/∂v = sigmoid(v)/σ. Expected values:
/// mpmath at 50 digits, `s = log1p(exp(mpf(v))) + mpf('0.001')`, `float(log(s))` and
/// `float(1/(1 + exp(-mpf(v)))/s)`. Tolerances: 1e-14 relative for ln σ (f64 arithmetic on an exact f32 input),
/// 1e-6 relative for the gradient (rounded to f32 on its way into the network); at v = −800, softplus and sigmoid
/// underflow to 0, so σ is the floor and the gradient exactly 0.
#[test]
fn softplus_std_head_on_both_sides_and_far_out() {
    let config = profile::paper(envs::Task::Pendulum, Algo::PPO_CLIP, 0).policy;
    assert_eq!(config.std, agents::config::StdParam::Softplus);
    assert_eq!(config.sigma_min, 1e-3);
    for (v, log_sigma, grad) in [
        (-800.0, -6.907_755_278_982_137, 0.0),
        (-40.0, -6.907_755_278_982_132, 4.248_354_255_291_570_6e-15),
        (-0.0, -0.365_071_265_225_420_7, 0.720_308_335_181_404_5),
        (0.0, -0.365_071_265_225_420_7, 0.720_308_335_181_404_5),
        (20.0, 2.995_782_272_407_085, 0.049_997_500_016_788_855),
        (800.0, 6.684_612_977_667_146, 0.001_249_998_437_501_953),
    ] {
        let (l, g) = std_head_at(&config, v);
        assert!(
            (l - log_sigma).abs() <= 1e-14 * log_sigma.abs(),
            "v = {v}: ln σ {l} vs {log_sigma}"
        );
        assert!(
            (g - grad).abs() <= 1e-6 * grad,
            "v = {v}: ∂ln σ/∂v {g:e} vs {grad:e}"
        );
    }
}

/// σ = softplus(tanh v) (the released code's head): ln σ and ∂ln σ/∂v = sigmoid(t)(1 − t²)/σ with t = tanh v, on
/// both sides of 0 and into tanh's saturation. Expected values: mpmath at 50 digits, `t = tanh(mpf(v))`,
/// `s = log1p(exp(t))`, `float(log(s))` and `float(1/(1 + exp(-t))*(1 - t*t)/s)`; tolerances as above. At
/// |v| = 40, f64's tanh is exactly ±1, so the gradient is exactly 0 (the true one is ~5e-35).
#[test]
fn softplus_tanh_std_head_on_both_sides_and_saturated() {
    let mut config = profile::paper(envs::Task::Pendulum, Algo::PPO_CLIP, 0).policy;
    config.std = agents::config::StdParam::SoftplusTanh;
    config.sigma_min = 0.0;
    for (v, log_sigma, grad) in [
        (-10.0, -1.160_716_371_849_814_4, 7.078_166_330_466_605e-9),
        (-1.0, -0.959_287_018_680_335_6, 0.348_877_375_878_396_4),
        (0.0, -0.366_512_920_581_664_35, 0.721_347_520_444_481_7),
        (0.5, -0.050_592_911_846_914_54, 0.507_537_569_983_503),
        (10.0, 0.272_513_878_207_802_3, 4.589_562_148_824_339e-9),
    ] {
        let (l, g) = std_head_at(&config, v);
        assert!(
            (l - log_sigma).abs() <= 1e-14 * log_sigma.abs(),
            "v = {v}: ln σ {l} vs {log_sigma}"
        );
        assert!(
            (g - grad).abs() <= 1e-6 * grad,
            "v = {v}: ∂ln σ/∂v {g:e} vs {grad:e}"
        );
    }
    for v in [-40.0, 40.0] {
        let (l, g) = std_head_at(&config, v);
        assert!(l.is_finite(), "v = {v}: ln σ {l}");
        assert_eq!(g, 0.0, "v = {v}");
    }
}
