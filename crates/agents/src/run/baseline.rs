//! The two reference policies (`cargo xtask reproduce` evaluates them beside every grid): the paper does not report but every row of its Table 3 should be read against: a
//! uniformly random policy and the zero-action policy, evaluated under the same episode cap and episode count as the
//! trained agents.
//!
//! They matter because the paper's episodes are capped at 120 steps: standing still already earns the healthy reward
//! of Hopper, Walker2d, Ant and Humanoid on every step, which puts the zero-action policy above several published
//! values.

use std::path::Path;

use envs::{Env, Task};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use runs::{EvalResult, RunInfo, files, write_json};

use crate::episode_terms::EpisodeAccumulator;
use crate::error::{AgentError, Result};

/// A policy that needs no training (declared in `catalog` with its label and colour, which the report uses).
pub use catalog::Baseline;

/// The outcome of evaluating a baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineEval {
    /// Return of every episode, in order.
    pub returns: Vec<f64>,
    /// Environment steps taken over all episodes.
    pub env_steps: u64,
    /// Every episode broken down (reward terms, length, ending), for `cargo xtask eval --baseline ... --terms`.
    pub terms: Vec<crate::episode_terms::EpisodeTerms>,
}

// The written eval.json takes its statistics from `runs::EvalResult::from_returns`; the tests read the
// mean directly.
#[cfg(test)]
impl BaselineEval {
    /// Mean episode return.
    pub fn mean(&self) -> f64 {
        self.returns.iter().sum::<f64>() / self.returns.len().max(1) as f64
    }
}

/// Runs `episodes` episodes of `baseline` on `task`, each capped at `episode_cap` steps. Episode `i` is reset with
/// seed `seed + i`; the random policy's actions come from its own stream seeded with `seed`.
pub fn evaluate(
    task: Task,
    baseline: Baseline,
    episodes: usize,
    episode_cap: usize,
    seed: u64,
) -> Result<BaselineEval> {
    let mut env = envs::make_with_limit(task, episode_cap).map_err(|e| {
        AgentError::Env(format!(
            "creating task `{task}` for the {} baseline: {e}",
            baseline.name()
        ))
    })?;
    let low = env.action_space().low().to_vec();
    let high = env.action_space().high().to_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut action = vec![0.0; low.len()];
    let mut returns = Vec::with_capacity(episodes.min(1 << 16));
    let mut env_steps = 0;
    let mut terms = Vec::with_capacity(episodes);
    let saturation = runs::Saturation::new(&low, &high);
    for episode in 0..episodes {
        env.reset(Some(seed.wrapping_add(episode as u64)));
        let mut episode_return = 0.0;
        let index = u32::try_from(episode)
            .map_err(|_| AgentError::out_of_range("episodes", episodes, "at most 2^32"))?;
        let mut detail = EpisodeAccumulator::new(baseline == Baseline::Zero, index);
        loop {
            for (k, a) in action.iter_mut().enumerate() {
                *a = match baseline {
                    Baseline::Random => rng.random_range(low[k]..=high[k]),
                    Baseline::Zero => 0.0_f64.clamp(low[k], high[k]),
                };
            }
            let step = env.step(&action).map_err(|e| {
                AgentError::Env(format!(
                    "{} baseline on `{task}`, episode {episode}: {e}",
                    baseline.name()
                ))
            })?;
            env_steps += 1;
            episode_return += step.reward;
            detail.add_saturation(saturation.count(&action), action.len() as u64);
            detail.add_step(&step);
            if step.terminated || step.truncated {
                break;
            }
        }
        returns.push(episode_return);
        terms.push(detail.finish());
    }
    Ok(BaselineEval {
        returns,
        env_steps,
        terms,
    })
}

/// The profile a baseline is recorded under: its name and, for `reproduce --variant`, the variant.
#[derive(Debug, Clone, Copy)]
pub struct ProfileName<'a> {
    /// The profile, e.g. `paper`.
    pub name: &'a str,
    /// The variant, if any.
    pub variant: Option<&'a str>,
}

