//! The `Env` trait, what a step returns, and the `TimeLimit` wrapper.

use crate::{BoxSpace, EnvError, EnvRng};

/// A continuous-control environment in Gymnasium's style.
///
/// Object safe: agents hold `Box<dyn Env + Send>`. Stepping does not allocate:
/// the observation lives in a buffer owned by the environment and [`Step`]
/// borrows it, so copy it out (or use it) before the next call.
///
/// Protocol: `reset` (or a task's `set_state`) before the first `step`. An
/// episode that ends because the simulation went unstable (see
/// [`Instability`]) must be reset before stepping again; a normal termination
/// need not be (like `env.unwrapped` in Gymnasium, which keeps stepping).
pub trait Env {
    /// The observation space (unbounded boxes for every task here but Pendulum).
    fn observation_space(&self) -> &BoxSpace;

    /// The action space (the actuators' control ranges).
    fn action_space(&self) -> &BoxSpace;

    /// Starts an episode and returns its first observation. `Some(seed)`
    /// reseeds the environment's own RNG; `None` continues its stream.
    fn reset(&mut self, seed: Option<u64>) -> &[f64];

    /// Applies `action` for one environment step.
    ///
    /// Errors: wrong length, a NaN/infinite entry (naming index and value), or
    /// stepping an environment that needs a reset. Actions are not clipped to
    /// the action space (Gymnasium's tasks do not clip either; MuJoCo clamps
    /// the control internally, while control costs use the action as given).
    fn step(&mut self, action: &[f64]) -> Result<Step<'_>, EnvError>;

    /// The current observation (the one the last `reset`/`step` returned).
    fn obs(&self) -> &[f64];

    /// The environment's RNG (serialisable, for checkpoints).
    fn rng(&self) -> &EnvRng;

    /// Replaces the environment's RNG, e.g. with one restored from a checkpoint.
    fn set_rng(&mut self, rng: EnvRng);
}

impl<E: Env + ?Sized> Env for Box<E> {
    fn observation_space(&self) -> &BoxSpace {
        (**self).observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        (**self).action_space()
    }
    fn reset(&mut self, seed: Option<u64>) -> &[f64] {
        (**self).reset(seed)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step<'_>, EnvError> {
        (**self).step(action)
    }
    fn obs(&self) -> &[f64] {
        (**self).obs()
    }
    fn rng(&self) -> &EnvRng {
        (**self).rng()
    }
    fn set_rng(&mut self, rng: EnvRng) {
        (**self).set_rng(rng)
    }
}

/// The outcome of one [`Env::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<'a> {
    /// The observation after the step (borrowed from the environment).
    pub obs: &'a [f64],
    /// The step's reward.
    pub reward: f64,
    /// The episode ended in a terminal state (a fall, or an instability).
    pub terminated: bool,
    /// The episode was cut by a time limit ([`TimeLimit`]); never set by a bare task.
    pub truncated: bool,
    /// Reward terms, instability flag and Gymnasium's info entries.
    pub info: StepInfo,
}

/// The terms a reward is made of. The reward is
/// `forward + healthy + other − ctrl_cost − contact_cost`; the tasks compute it
/// in Gymnasium's operation order, so the sum of these terms may differ from
/// `reward` in the last bit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardTerms {
    /// Forward-progress reward (weight × velocity).
    pub forward: f64,
    /// Healthy (alive) reward.
    pub healthy: f64,
    /// Control cost (positive; subtracted).
    pub ctrl_cost: f64,
    /// Contact cost (positive; subtracted): Ant's, and HumanoidStandup's impact cost.
    pub contact_cost: f64,
    /// Any other signed term: Reacher's `−distance`, Pendulum's
    /// `−(θ² + 0.1·θ̇²)`, InvertedDoublePendulum's `−(distance + velocity penalties)`,
    /// Pusher's `reward_dist + 0.5·reward_near`, HumanoidStandup's `qpos[2]/timestep`.
    pub other: f64,
}

/// Why a step was declared unstable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Instability {
    /// MuJoCo raised `mjWARN_BADQPOS` during the step (and reset its data).
    BadQpos,
    /// MuJoCo raised `mjWARN_BADQVEL` during the step (and reset its data).
    BadQvel,
    /// MuJoCo raised `mjWARN_BADQACC` during the step (and reset its data).
    BadQacc,
    /// The state or observation held a NaN or infinity after the step.
    NonFinite,
}

impl std::fmt::Display for Instability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Instability::BadQpos => "MuJoCo warning: bad qpos",
            Instability::BadQvel => "MuJoCo warning: bad qvel",
            Instability::BadQacc => "MuJoCo warning: bad qacc",
            Instability::NonFinite => "non-finite state",
        })
    }
}

