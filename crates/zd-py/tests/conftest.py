"""Shared helpers: the repository's paths and the `zd` command's JSON, the
Rust numbers every Python function is checked against."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
PANDA = REPO / "crates" / "zd-kinematics" / "robots" / "panda.urdf"
ROBOTS = REPO / "crates" / "zd-kinematics" / "robots"
PLANAR = REPO / "crates" / "zd-kinematics" / "robots" / "planar5.urdf"
SCENARIOS = REPO / "scenarios"


def _binary(name: str, package: str) -> Path:
    """A workspace binary (built by the README's test command; built here if missing)."""
    exe = REPO / "target" / "debug" / name
    if not exe.exists():
        subprocess.run(["cargo", "build", "-q", "-p", package], cwd=REPO, check=True)
    return exe


def zd_json(*args: str) -> object:
    """`zd ARGS --json`, parsed (its exit code is not checked: a failed run still prints)."""
    out = subprocess.run(
        [str(_binary("zd", "zd-cli")), *args, "--json"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert out.stdout, out.stderr
    return json.loads(out.stdout)


def xtask_verify_order_quick(tmp: Path) -> dict:
    """`cargo xtask verify-order --quick --json FILE`, read back."""
    file = tmp / "vo.json"
    subprocess.run(
        [str(_binary("xtask", "xtask")), "verify-order", "--quick", "--json", str(file)],
        cwd=REPO,
        check=True,
        capture_output=True,
    )
    return json.loads(file.read_text())


@pytest.fixture
def panda():
    import zd

    return zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")


def pytest_report_header(config):
    return f"zd repository: {REPO}"


os.environ.setdefault("RUST_BACKTRACE", "0")
