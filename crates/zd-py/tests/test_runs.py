"""zd.track and zd.verify_order: the commands' documents; errors; the GIL."""

import threading
import time

import pytest

import zd
from conftest import SCENARIOS, xtask_verify_order_quick, zd_json

#: Keys that hold measured times, which differ from run to run.
TIMING = {"actpu_ns", "median_ns", "p99_ns"}


def without_timing(doc):
    if isinstance(doc, dict):
        return {k: without_timing(v) for k, v in doc.items() if k not in TIMING}
    if isinstance(doc, list):
        return [without_timing(v) for v in doc]
    return doc


def test_track_is_the_commands_document():
    file = SCENARIOS / "panda-pose-circle.toml"
    got = zd.track(file)
    want = zd_json("track", str(file))
    assert without_timing(got) == without_timing(want)
    assert [r["verdict"] for r in got["runs"]] == ["tracked"] * 3
    assert got["runs"][0]["actpu_ns"] > 0


def test_a_run_that_did_not_track_raises_with_its_report():
    # Example 1 at tau = 10 ms: NI's O(tau) lag is beyond the tolerance.
    with pytest.raises(zd.TrackingError, match="a run did not track: NI@0.01") as e:
        zd.track(SCENARIOS / "example1.toml")
    report = e.value.report
    verdicts = {(r["algorithm"], r["tau"]): r["verdict"] for r in report["runs"]}
    assert verdicts[("NI", 0.01)] == "failed"
    assert verdicts[("ZD-III", 0.01)] == "tracked"
    # Asked not to check, the same document comes back.
    assert without_timing(zd.track(SCENARIOS / "example1.toml", check=False)) == without_timing(report)


def test_bad_scenarios_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="missing.toml"):
        zd.track(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    text = (SCENARIOS / "panda-pose-circle.toml").read_text()
    text = text.replace("../crates", str(SCENARIOS.parent / "crates")).replace('"pose"', '"twist"')
    bad.write_text(text)
    with pytest.raises(ValueError, match="task"):
        zd.track(bad)


def test_verify_order_is_the_xtasks_document(tmp_path):
    got = zd.verify_order(quick=True)
    assert got["pass"] is True
    want = xtask_verify_order_quick(tmp_path)
    assert without_timing(got) == without_timing(want)
    assert got["solver"]["derivative_known"]["ZD-III"]["slope"] == pytest.approx(4.0, abs=0.15)


def test_long_calls_release_the_gil():
    # While zd.track runs, another Python thread keeps counting.
    counts = []
    done = threading.Event()

    def count():
        n = 0
        while not done.is_set():
            n += 1
            if n % 1000 == 0:
                counts.append(time.perf_counter())
        counts.append(time.perf_counter())

    worker = threading.Thread(target=count)
    worker.start()
    start = time.perf_counter()
    zd.track(SCENARIOS / "panda-pose-circle.toml")
    end = time.perf_counter()
    done.set()
    worker.join()
    during = [c for c in counts if start < c < end]
    assert len(during) > 10, f"the other thread ran {len(during)} times in {end - start:.2f} s"
