#!/usr/bin/env python3
"""Write the golden traces tests/golden/<task>-seed<S>.json from Gymnasium's own v4 tasks.

Contract: the file format of tests/golden/README.md.
Pinned stack: requirements.txt (gymnasium 0.29.1, mujoco 2.3.1.post1, numpy 1.26.4);
the script refuses to run on any other versions, because the traces are only golden
for that stack.

Per task and seed S in (0, 7):
  * env = gym.make(<id>, **kwargs).unwrapped -- Gymnasium's own model and code, without
    the TimeLimit/OrderEnforcing/PassiveEnvChecker wrappers, so stepping goes on after
    termination and every file has the full step count;
  * env.reset(seed=S); "qpos"/"qvel" are the state that reset_model passed to set_state
    (init + noise), "qpos_after_reset" is data.qpos after reset's mj_forward (which
    normalises free-joint quaternions in place, so it differs for Ant and Humanoid);
  * actions: float32, drawn up front from numpy's PCG64 generator seeded with
    SeedSequence([S, ACTION_STREAM]) as uniform(scale*low, scale*high) over the action
    space bounds, then cast to float32. scale = 1.0 for seed 0 (inside the bounds) and
    1.5 for seed 7 (a third of the entries beyond the bounds, so MuJoCo's ctrl clamping
    and the control costs on the UNclipped action are exercised);
  * each step records obs, reward, terminated, the numeric info entries, qpos, qvel and
    data.ncon.

Numbers are written with Python's float repr (shortest string that round-trips the
float64 exactly). Running the script twice gives byte-identical files.
"""

from __future__ import annotations

import json
import math
import os
import sys

import gymnasium
import mujoco
import numpy as np

PINNED = {"gymnasium": "0.29.1", "mujoco": "2.3.1", "numpy": "1.26.4"}
HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = "tests/golden/generate.py"

# Second word of every action seed sequence; an arbitrary constant that keeps the
# action stream independent of the env's own reset noise stream (which is seeded by S).
ACTION_STREAM = 0x60D
SEEDS = (0, 7)
# Action range scale per seed: 1.0 stays inside the bounds, 1.5 pushes beyond them.
ACTION_SCALE = {0: 1.0, 7: 1.5}

# task -> (gym id, constructor kwargs, steps). 80 steps for all but Pusher: contacts
# appear within the first steps for hopper, walker2d, ant, humanoid, halfcheetah and
# humanoidstandup, and the files stay small (the 376-dim observations of Humanoid and
# HumanoidStandup make theirs the largest). Pusher's trace is its whole 100-step episode
# (its registered max_episode_steps).
TASKS = {
    "swimmer": ("Swimmer-v4", {}, 80),
    "reacher": ("Reacher-v4", {}, 80),
    "hopper": ("Hopper-v4", {}, 80),
    "walker2d": ("Walker2d-v4", {}, 80),
    "ant": ("Ant-v4", {"use_contact_forces": True}, 80),
    "humanoid": ("Humanoid-v4", {}, 80),
    "halfcheetah": ("HalfCheetah-v4", {}, 80),
    "invertedpendulum": ("InvertedPendulum-v4", {}, 80),
    "inverteddoublependulum": ("InvertedDoublePendulum-v4", {}, 80),
    "pusher": ("Pusher-v4", {}, 100),
    "humanoidstandup": ("HumanoidStandup-v4", {}, 80),
}


def check_versions() -> None:
    found = {"gymnasium": gymnasium.__version__, "mujoco": mujoco.__version__, "numpy": np.__version__}
    if found != PINNED:
        sys.exit(f"generate.py needs {PINNED} (requirements.txt), found {found}")


def finite_list(values, what: str) -> list[float]:
    out = [float(v) for v in np.asarray(values, dtype=np.float64).ravel()]
    for i, v in enumerate(out):
        if not math.isfinite(v):
            raise ValueError(f"non-finite value {v} in {what} at index {i}")
    return out


def finite_scalar(value, what: str) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"non-finite value {v} in {what}")
    return v


def draw_actions(env, seed: int, n_steps: int) -> np.ndarray:
    space = env.action_space
    low = space.low.astype(np.float64)
    high = space.high.astype(np.float64)
    scale = ACTION_SCALE[seed]
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, ACTION_STREAM])))
    actions = rng.uniform(scale * low, scale * high, size=(n_steps, low.size)).astype(np.float32)
    assert actions.dtype == space.dtype == np.float32
    return actions


