"""Shared fixtures: the marsnav command line beside the Python package, and small training runs."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest


def _binary() -> str:
    given = os.environ.get("MARSNAV_BIN")
    if given:
        return given
    target = Path(os.environ.get("CARGO_TARGET_DIR", Path(__file__).resolve().parents[2] / "target"))
    built = target / "release" / "marsnav"
    if built.exists():
        return str(built)
    found = shutil.which("marsnav")
    if found:
        return found
    raise RuntimeError("no marsnav binary: build it (cargo build --release) or set MARSNAV_BIN")


@pytest.fixture(scope="session")
def cli():
    """Runs the marsnav command line; returns its stdout (JSON parsed when it is JSON)."""
    binary = _binary()

    def run(*args, check=True):
        done = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            raise AssertionError(f"marsnav {' '.join(map(str, args))} failed:\n{done.stderr}")
        try:
            return json.loads(done.stdout)
        except json.JSONDecodeError:
            return done

    return run


#: A run small enough for the suite: DQN-HER on the paper's 10×10 map.
SMALL_RUN = {"algo": "dqn-her", "terrain": "paper-10x10", "episodes": 300, "seed": 3}


@pytest.fixture(scope="session")
def small_policy(tmp_path_factory, cli):
    """A policy trained by the command line (the run folder)."""
    out = tmp_path_factory.mktemp("cli") / "run"
    cli("train", "--algo", SMALL_RUN["algo"], "--terrain", SMALL_RUN["terrain"], "--episodes", SMALL_RUN["episodes"],
        "--seed", SMALL_RUN["seed"], "--no-record", "--out", out, "--json")
    return out
