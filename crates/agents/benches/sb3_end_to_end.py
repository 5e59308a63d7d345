"""Training throughput end to end: our `modern` PPO-Clip against Stable-Baselines3's PPO, same hyperparameters, same
number of environments, same machine, in one run.

Ours: ``xtask train --profile modern --algo ppo-clip --set run.num_envs=N --threads T`` (the release binary of this
checkout, which must be built: ``cargo build --release -p xtask``), timed by the run's own ``run.json``
``wall_time_s`` (training only; the final evaluation is not counted). Stable-Baselines3: ``PPO("MlpPolicy", ...)``
on ``VecNormalize(SubprocVecEnv([gym.make(task)] * N))`` with the values of the `modern` profile
(crates/agents/src/profile.rs; docs/PROTOCOLS.md §3): n_steps 2048 per env, batch_size 64, 10 epochs, lr 3e-4
linearly annealed, gamma 0.99, GAE lambda 0.95, clip 0.2, ent_coef 0, vf_coef 0.5, max_grad_norm 0.5, 64-64 tanh
actor and critic with orthogonal initialisation, observation and reward normalisation clipped at 10, on the CPU
with torch limited to one thread per process. Timed by the wall clock around ``learn`` (which includes its rollout
collection and updates, as ours does).

The budget is a whole number of updates (N x 2048 steps each) so that both do the same work; the ratio is ours
over theirs. This measures speed only: whether the returns agree needs the full 1 M steps over several seeds.

Usage::

    python crates/agents/benches/sb3_end_to_end.py --task Hopper-v4 --envs 8 --updates 2 --threads 2
"""

import argparse
import json
import os
import platform
import shutil
import subprocess
import tempfile
import time


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def ours(xtask, task, envs, threads, steps, seed):
    out = tempfile.mkdtemp(prefix="e2e-ours-")
    try:
        subprocess.run(
            [
                xtask, "train", "--task", task, "--algo", "ppo-clip", "--profile", "modern", "--seed", str(seed),
                "--set", f"run.budget={steps}", "--set", f"run.num_envs={envs}", "--threads", str(threads),
                "--set", "eval.episodes=1", "--out", os.path.join(out, "run"), "--quiet",
            ],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        with open(os.path.join(out, "run", "run.json")) as f:
            info = json.load(f)
        return info["env_steps"] / info["wall_time_s"]
    finally:
        shutil.rmtree(out, ignore_errors=True)


def sb3(task, envs, steps, seed):
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import SubprocVecEnv, VecNormalize

    torch.set_num_threads(1)
    venv = VecNormalize(SubprocVecEnv([lambda: gym.make(task) for _ in range(envs)]), clip_obs=10.0, clip_reward=10.0)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=2048,
        batch_size=64,
        n_epochs=10,
        learning_rate=lambda progress: 3e-4 * progress,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.Tanh, ortho_init=True),
        device="cpu",
        seed=seed,
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    elapsed = time.perf_counter() - start
    venv.close()
    return model.num_timesteps / elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", default="Hopper-v4", help="Gymnasium id; ours is its lowercase name")
    parser.add_argument("--envs", type=int, default=8)
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--updates", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--xtask", default=os.path.join(os.path.dirname(__file__), "../../../target/release/xtask"))
    args = parser.parse_args()
    steps = args.updates * args.envs * 2048
    ours_task = args.task.split("-")[0].lower()

    import stable_baselines3
    import torch

    print(
        f"CPU: {cpu_model()}, {os.cpu_count()} cores; stable-baselines3 {stable_baselines3.__version__}, "
        f"torch {torch.__version__}; {steps} env steps ({args.updates} updates of {args.envs} x 2048)"
    )
    ours_rate = ours(args.xtask, ours_task, args.envs, args.threads, steps, args.seed)
    sb3_rate = sb3(args.task, args.envs, steps, args.seed)
    print("| task | envs | ours threads | ours steps/s | SB3 steps/s | ours / SB3 |")
    print("|---|---:|---:|---:|---:|---:|")
    print(
        f"| {args.task} | {args.envs} | {args.threads} | {ours_rate:,.0f} | {sb3_rate:,.0f} | "
        f"{ours_rate / sb3_rate:.1f} |"
    )


if __name__ == "__main__":
    main()