def trace(task: str, seed: int) -> dict:
    gym_id, kwargs, n_steps = TASKS[task]
    env = gymnasium.make(gym_id, **kwargs).unwrapped
    # Record the state reset_model hands to set_state. That, not data.qpos after reset,
    # is what a replay must write: mj_forward normalises free-joint quaternions inside
    # data.qpos, and Gymnasium's reset noise leaves them unnormalised (Ant, Humanoid),
    # so normalising the already-normalised qpos again can move it by an ulp.
    written = []
    set_state = env.set_state

    def recording_set_state(qpos, qvel):
        written.append((np.array(qpos, dtype=np.float64), np.array(qvel, dtype=np.float64)))
        set_state(qpos, qvel)

    env.set_state = recording_set_state
    reset_obs, _ = env.reset(seed=seed)
    env.set_state = set_state
    assert len(written) == 1, f"{task}: reset called set_state {len(written)} times"
    assert reset_obs.dtype == np.float64, f"{task}: observation dtype {reset_obs.dtype}"
    assert np.array_equal(written[0][1], env.data.qvel), f"{task}: qvel changed at reset"
    record = {
        "task": task,
        "gym_id": gym_id,
        "generator": {
            "gymnasium": gymnasium.__version__,
            "mujoco": mujoco.__version__,
            "script": SCRIPT,
            "numpy": np.__version__,
            "actions": (
                f"float32(uniform({ACTION_SCALE[seed]}*low, {ACTION_SCALE[seed]}*high)), "
                f"numpy PCG64(SeedSequence([{seed}, {ACTION_STREAM}]))"
            ),
        },
        "seed": seed,
        "frame_skip": int(env.frame_skip),
        "qpos": finite_list(written[0][0], "qpos written at reset"),
        "qvel": finite_list(written[0][1], "qvel written at reset"),
        "qpos_after_reset": finite_list(env.data.qpos, "data.qpos after reset"),
        "reset_obs": finite_list(reset_obs, "reset obs"),
    }
    actions = draw_actions(env, seed, n_steps)
    record["actions"] = [finite_list(a, f"action {t}") for t, a in enumerate(actions)]
    steps = []
    for t, action in enumerate(actions):
        obs, reward, terminated, truncated, info = env.step(action)
        assert truncated is False, f"{task} step {t}: the unwrapped env never truncates"
        steps.append({
            "obs": finite_list(obs, f"obs of step {t}"),
            "reward": finite_scalar(reward, f"reward of step {t}"),
            "terminated": bool(terminated),
            "info": {
                key: finite_scalar(value, f"info[{key}] of step {t}")
                for key, value in info.items()
                if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
            },
            "qpos": finite_list(env.data.qpos, f"qpos of step {t}"),
            "qvel": finite_list(env.data.qvel, f"qvel of step {t}"),
            "ncon": int(env.data.ncon),
        })
    record["steps"] = steps
    env.close()
    return record


def dumps(record: dict) -> str:
    """JSON with one top-level key per line and one action / step per line (diffable)."""
    compact = {"separators": (",", ":"), "allow_nan": False}
    lines = ["{"]
    keys = list(record)
    for i, key in enumerate(keys):
        comma = "," if i + 1 < len(keys) else ""
        value = record[key]
        if key in ("actions", "steps"):
            items = [json.dumps(item, **compact) for item in value]
            body = ",\n".join("    " + item for item in items)
            lines.append(f'  "{key}": [\n{body}\n  ]{comma}')
        else:
            lines.append(f'  "{key}": {json.dumps(value, **compact)}{comma}')
    lines.append("}")
    return "\n".join(lines) + "\n"


def main() -> None:
    check_versions()
    total = 0
    print("| file | steps | steps with ncon > 0 | max ncon | first terminated step | "
          "actions outside bounds | bytes |")
    print("|---|---|---|---|---|---|---|")
    for task in TASKS:
        for seed in SEEDS:
            record = trace(task, seed)
            text = dumps(record)
            name = f"{task}-seed{seed}.json"
            with open(os.path.join(HERE, name), "w", encoding="utf-8") as f:
                f.write(text)
            total += len(text)
            steps = record["steps"]
            ncons = [s["ncon"] for s in steps]
            terminated = next((t for t, s in enumerate(steps) if s["terminated"]), None)
            env = gymnasium.make(TASKS[task][0], **TASKS[task][1]).unwrapped
            low, high = env.action_space.low, env.action_space.high
            env.close()
            acts = np.asarray(record["actions"])
            outside = int(np.sum((acts < low) | (acts > high)))
            print(f"| {name} | {len(steps)} | {sum(n > 0 for n in ncons)} | {max(ncons)} | "
                  f"{'-' if terminated is None else terminated} | {outside} of {acts.size} | {len(text)} |")
    print(f"total bytes: {total}")


if __name__ == "__main__":
    main()
