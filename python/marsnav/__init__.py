"""marsnav for Python: the rover's worlds as Gymnasium environments, its trainer and its saved policies.

Importing the package registers three environments:

- ``marsnav/Grid-v0``: the paper's grid task, four moves between 3 m cells (``Discrete(4)``);
- ``marsnav/Physics-v0``: the same task with the rapier2d rover driving each move;
- ``marsnav/RoverContinuous-v0``: the continuous-control world (speed and turn rate).

Each observes a goal-conditioned ``Dict`` (``observation``, ``achieved_goal``, ``desired_goal``) and has
a vectorised ``compute_reward`` computed by the same Rust function the trainer uses, so that
Stable-Baselines3's ``HerReplayBuffer`` works unchanged. ``marsnav.vector`` steps many grid worlds in
one call (``marsnav.sb3.vec_env`` is the same for Stable-Baselines3). ``marsnav.train`` runs the Rust
trainer into a run folder and ``marsnav.resume`` continues one; ``marsnav.Policy.load`` reads a saved
policy; ``marsnav.ray.sweep`` runs grids of training runs on a Ray cluster. The names the functions
take are in :mod:`marsnav.types`.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Mapping, Optional, Tuple

import gymnasium

from . import _check, _native
from .envs import GridEnv, PhysicsEnv, RoverContinuousEnv, VectorGridEnv, vector
from .policy import Policy

__version__ = _native.__version__

__all__ = [
    "GridEnv",
    "PhysicsEnv",
    "RoverContinuousEnv",
    "VectorGridEnv",
    "Policy",
    "vector",
    "train",
    "resume",
    "eval_goals",
    "bundled_terrains",
]


def train(config: Mapping[str, Any]) -> Dict[str, Any]:
    """Train as ``marsnav train`` would and return the run's ``summary.json`` as a dict.

    ``config`` holds the command's flags by name (``algo``, ``terrain``, ``obs``, ``env``, ``levels``,
    ``episodes``, ``seed``, ``config`` (a TOML file), ``out`` (the run folder; one that holds a run is
    refused unless ``overwrite`` is true), ``set`` (a list of ``KEY=VALUE`` strings)); ``terrain`` is one
    string or a list of them (a pool of every field they name, sizes mixed under ``obs="local"``); every other key is a
    setting, dotted (``"dqn.gamma": 0.9``) or nested (``"dqn": {"gamma": 0.9}``), read by the library
    into its own request type. The run folder is written exactly as the command line writes it, without
    a recording. The GIL is released while training; Ctrl-C stops the run with its checkpoint saved and
    raises ``KeyboardInterrupt``. A bad configuration raises ``ValueError`` naming the key; a run to
    continue takes :func:`resume`.
    """
    if not isinstance(config, Mapping):
        raise TypeError(f"the configuration must be a dict, got {type(config).__name__}")
    if "resume" in config:
        raise ValueError("config['resume']: a run is continued by marsnav.resume(out), not by train")
    plain = {k: os.fspath(v) if isinstance(v, os.PathLike) else v for k, v in config.items()}
    _check.settings(plain, "config")
    summary: Dict[str, Any] = json.loads(_native.train(json.dumps(plain)))
    return summary


def resume(run: "str | os.PathLike[str]", episodes: Optional[int] = None) -> Dict[str, Any]:
    """Continue the run in folder ``run`` from its last saved state, as ``marsnav train --resume RUN``
    does, up to ``episodes`` (by default the number it was started with), and return its
    ``summary.json`` as a dict. A folder of several seeds resumes as a whole: every unfinished seed
    continues and the aggregate is written again. A run that finished but lost its state is refused
    (``ValueError``) rather than trained again over its results."""
    n = None if episodes is None else _check.integer(episodes, "episodes", 1)
    summary: Dict[str, Any] = json.loads(_native.resume(_check.text(run, "run"), n))
    return summary


def eval_goals(terrain: str, n: Optional[int] = None, seed: int = 0) -> List[Tuple[int, int]]:
    """The goals ``marsnav eval --terrain TERRAIN --goals N --seed SEED`` runs, in its order (every
    reachable goal once when ``n`` is None): reset a marsnav env with ``options={"goal": g}`` for each to
    run the same episodes in Python."""
    count = None if n is None else _check.integer(n, "n", 1)
    return [(int(x), int(y)) for x, y in _native.eval_goals(_check.text(terrain, "terrain"), count, _check.seed(seed))]


def bundled_terrains() -> List[str]:
    """The names of the terrains that ship with marsnav."""
    return list(_native.bundled_terrains())


def _register() -> None:
    specs = {
        "marsnav/Grid-v0": ("marsnav.envs:GridEnv", "marsnav.envs:vector"),
        "marsnav/Physics-v0": ("marsnav.envs:PhysicsEnv", None),
        "marsnav/RoverContinuous-v0": ("marsnav.envs:RoverContinuousEnv", None),
    }
    for env_id, (entry, vector_entry) in specs.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry, vector_entry_point=vector_entry)


_register()
