"""Env steps per second of vector environments, ours beside the peers, measured in one process and one run.

Rows: task x number of environments x worker threads. Columns: ``ppo_cim.make_vec`` (our env pool, stepped in Rust
with the GIL released), EnvPool's ``envpool.make`` (its C++ thread pool) and Gymnasium 0.29.1's ``SyncVectorEnv`` and
``AsyncVectorEnv`` over Gymnasium's own v4 task. Every environment gets uniform random actions drawn once per batch
from one seeded NumPy generator, so the cost of drawing them is the same for every column. A cell is the best of
``--repeats`` timed windows of ``--seconds`` each, after one warm-up window; the ratio columns divide our rate by the
peer's rate measured in the same run, which is what survives a change of machine.

Gymnasium's SyncVectorEnv always runs on one thread; AsyncVectorEnv runs one process per environment, whatever the
thread column says (it is listed on the rows with threads = all cores). EnvPool and ours use exactly ``threads``
workers.

Usage (after the Rust set-up and ``pip install ./crates/python`` in a venv with gymnasium 0.29.1, mujoco and
envpool)::

    python crates/python/benches/vector_envs.py --out docs/bench-vector-envs.csv

It prints a Markdown table; ``--out`` also writes the raw rates as CSV.
"""

import argparse
import csv
import importlib.metadata
import os
import platform
import sys
import time

import numpy as np


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def rate(step, num_envs, action_shape, seconds, repeats, seed):
    """Best steps/s over `repeats` windows of `seconds` (after one warm-up window)."""
    rng = np.random.default_rng(seed)
    shape = (num_envs,) + tuple(action_shape)
    best = 0.0
    for window in range(repeats + 1):
        steps = 0
        start = time.perf_counter()
        while True:
            step(rng.uniform(-1.0, 1.0, shape))
            steps += num_envs
            elapsed = time.perf_counter() - start
            if elapsed >= seconds:
                break
        if window > 0:
            best = max(best, steps / elapsed)
    return best


def ours(task, num_envs, threads):
    import ppo_cim  # noqa: F401  (registers the ids)

    env = ppo_cim.make_vec(f"ppo_cim/{task}", num_envs, seed=0, num_threads=threads)
    env.reset(seed=0)
    return env, env.single_action_space.shape, env.step, env.close


def envpool_env(task, num_envs, threads):
    import envpool

    env = envpool.make(task, env_type="gymnasium", num_envs=num_envs, num_threads=threads, seed=0)
    env.reset()

    def close():
        # EnvPool 1.2.5's gymnasium-style pool has no `closed` attribute, which gymnasium's VectorEnv.close reads;
        # its threads end with the object.
        pass

    return env, env.action_space.shape, env.step, close


def gym_vector(task, num_envs, asynchronous):
    import gymnasium as gym

    fns = [lambda: gym.make(task) for _ in range(num_envs)]
    env = gym.vector.AsyncVectorEnv(fns) if asynchronous else gym.vector.SyncVectorEnv(fns)
    env.reset(seed=0)
    return env, env.single_action_space.shape, env.step, env.close


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", default="Hopper-v4,Ant-v4,Humanoid-v4")
    parser.add_argument("--envs", default="8,32")
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip", default="", help="columns to leave out: ours,envpool,sync,async")
    parser.add_argument("--out", help="CSV of the raw rates")
    args = parser.parse_args()

    cores = os.cpu_count() or 1
    skip = set(filter(None, args.skip.split(",")))
    versions = {"python": platform.python_version(), "numpy": np.__version__}
    for name in ("gymnasium", "mujoco", "envpool", "ppo_cim"):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:  # a missing peer is reported, not fatal
            versions[name] = "missing"
    print(f"CPU: {cpu_model()}, {cores} cores; " + ", ".join(f"{k} {v}" for k, v in versions.items()))

    rows = []
    for task in args.tasks.split(","):
        for num_envs in map(int, args.envs.split(",")):
            for threads in sorted({1, cores}):
                row = {"task": task, "envs": num_envs, "threads": threads}
                makers = {
                    "ours": lambda: ours(task, num_envs, threads),
                    "envpool": lambda: envpool_env(task, num_envs, threads),
                }
                if threads == 1:
                    makers["sync"] = lambda: gym_vector(task, num_envs, False)
                else:
                    makers["async"] = lambda: gym_vector(task, num_envs, True)
                for column, make in makers.items():
                    if column in skip:
                        continue
                    env, action_shape, step, close = make()
                    try:
                        row[column] = rate(step, num_envs, action_shape, args.seconds, args.repeats, 0)
                    finally:
                        close()
                rows.append(row)
                print(row, file=sys.stderr, flush=True)

    def cell(value):
        return f"{value:,.0f}" if value is not None else "—"

    def ratio(a, b):
        return f"{a / b:.2f}" if a is not None and b else "—"

    print()
    print("| task | envs | threads | ours | EnvPool | Gymnasium Sync | Gymnasium Async | ours / EnvPool | ours / Gymnasium |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        gym_rate = r.get("sync") or r.get("async")
        print(
            f"| {r['task']} | {r['envs']} | {r['threads']} | {cell(r.get('ours'))} | {cell(r.get('envpool'))} | "
            f"{cell(r.get('sync'))} | {cell(r.get('async'))} | {ratio(r.get('ours'), r.get('envpool'))} | "
            f"{ratio(r.get('ours'), gym_rate)} |"
        )
    # Scaling: all cores over one thread, per task and number of environments, for ours and EnvPool.
    if cores > 1:
        print()
        print(f"| task | envs | ours, {cores} threads / 1 | EnvPool, {cores} threads / 1 | linear |")
        print("|---|---:|---:|---:|---:|")
        by_key = {(r["task"], r["envs"], r["threads"]): r for r in rows}
        for task in args.tasks.split(","):
            for num_envs in map(int, args.envs.split(",")):
                one, all_ = by_key.get((task, num_envs, 1)), by_key.get((task, num_envs, cores))
                if one and all_:
                    print(
                        f"| {task} | {num_envs} | {ratio(all_.get('ours'), one.get('ours'))} | "
                        f"{ratio(all_.get('envpool'), one.get('envpool'))} | {cores}.00 |"
                    )
    if args.out:
        with open(args.out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=["task", "envs", "threads", "ours", "envpool", "sync", "async"])
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
