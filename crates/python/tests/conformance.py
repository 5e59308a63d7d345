"""Stepping a ppo_cim task and Gymnasium 0.29.1's own v4 task from the same states (shared by the tests)."""

import gymnasium
import numpy as np

import ppo_cim  # noqa: F401  (registers the ids)


def segments(gym_id, total_steps, segment_steps, seed=0, dtype=np.float64, **kwargs):
    """Yields, per step, (ours, theirs) as (obs, reward, terminated, truncated, info) tuples, plus the start
    observations of each segment as a step with reward None.

    Each segment starts both envs from one state of Gymnasium's own trajectory through the same path: ``reset``
    (which runs ``mj_resetData``), then ``set_state(qpos, qvel)``; both then take the same uniformly random actions.
    """
    theirs = gymnasium.make(gym_id, **kwargs)
    ours = gymnasium.make(f"ppo_cim/{gym_id}", **kwargs)
    rng = np.random.default_rng(seed)
    theirs.reset(seed=seed)
    ours.reset(seed=seed)
    space = theirs.action_space
    done = 0
    while done < total_steps:
        qpos, qvel = theirs.unwrapped.data.qpos.copy(), theirs.unwrapped.data.qvel.copy()
        theirs.reset()
        ours.reset()
        theirs.unwrapped.set_state(qpos, qvel)
        ours.unwrapped.set_state(qpos, qvel)
        yield (ours.unwrapped._native.get_state(), None), (theirs.unwrapped._get_obs(), None)
        for _ in range(segment_steps):
            action = rng.uniform(space.low, space.high).astype(dtype)
            a = ours.step(action)
            b = theirs.step(action)
            done += 1
            yield a, b
            if b[2] or b[3] or a[2] or a[3]:
                theirs.reset()
                break
