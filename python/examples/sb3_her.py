"""Stable-Baselines3's DQN with Hindsight Experience Replay on marsnav/Grid-v0, then a greedy evaluation on
every reachable goal.

    python python/examples/sb3_her.py [--terrain paper-10x10] [--obs coords] [--steps 50000] [--seed 0]

The environment's compute_reward (the Rust GoalReward) is what SB3's HerReplayBuffer relabels with.
"""

import argparse
import time

import gymnasium
from stable_baselines3 import DQN, HerReplayBuffer

import marsnav


def evaluate(model, terrain: str, obs: str) -> dict:
    """Greedy success over every reachable goal, as `marsnav eval` counts it."""
    env = gymnasium.make("marsnav/Grid-v0", terrain=terrain, obs=obs)
    outcomes = []
    for goal in marsnav.eval_goals(terrain):
        obs, _ = env.reset(options={"goal": goal})
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(int(action))
            if terminated or truncated:
                outcomes.append(info["outcome"])
                break
    n = len(outcomes)
    return {o: outcomes.count(o) / n for o in ("success", "collision", "timeout")} | {"goals": n}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrain", default="paper-10x10")
    parser.add_argument("--obs", default="coords", help="coords, one-hot or local")
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env = gymnasium.make("marsnav/Grid-v0", terrain=args.terrain, obs=args.obs, seed=args.seed)
    model = DQN(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        learning_starts=1000,
        exploration_fraction=0.3,
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    wall = time.perf_counter() - start
    result = evaluate(model, args.terrain, args.obs)
    print(f"SB3 DQN + HER on {args.terrain} ({args.obs}), {args.steps} env steps in {wall:.0f} s ({args.steps / wall:.0f} steps/s)")
    print(f"greedy over {result['goals']} goals: success {100 * result['success']:.1f} %, "
          f"collision {100 * result['collision']:.1f} %, timeout {100 * result['timeout']:.1f} %")


if __name__ == "__main__":
    main()
