//! HalfCheetah-v4: a planar two-legged runner (GYMNASIUM-V4.md §3.8).
//!
//! - obs (17) = qpos[1..9] ‖ qvel (9), nothing clipped
//! - reward = 1.0·(x_after − x_before)/dt − 0.1·Σa², x = qpos[0]; no healthy reward
//! - never terminates (no health test at all: the cheetah may flip onto its back and run on)
//! - reset: qpos += U(±0.1), qvel += 0.1·N(0, 1) (Gaussian velocities, as Ant's)
//! - info: `x_position`, `x_velocity`, `reward_run`, `reward_ctrl` (= −ctrl_cost)

use super::{Data, MujocoTask, Outcome, Sizes, sum_of_squares};
use crate::{EnvRng, Extras, RewardTerms};

pub(crate) const SIZES: Sizes = Sizes {
    nq: 9,
    nv: 9,
    nu: 6,
    nbody: 8,
};
const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 0.1;
const RESET_NOISE_SCALE: f64 = 0.1;

#[derive(Debug, Default)]
pub(crate) struct HalfCheetah {
    x_before: f64,
}

impl HalfCheetah {
    pub(crate) fn new() -> Self {
        Self::default()
    }
}

impl MujocoTask for HalfCheetah {
    fn reset_noise(&mut self, rng: &mut EnvRng, qpos: &mut [f64], qvel: &mut [f64]) {
        for v in qpos.iter_mut() {
            *v += rng.uniform(-RESET_NOISE_SCALE, RESET_NOISE_SCALE);
        }
        for v in qvel.iter_mut() {
            *v += RESET_NOISE_SCALE * rng.standard_normal();
        }
    }

    fn before_step(&mut self, data: &Data, _action: &[f64]) {
        self.x_before = data.qpos()[0];
    }

    fn after_step(&mut self, data: &Data, action: &[f64], dt: f64) -> Outcome {
        let x = data.qpos()[0];
        let x_velocity = (x - self.x_before) / dt;
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let forward_reward = FORWARD_REWARD_WEIGHT * x_velocity;
        Outcome {
            reward: forward_reward - ctrl_cost,
            terminated: false,
            terms: RewardTerms {
                forward: forward_reward,
                ctrl_cost,
                ..RewardTerms::default()
            },
            extras: Extras::from_pairs(&[
                ("x_position", x),
                ("x_velocity", x_velocity),
                ("reward_run", forward_reward),
                ("reward_ctrl", -ctrl_cost),
            ]),
        }
    }

    fn write_obs(&self, data: &Data, obs: &mut [f64]) {
        obs[..8].copy_from_slice(&data.qpos()[1..]);
        obs[8..].copy_from_slice(data.qvel());
    }
}
