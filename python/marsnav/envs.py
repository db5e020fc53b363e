"""Gymnasium environments over marsnav's Rust worlds.

Every environment observes a goal-conditioned ``Dict``:

- ``observation``: the part of the network input that does not depend on the goal: the agent's
  coordinates scaled to [-1, 1] (``coords``), its one-hot column and row (``one-hot``), or the sensed
  window around it, blocked then unknown per cell (``local``); in the continuous world the pose,
  velocity and ray ranges;
- ``achieved_goal``: the agent's cell ``[x, y]`` (in metres in the continuous world);
- ``desired_goal``: the goal cell ``[x, y]`` (the goal cell's centre in metres there).

``compute_reward(achieved_goal, desired_goal, info)`` takes single goals or batches and calls the same
Rust function the trainer relabels with: +1 on the goal, -1 on a collision (``info["collision"]``, or
``info["contact"]`` in the continuous world), 0 otherwise.
"""

from __future__ import annotations

import json
from typing import Any, Mapping, Optional, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native

_FREE = np.array([196, 120, 70], dtype=np.uint8)
_ROCK = np.array([72, 44, 30], dtype=np.uint8)
_UNKNOWN = np.array([120, 82, 58], dtype=np.uint8)
_GOAL = np.array([60, 200, 90], dtype=np.uint8)
_ROVER = np.array([70, 140, 230], dtype=np.uint8)


def _json(settings: Optional[Mapping[str, Any]], what: str) -> Optional[str]:
    if settings is None:
        return None
    if not isinstance(settings, Mapping):
        raise ValueError(f"{what} settings must be a dict, got {type(settings).__name__}")
    return json.dumps(dict(settings))


def _render_mode(mode: Optional[str]) -> Optional[str]:
    if mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode {mode!r} is not supported: use 'rgb_array' or None")
    return mode


def _infos(info: Any, n: int) -> list:
    """The info dicts of a batch of ``n`` transitions (one dict stands for all)."""
    if isinstance(info, Mapping):
        return [info] * n
    infos = list(np.asarray(info, dtype=object).reshape(-1)) if n else []
    if len(infos) != n:
        raise ValueError(f"{len(infos)} info dicts for {n} goals")
    return infos


def _goal_batch(achieved, desired):
    a = np.asarray(achieved, dtype=np.float32)
    d = np.asarray(desired, dtype=np.float32)
    if a.shape != d.shape or a.shape[-1:] != (2,):
        raise ValueError(f"achieved {a.shape} and desired {d.shape} goals must both be (..., 2)")
    return a, d, a.shape[:-1]


def _batched_reward(achieved_goal, desired_goal, info, flag: str, rule):
    """``rule(achieved (n, 2), desired (n, 2), ended_on_a_collision (n,))`` over one transition (a scalar)
    or a batch (its leading shape); ``info[flag]`` marks the transitions that collided."""
    a, d, shape = _goal_batch(achieved_goal, desired_goal)
    n = int(np.prod(shape)) if shape else 1
    collided = np.array([i.get(flag) is not None for i in _infos(info, n)], dtype=bool)
    reward = rule(a.reshape(-1, 2), d.reshape(-1, 2), collided)
    return reward.reshape(shape) if shape else np.float32(reward[0])


def _canvas(grid: np.ndarray, belief: Optional[np.ndarray]):
    """The map's image, its height in cells and the pixels per cell."""
    h, w = grid.shape
    px = _cell_size_px(w, h)
    return _paint_grid(grid, belief, px), h, px


