#!/usr/bin/env python3
"""Prove that the project's MJCF models in assets/ are physics-identical to Gymnasium's.

Three checks per model, each bit-exact (no tolerance: every float is compared by
its IEEE-754 bytes, so even a one-ulp change or a NaN payload counts):

1. Compiled model: both XML files are compiled with ``mujoco.MjModel.from_xml_path``
   and every public attribute of ``MjModel`` is compared -- all numpy arrays
   (``body_mass``, ``geom_size``, ``jnt_range``, ``dof_armature``, ...), all integer
   sizes (``nq``, ``nv``, ...), the ``names`` and ``text_data`` byte buffers, and every
   field of the nested structs ``opt`` (MjOption), ``stat`` (MjStatistic) and ``vis``
   (MjVisual and its sub-structs).
2. Rollout: 100 env steps with the same seeded actions (uniform in 1.5x the
   ctrlrange, so MuJoCo's ctrl clamping is exercised) on both compiled models, with
   the call sequence of Gymnasium's MujocoEnv; qpos, qvel, qacc, xpos, cfrc_ext and
   ncon must agree after every step.
3. Golden replay: every tests/golden/<task>-seed<S>.json written by generate.py
   (from Gymnasium's own model) is replayed on OUR model with a minimal
   reimplementation of the call sequence of docs/GYMNASIUM-V4.md §1.2-1.3
   (mj_resetData; write qpos/qvel; mj_forward; then per step ctrl = a,
   mj_step x frame_skip, mj_rnePostConstraint); qpos after the reset and qpos/qvel/ncon
   after every step must equal the recorded ones bit for bit.

Usage:  python check_models.py [--reference DIR] [--assets DIR] [--golden DIR]
The reference directory defaults to the assets folder of the installed gymnasium
package (0.29.1, see requirements.txt). Exit status 0 means zero differences.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import struct
import sys

import mujoco
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

# task name -> frame_skip of its Gymnasium v4 env (docs/GYMNASIUM-V4.md §2).
FRAME_SKIP = {
    "swimmer": 4,
    "reacher": 2,
    "hopper": 4,
    "walker2d": 4,
    "ant": 5,
    "humanoid": 5,
    "halfcheetah": 5,
    "invertedpendulum": 2,
    "inverteddoublependulum": 5,
    "pusher": 5,
    "humanoidstandup": 5,
}

# The project names each model after its task; Gymnasium's file names differ for three.
REFERENCE_FILE = {
    "halfcheetah": "half_cheetah.xml",
    "invertedpendulum": "inverted_pendulum.xml",
    "inverteddoublependulum": "inverted_double_pendulum.xml",
}

# Fields whose difference would be purely visual (rendering only). The brief allows
# differences there; our models keep the visual elements, so none is expected and
# any difference found is still printed.
VISUAL_PREFIXES = (
    "geom_rgba",
    "site_rgba",
    "tendon_rgba",
    "skin_rgba",
    "geom_matid",
    "site_matid",
    "tendon_matid",
    "mat_",
    "tex_",
    "ntex",
    "nmat",
    "light_",
    "nlight",
    "cam_",
    "ncam",
    "vis.",
)

ROLLOUT_STEPS = 100
ROLLOUT_SEED = 20240613
ROLLOUT_SCALE = 1.5


def float_bytes(x: float) -> bytes:
    return struct.pack("<d", float(x))


def flatten_struct(obj, prefix: str, out: dict) -> None:
    """Record every public non-callable field of a MuJoCo struct, recursing into sub-structs."""
    for name in dir(obj):
        if name.startswith("_"):
            continue
        value = getattr(obj, name)
        if callable(value) or isinstance(value, type):
            continue
        key = f"{prefix}{name}"
        if isinstance(value, np.ndarray):
            out[key] = value.copy()
        elif isinstance(value, (bytes, str)):
            out[key] = value
        elif isinstance(value, (bool, int, float, np.integer, np.floating)):
            out[key] = value
        else:
            flatten_struct(value, key + ".", out)


def model_fields(model: mujoco.MjModel) -> dict:
    fields: dict = {}
    flatten_struct(model, "", fields)
    return fields


def same_value(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)):
            return False
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (float, np.floating)) or isinstance(b, (float, np.floating)):
        return float_bytes(a) == float_bytes(b)
    return type(a) is type(b) and a == b


def describe_difference(a, b) -> str:
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        if a.shape != b.shape or a.dtype != b.dtype:
            return f"shape/dtype {a.shape}/{a.dtype} vs {b.shape}/{b.dtype}"
        if a.dtype.kind in "fiu":
            diff = np.abs(a.astype(np.float64) - b.astype(np.float64))
            idx = np.unravel_index(int(np.nanargmax(diff)), a.shape) if diff.size else ()
            return f"max |diff| {float(np.nanmax(diff)):.3e} at {idx}: {a[idx]!r} vs {b[idx]!r}"
    return f"{a!r:.80} vs {b!r:.80}"


def compare_models(ref: mujoco.MjModel, ours: mujoco.MjModel) -> tuple[int, list, list]:
    """Returns (fields compared, physics differences, visual differences)."""
    ref_fields = model_fields(ref)
    our_fields = model_fields(ours)
    physics, visual = [], []
    for key in sorted(set(ref_fields) | set(our_fields)):
        if key not in ref_fields or key not in our_fields:
            physics.append((key, "field present in only one model"))
            continue
        if not same_value(ref_fields[key], our_fields[key]):
            entry = (key, describe_difference(ref_fields[key], our_fields[key]))
            (visual if key.startswith(VISUAL_PREFIXES) else physics).append(entry)
    return len(ref_fields), physics, visual


def step_env(model, data, ctrl, frame_skip: int) -> None:
    """One Gymnasium v4 env step: ctrl = a; mj_step x frame_skip; mj_rnePostConstraint."""
    data.ctrl[:] = ctrl
    for _ in range(frame_skip):
        mujoco.mj_step(model, data)
    mujoco.mj_rnePostConstraint(model, data)


def reset_to(model, data, qpos, qvel) -> None:
    """Gymnasium's reset path: mj_resetData, write the state, mj_forward."""
    mujoco.mj_resetData(model, data)
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    mujoco.mj_forward(model, data)


