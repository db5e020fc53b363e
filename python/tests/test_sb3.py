"""Stable-Baselines3's DQN with its HerReplayBuffer runs on marsnav/Grid-v0 unchanged."""

import os

import gymnasium
import numpy as np
import pytest

import marsnav  # noqa: F401  (registers the envs)

if not os.environ.get("MARSNAV_REQUIRE_ALL"):
    pytest.importorskip("stable_baselines3", reason="Stable-Baselines3 is installed by .ci/run")


def test_sb3_dqn_with_her_trains_on_the_grid():
    from stable_baselines3 import DQN, HerReplayBuffer

    env = gymnasium.make("marsnav/Grid-v0", obs="coords")
    model = DQN(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        learning_starts=200,
        buffer_size=20_000,
        batch_size=64,
        seed=0,
        device="cpu",
        verbose=0,
    )
    model.learn(total_timesteps=3000)
    assert model.num_timesteps >= 3000
    # The buffer relabelled through the env's compute_reward: its rewards are the rule's.
    buf = model.replay_buffer
    assert buf.size() > 0
    sample = buf.sample(256)
    rewards = sample.rewards.reshape(-1)
    assert set(np.unique(rewards)).issubset({-1.0, 0.0, 1.0})
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(int(action))
