"""A sweep on a local Ray instance writes the run folders and the table `marsnav reproduce` writes."""

import json
import os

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


def test_a_two_task_sweep_equals_marsnav_reproduce(cli, tmp_path):
    grid = {"algo": ["dqn-her", "gdh-dqn"], "terrain": ["paper-10x10"], "episodes": [150]}
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        table = mray.sweep(grid, seeds=[0], out=tmp_path / "sweep")
    finally:
        ray.shutdown()
    for algo in grid["algo"]:
        run = tmp_path / "sweep" / "table-3" / f"{algo}-paper-10x10" / "seed-0"
        for name in ["summary.json", "curve.csv", "eval.csv", "config.toml", "policy/policy.json", "policy-best/policy.json"]:
            assert (run / name).exists(), f"{run}/{name}"
    assert json.loads((tmp_path / "sweep" / "table-3.json").read_text())["rows"] == table["rows"]
    reproduced = cli("reproduce", "--table", 3, "--maps", "paper-10x10", "--algos", "dqn-her,gdh-dqn",
                     "--episodes", 150, "--seeds", 1, "--jobs", 2, "--out", tmp_path / "cli", "--json")
    assert _rows(table) == _rows(reproduced)
    # A worker on another node writes its folder there; the files it sends back make it here.
    run = tmp_path / "sweep" / "table-3" / "dqn-her-paper-10x10" / "seed-0"
    mray._write_missing(tmp_path / "copy", mray._folder_files(run))
    assert mray._folder_files(tmp_path / "copy") == mray._folder_files(run)
    lines = lambda p: [l for l in p.read_text().splitlines() if l.startswith("| 10x10")]  # noqa: E731
    assert lines(tmp_path / "sweep" / "table-3.md") == lines(tmp_path / "cli" / "table-3.md")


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
