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

Arguments are checked as given: a wrong type raises ``TypeError``, a wrong value ``ValueError``, each
naming the argument; nothing is coerced. Every env pickles (its settings and its episode so far), so
that subprocess vector envs and ``copy.deepcopy`` work.
"""

from __future__ import annotations

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from . import _check, _native
from .types import OBS, Obs, World

#: An observation of every env: ``observation``, ``achieved_goal``, ``desired_goal``.
DictObs = Dict[str, NDArray[np.float32]]

_FREE = np.array([196, 120, 70], dtype=np.uint8)
_ROCK = np.array([72, 44, 30], dtype=np.uint8)
_GOAL = np.array([60, 200, 90], dtype=np.uint8)
_ROVER = np.array([70, 140, 230], dtype=np.uint8)



def _render_mode(mode: Optional[str]) -> Optional[str]:
    if mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode {mode!r} is not supported: use 'rgb_array' or None")
    return mode


def _infos(info: Any, n: int) -> List[Mapping[str, Any]]:
    """The info dicts of a batch of ``n`` transitions (one dict stands for all)."""
    if isinstance(info, Mapping):
        return [info] * n
    infos = list(np.asarray(info, dtype=object).reshape(-1)) if n else []
    if len(infos) != n:
        raise ValueError(f"{len(infos)} info dicts for {n} goals")
    return infos


def _goal_batch(achieved: Any, desired: Any, cells: bool) -> Tuple[NDArray[np.float32], NDArray[np.float32], Tuple[int, ...]]:
    if cells:
        a, d = _check.goal_cells(achieved, "achieved_goal"), _check.goal_cells(desired, "desired_goal")
    else:
        a, d = np.asarray(achieved, dtype=np.float32), np.asarray(desired, dtype=np.float32)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(d))):
            raise ValueError("achieved_goal and desired_goal must be finite positions")
    if a.shape != d.shape or a.shape[-1:] != (2,):
        raise ValueError(f"achieved {a.shape} and desired {d.shape} goals must both be (..., 2)")
    return a, d, tuple(a.shape[:-1])


RewardRule = Callable[[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_]], NDArray[np.float32]]


def _batched_reward(achieved_goal: Any, desired_goal: Any, info: Any, flag: str, rule: RewardRule, cells: bool) -> Any:
    """``rule(achieved (n, 2), desired (n, 2), ended_on_a_collision (n,))`` over one transition (a scalar)
    or a batch (its leading shape); ``info[flag]`` marks the transitions that collided."""
    a, d, shape = _goal_batch(achieved_goal, desired_goal, cells)
    n = int(np.prod(shape)) if shape else 1
    collided = np.array([i.get(flag) is not None for i in _infos(info, n)], dtype=bool)
    reward = rule(a.reshape(-1, 2), d.reshape(-1, 2), collided)
    return reward.reshape(shape) if shape else np.float32(reward[0])


def _canvas(grid: NDArray[np.uint8], belief: Optional[NDArray[np.uint8]]) -> Tuple[NDArray[np.uint8], int, int]:
    """The map's image, its height in cells and the pixels per cell."""
    h, w = grid.shape
    px = int(max(4, min(24, 480 // max(w, h))))
    colours = np.where(grid[..., None] == 1, _ROCK, _FREE)
    if belief is not None:
        # The truth, dimmed where the rover has not sensed it yet.
        colours = np.where((belief == 2)[..., None], (colours * 0.6).astype(np.uint8), colours)
    image = np.repeat(np.repeat(colours[::-1], px, axis=0), px, axis=1)
    return np.ascontiguousarray(image, dtype=np.uint8), h, px


def _paint_cell(image: NDArray[np.uint8], cell: Sequence[float], height: int, px: int, colour: Any, inset: int) -> None:
    x, y = int(cell[0]), int(cell[1])
    row = height - 1 - y
    image[row * px + inset:(row + 1) * px - inset, x * px + inset:(x + 1) * px - inset] = colour


def _paint_rover(image: NDArray[np.uint8], pose: Sequence[float], cell_size: float, height: int, px: int) -> None:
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


def _move(action: Any) -> int:
    """A discrete action as given: an integer move 0–3 (a Python or numpy integer, or a 0-d array)."""
    # The common case first, cheaply: a step costs a few microseconds.
    if type(action) is int and 0 <= action <= 3:
        return action
    if isinstance(action, np.ndarray) and action.shape == ():
        action = action.item()
    return _check.integer(action, "action", 0, 3)


class _DiscreteTask(gymnasium.Env[DictObs, np.int64]):
    """The discrete task in one of marsnav's two worlds."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}
    _world: World = "grid"

    def __init__(
        self,
        terrain: str = "paper-10x10",
        obs: Obs = "one-hot",
        seed: int = 0,
        physics: Optional[Mapping[str, Any]] = None,
        sensing: Optional[Mapping[str, Any]] = None,
        render_mode: Optional[str] = None,
    ):
        self._args = dict(terrain=terrain, obs=obs, seed=seed, physics=physics, sensing=sensing, render_mode=render_mode)
        self.render_mode = _render_mode(render_mode)
        self.core = _native.WorldCore(
            _check.text(terrain, "terrain"),
            self._world,
            _check.choice(obs, "obs", OBS),
            _check.seed(seed),
            _check.settings(physics, "physics"),
            _check.settings(sensing, "sensing"),
        )
        w, h = self.core.width, self.core.height
        low, high = (-1.0, 1.0) if obs == "coords" else (0.0, 1.0)
        goal = spaces.Box(low=np.zeros(2, np.float32), high=np.array([w - 1, h - 1], np.float32), dtype=np.float32)
        self.observation_space = spaces.Dict(  # type: ignore[assignment]
            {
                "observation": spaces.Box(low, high, shape=(self.core.obs_dim,), dtype=np.float32),
                "achieved_goal": goal,
                "desired_goal": goal,
            }
        )
        self.action_space = spaces.Discrete(4)

    @staticmethod
    def _dict(o: NDArray[np.float32], a: NDArray[np.float32], d: NDArray[np.float32]) -> DictObs:
        return {"observation": o, "achieved_goal": a, "desired_goal": d}

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[DictObs, Dict[str, Any]]:
        """Starts an episode at the terrain's start with a goal drawn from the reachable goal set.

        ``seed`` reseeds the goal draws (and the sand's noise in physics). ``options`` may hold
        ``goal``, a cell ``(x, y)`` to head for instead (a free cell reachable from the start, other than
        it), and ``start``, a cell to start from instead of the terrain's (free and reachable, not the
        goal). Returns the observation and ``{"steps": 0}``."""
        seed = _check.optional_seed(seed)
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"goal", "start"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}: expected goal, start")
        goal = _check.cell(options["goal"], "options['goal']") if options.get("goal") is not None else None
        start = _check.cell(options["start"], "options['start']") if options.get("start") is not None else None
        o, a, d = self.core.reset(seed, goal, start)
        return self._dict(o, a, d), {"steps": 0}

    def step(self, action: Any) -> Tuple[DictObs, float, bool, bool, Dict[str, Any]]:
        """One move: ``action`` 0 up, 1 down, 2 left, 3 right (an integer). Returns the observation, the
        reward (+1 on the goal, -1 on a collision, 0 otherwise), terminated (goal or collision), truncated
        (the step limit, length + width of the map) and ``info``: ``steps``, ``collision`` (``None``,
        ``"obstacle"`` with ``obstacle`` its cell, or ``"border"``), ``is_success``, ``outcome``
        (``None`` under way, else ``"success"``, ``"collision"`` or ``"timeout"``), and in physics
        ``pose``, ``sim_time``, ``slip`` and ``arrived``."""
        o, a, d, reward, terminated, truncated, info = self.core.step(_move(action))
        return self._dict(o, a, d), float(reward), bool(terminated), bool(truncated), info

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """+1 where the achieved cell is the desired one, -1 where the step collided, 0 elsewhere, for one
        pair of cells or a batch; goals that are not cells are refused."""
        return _batched_reward(achieved_goal, desired_goal, info, "collision", _native.sparse_rewards, True)

    def render(self) -> Optional[NDArray[np.uint8]]:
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

    def __getstate__(self) -> Dict[str, Any]:
        return {"args": self._args, "episode": bytes(self.core.state())}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        type(self).__init__(self, **state["args"])
        self.core.restore(state["episode"])


class GridEnv(_DiscreteTask):
    """``marsnav/Grid-v0``: the paper's grid task, four moves between 3 m cells.

    ``terrain`` is a terrain file, a bundled name (``paper-10x10``, ``paper-20x20``, ``paper-20x30``) or a
    generator spec ``gen:PRESET:WxH:SEED``; ``obs`` is ``coords``, ``one-hot`` or ``local``; ``physics``
    and ``sensing`` are dicts of the ``[physics]`` and ``[sensing]`` settings of a configuration file.
    An episode ends on the goal (+1) or a collision (-1, terminated), or after length + width moves
    (truncated). ``reset(options={"goal": (x, y), "start": (x, y)})`` fixes the goal and the start.
    """

    _world = "grid"


class PhysicsEnv(_DiscreteTask):
    """``marsnav/Physics-v0``: the grid task with the rapier2d rover driving each move.

    A move turns the rover in place and drives it to the next cell's centre; a collision is a real
    contact with a rock or the boundary. ``info`` carries the pose, the simulated time, the slip and
    whether the rover arrived. Arguments as for :class:`GridEnv`.
    """

    _world = "physics"


class RoverContinuousEnv(gymnasium.Env[DictObs, NDArray[np.float32]]):
    """``marsnav/RoverContinuous-v0``: the rover driven by forward speed and turn rate.

    An action is ``[speed, turn]`` in [-1, 1], fractions of the drive's top forward speed (1.5 m/s by
    default; negative: reverse) and top turn rate (1.5 rad/s, counter-clockwise positive). One step holds
    the command for one control period (0.1 s by default). ``observation`` is
    ``[x, y, cos θ, sin θ, v, ω, r₁ … rₙ]`` (position scaled to [-1, 1] over the field, speeds as fractions
    of their limits, ranges as fractions of the sensor's range); the goals are positions in metres,
    ``reset(options={"goal": (x, y)})``'s too. The episode ends within ``goal_radius`` of the goal's
    centre (+1) or on a contact (-1), and is truncated after the grid task's step limit times
    ``periods_per_move`` periods. ``task`` holds those two settings.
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
        self._args = dict(terrain=terrain, seed=seed, physics=physics, task=task, render_mode=render_mode)
        self.render_mode = _render_mode(render_mode)
        self.core = _native.ContinuousCore(
            _check.text(terrain, "terrain"),
            _check.seed(seed),
            _check.settings(physics, "physics"),
            _check.settings(task, "task"),
        )
        width, height = self.core.size_m
        n = self.core.rays
        low = np.array([-1.0] * 6 + [0.0] * n, np.float32)
        high = np.array([1.0] * 6 + [1.0] * n, np.float32)
        goal = spaces.Box(np.zeros(2, np.float32), np.array([width, height], np.float32), dtype=np.float32)
        self.observation_space = spaces.Dict(  # type: ignore[assignment]
            {"observation": spaces.Box(low, high, dtype=np.float32), "achieved_goal": goal, "desired_goal": goal}
        )
        self._limits = np.array([self.core.max_speed, self.core.max_turn_rate], np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[DictObs, Dict[str, Any]]:
        """Starts an episode at the terrain's start, at rest. ``options["goal"]``, a point ``(x, y)`` in
        metres, picks the goal cell holding it (its centre is then ``desired_goal``); by default the
        goal is drawn from the reachable goal set."""
        seed = _check.optional_seed(seed)
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"goal"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}: expected goal")
        goal = _check.point(options["goal"], "options['goal']") if options.get("goal") is not None else None
        o, a, d = self.core.reset(seed, goal)
        return {"observation": o, "achieved_goal": a, "desired_goal": d}, {"steps": 0}

    def step(self, action: Any) -> Tuple[DictObs, float, bool, bool, Dict[str, Any]]:
        """Holds ``action`` ``[speed, turn]`` (two numbers in [-1, 1], clipped) for one control period.
        Returns the observation, the reward, terminated, truncated and ``info``: ``steps``, ``slip``,
        ``pose``, ``contact`` (``None``, ``"rock"``, ``"crater"`` or ``"boundary"``), ``is_success`` and
        ``outcome``."""
        a = np.asarray(action)
        if a.dtype.kind not in "fiu" or a.dtype == np.bool_:
            raise TypeError(f"action must be two numbers [speed, turn], got {action!r}")
        if a.shape != (2,):
            raise ValueError(f"action must be [speed, turn] (shape (2,)), got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {action!r}")
        command = np.clip(a.astype(np.float32), -1.0, 1.0) * self._limits
        o, ach, des, reward, terminated, truncated, info = self.core.step(command.astype(np.float32))
        obs = {"observation": o, "achieved_goal": ach, "desired_goal": des}
        return obs, float(reward), bool(terminated), bool(truncated), info

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """+1 within ``goal_radius`` of the desired position, -1 where the step ended on a contact, 0
        elsewhere."""
        radius = self.core.goal_radius

        def rule(a: NDArray[np.float32], d: NDArray[np.float32], contact: NDArray[np.bool_]) -> NDArray[np.float32]:
            return _native.continuous_rewards(a, d, contact, radius)

        return _batched_reward(achieved_goal, desired_goal, info, "contact", rule, False)

    def render(self) -> Optional[NDArray[np.uint8]]:
        if self.render_mode != "rgb_array":
            return None
        image, h, px = _canvas(self.core.grid(), None)
        size = self.core.cell_size
        gx, gy = self.core.goal
        _paint_cell(image, (gx // size, gy // size), h, px, _GOAL, max(1, px // 6))
        _paint_rover(image, self.core.pose, size, h, px)
        return image

    def __getstate__(self) -> Dict[str, Any]:
        return {"args": self._args, "episode": bytes(self.core.state())}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        RoverContinuousEnv.__init__(self, **state["args"])
        self.core.restore(state["episode"])


def _actions(actions: Any, n: int) -> NDArray[np.int64]:
    """A vector env's actions as given: ``n`` integer moves 0–3."""
    a = np.asarray(actions)
    if a.dtype.kind not in "iu":
        raise TypeError(f"actions must be integers (one move 0-3 per world), got dtype {a.dtype}")
    if a.shape != (n,):
        raise ValueError(f"actions must be one move per world, shape ({n},), got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.int64)


def _vector_info(steps: Any, collision: Any, obstacle: Any, hit: Any, success: Any, outcome: Any) -> Dict[str, Any]:
    """A vector step's info: the single env's keys and values, each with its mask (Gymnasium's vector
    convention), as the core built them."""
    every = np.ones(len(steps), dtype=bool)
    return {
        "steps": steps,
        "_steps": every,
        "collision": collision,
        "_collision": every,
        "obstacle": obstacle,
        "_obstacle": hit,
        "is_success": success,
        "_is_success": every,
        "outcome": outcome,
        "_outcome": every,
    }


class VectorGridEnv(VectorEnv[DictObs, NDArray[np.int64], NDArray[np.int64]]):
    """``num_envs`` grid worlds on one terrain, stepped in Rust in one call (the GIL released).

    Observations are the single env's ``Dict`` with a leading axis of ``num_envs``, and ``info`` holds
    the single env's keys (``steps``, ``collision``, ``obstacle``, ``is_success``, ``outcome``), each an
    array with its mask ``_key``. A world whose episode ended resets on the next step
    (``AutoresetMode.NEXT_STEP``, Gymnasium's default): that step ignores its action and returns the new
    episode's first observation, reward 0, neither terminated nor truncated. World ``i`` draws its goals
    from the stream of ``seed + i``. ``render()`` returns each world's picture.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"]}

    def __init__(
        self,
        terrain: str = "paper-10x10",
        num_envs: int = 8,
        obs: Obs = "one-hot",
        seed: int = 0,
        physics: Optional[Mapping[str, Any]] = None,
        sensing: Optional[Mapping[str, Any]] = None,
        render_mode: Optional[str] = None,
    ):
        self._args = dict(terrain=terrain, num_envs=num_envs, obs=obs, seed=seed, physics=physics, sensing=sensing,
                          render_mode=render_mode)
        self.render_mode = _render_mode(render_mode)
        self.core = _native.VectorCore(
            _check.text(terrain, "terrain"),
            _check.integer(num_envs, "num_envs", 1),
            _check.choice(obs, "obs", OBS),
            _check.seed(seed),
            _check.settings(physics, "physics"),
            _check.settings(sensing, "sensing"),
        )
        self.num_envs = self.core.num_envs
        single = GridEnv(terrain, obs, seed, physics, sensing)
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(
        self, *, seed: Optional[Union[int, List[int]]] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[DictObs, Dict[str, Any]]:
        """Starts every world's episode (world ``i`` reseeded by ``seed + i`` when ``seed`` is given)."""
        if isinstance(seed, list):
            raise TypeError("seed must be one integer (world i is seeded by seed + i), not a list")
        seed = _check.optional_seed(seed)
        super().reset(seed=seed)
        if options:
            raise ValueError(f"a vector env takes no reset options, got {sorted(options)}")
        o, a, d = self.core.reset(seed)
        return {"observation": o, "achieved_goal": a, "desired_goal": d}, {}

    def step(self, actions: Any) -> Tuple[DictObs, Any, Any, Any, Dict[str, Any]]:
        """One move in every world: ``actions``, one integer move per world."""
        o, a, d, reward, terminated, truncated, *info = self.core.step(_actions(actions, self.num_envs))
        return {"observation": o, "achieved_goal": a, "desired_goal": d}, reward, terminated, truncated, _vector_info(*info)

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """As :meth:`GridEnv.compute_reward`; ``info`` may be this env's batched info."""
        if isinstance(info, Mapping) and isinstance(info.get("collision"), np.ndarray):
            # This env's own batched info: one entry per world.
            a, d, shape = _goal_batch(achieved_goal, desired_goal, True)
            collided = np.array([c is not None for c in np.asarray(info["collision"]).reshape(-1)], dtype=bool)
            return _native.sparse_rewards(a.reshape(-1, 2), d.reshape(-1, 2), collided).reshape(shape)
        return _batched_reward(achieved_goal, desired_goal, info, "collision", _native.sparse_rewards, True)

    def render(self) -> Optional[Tuple[NDArray[np.uint8], ...]]:
        if self.render_mode != "rgb_array":
            return None
        frames = []
        for i in range(self.num_envs):
            image, h, px = _canvas(self.core.grid(), None)
            agent, goal = self.core.cells(i)
            _paint_cell(image, goal, h, px, _GOAL, max(1, px // 6))
            _paint_cell(image, agent, h, px, _ROVER, max(1, px // 4))
            frames.append(image)
        return tuple(frames)

    def __getstate__(self) -> Dict[str, Any]:
        return {"args": self._args, "episodes": bytes(self.core.state())}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        VectorGridEnv.__init__(self, **state["args"])
        self.core.restore(state["episodes"])


def vector(
    terrain: str = "paper-10x10",
    num_envs: int = 8,
    obs: Obs = "one-hot",
    seed: int = 0,
    physics: Optional[Mapping[str, Any]] = None,
    sensing: Optional[Mapping[str, Any]] = None,
    render_mode: Optional[str] = None,
    **kwargs: Any,
) -> VectorGridEnv:
    """A :class:`VectorGridEnv`; also the vector entry point of ``gymnasium.make_vec("marsnav/Grid-v0",
    num_envs=N, vectorization_mode="vector_entry_point")``."""
    if kwargs:
        raise TypeError(f"unknown arguments {sorted(kwargs)} for a marsnav vector env")
    return VectorGridEnv(terrain, num_envs, obs, seed, physics, sensing, render_mode)


__all__: Sequence[str] = ["GridEnv", "PhysicsEnv", "RoverContinuousEnv", "VectorGridEnv", "vector", "DictObs"]
