//! Humanoid-v4: a 3D biped.
//!
//! - obs (376) = qpos[2..24] ‖ qvel (23) ‖ cinert (14×10) ‖ cvel (14×6) ‖
//!   qfrc_actuator (23) ‖ cfrc_ext (14×6); world body included, nothing clipped
//! - reward = 1.25·(c.x_after − c.x_before)/dt + 5.0 − 0.1·Σ ctrl², where
//!   c = Σ mᵢ·xiposᵢ / Σ mᵢ (the lagged body coms) and ctrl holds the action as
//!   given (unclipped). No contact cost in v4.
//! - healthy (strict): 1.0 < qpos[2] < 2.0
//! - reset: qpos += U(±1e-2), qvel += U(±1e-2)

use super::{Data, Model, MujocoTask, Outcome, Sizes, XyMotion, sum_of_squares, uniform_noise};
use crate::{EnvRng, RewardTerms};

pub(crate) const SIZES: Sizes = Sizes {
    nq: 24,
    nv: 23,
    nu: 17,
    nbody: 14,
};
const FORWARD_REWARD_WEIGHT: f64 = 1.25;
const CTRL_COST_WEIGHT: f64 = 0.1;
const HEALTHY_REWARD: f64 = 5.0;
const RESET_NOISE_SCALE: f64 = 1e-2;

#[derive(Debug)]
pub(crate) struct Humanoid {
    body_mass: Vec<f64>,
    total_mass: f64,
    xy_before: [f64; 2],
}

impl Humanoid {
    pub(crate) fn new(model: &Model) -> Self {
        let body_mass = model.body_mass().to_vec();
        Humanoid {
            total_mass: body_mass.iter().sum(),
            body_mass,
            xy_before: [0.0; 2],
        }
    }

    fn mass_center_xy(&self, data: &Data) -> [f64; 2] {
        let xipos = data.xipos();
        let (mut x, mut y) = (0.0, 0.0);
        for (i, m) in self.body_mass.iter().enumerate() {
            x += m * xipos[3 * i];
            y += m * xipos[3 * i + 1];
        }
        [x / self.total_mass, y / self.total_mass]
    }
}

impl MujocoTask for Humanoid {
    fn reset_noise(&mut self, rng: &mut EnvRng, qpos: &mut [f64], qvel: &mut [f64]) {
        uniform_noise(rng, RESET_NOISE_SCALE, qpos, qvel);
    }

    fn before_step(&mut self, data: &Data, _action: &[f64]) {
        self.xy_before = self.mass_center_xy(data);
    }

    fn after_step(&mut self, data: &Data, _action: &[f64], dt: f64) -> Outcome {
        let motion = XyMotion::new(self.xy_before, self.mass_center_xy(data), dt);
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(data.ctrl());
        let forward_reward = FORWARD_REWARD_WEIGHT * motion.x_velocity;
        let rewards = forward_reward + HEALTHY_REWARD;
        let z = data.qpos()[2];
        Outcome {
            reward: rewards - ctrl_cost,
            terminated: !(1.0 < z && z < 2.0),
            terms: RewardTerms {
                forward: forward_reward,
                healthy: HEALTHY_REWARD,
                ctrl_cost,
                ..RewardTerms::default()
            },
            extras: motion.extras(
                &[
                    ("reward_linvel", forward_reward),
                    ("reward_quadctrl", -ctrl_cost),
                    ("reward_alive", HEALTHY_REWARD),
                ],
                forward_reward,
            ),
        }
    }

    fn write_obs(&self, data: &Data, obs: &mut [f64]) {
        write_obs(data, obs);
    }
}

/// The 376-entry observation of Humanoid-v4, which HumanoidStandup-v4 shares.
pub(crate) fn write_obs(data: &Data, obs: &mut [f64]) {
    let mut at = 0;
    for block in [
        &data.qpos()[2..],
        data.qvel(),
        data.cinert(),
        data.cvel(),
        data.qfrc_actuator(),
        data.cfrc_ext(),
    ] {
        obs[at..at + block.len()].copy_from_slice(block);
        at += block.len();
    }
}
