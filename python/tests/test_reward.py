"""compute_reward is the Rust GoalReward: on real episodes, on relabelled goals, single and batched."""

import gymnasium
import numpy as np

import marsnav
from marsnav import _native


def _episodes(env, n, seed):
    """Transitions of random episodes: achieved goal, desired goal, reward, info."""
    out = []
    env.reset(seed=seed)
    for _ in range(n):
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        out.append((obs["achieved_goal"], obs["desired_goal"], reward, info))
        if term or trunc:
            env.reset()
    return out


def test_compute_reward_matches_the_step_reward_and_relabelled_goals():
    env = gymnasium.make("marsnav/Grid-v0", terrain="paper-20x20")
    env.action_space.seed(0)
    steps = _episodes(env, 2000, 0)
    achieved = np.stack([s[0] for s in steps])
    desired = np.stack([s[1] for s in steps])
    infos = np.array([s[3] for s in steps], dtype=object)
    rewards = np.array([s[2] for s in steps], dtype=np.float32)
    ours = env.unwrapped.compute_reward(achieved, desired, infos)
    assert ours.shape == (len(steps),) and (ours == rewards).all()
    assert (rewards == -1).any()
    # Relabel every transition with a goal from later in the batch (the 'future' strategy) and with its
    # own achieved goal: the reward is the rule's, and the Rust function's.
    rng = np.random.default_rng(1)
    future = achieved[np.minimum(np.arange(len(steps)) + rng.integers(0, 20, len(steps)), len(steps) - 1)]
    collided = np.array([i["collision"] is not None for i in infos])
    for goals in (future, achieved):
        got = env.unwrapped.compute_reward(achieved, goals, infos)
        rule = np.where(collided, -1.0, np.where((achieved == goals).all(axis=1), 1.0, 0.0))
        assert (got == rule).all()
        assert (got == _native.sparse_rewards(achieved, goals, collided)).all()
    # With its own achieved goal every collision-free step is a success.
    assert (env.unwrapped.compute_reward(achieved, achieved, infos)[~collided] == 1).all()
    # A single transition gives a scalar; a (batch, k, 2) array keeps its leading shape.
    assert env.unwrapped.compute_reward(achieved[0], desired[0], infos[0]) == rewards[0]
    assert env.unwrapped.compute_reward(achieved.reshape(40, 50, 2), desired.reshape(40, 50, 2), infos).shape == (40, 50)


def test_the_continuous_reward_is_the_rust_one():
    env = gymnasium.make("marsnav/RoverContinuous-v0")
    env.action_space.seed(0)
    steps = _episodes(env, 600, 2)
    achieved = np.stack([s[0] for s in steps])
    desired = np.stack([s[1] for s in steps])
    infos = [s[3] for s in steps]
    rewards = np.array([s[2] for s in steps], dtype=np.float32)
    assert (env.unwrapped.compute_reward(achieved, desired, infos) == rewards).all()
    radius = env.unwrapped.core.goal_radius
    contact = np.array([i["contact"] is not None for i in infos])
    near = achieved + np.float32(0.5 * radius)
    got = env.unwrapped.compute_reward(achieved, near, infos)
    assert (got == np.where(contact, -1.0, 1.0)).all()
    far = achieved + np.float32(3 * radius)
    assert (env.unwrapped.compute_reward(achieved, far, infos) == np.where(contact, -1.0, 0.0)).all()


def test_mismatched_batches_raise_value_error():
    env = gymnasium.make("marsnav/Grid-v0")
    try:
        env.unwrapped.compute_reward(np.zeros((3, 2)), np.zeros((4, 2)), [{}] * 3)
    except ValueError as e:
        assert "(..., 2)" in str(e)
    else:
        raise AssertionError("no error")
    try:
        env.unwrapped.compute_reward(np.zeros((3, 2)), np.zeros((3, 2)), [{"collision": None}] * 2)
    except ValueError as e:
        assert "2 info dicts for 3 goals" in str(e)
    else:
        raise AssertionError("no error")
    assert marsnav.GridEnv is not None
