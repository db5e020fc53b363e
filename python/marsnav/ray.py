"""Training sweeps on a Ray cluster: every combination of a grid of settings × seeds as one Ray task.

Each task trains one run in a Ray worker's scratch space, exactly as ``marsnav train`` would, and sends
its folder back; the driver alone writes it, laid out as ``marsnav reproduce`` lays out its own:
``OUT/table-N/ALGO-MAP[-SETTINGS]/seed-S/``. The sweep then tabulates the runs with the same Rust code
``marsnav reproduce`` uses, into ``OUT/table-N.json`` and ``OUT/table-N.md``, and returns the table.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from . import _native

#: Keys of a sweep's grid that name the row of the table rather than a setting.
_ROW_KEYS = ("algo", "terrain", "episodes")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.=_-]+", "-", text).strip("-")


def _combinations(grid: Mapping[str, Sequence[Any]]) -> List[Dict[str, Any]]:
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


Plan = Tuple[List[Tuple[str, str]], List[Dict[str, Any]]]


def plan(grid: Mapping[str, Sequence[Any]], seeds: Iterable[int], out: "str | os.PathLike[str]", table: int = 3) -> Plan:
    """The sweep's runs without running them: ``(groups, tasks)``, ``groups`` as ``(folder, settings)``
    rows of the table and ``tasks`` the :func:`marsnav.train` configuration of every run."""
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("at least one seed is needed")
    root = Path(out) / f"table-{int(table)}"
    groups: List[Tuple[str, str]] = []
    tasks: List[Dict[str, Any]] = []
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


def _folder_files(folder: Path) -> Dict[str, bytes]:
    """Every file of a run folder, by its path inside it (hidden leftovers of interrupted writes aside;
    the folder's mark as marsnav's, which is hidden, kept)."""
    files = (p for p in sorted(folder.rglob("*")) if p.is_file())
    return {str(p.relative_to(folder)): p.read_bytes() for p in files if not p.name.startswith(".") or p.name == _MARKER}


#: The file that marks a folder as a marsnav run (``marsnav::usecase::MARKER``).
_MARKER = ".marsnav-run.json"


def _write_folder(folder: Path, files: Mapping[str, bytes]) -> None:
    """Writes ``files`` as the folder ``folder``, whole: built beside it, then put in its place, so that
    a driver stopped in the middle leaves the old folder or the new one."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = folder.with_name(f".{folder.name}.next")
    if staging.exists():
        shutil.rmtree(staging)
    for name, data in files.items():
        path = staging / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    old = folder.with_name(f".{folder.name}.old")
    if folder.exists():
        if old.exists():
            shutil.rmtree(old)
        folder.rename(old)
    staging.rename(folder)
    if old.exists():
        shutil.rmtree(old)


def _state_of(folder: Path, episodes: Optional[int]) -> str:
    """What a run folder holds for a sweep: ``"new"`` (nothing, or an empty folder), ``"done"`` (a run
    that ended with the episodes asked for), ``"partial"`` (a run of marsnav's to continue); anything
    else is refused."""
    if not folder.exists() or (folder.is_dir() and not any(folder.iterdir())):
        return "new"
    if not folder.is_dir() or not ((folder / _MARKER).exists() or (folder / "state.bin").exists()
                                   or (folder / "summary.json").exists()):
        raise ValueError(f"{folder} is not a marsnav run and is not empty: a sweep writes only into its own runs")
    summary = folder / "summary.json"
    if summary.exists():
        s = json.loads(summary.read_text())
        if not s.get("interrupted") and (episodes is None or s.get("episodes", 0) >= int(episodes)):
            return "done"
    return "partial"


def _train_remote() -> Any:
    import ray

    @ray.remote
    def train_task(config: Dict[str, Any], files: Optional[Dict[str, bytes]]) -> Dict[str, bytes]:
        """Trains (or, given a stopped run's files, continues) one run in scratch space of this worker's
        own, and sends its folder back; nothing stays on the worker."""
        import marsnav

        scratch = Path(tempfile.mkdtemp(prefix="marsnav-sweep-"))
        try:
            run = scratch / "run"
            if files:
                _write_folder(run, files)
            marsnav._native.continue_training(json.dumps({**config, "out": str(run)}))
            return _folder_files(run)
        finally:
            shutil.rmtree(scratch, ignore_errors=True)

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
) -> Dict[str, Any]:
    """Run every combination of ``grid`` × ``seeds`` as a Ray task and tabulate the runs.

    ``grid`` maps setting names (``algo``, ``terrain``, ``episodes``, any ``--set`` key such as
    ``"dqn.gamma"``) to lists of values. Each task asks Ray for ``cpus_per_task`` CPUs and runs one
    trainer. ``address=None`` starts (or joins) a local Ray instance; ``"auto"`` or ``"ray://HOST:10001"``
    joins a cluster, on whose every node marsnav must be installed.

    Only the driver writes: ``out`` is resolved to an absolute path here, each task trains in scratch
    space of its worker's own and sends its run folder back, and the driver writes it under ``out``
    (so ``out`` need not be shared between the nodes, and no worker's working folder receives anything).
    A sweep reruns idempotently: runs that ended are kept and tabulated, runs that stopped are sent to a
    worker and continued, missing ones are trained; ``overwrite`` trains every run again. A folder in the
    way that is not a marsnav run is refused before anything runs. ``init`` is passed on to ``ray.init``.
    Returns the table as ``marsnav reproduce --json`` prints it: the paper's figures (Table ``table``)
    beside each row's mean over seeds.
    """
    import ray

    root = Path(out).resolve()
    groups, tasks = plan(grid, seeds, root, table)
    todo = []
    for task in tasks:
        folder = Path(task.pop("out"))
        state = "new" if overwrite else _state_of(folder, task.get("episodes"))
        if state != "done":
            files = _folder_files(folder) if state == "partial" else None
            todo.append((folder, task, files))
    started = time.time()
    if todo and not ray.is_initialized():
        ray.init(address=address, **dict(init or {}))
    train_task = _train_remote().options(num_cpus=cpus_per_task)
    refs = [train_task.remote(task, files) for _, task, files in todo]
    for (folder, _, _), files in zip(todo, ray.get(refs)):
        _write_folder(folder, files)
    table_json: Dict[str, Any] = json.loads(_native.tabulate(str(int(table)), groups, os.fspath(root), time.time() - started))
    return table_json
