"""The vector env steps like that many single envs, with Gymnasium's next-step autoreset."""

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import marsnav


@pytest.mark.parametrize("obs", ["one-hot", "coords", "local"])
def test_the_vector_env_steps_like_single_envs(obs):
    n = 6
    terrain = "paper-10x10" if obs != "local" else "gen:gusev:30x30:5"
    vec = marsnav.vector(terrain, n, obs=obs, seed=0)
    singles = [gymnasium.make("marsnav/Grid-v0", terrain=terrain, obs=obs) for _ in range(n)]
    vo, _ = vec.reset(seed=10)
    so = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    assert vec.observation_space.contains(vo)
    pending = [False] * n
    rng = np.random.default_rng(0)
    for _ in range(300):
        actions = rng.integers(0, 4, n)
        vo, vr, vterm, vtrunc, info = vec.step(actions)
        for i, e in enumerate(singles):
            if pending[i]:
                o, r, term, trunc = e.reset()[0], 0.0, False, False
            else:
                o, r, term, trunc, _ = e.step(int(actions[i]))
            pending[i] = term or trunc
            for key in o:
                assert np.array_equal(vo[key][i], o[key]), key
            assert (vr[i], vterm[i], vtrunc[i]) == (r, term, trunc)
        assert info["collision"].shape == (n,)
        # compute_reward on the batch and its info gives the step's rewards (0 on an autoreset step).
        assert (vec.compute_reward(vo["achieved_goal"], vo["desired_goal"], info) == vr).all()


def test_make_vec_and_the_metadata():
    vec = gymnasium.make_vec("marsnav/Grid-v0", num_envs=4, vectorization_mode="vector_entry_point", obs="coords")
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, _ = vec.reset(seed=0)
    assert obs["observation"].shape == (4, 2)
    obs, reward, term, trunc, info = vec.step(vec.action_space.sample())
    assert reward.shape == term.shape == trunc.shape == (4,)


def test_bad_vector_input_raises_value_error():
    vec = marsnav.vector("paper-10x10", 3)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"one move per world, shape \(3,\), got shape \(2,\)"):
        vec.step(np.array([0, 1]))
    with pytest.raises(ValueError, match="not a move"):
        vec.step(np.array([0, 1, 9]))
    with pytest.raises(ValueError, match="num_envs must be an integer from 1"):
        marsnav.vector("paper-10x10", 0)
    with pytest.raises(ValueError, match="1 to 65536"):
        marsnav.vector("paper-10x10", 70000)
