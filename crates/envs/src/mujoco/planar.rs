//! What Hopper-v4 and Walker2d-v4 share: the same reward (forward weight 1 on qpos[0], ctrl weight 1e-3, healthy
//! reward 1 paid whether or not the step terminates), observation (qpos[1..] ‖ clip(qvel, −10, 10)) and uniform
//! reset noise. A task is a [`PlanarBody`]: its noise scale and its health test.

use std::marker::PhantomData;

use super::{Data, MujocoTask, Outcome, sum_of_squares, uniform_noise};
use crate::{EnvRng, Extras, RewardTerms};

const CTRL_COST_WEIGHT: f64 = 1e-3;
const HEALTHY_REWARD: f64 = 1.0;

/// What a planar walker does not share with the other.
pub(crate) trait PlanarBody: Send + std::fmt::Debug {
    /// The half-width of the uniform reset noise on qpos and qvel.
    const RESET_NOISE_SCALE: f64;

    /// Whether the state after a step is healthy (not terminal).
    fn is_healthy(data: &Data) -> bool;
}

/// A planar walker: the [`MujocoTask`] of Hopper and Walker2d.
#[derive(Debug)]
pub(crate) struct Planar<B> {
    x_before: f64,
    body: PhantomData<B>,
}

impl<B: PlanarBody> Planar<B> {
    pub(crate) fn new() -> Self {
        Planar {
            x_before: 0.0,
            body: PhantomData,
        }
    }
}

impl<B: PlanarBody> MujocoTask for Planar<B> {
    fn reset_noise(&mut self, rng: &mut EnvRng, qpos: &mut [f64], qvel: &mut [f64]) {
        uniform_noise(rng, B::RESET_NOISE_SCALE, qpos, qvel);
    }

    fn before_step(&mut self, data: &Data, _action: &[f64]) {
        self.x_before = data.qpos()[0];
    }

    fn after_step(&mut self, data: &Data, action: &[f64], dt: f64) -> Outcome {
        let x = data.qpos()[0];
        let x_velocity = (x - self.x_before) / dt;
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let forward_reward = x_velocity;
        let rewards = forward_reward + HEALTHY_REWARD;
        Outcome {
            reward: rewards - ctrl_cost,
            terminated: !B::is_healthy(data),
            terms: RewardTerms {
                forward: forward_reward,
                healthy: HEALTHY_REWARD,
                ctrl_cost,
                ..RewardTerms::default()
            },
            extras: Extras::from_pairs(&[("x_position", x), ("x_velocity", x_velocity)]),
        }
    }

    fn write_obs(&self, data: &Data, obs: &mut [f64]) {
        let (qpos, qvel) = (data.qpos(), data.qvel());
        let n = qpos.len() - 1;
        obs[..n].copy_from_slice(&qpos[1..]);
        for (o, v) in obs[n..].iter_mut().zip(qvel) {
            *o = v.clamp(-10.0, 10.0);
        }
    }
}
