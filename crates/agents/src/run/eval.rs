//! Evaluation: test episodes of a policy with frozen observation statistics, in the profile's Table-3 mode and the
//! other mode, from evaluation streams independent of training; and evaluation of a run folder's final checkpoint.

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use nn::SingleScratch;

use envs::{Env, EnvRng};

use crate::config::Config;
use crate::episode_terms::{EpisodeAccumulator, EpisodeTerms};
use crate::error::{AgentError, Result};
use crate::normalizer::ObsNormalizer;
use crate::policy::Policy;
use crate::trainer::sample_action;
use runs::{EvalResult, RunLock, files};

use super::config_file::read_config_file;
use super::folder::load_state;
use super::runner::clip_to_box;
use super::{EnvFactory, default_env, streams};

/// Runs `episodes` test episodes of `policy` (frozen observation statistics), with the evaluation seed streams of
/// `config.seed` (independent of training). Deterministic: the mean action; otherwise sampled actions. Actions are
/// clipped to the box as in training when `policy.clip_actions`.
pub fn evaluate(
    config: &Config,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    deterministic: bool,
) -> Result<EvalResult> {
    evaluate_in(
        config,
        default_env(config)?,
        policy,
        obs_norm,
        episodes,
        deterministic,
        None,
    )
}

/// [`evaluate`] in the Table-3 mode `config.eval.deterministic` (the top level of the result, bit-identical to an
/// evaluation in that mode alone) and then in the other mode (`other_mode`). Both modes reset a fresh environment
/// from the same evaluation stream, so they face the same initial states; the stochastic mode draws its action noise
/// from the evaluation-actions stream, which the deterministic mode never touches.
pub fn evaluate_both(
    config: &Config,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
) -> Result<EvalResult> {
    evaluate_both_in(
        config,
        &|| default_env(config),
        policy,
        obs_norm,
        episodes,
        None,
    )
}

pub(super) fn evaluate_both_in(
    config: &Config,
    make_env: &EnvFactory<'_>,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    mut terms: Option<&mut Vec<EpisodeTerms>>,
) -> Result<EvalResult> {
    let primary = config.eval.deterministic;
    let mut eval = evaluate_in(
        config,
        make_env()?,
        policy,
        obs_norm,
        episodes,
        primary,
        terms.as_deref_mut(),
    )?;
    let other = evaluate_in(
        config,
        make_env()?,
        policy,
        obs_norm,
        episodes,
        !primary,
        terms,
    )?;
    eval.other_mode = Some(Box::new(other));
    Ok(eval)
}

fn evaluate_in(
    config: &Config,
    mut env: Box<dyn Env + Send>,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    deterministic: bool,
    terms: Option<&mut Vec<EpisodeTerms>>,
) -> Result<EvalResult> {
    play_in(
        config,
        env.as_mut(),
        policy,
        obs_norm,
        episodes,
        deterministic,
        terms,
        &mut |_, _| {},
    )
}

/// What the evaluation loop shows its observer: after each reset (`step` 0) and after each step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Step {
    pub(super) episode: u32,
    pub(super) step: u32,
    pub(super) ret: f64,
    pub(super) done: bool,
}

