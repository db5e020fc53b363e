"""Python and the command line agree: the same episodes from the same seed, the same training summary."""

import gymnasium
import numpy as np
import pytest

import marsnav
from conftest import SMALL_RUN

#: Fields of a summary that measure the machine rather than the run.
WALL = {"wall_s", "env_steps_per_s", "machine"}


def _strip(summary):
    return {k: v for k, v in summary.items() if k not in WALL}


def test_the_same_seed_gives_the_same_episodes_as_marsnav_eval(cli, small_policy):
    report = cli("eval", "--policy", small_policy, "--goals", 12, "--seed", 7, "--json", "--per-episode")
    episodes = report["fields"][0]["episodes"]
    goals = marsnav.eval_goals(SMALL_RUN["terrain"], 12, seed=7)
    assert [tuple(e["goal"].values()) if isinstance(e["goal"], dict) else tuple(e["goal"]) for e in episodes] == goals
    policy = marsnav.Policy.load(small_policy)
    env = gymnasium.make("marsnav/Grid-v0", terrain=SMALL_RUN["terrain"])
    for goal, expected in zip(goals, episodes):
        obs, _ = env.reset(seed=7, options={"goal": goal})
        policy.reset()
        steps, outcome = 0, None
        while outcome is None:
            obs, _, terminated, truncated, info = env.step(policy.act(obs, env))
            steps += 1
            outcome = info["outcome"]
        assert (outcome, steps) == (expected["outcome"], expected["steps"]), goal


def test_train_returns_the_summary_the_cli_writes(cli, tmp_path):
    by_cli = cli("train", "--algo", "gdh-dqn", "--terrain", "paper-10x10", "--episodes", 200, "--seed", 5,
                 "--set", "dqn.gamma=0.95", "--no-record", "--out", tmp_path / "cli", "--json")
    by_python = marsnav.train({"algo": "gdh-dqn", "terrain": "paper-10x10", "episodes": 200, "seed": 5,
                               "dqn": {"gamma": 0.95}, "out": tmp_path / "py"})
    assert _strip(by_python) == _strip(by_cli)
    assert by_python["episodes"] == 200 and by_python["levels"] >= 1
    for name in ["summary.json", "curve.csv", "eval.csv", "config.toml", "policy/policy.json", "policy-best/policy.json"]:
        assert (tmp_path / "py" / name).exists(), name
    assert (tmp_path / "py" / "curve.csv").read_text() == (tmp_path / "cli" / "curve.csv").read_text()
    # The folder now holds a run: training into it again is refused, unless told to overwrite it.
    again = {"algo": "dqn", "terrain": "paper-10x10", "episodes": 20, "out": tmp_path / "py"}
    with pytest.raises(ValueError, match="already holds a run") as refused:
        marsnav.train(again)
    # The error names the Python call's keys, not the command line's flags.
    assert "marsnav.resume(out)" in str(refused.value) and '"overwrite": True' in str(refused.value)
    assert "--" not in str(refused.value)
    assert marsnav.train({**again, "overwrite": True})["algo"] == "dqn"


@pytest.mark.parametrize(
    "config,message",
    [
        ({"algo": "dqn-fast"}, "dqn-fast"),
        ({"dqn.gamma": 2.0}, "gamma"),
        ({"no_such_setting": 1}, "unknown setting 'no_such_setting'"),
        ({"episodes": -3}, "episodes"),
        ({"terrain": "nowhere.txt"}, "nowhere.txt"),
    ],
)
def test_bad_training_configurations_raise_value_error(config, message, tmp_path):
    if isinstance(config, dict):
        config = {**config, "out": str(tmp_path / "never")}
    with pytest.raises(ValueError, match=message):
        marsnav.train(config)
    assert not (tmp_path / "never").exists()


