"""What a Gymnasium and Stable-Baselines3 user relies on: arguments checked as given (a wrong type a
TypeError, a wrong value a ValueError, each naming the argument), the continuous env's goals in metres,
the vector env's info as the single env's, envs and policies that pickle, and SB3 on the vector env."""

import copy
import os
import pickle
import re

import gymnasium
import numpy as np
import pytest

import marsnav

REQUIRE = bool(os.environ.get("MARSNAV_REQUIRE_ALL"))


@pytest.mark.parametrize(
    "call,error,message",
    [
        (lambda e: e.step(2.7), TypeError, re.escape("action must be an integer, got 2.7 (float)")),
        (lambda e: e.step("3"), TypeError, re.escape("action must be an integer, got '3' (str)")),
        (lambda e: e.step(True), TypeError, re.escape("action must be an integer, got True (bool)")),
        (lambda e: e.step(-1), ValueError, "action must be an integer from 0 to 3, got -1"),
        (lambda e: e.reset(options={"goal": "12"}), TypeError, r"options\['goal'\] must be a pair of integers"),
        (lambda e: e.reset(options={"goal": (-1, 2)}), ValueError, r"options\['goal'\] \(-1, 2\) is not a cell"),
        (lambda e: e.reset(options={"goal": (1.5, 2)}), TypeError, r"options\['goal'\]\[0\] must be an integer"),
        (lambda e: e.reset(options={"goal": (0, 0)}), ValueError, "is the start cell"),
        (lambda e: e.reset(seed=-1), ValueError, "seed must be an integer from 0"),
        (lambda e: e.reset(seed="5"), TypeError, "seed must be an integer, got '5'"),
        (lambda e: e.compute_reward([-3, -3], [0, 0], {}), ValueError, "achieved_goal must be cells"),
        (lambda e: e.compute_reward([np.nan, 0], [0, 0], {}), ValueError, "achieved_goal must be cells"),
        (lambda e: e.compute_reward([0.5, 0], [0, 0], {}), ValueError, "achieved_goal must be cells"),
    ],
)
def test_a_grid_env_refuses_what_it_is_not_given(call, error, message):
    env = marsnav.GridEnv("paper-10x10")
    env.reset(seed=0)
    with pytest.raises(error, match=message):
        call(env)
    assert env.compute_reward([3, 3], [3, 3], {}) == 1.0, "cells still score"


@pytest.mark.parametrize(
    "make,error,message",
    [
        (lambda: marsnav.GridEnv(seed="5"), TypeError, "seed must be an integer, got '5'"),
        (lambda: marsnav.GridEnv(seed=2.9), TypeError, "seed must be an integer, got 2.9"),
        (lambda: marsnav.GridEnv(seed=-1), ValueError, "seed must be an integer from 0"),
        (lambda: marsnav.GridEnv(obs="pixels"), ValueError, "obs 'pixels' is not one of coords, one-hot, local"),
        (lambda: marsnav.GridEnv(obs=1), TypeError, "obs must be a string"),
        (lambda: marsnav.GridEnv(terrain=10), TypeError, "terrain must be a string"),
        (lambda: marsnav.GridEnv(physics={"control_period": float("nan")}), ValueError,
         r"physics\['control_period'\] must be a finite number, got nan"),
        (lambda: marsnav.GridEnv(physics=[1]), TypeError, "physics must be a dict of settings"),
        (lambda: marsnav.PhysicsEnv(physics={"sensors": {"fov": -1}}), ValueError, "physics.sensors.fov"),
        (lambda: marsnav.GridEnv(sensing={"fov": 0}), ValueError, "sensing.fov"),
        (lambda: marsnav.vector(num_envs=-3), ValueError, "num_envs must be an integer from 1"),
        (lambda: marsnav.vector(num_envs=2.0), TypeError, "num_envs must be an integer"),
        (lambda: marsnav.vector(colour="red"), TypeError, r"unknown arguments \['colour'\]"),
    ],
)
def test_constructors_refuse_what_they_are_not_given(make, error, message):
    with pytest.raises(error, match=message):
        make()


def test_vector_and_continuous_actions_are_not_coerced():
    vec = marsnav.vector("paper-10x10", 2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2,\), got shape \(2, 2\)"):
        vec.step(np.zeros((2, 2), dtype=np.int64))
    with pytest.raises(TypeError, match="actions must be integers"):
        vec.step(np.array([0.0, 1.0]))
    cont = marsnav.RoverContinuousEnv("paper-10x10")
    cont.reset(seed=0)
    with pytest.raises(ValueError, match=r"\[speed, turn\] \(shape \(2,\)\), got shape \(\)"):
        cont.step(0.5)
    with pytest.raises(TypeError, match="two numbers"):
        cont.step(["a", "b"])
    with pytest.raises(ValueError, match="finite"):
        cont.step([np.inf, 0.0])


def test_the_continuous_envs_goals_are_in_metres():
    env = marsnav.RoverContinuousEnv("paper-10x10")
    x, y = marsnav.GridEnv("paper-10x10").core.goals()[5]
    centre = (3.0 * x + 1.5, 3.0 * y + 1.5)
    obs, _ = env.reset(seed=0, options={"goal": centre})
    assert tuple(obs["desired_goal"]) == centre
    obs, _ = env.reset(seed=0, options={"goal": (centre[0] + 1.4, centre[1] - 1.4)})
    assert tuple(obs["desired_goal"]) == centre, "the cell holding the point"
    with pytest.raises(ValueError, match=r"goal \(31, 2\) m lies outside the 30 m × 30 m field"):
        env.reset(options={"goal": (31.0, 2.0)})


