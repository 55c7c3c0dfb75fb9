"""The type stubs (python/zd/_zd.pyi) name what the native module has, and
every public item has a docstring."""

import ast
from pathlib import Path

import zd
from zd import _zd

STUB = Path(__file__).resolve().parents[1] / "python" / "zd" / "_zd.pyi"


def stubbed():
    """{name: set of member names} for classes, {name: None} for functions."""
    tree = ast.parse(STUB.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[node.name] = {
                n.name
                for n in node.body
                if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")
            } | {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        elif isinstance(node, ast.FunctionDef):
            out[node.name] = None
    return out


def test_the_stubs_name_what_the_module_has():
    stubs = stubbed()
    public = {n for n in dir(_zd) if not n.startswith("_")}
    assert public == set(stubs), "stubs and module differ"
    # zd.Obstacle, zd.grid, zd.sweep and zd.sweep_file are written in Python.
    assert set(zd.__all__) == public | {"Obstacle", "grid", "sweep", "sweep_file"}
    assert zd.Obstacle.__doc__
    for name, members in stubs.items():
        if members is None:
            continue
        have = {m for m in dir(getattr(_zd, name)) if not m.startswith("_")}
        if name == "TrackingError":
            # An exception's own members are Python's; `report` is set on raising.
            assert members == {"report"}
            continue
        assert have == members, name


def test_every_public_item_has_a_docstring():
    for name in zd.__all__:
        item = getattr(zd, name)
        assert item.__doc__, name
        if isinstance(item, type) and not issubclass(item, BaseException):
            for member in dir(item):
                if not member.startswith("_"):
                    assert getattr(item, member).__doc__, f"{name}.{member}"


def test_the_extension_module_is_small():
    # Built with the workspace's `wheel` profile (no debug info, stripped)
    # from the libraries only: no command-line parser, progress bar or
    # plotting linked in (docs/architecture.md).
    size = Path(_zd.__file__).stat().st_size
    assert 100_000 < size <= 6_000_000, size