/// What a step reports beside the reward.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// The reward's terms.
    pub terms: RewardTerms,
    /// `Some` when the simulation went unstable during this step. The episode
    /// is then terminated, the reward is 0, the returned observation is the
    /// last finite one (the pre-step observation), and the environment must be
    /// reset before stepping again. A NaN never reaches the caller.
    pub unstable: Option<Instability>,
    /// Gymnasium's numeric info entries, under Gymnasium's names.
    pub extras: Extras,
}

/// Maximum number of Gymnasium info entries a task reports (Ant and Humanoid: 9).
pub const MAX_EXTRAS: usize = 9;

/// A small fixed-capacity map of Gymnasium's info entries (`"x_position"`,
/// `"reward_ctrl"`, ...), kept inline so a step does not allocate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extras {
    entries: [(&'static str, f64); MAX_EXTRAS],
    len: usize,
}

impl Default for Extras {
    fn default() -> Self {
        Extras {
            entries: [("", 0.0); MAX_EXTRAS],
            len: 0,
        }
    }
}

/// Collects `(name, value)` pairs in order; at most [`MAX_EXTRAS`] are kept.
impl FromIterator<(&'static str, f64)> for Extras {
    fn from_iter<I: IntoIterator<Item = (&'static str, f64)>>(pairs: I) -> Self {
        let mut extras = Extras::default();
        for (name, value) in pairs.into_iter().take(MAX_EXTRAS) {
            extras.entries[extras.len] = (name, value);
            extras.len += 1;
        }
        extras
    }
}

impl Extras {
    /// Builds from `(name, value)` pairs; at most [`MAX_EXTRAS`] are kept.
    pub fn from_pairs(pairs: &[(&'static str, f64)]) -> Self {
        pairs.iter().copied().collect()
    }

    /// The value recorded under `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }

    /// The entries in Gymnasium's order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.entries[..self.len].iter().copied()
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Checks an action's length and finiteness against `space`.
pub(crate) fn check_action(space: &BoxSpace, action: &[f64]) -> Result<(), EnvError> {
    if action.len() != space.dim() {
        return Err(EnvError::ActionLength {
            expected: space.dim(),
            got: action.len(),
        });
    }
    if let Some((index, &value)) = action.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(EnvError::NonFiniteAction { index, value });
    }
    Ok(())
}

/// Gymnasium's `TimeLimit`: sets `truncated` once `max_episode_steps` steps
/// have elapsed since the last reset (`elapsed >= max_episode_steps`, so the
/// `max_episode_steps`-th step is the last of a full episode). Stepping past
/// the limit is allowed, as in Gymnasium, and keeps reporting `truncated`.
///
/// Horizons in use: Gymnasium's `max_episode_steps` (1000 for the locomotion
/// tasks, 50 Reacher, 200 Pendulum; see [`crate::TaskSpec`]), the PPO-CIM
/// paper's 120 and its released code's 100.
#[derive(Debug, Clone)]
pub struct TimeLimit<E> {
    env: E,
    max_episode_steps: usize,
    elapsed: usize,
}

impl<E: Env> TimeLimit<E> {
    /// Wraps `env`; `max_episode_steps ≥ 1`.
    pub fn new(env: E, max_episode_steps: usize) -> Result<Self, EnvError> {
        if max_episode_steps == 0 {
            return Err(EnvError::InvalidTimeLimit { got: 0 });
        }
        Ok(TimeLimit {
            env,
            max_episode_steps,
            elapsed: 0,
        })
    }

    /// The step cap.
    pub fn max_episode_steps(&self) -> usize {
        self.max_episode_steps
    }
    /// Steps taken since the last reset.
    pub fn elapsed_steps(&self) -> usize {
        self.elapsed
    }
    /// The wrapped environment.
    pub fn inner(&self) -> &E {
        &self.env
    }
    /// The wrapped environment, mutably. Resetting it directly does not reset
    /// the step counter.
    pub fn inner_mut(&mut self) -> &mut E {
        &mut self.env
    }
    /// Unwraps.
    pub fn into_inner(self) -> E {
        self.env
    }
}

impl<E: Env> Env for TimeLimit<E> {
    fn observation_space(&self) -> &BoxSpace {
        self.env.observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        self.env.action_space()
    }
    fn reset(&mut self, seed: Option<u64>) -> &[f64] {
        self.elapsed = 0;
        self.env.reset(seed)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step<'_>, EnvError> {
        let mut step = self.env.step(action)?;
        self.elapsed += 1;
        step.truncated |= self.elapsed >= self.max_episode_steps;
        Ok(step)
    }
    fn obs(&self) -> &[f64] {
        self.env.obs()
    }
    fn rng(&self) -> &EnvRng {
        self.env.rng()
    }
    fn set_rng(&mut self, rng: EnvRng) {
        self.env.set_rng(rng)
    }
}
