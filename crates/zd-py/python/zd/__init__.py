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
    formulas,
    start_ramp,
    track,
    verify_order,
)

__all__ = [
    "Formula",
    "SerialChain",
    "SerialTracker",
    "StewartPlatform",
    "StewartTracker",
    "TrackingError",
    "formulas",
    "start_ramp",
    "track",
    "verify_order",
]
