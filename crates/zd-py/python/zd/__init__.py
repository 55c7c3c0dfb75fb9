"""zd: look-ahead zeroing-dynamics (ZD) tracking control for robot manipulators.

A thin layer over the zd Rust crates (docs/python.md): discretization
formulas and their analysis, serial chains loaded from URDF, look-ahead
trackers for serial arms and Stewart platforms, and whole runs of scenario
files. Arrays go in and out as float64 numpy arrays.

Bad input raises ``ValueError`` (``TypeError`` for an argument of the wrong
type) naming the argument; a step or a run that did not track raises
``zd.TrackingError``.
"""

from ._zd import (
    Formula,
    SerialChain,
    SerialTracker,
    StewartPlatform,
    StewartTracker,
    TrackingError,
    __version__,
    _check_obstacle,
    formulas,
    start_ramp,
    track,
    verify_order,
)
from .sweeps import grid, sweep, sweep_file



class Obstacle(dict):
    """An obstacle for a tracker's ``obstacles=`` list, in the words of a
    scenario's ``[[obstacles]]`` table (docs/collision.md): ``shape`` (box,
    sphere, cylinder, capsule, mesh) with ``size``, ``radius``, ``length``,
    ``filename``, ``scale`` as URDF's ``<geometry>``, and its pose ``xyz``,
    ``rpy`` in the base frame. Checked when made: ``ValueError`` names a
    missing or foreign key, a size that is not positive and finite.

    It is a dict of those keys, so it pickles and prints as one."""

    def __init__(self, shape: str, **keys):
        super().__init__(shape=shape, **keys)
        _check_obstacle(self)


__all__ = [
    "Formula",
    "Obstacle",
    "SerialChain",
    "SerialTracker",
    "StewartPlatform",
    "StewartTracker",
    "TrackingError",
    "formulas",
    "grid",
    "start_ramp",
    "sweep",
    "sweep_file",
    "track",
    "verify_order",
]