/// Evaluates `baseline` and writes `run.json` and then `eval.json` (atomically) into `dir`, in the run-folder
/// layout that `cargo xtask report` reads.
pub fn write_run(
    dir: &Path,
    profile: ProfileName<'_>,
    task: Task,
    baseline: Baseline,
    episodes: usize,
    episode_cap: usize,
    seed: u64,
) -> Result<BaselineEval> {
    let started = std::time::Instant::now();
    let cpu_clock = super::ThreadCpuClock::start();
    let eval = evaluate(task, baseline, episodes, episode_cap, seed)?;
    let cpu_time_s = cpu_clock.elapsed_s();
    let spec = task.spec();
    let run = RunInfo {
        profile: profile.name.to_owned(),
        task: spec.name.to_owned(),
        algo: baseline.name().to_owned(),
        seed,
        obs_dim: Some(spec.obs_dim),
        act_dim: Some(spec.act_dim),
        mujoco_version: Some(envs::mujoco_version(task)),
        episode_cap: Some(u32::try_from(episode_cap).map_err(|_| {
            AgentError::out_of_range("run.episode_cap", episode_cap, "at most 2^32 − 1")
        })?),
        train_episodes: Some(0),
        wall_time_s: Some(started.elapsed().as_secs_f64()),
        cpu_time_s,
        env_steps: Some(eval.env_steps),
        updates: Some(0),
        finished: Some(true),
        machine: Some(runs::machine_description()),
        variant: profile.variant.map(str::to_owned),
    };
    let eval_json = EvalResult::from_returns(eval.returns.clone(), baseline == Baseline::Zero);
    std::fs::create_dir_all(dir).map_err(|e| AgentError::io(dir, e))?;
    // eval.json last: its presence is what marks the run finished.
    write_json(&dir.join(files::RUN), &run)?;
    write_json(&dir.join(files::EVAL), &eval_json)?;
    runs::RunRecord::from_run_dir(dir, None)?.write(dir)?;
    Ok(eval)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baselines_are_reproducible_and_distinct() {
        let first = evaluate(Task::Pendulum, Baseline::Random, 3, 50, 11).unwrap();
        let again = evaluate(Task::Pendulum, Baseline::Random, 3, 50, 11).unwrap();
        assert_eq!(first, again, "same seed, same returns");
        assert_eq!(
            first.env_steps, 150,
            "Pendulum never terminates: 3 capped episodes of 50 steps"
        );
        let zero = evaluate(Task::Pendulum, Baseline::Zero, 3, 50, 11).unwrap();
        assert_ne!(first.returns, zero.returns);
        // Pendulum's reward is -(angle² + 0.1 speed² + 0.001 u²) <= 0 on every step.
        assert!(zero.returns.iter().all(|r| *r <= 0.0));
    }

    /// What `cargo xtask eval --baseline ... --terms` writes: one row per episode whose terms add up to its return
    /// (tolerance 1e-9 relative: the env sums them in Gymnasium's order); the zero action pays no control cost at all.
    #[test]
    fn baseline_episodes_are_broken_down_into_their_reward_terms() {
        for baseline in [Baseline::Random, Baseline::Zero] {
            let eval = evaluate(Task::Pendulum, baseline, 3, 50, 11).unwrap();
            assert_eq!(eval.terms.len(), 3);
            assert_eq!(eval.returns.len(), eval.terms.len());
            for (t, ret) in eval.terms.iter().zip(&eval.returns) {
                assert_eq!(t.ret, *ret);
                let sum = t.forward + t.healthy + t.other - t.ctrl_cost - t.contact_cost;
                assert!((sum - ret).abs() <= 1e-9 * ret.abs().max(1.0), "{t:?}");
                assert_eq!(t.length, 50);
                assert!(t.truncated && !t.terminated);
                assert_eq!(t.sigma_mean, None);
                assert_eq!(t.deterministic, baseline == Baseline::Zero);
                match baseline {
                    Baseline::Zero => assert_eq!((t.ctrl_cost, t.saturated), (0.0, 0.0)),
                    // u ~ U(-2, 2): 0.001 E[u²] = 0.001 · 4/3 per step; 50 steps give 0.067 in expectation.
                    Baseline::Random => assert!(t.ctrl_cost > 0.01 && t.ctrl_cost < 0.2, "{t:?}"),
                }
            }
        }
    }

    /// A uniform action lies within 10⁻³ of its range of either bound with probability 2 · 10⁻³ (the saturation
    /// tolerance, `runs::SATURATION_TOLERANCE`): over 500 Pendulum episodes of 200 steps (10⁵ components, so about
    /// 200 ± 14 hits) the random policy's share is 2 · 10⁻³ within ±25 % (cargo-mutants: counting only the upper
    /// bound, share 10⁻³, and only actions at both bounds at once, share 0, survived).
    #[test]
    fn the_random_policy_saturates_at_both_bounds() {
        let eval = evaluate(Task::Pendulum, Baseline::Random, 500, 200, 11).unwrap();
        assert!(eval.terms.iter().all(|t| t.length == 200));
        let share = eval.terms.iter().map(|t| t.saturated).sum::<f64>() / eval.terms.len() as f64;
        assert!((share - 2e-3).abs() < 0.5e-3, "saturated share {share}");
    }

    /// `eval.json` says which policy acted: the zero action is deterministic, the random one is not.
    #[test]
    fn the_written_evaluation_names_its_mode() {
        let dir = crate::run::scratch("baseline-mode");
        let profile = ProfileName {
            name: "quick",
            variant: None,
        };
        for baseline in [Baseline::Zero, Baseline::Random] {
            let run = dir.join(baseline.name());
            write_run(&run, profile, Task::Pendulum, baseline, 2, 10, 0).unwrap();
            let text = std::fs::read_to_string(run.join(files::EVAL)).unwrap();
            let eval: EvalResult = serde_json::from_str(&text).unwrap();
            assert_eq!(eval.deterministic, baseline == Baseline::Zero, "{text}");
            assert_eq!(eval.episodes, 2);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(feature = "mujoco")]
    #[test]
    fn zero_action_hopper_earns_the_healthy_reward() {
        // With a 120-step cap the zero-action Hopper stays healthy for a while and collects about 1 per step
        // (issue 6 quotes about 115 for Gymnasium v4); a loose lower bound guards the reading of the reward.
        let eval = evaluate(Task::Hopper, Baseline::Zero, 2, 120, 0).unwrap();
        assert!(
            eval.mean() > 50.0,
            "zero-action Hopper mean {}",
            eval.mean()
        );
    }
}
