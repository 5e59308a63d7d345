//! Hopper-v4: a planar one-legged hopper.
//!
//! - obs (11) = qpos[1..6] ‖ clip(qvel, −10, 10)
//! - reward = (x_after − x_before)/dt + 1.0 − 1e-3·Σa², x = qpos[0]; the
//!   healthy reward is paid on every step, the terminating one included
//! - healthy (all strict): every entry of qpos[2..6] ‖ qvel (raw) in (−100, 100),
//!   0.7 < qpos[1], −0.2 < qpos[2] < 0.2; terminated = not healthy after the step
//! - reset: qpos += U(±5e-3), qvel += U(±5e-3)

use super::planar::{Planar, PlanarBody};
use super::{Data, Sizes};

pub(crate) const SIZES: Sizes = Sizes {
    nq: 6,
    nv: 6,
    nu: 3,
    nbody: 5,
};

/// Hopper's part of the planar walkers' shared code ([`Planar`]).
#[derive(Debug)]
pub(crate) struct HopperBody;

pub(crate) type Hopper = Planar<HopperBody>;

impl PlanarBody for HopperBody {
    const RESET_NOISE_SCALE: f64 = 5e-3;

    fn is_healthy(data: &Data) -> bool {
        let (qpos, qvel) = (data.qpos(), data.qvel());
        let state_ok = qpos[2..]
            .iter()
            .chain(qvel)
            .all(|&v| -100.0 < v && v < 100.0);
        let z_ok = 0.7 < qpos[1] && qpos[1] < f64::INFINITY;
        let angle_ok = -0.2 < qpos[2] && qpos[2] < 0.2;
        state_ok && z_ok && angle_ok
    }
}
