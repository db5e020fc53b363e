"""A sweep on a Ray cluster writes only where it is asked to, equals `marsnav reproduce`, and reruns
idempotently."""

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import marsnav.ray as mray

ray = pytest.importorskip("ray", reason="Ray is installed by .ci/run") if not os.environ.get("MARSNAV_REQUIRE_ALL") else __import__("ray")

WALL = {"wall_s", "env_steps_per_s", "machine"}


def _rows(table):
    """The table's rows without what measures the machine."""

    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in WALL}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return strip(table["rows"])


@pytest.fixture()
def cluster(tmp_path):
    """A Ray cluster started with `ray start --head` in a folder of its own (A), as on a real cluster:
    its workers' working folder is A, not the driver's."""
    a = tmp_path / "A"
    a.mkdir()
    ray_cli = Path(sys.executable).with_name("ray")
    env = {**os.environ, "RAY_AUTH_MODE": "disabled"}
    start = [str(ray_cli), "start", "--head", "--num-cpus", "2", "--include-dashboard", "false",
             "--port", "6390", "--disable-usage-stats"]
    subprocess.run(start, cwd=a, env=env, check=True, capture_output=True)
    try:
        yield a
    finally:
        subprocess.run([str(ray_cli), "stop", "--force"], cwd=a, env=env, capture_output=True)


def test_a_sweep_writes_only_into_the_drivers_out_and_reruns_idempotently(cli, tmp_path, cluster, monkeypatch):
    b = tmp_path / "B"
    b.mkdir()
    monkeypatch.chdir(b)
    grid = {"algo": ["dqn-her", "gdh-dqn"], "terrain": ["paper-10x10"], "episodes": [150]}
    ray.init(address="127.0.0.1:6390", log_to_driver=False)
    try:
        table = mray.sweep(grid, seeds=[0], out="sweep")
        runs = {algo: b / "sweep" / "table-3" / f"{algo}-paper-10x10" / "seed-0" for algo in grid["algo"]}
        for run in runs.values():
            for name in ["summary.json", "curve.csv", "eval.csv", "config.toml", "policy/policy.json",
                         "policy-best/policy.json"]:
                assert (run / name).exists(), f"{run}/{name}"
        assert not (cluster / "sweep").exists(), "nothing in the cluster's working folder"
        assert sorted(p.name for p in cluster.iterdir()) == [], "nor anything else"
        scratch = list(Path(tempfile.gettempdir()).glob("marsnav-sweep-*"))
        assert scratch == [], f"the workers leave no scratch behind: {scratch}"
        assert json.loads((b / "sweep" / "table-3.json").read_text())["rows"] == table["rows"]
        # Again: every run ended, none runs, the table is the same.
        before = {a: (r / "policy" / "model.safetensors").read_bytes() for a, r in runs.items()}
        again = mray.sweep(grid, seeds=[0], out="sweep")
        assert _rows(again) == _rows(table)
        assert {a: (r / "policy" / "model.safetensors").read_bytes() for a, r in runs.items()} == before
        # Extended: the runs continue from their state to the new budget, as `--resume --episodes` does.
        longer = mray.sweep({**grid, "episodes": [200]}, seeds=[0], out="sweep")
        assert [r["ours"]["per_seed"][0]["episodes"] for r in longer["rows"]] == [200, 200]
        # A folder in the way that is not a run is refused before anything runs.
        (b / "sweep" / "table-3" / "dqn-her-paper-10x10" / "seed-1").mkdir()
        (b / "sweep" / "table-3" / "dqn-her-paper-10x10" / "seed-1" / "notes.txt").write_text("mine")
        with pytest.raises(ValueError, match="not a marsnav run"):
            mray.sweep(grid, seeds=[0, 1], out="sweep")
        assert (b / "sweep" / "table-3" / "dqn-her-paper-10x10" / "seed-1" / "notes.txt").read_text() == "mine"
    finally:
        ray.shutdown()
    reproduced = cli("reproduce", "--table", 3, "--maps", "paper-10x10", "--algos", "dqn-her,gdh-dqn",
                     "--episodes", 150, "--seeds", 1, "--jobs", 2, "--out", tmp_path / "cli", "--json")
    assert _rows(table) == _rows(reproduced)
    lines = lambda p: [l for l in p.read_text().splitlines() if l.startswith("| 10x10")]  # noqa: E731
    assert (b / "sweep" / "table-3.md").exists() and lines(tmp_path / "cli" / "table-3.md")


def test_the_plan_of_a_sweep():
    groups, tasks = mray.plan({"algo": ["dqn-her"], "terrain": ["paper-10x10", "gen:gusev:30x30:1"],
                               "dqn.gamma": [0.9, 0.99]}, seeds=[0, 1], out="o")
    assert len(groups) == 4 and len(tasks) == 8
    assert groups[0] == (os.path.join("o", "table-3", "dqn-her-paper-10x10-dqn.gamma=0.9"), "dqn.gamma=0.9")
    assert tasks[1] == {"algo": "dqn-her", "terrain": "paper-10x10", "dqn.gamma": 0.9, "seed": 1,
                        "out": os.path.join("o", "table-3", "dqn-her-paper-10x10-dqn.gamma=0.9", "seed-1")}
    with pytest.raises(ValueError, match="list of values"):
        mray.plan({"algo": "dqn-her"}, seeds=[0], out="o")
    with pytest.raises(ValueError, match="empty"):
        mray.plan({"algo": []}, seeds=[0], out="o")
    with pytest.raises(ValueError, match="seed"):
        mray.plan({"algo": ["dqn-her"]}, seeds=[], out="o")
