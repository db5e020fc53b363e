"""Env steps per second through Python: marsnav's envs beside Gymnasium's FrozenLake 8x8, in one run.

    python python/bench/steps.py [--seconds 3]

Each row steps with uniformly random actions (drawn before timing), resetting ended episodes, for about
``--seconds`` of wall time, and prints a Markdown table with the machine it ran on. ``gymnasium.make``
rows include Gymnasium's default wrappers (order enforcing, the passive env checker, and FrozenLake's
time limit); ``unwrapped`` rows call the env itself.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium
import numpy as np

import marsnav


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores"


def single(env, seconds: float) -> float:
    """Steps per second of one env."""
    env.reset(seed=0)
    n = 1 << 14
    if isinstance(env.action_space, gymnasium.spaces.Discrete):
        actions = np.random.default_rng(0).integers(0, env.action_space.n, n).tolist()
    else:
        actions = list(np.random.default_rng(0).uniform(-1, 1, (n, 2)).astype(np.float32))
    steps, start = 0, time.perf_counter()
    while True:
        for a in actions[: 1 << 10] if steps == 0 else actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        steps += 1 << 10 if steps == 0 else n
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def vector(env, seconds: float) -> float:
    """Env steps per second of a vector env (num_envs per call)."""
    env.reset(seed=0)
    n = env.num_envs
    batches = np.random.default_rng(0).integers(0, 4, (256, n))
    calls, start = 0, time.perf_counter()
    while True:
        for a in batches:
            env.step(a)
        calls += len(batches)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls * n / elapsed


def sb3_vec(env, seconds: float) -> float:
    """Env steps per second of a Stable-Baselines3 VecEnv (step_async + step_wait, infos built)."""
    env.reset()
    n = env.num_envs
    batches = np.random.default_rng(0).integers(0, 4, (256, n))
    calls, start = 0, time.perf_counter()
    while True:
        for a in batches:
            env.step_async(a)
            env.step_wait()
        calls += len(batches)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls * n / elapsed


def sb3_rows(t: float) -> list:
    """SB3's DummyVecEnv of 64 Grid-v0 beside marsnav's adapter, when Stable-Baselines3 is installed."""
    try:
        from stable_baselines3.common.vec_env import DummyVecEnv

        import marsnav.sb3
    except ImportError:
        return []
    dummy = lambda: DummyVecEnv([lambda: gymnasium.make("marsnav/Grid-v0") for _ in range(64)])  # noqa: E731
    return [
        ("SB3 DummyVecEnv of 64 marsnav/Grid-v0", lambda: sb3_vec(dummy(), t)),
        ("marsnav.sb3.vec_env, 64 grid worlds (SB3 VecEnv)", lambda: sb3_vec(marsnav.sb3.vec_env(num_envs=64), t)),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="wall time per row")
    args = parser.parse_args()
    t = args.seconds
    rows = [
        ("FrozenLake-v1 8x8, gymnasium.make", lambda: single(gymnasium.make("FrozenLake-v1", map_name="8x8"), t)),
        ("FrozenLake-v1 8x8, unwrapped", lambda: single(gymnasium.make("FrozenLake-v1", map_name="8x8").unwrapped, t)),
        ("marsnav/Grid-v0 paper-10x10, gymnasium.make", lambda: single(gymnasium.make("marsnav/Grid-v0"), t)),
        ("marsnav/Grid-v0 paper-10x10, unwrapped", lambda: single(gymnasium.make("marsnav/Grid-v0").unwrapped, t)),
        (
            "marsnav/Grid-v0 gusev 30x30, local, unwrapped",
            lambda: single(gymnasium.make("marsnav/Grid-v0", obs="local", terrain="gen:gusev:30x30:0").unwrapped, t),
        ),
        ("marsnav/Physics-v0 paper-10x10, unwrapped", lambda: single(gymnasium.make("marsnav/Physics-v0").unwrapped, t)),
        (
            "marsnav/RoverContinuous-v0 paper-10x10, unwrapped",
            lambda: single(gymnasium.make("marsnav/RoverContinuous-v0").unwrapped, t),
        ),
        ("marsnav.vector 64 grid envs, one-hot", lambda: vector(marsnav.vector("paper-10x10", 64), t)),
        ("marsnav.vector 64 grid envs, coords", lambda: vector(marsnav.vector("paper-10x10", 64, obs="coords"), t)),
        (
            "gymnasium.make_vec marsnav/Grid-v0, 64 envs",
            lambda: vector(
                gymnasium.make_vec("marsnav/Grid-v0", num_envs=64, vectorization_mode="vector_entry_point"), t
            ),
        ),
    ] + sb3_rows(t)
    print(f"marsnav {marsnav.__version__}, gymnasium {gymnasium.__version__}, Python {platform.python_version()}")
    print(f"machine: {machine()}\n")
    print("| env | env steps/s |")
    print("|---|---:|")
    for name, run in rows:
        print(f"| {name} | {run():,.0f} |", flush=True)


if __name__ == "__main__":
    main()
