"""Training sweeps on a Ray cluster: every combination of a grid of settings × seeds as one Ray task.

Each task runs :func:`marsnav.train` in a Ray worker and writes its run folder exactly as
``marsnav train`` would, laid out as ``marsnav reproduce`` lays out its own:
``OUT/table-N/ALGO-MAP[-SETTINGS]/seed-S/``. The sweep then tabulates the runs with the same Rust code
``marsnav reproduce`` uses, into ``OUT/table-N.json`` and ``OUT/table-N.md``, and returns the table.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import time
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional, Sequence

from . import _native

#: Keys of a sweep's grid that name the row of the table rather than a setting.
_ROW_KEYS = ("algo", "terrain", "episodes")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.=_-]+", "-", text).strip("-")


def _combinations(grid: Mapping[str, Sequence[Any]]) -> list[dict]:
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError("grid must be a non-empty dict from setting names to lists of values")
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise ValueError(f"grid[{key!r}] must be a list of values, got {values!r}")
    keys = list(grid)
    lists = [list(grid[k]) for k in keys]
    for key, values in zip(keys, lists):
        if not values:
            raise ValueError(f"grid[{key!r}] is empty: the sweep would run nothing")
    return [dict(zip(keys, combo)) for combo in itertools.product(*lists)]


def plan(grid: Mapping[str, Sequence[Any]], seeds: Iterable[int], out: "str | os.PathLike[str]", table: int = 3):
    """The sweep's runs without running them: ``(groups, tasks)``, ``groups`` as ``(folder, settings)``
    rows of the table and ``tasks`` the :func:`marsnav.train` configuration of every run."""
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("at least one seed is needed")
    root = Path(out) / f"table-{int(table)}"
    groups, tasks = [], []
    for combo in _combinations(grid):
        algo = str(combo.get("algo", "gdh-dqn"))
        terrain = str(combo.get("terrain", "paper-10x10"))
        extra = {k: v for k, v in combo.items() if k not in _ROW_KEYS}
        settings = ", ".join(f"{k}={v}" for k, v in sorted(extra.items()))
        name = f"{algo}-{_slug(terrain)}" + (f"-{_slug(settings.replace(', ', '-'))}" if settings else "")
        folder = root / name
        groups.append((str(folder), settings))
        for s in seeds:
            tasks.append({**combo, "seed": s, "out": str(folder / f"seed-{s}")})
    return groups, tasks


def _folder_files(folder: Path) -> dict:
    """Every file of a run folder, by its path inside it (hidden leftovers of interrupted writes aside)."""
    files = (p for p in sorted(folder.rglob("*")) if p.is_file())
    return {str(p.relative_to(folder)): p.read_bytes() for p in files if not p.name.startswith(".")}


def _write_missing(folder: Path, files: Mapping[str, bytes]) -> None:
    """Writes the files a task sent back that the driver does not see (a worker on another node without a
    shared folder); files already there (the same folder, shared) are left as they are."""
    for name, data in files.items():
        path = folder / name
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)


def _train_remote():
    import ray

    @ray.remote
    def train_task(config: dict) -> dict:
        import marsnav

        marsnav.train(config)
        return _folder_files(Path(config["out"]))

    return train_task


def sweep(
    grid: Mapping[str, Sequence[Any]],
    seeds: Iterable[int],
    out: "str | os.PathLike[str]",
    address: Optional[str] = None,
    table: int = 3,
    cpus_per_task: float = 1,
    init: Optional[Mapping[str, Any]] = None,
    overwrite: bool = False,
) -> dict:
    """Run every combination of ``grid`` × ``seeds`` as a Ray task and tabulate the runs.

    ``grid`` maps setting names (``algo``, ``terrain``, ``episodes``, any ``--set`` key such as
    ``"dqn.gamma"``) to lists of values. Each task asks Ray for ``cpus_per_task`` CPUs and runs one
    trainer. ``address=None`` starts (or joins) a local Ray instance; ``"auto"`` or ``"ray://HOST:10001"``
    joins a cluster, on whose every node marsnav must be installed. Each task sends its run folder back,
    so ``out`` need not be shared between the nodes: the driver writes what it does not see.
    ``init`` is passed on to ``ray.init``. A run folder that already holds a run is refused (``ValueError``
    from its task) unless ``overwrite``. Returns the table as ``marsnav reproduce --json`` prints it: the
    paper's figures (Table ``table``) beside each row's mean over seeds.
    """
    import ray

    groups, tasks = plan(grid, seeds, out, table)
    if overwrite:
        tasks = [{**t, "overwrite": True} for t in tasks]
    started = time.time()
    if not ray.is_initialized():
        ray.init(address=address, **dict(init or {}))
    train_task = _train_remote().options(num_cpus=cpus_per_task)
    for task, files in zip(tasks, ray.get([train_task.remote(t) for t in tasks])):
        _write_missing(Path(task["out"]), files)
    return json.loads(_native.tabulate(str(int(table)), groups, os.fspath(out), time.time() - started))