def test_a_policy_acts_as_its_q_values_say_and_exposes_its_weights(small_policy):
    policy = marsnav.Policy.load(small_policy)
    meta = policy.meta
    assert policy.levels == 1 and meta["algo"] == "dqn-her"
    weights = policy.weights()
    sizes = meta["sizes"]
    for i in range(len(sizes) - 1):
        assert weights[f"{2 * i}.weight"].shape == (sizes[i + 1], sizes[i])
        assert weights[f"{2 * i}.bias"].shape == (sizes[i + 1],)
    env = gymnasium.make("marsnav/Grid-v0", terrain=SMALL_RUN["terrain"])
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        x = env.unwrapped.core.network_input()
        # The weights reproduce the network: ReLU between the layers, none after the last.
        h = x
        for i in range(len(sizes) - 1):
            h = weights[f"{2 * i}.weight"] @ h + weights[f"{2 * i}.bias"]
            if i < len(sizes) - 2:
                h = np.maximum(h, 0)
        q = policy.q_values(x)
        assert np.allclose(h, q, atol=1e-4)
        action = policy.act(obs)
        assert action == int(np.argmax(q))
        obs, _, term, trunc, _ = env.step(action)
        if term or trunc:
            obs, _ = env.reset()
    with pytest.raises(ValueError, match="no level 1"):
        policy.weights(1)


def test_a_policy_refuses_what_it_cannot_act_on(small_policy, tmp_path):
    with pytest.raises(ValueError):
        marsnav.Policy.load(tmp_path / "missing")
    policy = marsnav.Policy.load(small_policy)
    bigger = gymnasium.make("marsnav/Grid-v0", terrain="paper-20x20")
    obs, _ = bigger.reset(seed=0)
    with pytest.raises(ValueError, match="20"):
        policy.act(obs, bigger)
    with pytest.raises(TypeError, match="Dict observation"):
        policy.act([0.0, 1.0])


def _turn(k: int, mirror: bool, x: float, y: float):
    for _ in range(k):
        x, y = -y, x
    return (-x, y) if mirror else (x, y)


def test_a_local_policy_acts_on_its_values_averaged_over_the_eight_symmetries(cli, tmp_path):
    """Computed here from the weights alone: the window turned, the goal's offset and direction turned,
    the moves' values read at the turned moves, the eight averaged."""
    out = tmp_path / "local"
    cli("train", "--algo", "dqn-her", "--obs", "local", "--terrain", "gen:gusev:12x12:0", "--episodes", 30,
        "--set", "sensing.window=2", "--no-record", "--out", out, "--json")
    policy = marsnav.Policy.load(out)
    assert policy.meta["acting"] == {"symmetric": 2, "mask_repeats": True}
    weights, sizes = policy.weights(), policy.meta["sizes"]

    def network(x):
        for i in range(len(sizes) - 1):
            x = weights[f"{2 * i}.weight"] @ x + weights[f"{2 * i}.bias"]
            x = np.maximum(x, 0) if i < len(sizes) - 2 else x
        return x

    r, side = 2, 5
    n = side * side
    moves = [(0, 1), (0, -1), (-1, 0), (1, 0)]
    # The env must encode as the policy was trained: the defaults' goal distance is not a flat policy's.
    plain = gymnasium.make("marsnav/Grid-v0", terrain="gen:gusev:12x12:0", obs="local", sensing={"window": 2})
    obs, _ = plain.reset(seed=1)
    with pytest.raises(ValueError, match="sensing=policy.meta"):
        policy.act(obs, env=plain.unwrapped)
    env = gymnasium.make("marsnav/Grid-v0", terrain="gen:gusev:12x12:0", obs="local", sensing=policy.meta["sensing"])
    obs, _ = env.reset(seed=1)
    for _ in range(12):
        x = env.unwrapped.core.network_input()
        mean = np.zeros(4)
        for k in range(4):
            for mirror in (False, True):
                t = np.empty_like(x)
                for i in range(n):
                    dx, dy = _turn(k, mirror, i % side - r, i // side - r)
                    j = int((dy + r) * side + dx + r)
                    t[j], t[n + j] = x[i], x[n + i]
                g = x[2 * n:]
                t[2 * n:2 * n + 2] = _turn(k, mirror, g[0], g[1])
                t[2 * n + 2:2 * n + 4] = _turn(k, mirror, g[2], g[3])
                t[2 * n + 4] = g[4]
                q = network(t)
                mean += [q[moves.index(tuple(int(v) for v in _turn(k, mirror, *m)))] for m in moves]
        mean /= 8
        assert np.allclose(policy.q_values(x), mean, atol=1e-4)
        action = policy.act(obs, env=env.unwrapped)
        # A goal on a diagonal of the window ties two moves exactly; rounding picks one.
        assert mean[action] >= mean.max() - 1e-5
        obs, _, term, trunc, _ = env.step(action)
        if term or trunc:
            obs, _ = env.reset()
