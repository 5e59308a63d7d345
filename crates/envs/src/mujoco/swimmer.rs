//! Swimmer-v4: a three-link swimmer in a viscous fluid.
//!
//! - obs (8) = qpos[2..5] ‖ qvel[0..5]
//! - reward = 1.0·(x_after − x_before)/dt − 1e-4·Σa², x = qpos[0]
//! - reset: qpos += U(±0.1), qvel += U(±0.1); never terminates.

use super::{Data, MujocoTask, Outcome, Sizes, XyMotion, sum_of_squares, uniform_noise};
use crate::{EnvRng, RewardTerms};

pub(crate) const SIZES: Sizes = Sizes {
    nq: 5,
    nv: 5,
    nu: 2,
    nbody: 4,
};
const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 1e-4;
const RESET_NOISE_SCALE: f64 = 0.1;

#[derive(Debug, Default)]
pub(crate) struct Swimmer {
    xy_before: [f64; 2],
}

impl Swimmer {
    pub(crate) fn new() -> Self {
        Self::default()
    }
}

impl MujocoTask for Swimmer {
    fn reset_noise(&mut self, rng: &mut EnvRng, qpos: &mut [f64], qvel: &mut [f64]) {
        uniform_noise(rng, RESET_NOISE_SCALE, qpos, qvel);
    }

    fn before_step(&mut self, data: &Data, _action: &[f64]) {
        self.xy_before = [data.qpos()[0], data.qpos()[1]];
    }

    fn after_step(&mut self, data: &Data, action: &[f64], dt: f64) -> Outcome {
        let motion = XyMotion::new(self.xy_before, [data.qpos()[0], data.qpos()[1]], dt);
        let forward_reward = FORWARD_REWARD_WEIGHT * motion.x_velocity;
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        Outcome {
            reward: forward_reward - ctrl_cost,
            terminated: false,
            terms: RewardTerms {
                forward: forward_reward,
                ctrl_cost,
                ..RewardTerms::default()
            },
            extras: motion.extras(
                &[("reward_fwd", forward_reward), ("reward_ctrl", -ctrl_cost)],
                forward_reward,
            ),
        }
    }

    fn write_obs(&self, data: &Data, obs: &mut [f64]) {
        obs[..3].copy_from_slice(&data.qpos()[2..5]);
        obs[3..8].copy_from_slice(data.qvel());
    }
}
