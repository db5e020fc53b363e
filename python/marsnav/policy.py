"""Saved marsnav policies in Python: greedy actions and weights."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, Mapping, Optional

import gymnasium
import numpy as np
from numpy.typing import NDArray

from . import _native


def _world_core(env: Optional[gymnasium.Env[Any, Any]]) -> Optional[_native.WorldCore]:
    if env is None:
        return None
    core = getattr(getattr(env, "unwrapped", env), "core", None)
    if not isinstance(core, _native.WorldCore):
        raise TypeError("env must be a marsnav/Grid-v0 or marsnav/Physics-v0 environment")
    return core


class Policy:
    """A policy folder written by ``marsnav train`` (or a run folder holding ``policy/``).

    ``act(obs)`` takes the ``Dict`` observation of a ``marsnav/Grid-v0`` or ``marsnav/Physics-v0`` env and
    returns the greedy move, exactly as the Rust evaluation chooses it. A hierarchy keeps its subgoals
    between calls: call ``reset()`` at the start of every episode. Without ``env`` the policy encodes
    observations on the terrain it was trained on (and judges a hierarchy's subgoals there); pass the env
    it acts in to use that env's map. A policy pickles with its files (weights, ``policy.json``, terrain):
    unpickled, it needs no folder, and starts a new episode.
    """

    def __init__(self, core: _native.PolicyCore, files: Dict[str, bytes]):
        self._core = core
        self._files = files

    @classmethod
    def load(cls, path: "str | os.PathLike[str]") -> "Policy":
        """Read the policy in ``path``; ``ValueError`` when it is missing or damaged."""
        core = _native.PolicyCore(os.fspath(path))
        folder = Path(core.folder)
        files = {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and not p.name.startswith(".")}
        return cls(core, files)

    def reset(self) -> None:
        """Forget the episode so far (a hierarchy's subgoals)."""
        self._core.reset()

    def act(self, obs: Mapping[str, Any], env: Optional[gymnasium.Env[Any, Any]] = None) -> int:
        """The greedy move (0 up, 1 down, 2 left, 3 right) for the ``Dict`` observation ``obs`` of a
        marsnav env (``env`` the one it acts in, when not the policy's own terrain)."""
        if not isinstance(obs, Mapping) or not {"observation", "achieved_goal", "desired_goal"} <= set(obs):
            raise TypeError(
                "obs must be a marsnav env's Dict observation (observation, achieved_goal, desired_goal), "
                f"got {type(obs).__name__}"
            )

        def f32(v: Any) -> NDArray[np.float32]:
            return np.ascontiguousarray(v, dtype=np.float32).reshape(-1)

        core = _world_core(env)
        return int(self._core.act(f32(obs["observation"]), f32(obs["achieved_goal"]), f32(obs["desired_goal"]), core))

    def q_values(self, network_input: Any) -> NDArray[np.float32]:
        """The values the moves are chosen by, for a whole network input
        (``env.unwrapped.core.network_input()``): the network's Q-values, averaged over the grid's eight
        turns and mirrors for a local policy that acts so (``local.symmetric_acting``, on by default); the
        raw network is ``weights()``."""
        return self._core.q_values(np.ascontiguousarray(network_input, dtype=np.float32).reshape(-1))

    def weights(self, level: int = 0) -> Dict[str, NDArray[np.float32]]:
        """Level ``level``'s weights as numpy arrays (0: the moves), named as in its safetensors file:
        ``"2i.weight"`` (outputs × inputs) and ``"2i.bias"`` for layer ``i``, PyTorch's ``Linear`` layout
        with a ReLU between layers (the default local policy's first layer: ``"0.weight"`` of shape
        ``(512, 167)``)."""
        return dict(self._core.weights(level))

    @property
    def levels(self) -> int:
        """Levels of the learner (1: flat)."""
        return int(self._core.levels)

    @property
    def meta(self) -> Dict[str, Any]:
        """``policy.json``: algorithm, layer sizes, observation, terrain, episodes, seed, hierarchy, and
        how it acts."""
        meta: Dict[str, Any] = json.loads(self._core.meta)
        return meta

    @property
    def obs(self) -> str:
        """The observation it was trained on: ``coords``, ``one-hot`` or ``local``."""
        return str(self._core.encoding)

    def __getstate__(self) -> Dict[str, Any]:
        return {"files": self._files}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        with tempfile.TemporaryDirectory(prefix="marsnav-policy-") as d:
            for name, data in state["files"].items():
                (Path(d) / name).write_bytes(data)
            self._core = _native.PolicyCore(d)
        self._files = state["files"]

    def __repr__(self) -> str:
        m = self.meta
        return f"Policy({m['algo']} on {m['terrain']}, {m['episodes']} episodes, obs {m['obs']})"
