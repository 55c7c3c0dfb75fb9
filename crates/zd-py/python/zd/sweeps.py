"""Parameter sweeps over a scenario file on any ``concurrent.futures``-style
executor (docs/sweeps.md): a local process pool, a Dask ``Client``, Ray's
executor. What travels to a worker is the run's specification, plain data
(the scenario's path and a dict of overrides), never a zd object."""

from __future__ import annotations

import hashlib
import importlib.util
import itertools
import os
from typing import Any, Iterable, Mapping

from ._zd import _sweep_point as sweep_point
from ._zd import _sweep_points as sweep_points
from ._zd import track


def grid(axes: Mapping[str, Iterable[Any]]) -> list[dict[str, Any]]:
    """Every combination of the axes' values, as override dicts, in order
    (the last axis fastest). ``ValueError`` for an axis with no values."""
    keys = list(axes)
    values = []
    for key in keys:
        if not isinstance(key, str) or not key:
            raise ValueError(f"grid: an axis must be a dotted key of the scenario, got {key!r}")
        v = axes[key]
        if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
            raise ValueError(f"grid: axis {key!r} must be a list of values, got {v!r}")
        v = list(v)
        if not v:
            raise ValueError(f"grid: axis {key!r} has no values")
        values.append(v)
    return [dict(zip(keys, combo)) for combo in itertools.product(*values)]


def run_point(scenario: str, overrides: dict[str, Any]) -> list[dict[str, Any]]:
    """One grid point: ``zd.track(scenario, check=False, overrides=...)``, one
    row per run (algorithm and tau) with the overrides and every number,
    word and verdict of the run's JSON. Top-level, so that it pickles."""
    doc = track(scenario, check=False, overrides=overrides)
    rows = []
    for run in doc["runs"]:
        row = dict(overrides)
        for key, value in run.items():
            if isinstance(value, (int, float, str, bool)) or value is None:
                row[key] = value
        rows.append(row)
    return rows


def sweep_file(
    path: str | os.PathLike,
    executor: Any = None,
    *,
    shard: tuple[int, int] | None = None,
    frame: str | None = None,
) -> Any:
    """Runs a sweep file (docs/sweeps.md: a base scenario, a ``[grid]``, and
    optionally ``[[robots]]``) and returns its rows, the same rows as ``zd
    sweep FILE --json`` gives (one dict per run, in grid order).

    ``shard=(i, n)`` runs only the i-th of n contiguous blocks of the grid,
    as ``--shard i/n``. ``executor`` and ``frame`` as for :func:`sweep`;
    what travels to a worker is the file's path and a point's index. Every
    point's scenario is read before any runs (a ``ValueError`` names a bad
    one); a point whose worker fails is a ``RuntimeError`` naming it."""
    path = os.path.abspath(os.fspath(path))
    if not os.path.isfile(path):
        raise ValueError(f"sweep_file: no sweep file {path!r}")
    _check_executor(executor)
    _check_frame(frame)
    points = sweep_points(path, shard)
    digest = _digest(path)
    rows = _gather(run_sweep_point, (path, digest), points, executor)
    return _frame(rows, frame)


def _digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def run_sweep_point(spec: tuple[str, str], index: int) -> list[dict[str, Any]]:
    """Point ``index`` of the sweep file ``spec = (path, digest)``: its rows,
    after checking that the file is the one its points were listed from.
    Top-level, so that it pickles."""
    path, digest = spec
    if _digest(path) != digest:
        raise ValueError(f"sweep_file: {path!r} changed since its points were listed")
    rows = sweep_point(path, index)
    for row in rows:
        if row.get("point") != index:
            raise ValueError(f"sweep_file: point {index} gave a row of point {row.get('point')!r}")
    return rows


def _check_executor(executor: Any) -> None:
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(
            "sweep: executor must have submit(fn, *args) returning a future "
            f"(concurrent.futures, a Dask Client), got {type(executor).__name__}"
        )


def _gather(fn: Any, spec: Any, points: list[Any], executor: Any) -> list[dict[str, Any]]:
    """``fn(spec, point)`` for every point, here or on ``executor``, the
    rows in the points' order. A point that raised, or whose result is not
    a non-empty list of dicts, is named: never a shorter list."""
    if executor is None:
        parts = [(p, _named(p, lambda p=p: fn(spec, p))) for p in points]
    else:
        futures = [(p, executor.submit(fn, spec, p)) for p in points]
        parts = [(p, _named(p, f.result)) for p, f in futures]
    rows = []
    for p, part in parts:
        if not isinstance(part, list) or not part or not all(isinstance(r, dict) for r in part):
            raise RuntimeError(f"sweep: point {p!r} returned {type(part).__name__}, not its rows")
        rows.extend(part)
    return rows


def _named(point: Any, result: Any) -> Any:
    """``result()``, its error naming ``point``."""
    try:
        return result()
    except ValueError as e:
        raise ValueError(f"sweep: point {point!r}: {e}") from e
    except Exception as e:
        raise RuntimeError(f"sweep: point {point!r} did not return its rows: {e!r}") from e


def _check_frame(frame: str | None) -> None:
    """Before anything runs: a frame that could not be made loses no rows."""
    if frame not in (None, "pandas", "polars"):
        raise ValueError(f"sweep: frame must be None, 'pandas' or 'polars', got {frame!r}")
    if frame is not None and importlib.util.find_spec(frame) is None:
        raise ValueError(f"sweep: frame={frame!r} needs the {frame} package, which is not installed")


def _frame(rows: list[dict[str, Any]], frame: str | None) -> Any:
    if frame is None:
        return rows
    if frame == "pandas":
        import pandas

        return pandas.DataFrame(rows)
    if frame == "polars":
        import polars

        return polars.DataFrame(rows)
    _check_frame(frame)


def sweep(
    scenario: str | os.PathLike,
    axes: Mapping[str, Iterable[Any]],
    executor: Any = None,
    *,
    frame: str | None = None,
) -> Any:
    """Runs ``scenario`` at every point of the grid of ``axes`` (dotted keys
    to lists of values: ``{"tau": [0.01, 0.005], "algorithms": [["NI"],
    ["ZD-III"]]}``) and returns one row (a dict) per run, in grid order.

    ``executor``: anything with ``submit(fn, *args)`` returning a future with
    ``result()`` -- ``concurrent.futures.ProcessPoolExecutor``, a Dask
    ``distributed.Client``, Ray's executor; ``None`` runs here, one point
    after another. ``frame``: ``"pandas"`` or ``"polars"`` for a data frame
    of the rows. A bad key or value is a ``ValueError`` naming it, raised
    when its point runs."""
    # Absolute, so that a worker in another folder reads the same file.
    path = os.path.abspath(os.fspath(scenario))
    if not os.path.isfile(path):
        raise ValueError(f"sweep: no scenario file {path!r}")
    points = grid(axes)
    _check_executor(executor)
    _check_frame(frame)
    return _frame(_gather(run_point, path, points, executor), frame)