def rollout_compare(ref, ours, frame_skip: int) -> str | None:
    """Steps both models with the same actions; returns the first mismatch or None."""
    rng = np.random.Generator(np.random.PCG64(ROLLOUT_SEED))
    low, high = ref.actuator_ctrlrange[:, 0], ref.actuator_ctrlrange[:, 1]
    actions = rng.uniform(ROLLOUT_SCALE * low, ROLLOUT_SCALE * high, size=(ROLLOUT_STEPS, ref.nu))
    d_ref, d_ours = mujoco.MjData(ref), mujoco.MjData(ours)
    reset_to(ref, d_ref, ref.qpos0, np.zeros(ref.nv))
    reset_to(ours, d_ours, ours.qpos0, np.zeros(ours.nv))
    for t, action in enumerate(actions):
        step_env(ref, d_ref, action, frame_skip)
        step_env(ours, d_ours, action, frame_skip)
        for field in ("qpos", "qvel", "qacc", "xpos", "cfrc_ext"):
            a, b = getattr(d_ref, field), getattr(d_ours, field)
            if a.tobytes() != b.tobytes():
                return f"step {t}: {field} {describe_difference(a, b)}"
        if d_ref.ncon != d_ours.ncon:
            return f"step {t}: ncon {d_ref.ncon} vs {d_ours.ncon}"
    return None


def exact_array(values) -> np.ndarray:
    # JSON floats were written with repr(), which round-trips float64 exactly.
    return np.asarray(values, dtype=np.float64)


def replay_golden(ours, path: str) -> tuple[str | None, int]:
    """Replays one golden file on our model; returns (first mismatch or None, steps)."""
    with open(path, encoding="utf-8") as f:
        golden = json.load(f)
    data = mujoco.MjData(ours)
    reset_to(ours, data, exact_array(golden["qpos"]), exact_array(golden["qvel"]))
    # set_state's mj_forward normalises free-joint quaternions inside qpos.
    if data.qpos.tobytes() != exact_array(golden["qpos_after_reset"]).tobytes():
        return f"after reset: qpos {describe_difference(data.qpos.copy(), exact_array(golden['qpos_after_reset']))}", 0
    frame_skip = int(golden["frame_skip"])
    for t, (action, step) in enumerate(zip(golden["actions"], golden["steps"])):
        step_env(ours, data, exact_array(action), frame_skip)
        for field in ("qpos", "qvel"):
            expected = exact_array(step[field])
            if data.__getattribute__(field).tobytes() != expected.tobytes():
                return (
                    f"step {t}: {field} {describe_difference(getattr(data, field).copy(), expected)}",
                    t,
                )
        if data.ncon != step["ncon"]:
            return f"step {t}: ncon {data.ncon} vs {step['ncon']}", t
    return None, len(golden["steps"])


def default_reference_dir() -> str:
    import gymnasium

    return os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reference", default=None, help="folder with Gymnasium's XML files")
    parser.add_argument("--assets", default=os.path.join(REPO, "assets"))
    parser.add_argument("--golden", default=HERE)
    parser.add_argument("tasks", nargs="*", default=list(FRAME_SKIP))
    args = parser.parse_args()
    reference = args.reference or default_reference_dir()

    failures = 0
    for task in args.tasks:
        ref_path = os.path.join(reference, REFERENCE_FILE.get(task, f"{task}.xml"))
        our_path = os.path.join(args.assets, f"{task}.xml")
        with open(ref_path, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()[:16]
        ref = mujoco.MjModel.from_xml_path(ref_path)
        ours = mujoco.MjModel.from_xml_path(our_path)

        n_fields, physics, visual = compare_models(ref, ours)
        print(f"[{task}] reference sha256 {digest}; {n_fields} MjModel fields compared: "
              f"{len(physics)} physics differences, {len(visual)} visual-only differences")
        for key, what in physics:
            print(f"    PHYSICS  {key}: {what}")
        for key, what in visual:
            print(f"    visual   {key}: {what}")
        failures += len(physics)

        mismatch = rollout_compare(ref, ours, FRAME_SKIP[task])
        print(f"[{task}] {ROLLOUT_STEPS}-step rollout, actions U(±{ROLLOUT_SCALE}·ctrlrange): "
              + ("bit-identical" if mismatch is None else f"MISMATCH {mismatch}"))
        failures += mismatch is not None

        goldens = sorted(
            name for name in os.listdir(args.golden)
            if name.startswith(f"{task}-seed") and name.endswith(".json")
        )
        if not goldens:
            print(f"[{task}] no golden files found in {args.golden}")
        for name in goldens:
            mismatch, steps = replay_golden(ours, os.path.join(args.golden, name))
            print(f"[{task}] golden replay {name}: "
                  + (f"reset + {steps} steps, qpos/qvel/ncon bit-identical" if mismatch is None
                     else f"MISMATCH {mismatch}"))
            failures += mismatch is not None

    print("OK: zero physics differences" if failures == 0 else f"FAILED: {failures} problems")
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
