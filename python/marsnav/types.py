"""The names marsnav takes, as ``Literal`` types: the same strings as the command line and the files."""

from __future__ import annotations

from typing import Literal, Tuple

#: How an observation becomes the network's input.
Obs = Literal["coords", "one-hot", "local"]
#: The world of the discrete task.
World = Literal["grid", "physics"]
#: The learners.
Algo = Literal["gdh-dqn", "h-dqn", "dqn-her", "dqn", "dqn-shape"]
#: The classical planners.
Planner = Literal["astar", "dstar-lite"]
#: How an episode ended.
Outcome = Literal["success", "collision", "timeout"]
#: What a move ran into.
CollisionKind = Literal["obstacle", "border"]

OBS: Tuple[Obs, ...] = ("coords", "one-hot", "local")
WORLDS: Tuple[World, ...] = ("grid", "physics")
ALGOS: Tuple[Algo, ...] = ("gdh-dqn", "h-dqn", "dqn-her", "dqn", "dqn-shape")
OUTCOMES: Tuple[Outcome, ...] = ("success", "collision", "timeout")

__all__ = ["Obs", "World", "Algo", "Planner", "Outcome", "CollisionKind", "OBS", "WORLDS", "ALGOS", "OUTCOMES"]
