"""The three environments keep Gymnasium's contract, and bad arguments raise ValueError."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import marsnav

ENVS = [
    ("marsnav/Grid-v0", {}),
    ("marsnav/Grid-v0", {"obs": "coords", "terrain": "paper-20x30"}),
    ("marsnav/Grid-v0", {"obs": "local", "terrain": "gen:gusev:30x30:5"}),
    ("marsnav/Grid-v0", {"obs": "local", "terrain": "gen:gusev:30x30:5", "sensing": {"scales": 2, "trace": True}}),
    ("marsnav/Physics-v0", {}),
    ("marsnav/Physics-v0", {"obs": "local", "terrain": "gen:gusev:30x30:5"}),
    ("marsnav/RoverContinuous-v0", {}),
]


@pytest.mark.parametrize("env_id,kwargs", ENVS)
def test_check_env_passes(env_id, kwargs):
    env = gymnasium.make(env_id, render_mode="rgb_array", **kwargs)
    check_env(env.unwrapped)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3


def test_registered_on_import():
    for env_id in ["marsnav/Grid-v0", "marsnav/Physics-v0", "marsnav/RoverContinuous-v0"]:
        assert env_id in gymnasium.registry


def test_a_collision_terminates_and_the_step_limit_truncates():
    env = gymnasium.make("marsnav/Grid-v0")
    # The start of the 10x10 map is its south-west corner: moving down leaves the map.
    env.reset(seed=0, options={"goal": (9, 9)})
    _, reward, terminated, truncated, info = env.step(1)
    assert (reward, terminated, truncated, info["collision"]) == (-1.0, True, False, "border")
    # Right and back left between two free cells until the time limit: truncated, not terminated.
    env.reset(seed=0, options={"goal": (9, 9)})
    limit = env.unwrapped.core.step_limit
    for t in range(limit):
        _, reward, terminated, truncated, info = env.step(3 if t % 2 == 0 else 2)
        assert not terminated
        assert truncated == (t == limit - 1)
    assert info["outcome"] == "timeout" and reward == 0.0
    with pytest.raises(ValueError, match="call reset"):
        env.step(0)


def test_reaching_the_goal_terminates_with_plus_one():
    env = gymnasium.make("marsnav/Grid-v0")
    obs, _ = env.reset(options={"goal": (1, 0)})
    assert list(obs["desired_goal"]) == [1.0, 0.0] and list(obs["achieved_goal"]) == [0.0, 0.0]
    obs, reward, terminated, truncated, info = env.step(3)
    assert (reward, terminated, truncated, info["is_success"]) == (1.0, True, False, True)
    assert list(obs["achieved_goal"]) == [1.0, 0.0]


def test_the_same_seed_gives_the_same_episode():
    a, b = gymnasium.make("marsnav/Physics-v0"), gymnasium.make("marsnav/Physics-v0")
    actions = np.random.default_rng(0).integers(0, 4, 40)

    def run(env):
        obs, _ = env.reset(seed=11)
        out = [obs["desired_goal"].tolist()]
        for action in actions:
            obs, r, term, trunc, info = env.step(int(action))
            out.append((obs["achieved_goal"].tolist(), r, info["pose"]))
            if term or trunc:
                obs, _ = env.reset()
                out.append(obs["desired_goal"].tolist())
        return out

    assert run(a) == run(b)


def test_the_local_observation_is_the_sensed_window():
    env = gymnasium.make("marsnav/Grid-v0", obs="local", terrain="gen:gusev:30x30:5", sensing={"window": 2})
    obs, _ = env.reset(seed=0)
    window = obs["observation"]
    assert window.shape == (2 * 25,)
    blocked, unknown = window[:25], window[25:]
    assert blocked[12] == 0 and unknown[12] == 0  # the rover's own cell is known free
    belief = env.unwrapped.core.belief()
    assert belief is not None and (belief == 2).any()


def test_the_trace_and_the_coarse_rings_follow_the_window():
    env = gymnasium.make("marsnav/Grid-v0", obs="local", terrain="gen:gusev:30x30:5",
                         sensing={"window": 2, "scales": 2, "trace": True})
    obs, _ = env.reset(seed=0)
    window = obs["observation"]
    # Blocked, unknown and visits per window cell, then two rings of 25 blocks with three fractions each.
    assert window.shape == (3 * 25 + 2 * 3 * 25,)
    visits = window[50:75]
    assert visits[12] == pytest.approx(1 / 3) and visits.sum() == pytest.approx(1 / 3)  # the start, once
    rings = window[75:]
    assert ((rings >= 0) & (rings <= 1)).all()
    with pytest.raises(ValueError, match="sensing.scales must be between 0 and 3"):
        gymnasium.make("marsnav/Grid-v0", obs="local", sensing={"scales": 4})


def test_the_continuous_world_drives_and_collides():
    env = gymnasium.make("marsnav/RoverContinuous-v0")
    obs, _ = env.reset(seed=0)
    assert obs["observation"].shape == (6 + env.unwrapped.core.rays,)
    start = obs["achieved_goal"].copy()
    for _ in range(10):
        obs, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0], np.float32))
    assert np.linalg.norm(obs["achieved_goal"] - start) > 0.5
    # Reverse out of the south-west corner: the boundary is a contact, -1.
    env.reset(seed=0)
    for _ in range(400):
        obs, reward, terminated, truncated, info = env.step(np.array([-1.0, 0.0], np.float32))
        if terminated or truncated:
            break
    assert terminated and reward == -1.0 and info["contact"] == "boundary"


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"terrain": "no-such-map"}, "no-such-map"),
        ({"obs": "pixels"}, "pixels"),
        ({"terrain": "gen:gusev:30x30:0-5"}, "pool"),
        ({"sensing": {"window": 0}}, "sensing.window"),
        ({"sensing": {"colour": 1}}, "colour"),
        ({"physics": {"drive": {"max_speed": -1.0}}}, "max_speed"),
    ],
)
def test_bad_arguments_raise_value_error_with_the_rust_message(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gymnasium.make("marsnav/Grid-v0", **kwargs)


def test_only_rgb_array_renders():
    for cls in (marsnav.GridEnv, marsnav.PhysicsEnv, marsnav.RoverContinuousEnv):
        with pytest.raises(ValueError, match="render_mode"):
            cls(render_mode="human")
    assert marsnav.GridEnv().render() is None


def test_bad_actions_raise_value_error():
    env = gymnasium.make("marsnav/Grid-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer from 0 to 3, got 7"):
        env.unwrapped.step(7)
    cont = gymnasium.make("marsnav/RoverContinuous-v0")
    cont.reset(seed=0)
    with pytest.raises(ValueError):
        cont.unwrapped.core.step(np.array([1.0, 2.0, 3.0], np.float32))
    with pytest.raises(ValueError, match="not finite"):
        cont.unwrapped.core.step(np.array([np.nan, 0.0], np.float32))
    with pytest.raises(ValueError, match="goal"):
        env.reset(options={"goal": (0, 0)})  # the start is not a goal