def _cell_size_px(width: int, height: int) -> int:
    return int(max(4, min(24, 480 // max(width, height))))


def _paint_grid(grid: np.ndarray, belief: Optional[np.ndarray], px: int) -> np.ndarray:
    """An image of the map, north up (row 0 of ``grid`` at the bottom)."""
    colours = np.where(grid[..., None] == 1, _ROCK, _FREE)
    if belief is not None:
        # The truth, dimmed where the rover has not sensed it yet.
        colours = np.where((belief == 2)[..., None], (colours * 0.6).astype(np.uint8), colours)
    image = np.repeat(np.repeat(colours[::-1], px, axis=0), px, axis=1)
    return np.ascontiguousarray(image)


def _paint_cell(image: np.ndarray, cell, height: int, px: int, colour, inset: int) -> None:
    x, y = int(cell[0]), int(cell[1])
    row = height - 1 - y
    image[row * px + inset:(row + 1) * px - inset, x * px + inset:(x + 1) * px - inset] = colour


def _paint_rover(image: np.ndarray, pose, cell_size: float, height: int, px: int) -> None:
    """A disc at the rover's position with a line along its heading."""
    scale = px / cell_size
    cx, cy = pose[0] * scale, (height * cell_size - pose[1]) * scale
    r = max(2.0, 0.35 * px)
    ys, xs = np.mgrid[0:image.shape[0], 0:image.shape[1]]
    image[(xs - cx) ** 2 + (ys - cy) ** 2 <= r * r] = _ROVER
    for t in np.linspace(0.0, 1.6 * r, max(4, int(2 * r))):
        x, y = int(cx + t * np.cos(pose[2])), int(cy - t * np.sin(pose[2]))
        if 0 <= y < image.shape[0] and 0 <= x < image.shape[1]:
            image[y, x] = 255


class _DiscreteTask(gymnasium.Env):
    """The discrete task in one of marsnav's two worlds."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}
    _world = "grid"

    def __init__(
        self,
        terrain: str = "paper-10x10",
        obs: str = "one-hot",
        seed: int = 0,
        physics: Optional[Mapping[str, Any]] = None,
        sensing: Optional[Mapping[str, Any]] = None,
        render_mode: Optional[str] = None,
    ):
        self.render_mode = _render_mode(render_mode)
        self.core = _native.WorldCore(
            str(terrain), self._world, obs, int(seed), _json(physics, "physics"), _json(sensing, "sensing")
        )
        w, h = self.core.width, self.core.height
        low, high = (-1.0, 1.0) if obs == "coords" else (0.0, 1.0)
        goal = spaces.Box(low=np.zeros(2, np.float32), high=np.array([w - 1, h - 1], np.float32), dtype=np.float32)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(low, high, shape=(self.core.obs_dim,), dtype=np.float32),
                "achieved_goal": goal,
                "desired_goal": goal,
            }
        )
        self.action_space = spaces.Discrete(4)

    @staticmethod
    def _dict(o, a, d) -> dict:
        return {"observation": o, "achieved_goal": a, "desired_goal": d}

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"goal", "start"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}: expected goal, start")
        goal = tuple(int(v) for v in options["goal"]) if options.get("goal") is not None else None
        start = tuple(int(v) for v in options["start"]) if options.get("start") is not None else None
        o, a, d = self.core.reset(seed, goal, start)
        return self._dict(o, a, d), {"steps": 0}

    def step(self, action):
        o, a, d, reward, terminated, truncated, info = self.core.step(int(action))
        return self._dict(o, a, d), float(reward), bool(terminated), bool(truncated), info

    def compute_reward(self, achieved_goal, desired_goal, info):
        """+1 where the achieved cell is the desired one, -1 where the step collided, 0 elsewhere."""
        return _batched_reward(achieved_goal, desired_goal, info, "collision", _native.sparse_rewards)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        image, h, px = _canvas(self.core.grid(), self.core.belief())
        _paint_cell(image, self.core.goal, h, px, _GOAL, max(1, px // 6))
        pose = self.core.pose
        if pose is None:
            _paint_cell(image, self.core.agent, h, px, _ROVER, max(1, px // 4))
        else:
            _paint_rover(image, pose, self.core.cell_size, h, px)
        return image


class GridEnv(_DiscreteTask):
    """``marsnav/Grid-v0``: the paper's grid task, four moves between 3 m cells.

    ``terrain`` is a terrain file, a bundled name (``paper-10x10``, ``paper-20x20``, ``paper-20x30``) or a
    generator spec ``gen:PRESET:WxH:SEED``; ``obs`` is ``coords``, ``one-hot`` or ``local``; ``physics``
    and ``sensing`` are dicts of the ``[physics]`` and ``[sensing]`` settings of a configuration file.
    An episode ends on the goal (+1) or a collision (-1, terminated), or after length + width moves
    (truncated). ``reset(options={"goal": (x, y)})`` fixes the goal.
    """

    _world = "grid"


class PhysicsEnv(_DiscreteTask):
    """``marsnav/Physics-v0``: the grid task with the rapier2d rover driving each move.

    A move turns the rover in place and drives it to the next cell's centre; a collision is a real
    contact with a rock or the boundary. ``info`` carries the pose, the simulated time, the slip and
    whether the rover arrived. Arguments as for :class:`GridEnv`.
    """

    _world = "physics"


class RoverContinuousEnv(gymnasium.Env):
    """``marsnav/RoverContinuous-v0``: the rover driven by forward speed and turn rate.

    An action is ``[speed, turn]`` in [-1, 1], fractions of the drive's top forward speed (1.5 m/s by
    default; negative: reverse) and top turn rate (1.5 rad/s, counter-clockwise positive). One step holds
    the command for one control period (0.1 s by default). ``observation`` is
    ``[x, y, cos θ, sin θ, v, ω, r₁ … rₙ]`` (position scaled to [-1, 1] over the field, speeds as fractions
    of their limits, ranges as fractions of the sensor's range); the goals are positions in metres. The
    episode ends within ``goal_radius`` of the goal's centre (+1) or on a contact (-1), and is truncated
    after the grid task's step limit times ``periods_per_move`` periods. ``task`` holds those two settings.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        terrain: str = "paper-10x10",
        seed: int = 0,
        physics: Optional[Mapping[str, Any]] = None,
        task: Optional[Mapping[str, Any]] = None,
        render_mode: Optional[str] = None,
    ):
        self.render_mode = _render_mode(render_mode)
        self.core = _native.ContinuousCore(str(terrain), int(seed), _json(physics, "physics"), _json(task, "task"))
        width, height = self.core.size_m
        n = self.core.rays
        low = np.array([-1.0] * 6 + [0.0] * n, np.float32)
        high = np.array([1.0] * 6 + [1.0] * n, np.float32)
        goal = spaces.Box(np.zeros(2, np.float32), np.array([width, height], np.float32), dtype=np.float32)
        self.observation_space = spaces.Dict(
            {"observation": spaces.Box(low, high, dtype=np.float32), "achieved_goal": goal, "desired_goal": goal}
        )
        self._limits = np.array([self.core.max_speed, self.core.max_turn_rate], np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"goal"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}: expected goal")
        goal = tuple(int(v) for v in options["goal"]) if options.get("goal") is not None else None
        o, a, d = self.core.reset(seed, goal)
        return {"observation": o, "achieved_goal": a, "desired_goal": d}, {"steps": 0}

    def step(self, action):
        command = np.clip(np.asarray(action, dtype=np.float32).reshape(-1), -1.0, 1.0) * self._limits
        o, a, d, reward, terminated, truncated, info = self.core.step(command.astype(np.float32))
        obs = {"observation": o, "achieved_goal": a, "desired_goal": d}
        return obs, float(reward), bool(terminated), bool(truncated), info

    def compute_reward(self, achieved_goal, desired_goal, info):
        """+1 within ``goal_radius`` of the desired position, -1 where the step ended on a contact, 0
        elsewhere."""
        radius = self.core.goal_radius
        rule = lambda a, d, contact: _native.continuous_rewards(a, d, contact, radius)  # noqa: E731
        return _batched_reward(achieved_goal, desired_goal, info, "contact", rule)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        image, h, px = _canvas(self.core.grid(), None)
        size = self.core.cell_size
        gx, gy = self.core.goal
        _paint_cell(image, (gx // size, gy // size), h, px, _GOAL, max(1, px // 6))
        _paint_rover(image, self.core.pose, size, h, px)
        return image


class VectorGridEnv(VectorEnv):
    """``num_envs`` grid worlds on one terrain, stepped in Rust in one call (the GIL released).

    Observations are the single env's ``Dict`` with a leading axis of ``num_envs``. A world whose episode
    ended resets on the next step (``AutoresetMode.NEXT_STEP``, Gymnasium's default): that step ignores its
    action and returns the new episode's first observation, reward 0, neither terminated nor truncated.
    ``info`` holds ``collision`` (with its mask ``_collision``). World ``i`` draws its goals from the
    stream of ``seed + i``.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        terrain: str = "paper-10x10",
        num_envs: int = 8,
        obs: str = "one-hot",
        seed: int = 0,
        physics: Optional[Mapping[str, Any]] = None,
        sensing: Optional[Mapping[str, Any]] = None,
    ):
        self.core = _native.VectorCore(
            str(terrain), int(num_envs), obs, int(seed), _json(physics, "physics"), _json(sensing, "sensing")
        )
        self.num_envs = self.core.num_envs
        single = GridEnv(terrain, obs, seed, physics, sensing)
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._mask = np.ones(self.num_envs, dtype=bool)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"a vector env takes no reset options, got {sorted(options)}")
        o, a, d = self.core.reset(seed)
        return {"observation": o, "achieved_goal": a, "desired_goal": d}, {}

    def step(self, actions):
        o, a, d, reward, terminated, truncated, collision = self.core.step(np.asarray(actions, dtype=np.int64).reshape(-1))
        obs = {"observation": o, "achieved_goal": a, "desired_goal": d}
        return obs, reward, terminated, truncated, {"collision": collision, "_collision": self._mask}

    def compute_reward(self, achieved_goal, desired_goal, info):
        """As :meth:`GridEnv.compute_reward`; ``info`` may be this env's batched info."""
        if isinstance(info, Mapping) and isinstance(info.get("collision"), np.ndarray):
            # This env's own batched info: one flag per world.
            a, d, shape = _goal_batch(achieved_goal, desired_goal)
            collided = np.asarray(info["collision"], dtype=bool).reshape(-1)
            return _native.sparse_rewards(a.reshape(-1, 2), d.reshape(-1, 2), collided).reshape(shape)
        return _batched_reward(achieved_goal, desired_goal, info, "collision", _native.sparse_rewards)


def vector(
    terrain: str = "paper-10x10",
    num_envs: int = 8,
    obs: str = "one-hot",
    seed: int = 0,
    physics: Optional[Mapping[str, Any]] = None,
    sensing: Optional[Mapping[str, Any]] = None,
    **kwargs: Any,
) -> VectorGridEnv:
    """A :class:`VectorGridEnv`; also the vector entry point of ``gymnasium.make_vec("marsnav/Grid-v0",
    num_envs=N, vectorization_mode="vector_entry_point")``."""
    kwargs.pop("render_mode", None)
    if kwargs:
        raise ValueError(f"unknown arguments {sorted(kwargs)} for a marsnav vector env")
    return VectorGridEnv(terrain, num_envs, obs, seed, physics, sensing)


__all__: Sequence[str] = ["GridEnv", "PhysicsEnv", "RoverContinuousEnv", "VectorGridEnv", "vector"]
