"""Saved marsnav policies in Python: greedy actions and weights."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional

import gymnasium
import numpy as np

from . import _native


def _world_core(env: Optional[gymnasium.Env]):
    if env is None:
        return None
    core = getattr(getattr(env, "unwrapped", env), "core", None)
    if not isinstance(core, _native.WorldCore):
        raise ValueError("a policy acts in a marsnav/Grid-v0 or marsnav/Physics-v0 environment")
    return core


class Policy:
    """A policy folder written by ``marsnav train`` (or a run folder holding ``policy/``).

    ``act(obs)`` takes the ``Dict`` observation of a ``marsnav/Grid-v0`` or ``marsnav/Physics-v0`` env and
    returns the greedy move, exactly as the Rust evaluation chooses it. A hierarchy keeps its subgoals
    between calls: call ``reset()`` at the start of every episode. Without ``env`` the policy encodes
    observations on the terrain it was trained on (and judges a hierarchy's subgoals there); pass the env
    it acts in to use that env's map.
    """

    def __init__(self, core: "_native.PolicyCore"):
        self._core = core

    @classmethod
    def load(cls, path: "str | os.PathLike[str]") -> "Policy":
        """Read the policy in ``path``; ``ValueError`` when it is missing or damaged."""
        return cls(_native.PolicyCore(os.fspath(path)))

    def reset(self) -> None:
        """Forget the episode so far (a hierarchy's subgoals)."""
        self._core.reset()

    def act(self, obs: Mapping[str, Any], env: Optional[gymnasium.Env] = None) -> int:
        """The greedy move (0 up, 1 down, 2 left, 3 right) for the ``Dict`` observation ``obs``."""
        try:
            o, a, d = obs["observation"], obs["achieved_goal"], obs["desired_goal"]
        except (KeyError, TypeError):
            raise ValueError("obs must be a marsnav env's Dict observation") from None
        f32 = lambda v: np.ascontiguousarray(v, dtype=np.float32).reshape(-1)  # noqa: E731
        return int(self._core.act(f32(o), f32(a), f32(d), _world_core(env)))

    def q_values(self, network_input) -> np.ndarray:
        """The values the moves are chosen by, for a whole network input
        (``env.unwrapped.core.network_input()``): the network's Q-values, averaged over the grid's eight
        turns and mirrors for a local policy (which acts so unless trained with
        ``sensing.symmetric = false``); the raw network is ``weights()``."""
        return self._core.q_values(np.ascontiguousarray(network_input, dtype=np.float32).reshape(-1))

    def weights(self, level: int = 0) -> dict:
        """Level ``level``'s weights as numpy arrays (0: the moves), named as in its safetensors file:
        ``"2i.weight"`` (outputs × inputs) and ``"2i.bias"`` for layer ``i``, PyTorch's ``Linear`` layout
        with a ReLU between layers."""
        return dict(self._core.weights(level))

    @property
    def levels(self) -> int:
        """Levels of the learner (1: flat)."""
        return self._core.levels

    @property
    def meta(self) -> dict:
        """``policy.json``: algorithm, layer sizes, observation, terrain, episodes, seed, hierarchy."""
        return json.loads(self._core.meta)

    @property
    def obs(self) -> str:
        """The observation it was trained on: ``coords``, ``one-hot`` or ``local``."""
        return self._core.encoding

    def __repr__(self) -> str:
        m = self.meta
        return f"Policy({m['algo']} on {m['terrain']}, {m['episodes']} episodes, obs {m['obs']})"