/// The evaluation loop on any environment, with an observer that sees the environment after every reset and step
/// (videos render it; the evaluation itself passes a no-op, so its returns are the same with or without one).
#[allow(clippy::too_many_arguments)]
pub(super) fn play_in<E: Env + ?Sized>(
    config: &Config,
    env: &mut E,
    policy: &Policy,
    obs_norm: &ObsNormalizer,
    episodes: u32,
    deterministic: bool,
    mut terms: Option<&mut Vec<EpisodeTerms>>,
    observe: &mut dyn FnMut(&E, Step),
) -> Result<EvalResult> {
    env.set_rng(EnvRng::new(
        config.env.rng,
        streams::stream_seed(config.seed, streams::EVAL_ENV),
    ));
    let mut actor = EvalActor::new(config, env, policy, obs_norm, deterministic);
    let mut obs_raw = Vec::new();
    // Capacity capped: `episodes` is user input, and a huge count must fail as slowly as it runs, not abort here.
    let mut returns = Vec::with_capacity((episodes as usize).min(1 << 16));
    for episode in 0..episodes {
        obs_raw.clear();
        obs_raw.extend_from_slice(env.reset(None));
        let mut ret = 0.0;
        let mut detail = terms
            .is_some()
            .then(|| EpisodeAccumulator::new(deterministic, episode));
        let mut len = 0u32;
        observe(
            env,
            Step {
                episode,
                step: 0,
                ret: 0.0,
                done: false,
            },
        );
        loop {
            actor.act(&obs_raw, detail.as_mut())?;
            let step = env
                .step(&actor.action)
                .map_err(|e| AgentError::Env(e.to_string()))?;
            if !step.reward.is_finite() {
                return Err(AgentError::NonFiniteEnv {
                    what: "reward (evaluation)".into(),
                    value: step.reward,
                    env_step: 0,
                    episode: u64::from(episode),
                });
            }
            ret += step.reward;
            if let Some(d) = detail.as_mut() {
                d.add_step(&step);
            }
            obs_raw.clear();
            obs_raw.extend_from_slice(step.obs);
            let done = step.terminated || step.truncated;
            len = len.saturating_add(1);
            observe(
                env,
                Step {
                    episode,
                    step: len,
                    ret,
                    done,
                },
            );
            if done {
                break;
            }
        }
        returns.push(ret);
        if let (Some(sink), Some(d)) = (terms.as_deref_mut(), detail) {
            sink.push(d.finish());
        }
        crate::fault::reached(crate::fault::Point::Eval);
    }
    let mut result = EvalResult::from_returns(returns, deterministic);
    result.saturated = Some(actor.saturated as f64 / actor.components.max(1) as f64);
    Ok(result)
}

/// The evaluated policy's side of the loop: from a raw observation to the action the env is stepped with (the mean,
/// or a sample from the evaluation's own action stream), counting the action entries at the box's bounds.
struct EvalActor<'a> {
    policy: &'a Policy,
    obs_norm: &'a ObsNormalizer,
    deterministic: bool,
    clip_actions: bool,
    rng: ChaCha8Rng,
    scratch: SingleScratch,
    obs: Vec<f32>,
    mean: Vec<f64>,
    log_std: Vec<f64>,
    action: Vec<f64>,
    low: Vec<f64>,
    high: Vec<f64>,
    saturation: runs::Saturation,
    /// Action entries at a bound ([`runs::Saturation`]), over the whole evaluation.
    saturated: u64,
    /// Action entries taken, over the whole evaluation.
    components: u64,
}

impl<'a> EvalActor<'a> {
    fn new<E: Env + ?Sized>(
        config: &Config,
        env: &E,
        policy: &'a Policy,
        obs_norm: &'a ObsNormalizer,
        deterministic: bool,
    ) -> Self {
        let n = policy.n_actions();
        let (low, high) = (
            env.action_space().low().to_vec(),
            env.action_space().high().to_vec(),
        );
        let saturation = runs::Saturation::new(&low, &high);
        Self {
            policy,
            obs_norm,
            deterministic,
            clip_actions: config.policy.clip_actions,
            rng: ChaCha8Rng::seed_from_u64(streams::stream_seed(
                config.seed,
                streams::EVAL_ACTIONS,
            )),
            scratch: SingleScratch::for_network(policy.net()),
            obs: vec![0.0f32; env.observation_space().dim()],
            mean: vec![0.0; n],
            log_std: vec![0.0; n],
            action: vec![0.0; n],
            low,
            high,
            saturation,
            saturated: 0,
            components: 0,
        }
    }

