"""zd.sweep over a scenario file (docs/sweeps.md): the same rows here and on
a process pool, overrides reach the run, bad axes and keys are named."""

import pickle
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import pytest
import zd

EXAMPLE1 = Path(__file__).resolve().parents[3] / "scenarios" / "example1.toml"

# Example 1 shortened: 2 s of the clover, two gaps, two algorithms.
AXES = {"tau": [0.01, 0.005], "algorithms": [["NI"], ["ZD-III"]], "duration": [2.0]}

# The per-step timings differ from run to run; every other figure is exact.
TIMINGS = {"actpu_ns", "median_ns", "p99_ns"}


def figures(rows):
    return [{k: v for k, v in r.items() if k not in TIMINGS} for r in rows]


def test_a_grid_is_every_combination_in_order():
    points = zd.grid({"a": [1, 2], "b": ["x", "y", "z"]})
    assert len(points) == 6
    assert points[0] == {"a": 1, "b": "x"} and points[-1] == {"a": 2, "b": "z"}
    for bad in ({"tau": []}, {"tau": 0.01}, {"": [1]}, {"tau": "0.01"}):
        with pytest.raises(ValueError, match="grid"):
            zd.grid(bad)


def test_the_same_rows_here_and_on_a_process_pool():
    here = zd.sweep(EXAMPLE1, AXES)
    assert len(here) == 4
    assert [(r["tau"], r["algorithm"]) for r in here] == [
        (0.01, "NI"),
        (0.01, "ZD-III"),
        (0.005, "NI"),
        (0.005, "ZD-III"),
    ]
    # ZD-III's error is far below NI's at each gap, and halves NI's with tau.
    by = {(r["tau"], r["algorithm"]): r["msste"] for r in here}
    assert by[0.01, "ZD-III"] < 1e-3 * by[0.01, "NI"]
    assert 1.5 < by[0.01, "NI"] / by[0.005, "NI"] < 2.5
    with ProcessPoolExecutor(max_workers=2) as pool:
        there = zd.sweep(EXAMPLE1, AXES, executor=pool)
    assert figures(there) == figures(here)
    assert all(r["median_ns"] > 0 for r in there)
    with ThreadPoolExecutor(max_workers=2) as pool:
        assert figures(zd.sweep(EXAMPLE1, AXES, executor=pool)) == figures(here)


def test_what_travels_is_plain_data():
    # The worker's function and its arguments pickle without zd objects.
    point = zd.grid(AXES)[0]
    assert pickle.loads(pickle.dumps((str(EXAMPLE1), point))) == (str(EXAMPLE1), point)
    from zd.sweeps import run_point

    assert pickle.loads(pickle.dumps(run_point)) is run_point


def test_overrides_reach_the_run_and_bad_keys_are_named():
    point = {"tau": 0.01, "duration": 1.0, "algorithms": ["NI"]}
    doc = zd.track(EXAMPLE1, check=False, overrides=point)
    assert [r["tau"] for r in doc["runs"]] == [0.01]
    wide = zd.track(EXAMPLE1, check=False, overrides={**point, "path.radius": 0.3})
    # NI lags the slower (smaller) clover less.
    assert wide["runs"][0]["msste"] < 0.8 * doc["runs"][0]["msste"]
    with pytest.raises(ValueError, match="radios"):
        zd.track(EXAMPLE1, overrides={"path.radios": 0.3})
    with pytest.raises(ValueError, match="tau.x"):
        zd.track(EXAMPLE1, overrides={"tau.x": 1.0})
    with pytest.raises(TypeError, match="overrides"):
        zd.track(EXAMPLE1, overrides=[("tau", 0.01)])
    with pytest.raises(ValueError, match="overrides"):
        zd.track(EXAMPLE1, overrides={"tau": None})
    with pytest.raises(TypeError, match="executor must have submit"):
        zd.sweep(EXAMPLE1, AXES, executor=object())
    with pytest.raises(ValueError, match="no scenario file"):
        zd.sweep("nowhere.toml", AXES)
    with pytest.raises(ValueError, match="frame"):
        zd.sweep(EXAMPLE1, {"duration": [1.0], "tau": [0.01], "algorithms": [["NI"]]}, frame="excel")
