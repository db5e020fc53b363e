"""Stable-Baselines3 on marsnav's vector env: a ``VecEnv`` over many grid worlds stepped in Rust in one
call, for PPO, A2C, DQN and the other on-policy and off-policy learners of Stable-Baselines3.

SB3 resets an ended episode within the step that ended it: the step returns the new episode's first
observation, and the ended one's last in ``infos[i]["terminal_observation"]`` (with
``infos[i]["TimeLimit.truncated"]`` set when the time limit ended it, so that SB3 bootstraps then, as
Gymnasium's contract asks). Each info holds the single env's keys too: ``steps``, ``collision``,
``is_success``, ``outcome``. ``env_method("compute_reward", …)`` answers as the single env does, which
``HerReplayBuffer`` calls.
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Type, Union

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from . import _check, _native
from .envs import GridEnv, _actions
from .types import OBS, Obs

class MarsnavVecEnv(VecEnv):
    """``num_envs`` grid worlds on ``terrain`` as an SB3 ``VecEnv`` (arguments as for
    :class:`marsnav.VectorGridEnv`); world ``i`` draws its goals from the stream of ``seed + i``."""

    def __init__(
        self,
        terrain: str = "paper-10x10",
        num_envs: int = 8,
        obs: Obs = "one-hot",
        seed: int = 0,
        physics: Optional[Mapping[str, Any]] = None,
        sensing: Optional[Mapping[str, Any]] = None,
    ):
        self.core = _native.VectorCore(
            _check.text(terrain, "terrain"),
            _check.integer(num_envs, "num_envs", 1),
            _check.choice(obs, "obs", OBS),
            _check.seed(seed),
            _check.settings(physics, "physics"),
            _check.settings(sensing, "sensing"),
            "same-step",
        )
        self._single = GridEnv(terrain, obs, seed, physics, sensing)
        super().__init__(self.core.num_envs, self._single.observation_space, self._single.action_space)
        self._seed: Optional[int] = None
        self._actions: np.ndarray = np.zeros(self.num_envs, dtype=np.int64)

    def reset(self) -> VecEnvObs:
        o, a, d = self.core.reset(self._seed)
        self._seed = None
        return {"observation": o, "achieved_goal": a, "desired_goal": d}

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = _actions(actions, self.num_envs)

    def step_wait(self) -> VecEnvStepReturn:
        o, a, d, reward, terminated, truncated, steps, collision, obstacle, hit, success, outcome, fo, fa, fd = (
            self.core.step(self._actions)
        )
        dones = terminated | truncated
        infos: List[Dict[str, Any]] = []
        rows = zip(steps.tolist(), collision.tolist(), obstacle.tolist(), success.tolist(), outcome.tolist())
        for i, (n, c, cell, s, end) in enumerate(rows):
            info: Dict[str, Any] = {"steps": n, "collision": c, "is_success": s, "outcome": end}
            if cell is not None:
                info["obstacle"] = cell
            if dones[i]:
                info["terminal_observation"] = {"observation": fo[i], "achieved_goal": fa[i], "desired_goal": fd[i]}
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos.append(info)
        return {"observation": o, "achieved_goal": a, "desired_goal": d}, reward, dones, infos

    def close(self) -> None:
        pass

    def seed(self, seed: Optional[int] = None) -> Sequence[Union[None, int]]:
        """Seeds the next reset: world ``i`` with ``seed + i``."""
        self._seed = _check.optional_seed(seed)
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> List[Any]:
        return [getattr(self._single, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"the worlds of a marsnav vector env have no settable attribute {attr_name!r}")

    def env_method(self, method_name: str, *args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> List[Any]:
        if method_name != "compute_reward":
            raise AttributeError(f"a marsnav vector env's worlds answer compute_reward only, not {method_name!r}")
        return [self._single.compute_reward(*args, **kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: Type[gymnasium.Wrapper[Any, Any, Any, Any]], indices: VecEnvIndices = None) -> List[bool]:
        return [False for _ in self._indices(indices)]

    def _indices(self, indices: VecEnvIndices) -> List[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)


def vec_env(
    terrain: str = "paper-10x10",
    num_envs: int = 8,
    obs: Obs = "one-hot",
    seed: int = 0,
    physics: Optional[Mapping[str, Any]] = None,
    sensing: Optional[Mapping[str, Any]] = None,
) -> MarsnavVecEnv:
    """A :class:`MarsnavVecEnv`: ``PPO("MultiInputPolicy", marsnav.sb3.vec_env(num_envs=64))``."""
    return MarsnavVecEnv(terrain, num_envs, obs, seed, physics, sensing)


__all__ = ["MarsnavVecEnv", "vec_env"]
