//! Ant-v4 with `use_contact_forces=True`: a quadruped.
//!
//! - obs (111) = qpos[2..15] ‖ qvel (14) ‖ clip(cfrc_ext, −1, 1) (14 bodies × 6,
//!   world body included, per body [torque 3, force 3])
//! - reward = forward + 1.0 − 0.5·Σa² − 5e-4·Σ clip(cfrc_ext, −1, 1)², with
//!   forward = (xpos[torso].x_after − xpos[torso].x_before)/dt from the lagged
//!   body-frame position (not qpos[0])
//! - healthy: every qpos/qvel entry finite and 0.2 ≤ qpos[2] ≤ 1.0 (inclusive)
//! - reset: qpos += U(±0.1) (all 15, quaternion included, not renormalised),
//!   qvel += 0.1·N(0, 1) (Gaussian)
//! - info quirk kept from Gymnasium: `reward_ctrl` holds −contact_cost.
//!
//! Gymnasium's default, `use_contact_forces=False` ([`super::MujocoEnv::ant`]): obs (27) = qpos[2..15] ‖ qvel,
//! reward = forward + 1.0 − 0.5·Σa² (no contact cost), `reward_ctrl` = −ctrl_cost; the rest as above.

use super::{Data, Model, MujocoTask, Outcome, Sizes, XyMotion, sum_of_squares};
use crate::{EnvError, EnvRng, RewardTerms};

pub(crate) const SIZES: Sizes = Sizes {
    nq: 15,
    nv: 14,
    nu: 8,
    nbody: 14,
};
const CTRL_COST_WEIGHT: f64 = 0.5;
const CONTACT_COST_WEIGHT: f64 = 5e-4;
const HEALTHY_REWARD: f64 = 1.0;
const RESET_NOISE_SCALE: f64 = 0.1;

#[derive(Debug)]
pub(crate) struct Ant {
    torso: usize,
    use_contact_forces: bool,
    xy_before: [f64; 2],
}

impl Ant {
    /// Observations without contact forces (`use_contact_forces=False`): qpos[2..15] ‖ qvel.
    pub(crate) const OBS_DIM_WITHOUT_CONTACT_FORCES: usize = 27;

    pub(crate) fn new(model: &Model, use_contact_forces: bool) -> Result<Self, EnvError> {
        Ok(Ant {
            torso: model.body_id("torso")?,
            use_contact_forces,
            xy_before: [0.0; 2],
        })
    }

    fn torso_xy(&self, data: &Data) -> [f64; 2] {
        let xpos = data.xpos();
        [xpos[3 * self.torso], xpos[3 * self.torso + 1]]
    }
}

impl MujocoTask for Ant {
    fn reset_noise(&mut self, rng: &mut EnvRng, qpos: &mut [f64], qvel: &mut [f64]) {
        for v in qpos.iter_mut() {
            *v += rng.uniform(-RESET_NOISE_SCALE, RESET_NOISE_SCALE);
        }
        for v in qvel.iter_mut() {
            *v += RESET_NOISE_SCALE * rng.standard_normal();
        }
    }

    fn before_step(&mut self, data: &Data, _action: &[f64]) {
        self.xy_before = self.torso_xy(data);
    }

    fn after_step(&mut self, data: &Data, action: &[f64], dt: f64) -> Outcome {
        let motion = XyMotion::new(self.xy_before, self.torso_xy(data), dt);
        let forward_reward = motion.x_velocity;
        let (qpos, qvel) = (data.qpos(), data.qvel());
        let healthy =
            qpos.iter().chain(qvel).all(|v| v.is_finite()) && (0.2..=1.0).contains(&qpos[2]);
        let rewards = forward_reward + HEALTHY_REWARD;
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        // Without contact forces Gymnasium neither computes nor subtracts the contact cost, and leaves
        // `reward_ctrl` at −ctrl_cost.
        let (contact_cost, costs, reward_ctrl) = if self.use_contact_forces {
            let contact_cost = CONTACT_COST_WEIGHT
                * data
                    .cfrc_ext()
                    .iter()
                    .map(|f| f.clamp(-1.0, 1.0).powi(2))
                    .sum::<f64>();
            (contact_cost, ctrl_cost + contact_cost, -contact_cost)
        } else {
            (0.0, ctrl_cost, -ctrl_cost)
        };
        Outcome {
            reward: rewards - costs,
            terminated: !healthy,
            terms: RewardTerms {
                forward: forward_reward,
                healthy: HEALTHY_REWARD,
                ctrl_cost,
                contact_cost,
                other: 0.0,
            },
            extras: motion.extras(
                &[
                    ("reward_forward", forward_reward),
                    ("reward_ctrl", reward_ctrl),
                    ("reward_survive", HEALTHY_REWARD),
                ],
                forward_reward,
            ),
        }
    }

    fn write_obs(&self, data: &Data, obs: &mut [f64]) {
        obs[..13].copy_from_slice(&data.qpos()[2..15]);
        obs[13..27].copy_from_slice(data.qvel());
        if !self.use_contact_forces {
            return;
        }
        for (o, f) in obs[27..111].iter_mut().zip(data.cfrc_ext()) {
            *o = f.clamp(-1.0, 1.0);
        }
    }
}