    /// Sets `self.action` for `obs_raw`, and adds the step's log σ and saturation to `detail` when it is kept.
    fn act(&mut self, obs_raw: &[f64], mut detail: Option<&mut EpisodeAccumulator>) -> Result<()> {
        self.obs_norm.apply(obs_raw, &mut self.obs);
        self.policy.act(
            &self.obs,
            &mut self.scratch,
            &mut self.mean,
            &mut self.log_std,
        )?;
        if let Some(d) = detail.as_deref_mut() {
            d.add_log_std(&self.log_std);
        }
        if self.deterministic {
            self.action.copy_from_slice(&self.mean);
        } else {
            sample_action(&mut self.rng, &self.mean, &self.log_std, &mut self.action)?;
        }
        let saturated_now = self.saturation.count(&self.action);
        let n = self.action.len() as u64;
        self.saturated += saturated_now;
        self.components += n;
        if let Some(d) = detail {
            d.add_saturation(saturated_now, n);
        }
        if self.clip_actions {
            clip_to_box(&mut self.action, &self.low, &self.high);
        }
        Ok(())
    }
}

/// A run folder's configuration and the policy of its last checkpoint.
struct SavedRun {
    config: Config,
    policy: Policy,
    obs_norm: ObsNormalizer,
    /// Held while the saved run is evaluated, when asked for.
    _lock: Option<RunLock>,
}

impl SavedRun {
    /// Reads `run_dir`'s configuration and checkpoint; refuses a zero `--episodes` after both have been read.
    fn open(run_dir: &Path, locked: bool, episodes: Option<u32>) -> Result<Self> {
        let (config, _) = read_config_file(&run_dir.join(files::CONFIG))?;
        // A run being trained has a checkpoint that is replaced under us; refuse rather than evaluate a moving target.
        let lock = if locked {
            Some(RunLock::acquire(run_dir)?)
        } else {
            None
        };
        let state = load_state(&run_dir.join(files::CHECKPOINT))?;
        if episodes == Some(0) {
            return Err(AgentError::out_of_range("--episodes", 0, "an integer ≥ 1"));
        }
        let mut policy = state.policy;
        policy.after_load();
        Ok(Self {
            config,
            policy,
            obs_norm: state.obs_norm,
            _lock: lock,
        })
    }
}

/// Evaluates the policy saved in a run folder (its final `checkpoint.bin`) over `episodes` test episodes.
pub fn evaluate_run(run_dir: &Path, episodes: u32, deterministic: bool) -> Result<EvalResult> {
    let saved = SavedRun::open(run_dir, true, Some(episodes))?;
    evaluate(
        &saved.config,
        &saved.policy,
        &saved.obs_norm,
        episodes,
        deterministic,
    )
}

/// [`evaluate_run`] in both modes with the run's own test-episode count: what `eval.json` holds for a run trained
/// with evaluation in both modes (the top level in the Table-3 mode, bit-identical to the one written after
/// training).
/// `episodes` overrides the count (`None`: the run's `eval.episodes`).
pub fn evaluate_run_both(run_dir: &Path, episodes: Option<u32>) -> Result<EvalResult> {
    let saved = SavedRun::open(run_dir, true, episodes)?;
    let episodes = episodes.unwrap_or(saved.config.eval.episodes);
    evaluate_both(&saved.config, &saved.policy, &saved.obs_norm, episodes)
}

/// [`evaluate_run_both`], also returning every test episode of both modes broken down (Table-3 mode first): the
/// returns are those of [`evaluate_run_both`], bit for bit. It takes no lock of its own: its caller (`cargo xtask
/// eval`) holds the folder's [`RunLock`] from before this evaluation to its write of `eval.json`, and the lock is
/// not reentrant.
pub fn evaluate_run_terms(
    run_dir: &Path,
    episodes: Option<u32>,
) -> Result<(EvalResult, Vec<EpisodeTerms>)> {
    let saved = SavedRun::open(run_dir, false, episodes)?;
    let episodes = episodes.unwrap_or(saved.config.eval.episodes);
    let mut terms = Vec::with_capacity(2 * episodes as usize);
    let eval = evaluate_both_in(
        &saved.config,
        &|| default_env(&saved.config),
        &saved.policy,
        &saved.obs_norm,
        episodes,
        Some(&mut terms),
    )?;
    Ok((eval, terms))
}

/// The final actor parameters of a run folder (its checkpoint), for inspection and tests.
pub fn load_policy(run_dir: &Path) -> Result<Policy> {
    let mut p = load_state(&run_dir.join(files::CHECKPOINT))?.policy;
    p.after_load();
    Ok(p)
}