def test_the_vector_envs_info_is_the_single_envs():
    n, actions = 3, np.random.default_rng(5).integers(0, 4, size=(60, 3))
    vec = marsnav.vector("paper-10x10", n, seed=4)
    singles = [marsnav.GridEnv("paper-10x10", seed=4 + i) for i in range(n)]
    vec.reset(seed=4)
    for i, e in enumerate(singles):
        e.reset(seed=4 + i)
    pending = [False] * n
    for row in actions:
        _, _, _, _, info = vec.step(row)
        for i, e in enumerate(singles):
            if pending[i]:
                e.reset()
                pending[i] = False
                continue
            _, _, term, trunc, single = e.step(int(row[i]))
            pending[i] = term or trunc
            for key in ["steps", "collision", "is_success", "outcome"]:
                assert info[f"_{key}"][i], key
                got = info[key][i]
                assert (got.item() if isinstance(got, np.generic) else got) == single[key], (key, got, single[key])
            assert bool(info["_obstacle"][i]) == ("obstacle" in single)
            if "obstacle" in single:
                assert info["obstacle"][i] == single["obstacle"]


def test_envs_pickle_with_their_episode_and_run_in_subprocesses():
    for env in [marsnav.GridEnv("paper-10x10", obs="local"), marsnav.PhysicsEnv("paper-10x10"),
                marsnav.RoverContinuousEnv("paper-10x10")]:
        continuous = isinstance(env, marsnav.RoverContinuousEnv)
        # Towards a far goal, east then north: moves that keep the episode going for a while.
        env.reset(seed=3)

        def act(k: int):
            return [0.6, 0.1] if continuous else (3 if k % 2 == 0 else 0)

        done, k = False, 0
        while k < 2 and not done:
            done = any(env.step(act(k))[2:4])
            k += 1
        for make in [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy]:
            clone = make(env)
            for j in range(k, k + 3):
                if done:
                    break
                a, b = env.step(act(j)), clone.step(act(j))
                assert all(np.array_equal(a[0][key], b[0][key]) for key in a[0]), type(env).__name__
                assert a[1:4] == b[1:4]
                done = a[2] or a[3]
            env, k = clone, k + 3
    vec = marsnav.vector("paper-10x10", 4, seed=1)
    vec.reset(seed=1)
    vec.step(np.array([0, 1, 2, 3]))
    again = pickle.loads(pickle.dumps(vec))
    step = np.array([3, 3, 0, 1])
    for x, y in zip(vec.step(step)[:4], again.step(step)[:4]):
        assert all(np.array_equal(x[k], y[k]) for k in x) if isinstance(x, dict) else np.array_equal(x, y)
    async_env = gymnasium.vector.AsyncVectorEnv([lambda: gymnasium.make("marsnav/Grid-v0") for _ in range(2)])
    try:
        obs, _ = async_env.reset(seed=0)
        assert obs["observation"].shape[0] == 2
        async_env.step(np.array([0, 3]))
    finally:
        async_env.close()


def test_a_policy_pickles_with_its_files(small_policy, tmp_path):
    policy = marsnav.Policy.load(small_policy)
    clone = pickle.loads(pickle.dumps(policy))
    env = marsnav.GridEnv("paper-10x10")
    obs, _ = env.reset(seed=0, options={"goal": (9, 9)})
    assert clone.act(obs) == policy.act(obs)
    assert clone.meta == policy.meta


def test_the_reset_and_step_contract_is_documented():
    for cls in [marsnav.GridEnv, marsnav.PhysicsEnv, marsnav.RoverContinuousEnv, marsnav.VectorGridEnv]:
        assert cls.reset.__doc__ and cls.step.__doc__, cls.__name__
    assert "start" in marsnav.GridEnv.reset.__doc__


sb3 = pytest.importorskip("stable_baselines3", reason="Stable-Baselines3 is installed by .ci/run") if not REQUIRE else __import__("stable_baselines3")


def test_ppo_trains_on_the_vector_env_through_the_sb3_adapter():
    import marsnav.sb3

    vec = marsnav.sb3.vec_env("paper-10x10", num_envs=16, seed=2)
    obs = vec.reset()
    assert obs["observation"].shape == (16, vec.observation_space["observation"].shape[0])
    done_seen = False
    for _ in range(40):
        vec.step_async(np.random.default_rng(0).integers(0, 4, size=16))
        obs, rewards, dones, infos = vec.step_wait()
        assert len(infos) == 16 and all("is_success" in i and "outcome" in i for i in infos)
        for i in np.flatnonzero(dones):
            done_seen = True
            assert set(infos[i]["terminal_observation"]) == {"observation", "achieved_goal", "desired_goal"}
            assert "TimeLimit.truncated" in infos[i]
    assert done_seen
    model = sb3.PPO("MultiInputPolicy", vec, n_steps=32, batch_size=128, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=1024)
    assert model.num_timesteps >= 1024
    action, _ = model.predict(vec.reset(), deterministic=True)
    assert action.shape == (16,)
    # HER's buffer asks the worlds for rewards through env_method.
    r = vec.env_method("compute_reward", np.array([[1, 1]]), np.array([[1, 1]]), [{}], indices=[0])
    assert r[0][0] == 1.0
