"""Arguments as the user wrote them, checked before they cross into Rust: a wrong type raises
``TypeError`` and a wrong value ``ValueError``, each naming the argument; nothing is coerced silently."""

from __future__ import annotations

import json
import math
import numbers
from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np

#: The largest seed a marsnav random stream takes.
_SEED_MAX = 2**64 - 1


def integer(value: Any, name: str, low: Optional[int] = None, high: Optional[int] = None) -> int:
    """``value`` as an int: a Python or numpy integer (not a bool, a float or a string), in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        bounds = f"from {low}" + (f" to {high}" if high is not None else " up")
        raise ValueError(f"{name} must be an integer {bounds}, got {n}")
    return n


def seed(value: Any, name: str = "seed") -> int:
    """A seed: a whole number from 0 to 2⁶⁴ − 1."""
    return integer(value, name, 0, _SEED_MAX)


def optional_seed(value: Any, name: str = "seed") -> Optional[int]:
    return None if value is None else seed(value, name)


def choice(value: Any, name: str, valid: Sequence[str]) -> str:
    """One of the names ``valid``."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {', '.join(valid)}; got {value!r}")
    if value not in valid:
        raise ValueError(f"{name} {value!r} is not one of {', '.join(valid)}")
    return value


def text(value: Any, name: str) -> str:
    """A string, or a path."""
    import os

    if isinstance(value, os.PathLike):
        return str(os.fspath(value))
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, got {value!r} ({type(value).__name__})")
    return value


def cell(value: Any, name: str) -> Tuple[int, int]:
    """A cell ``(x, y)``: a pair of whole numbers, neither negative."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) or len(value) != 2:
        raise TypeError(f"{name} must be a pair of integers (x, y), got {value!r}")
    x, y = (integer(v, f"{name}[{i}]") for i, v in enumerate(value))
    if x < 0 or y < 0:
        raise ValueError(f"{name} {(x, y)} is not a cell: coordinates are 0 or more")
    return x, y


def point(value: Any, name: str) -> Tuple[float, float]:
    """A point ``(x, y)`` in metres: a pair of finite numbers."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) or len(value) != 2:
        raise TypeError(f"{name} must be a pair of numbers (x, y) in metres, got {value!r}")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (numbers.Real, np.number)):
            raise TypeError(f"{name}[{i}] must be a number, got {v!r}")
        if not math.isfinite(float(v)):
            raise ValueError(f"{name}[{i}] must be finite, got {v}")
        out.append(float(v))
    return out[0], out[1]


def _finite(value: Any, path: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{path} must be a finite number, got {value}")
    if isinstance(value, Mapping):
        for k, v in value.items():
            _finite(v, f"{path}[{k!r}]")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _finite(v, f"{path}[{i}]")


def settings(value: Optional[Mapping[str, Any]], name: str) -> Optional[str]:
    """A dict of settings as JSON for Rust, its numbers checked finite (JSON has no NaN)."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise TypeError(f"{name} must be a dict of settings, got {type(value).__name__}")
    _finite(value, name)
    return json.dumps(dict(value), allow_nan=False)


def goal_cells(value: Any, name: str) -> np.ndarray:
    """Goals as an array of cells (..., 2): whole, finite and not negative."""
    a = np.asarray(value, dtype=np.float64)
    if a.shape[-1:] != (2,):
        raise ValueError(f"{name} must be cells [x, y] (shape (..., 2)), got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any(a < 0) or np.any(a != np.round(a)):
        raise ValueError(f"{name} must be cells: whole numbers of 0 or more, got {value!r}")
    return a.astype(np.float32)
