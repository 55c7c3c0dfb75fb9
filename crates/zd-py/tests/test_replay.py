"""zd.track(..., html=PATH) writes the replay page (docs/replay.md): one
self-contained file whose data is the runs' frames (the browser test in
crates/zd-replay/browser-test opens such pages in Chromium)."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
import zd

REPO = Path(__file__).resolve().parents[3]


def page_data(path):
    text = path.read_text()
    found = re.search(r'<script type="application/json" id="zd-data">(.*?)</script>', text, re.S)
    return text, json.loads(found.group(1))


def test_the_page_holds_every_run_and_the_arm_where_zd_puts_it(tmp_path):
    out = tmp_path / "run.html"
    doc = zd.track(REPO / "scenarios" / "panda-pose-circle.toml", html=out, overrides={"duration": 2.0})
    text, data = page_data(out)
    assert "Content-Security-Policy" in text and "default-src 'none'" in text
    assert "three.js" in text and "urdf-loader" in text  # the bundled libraries' licences
    assert len(data["runs"]) == len(doc["runs"]) == 3
    chain = zd.SerialChain.from_urdf(REPO / "crates" / "zd-kinematics" / "robots" / "panda.urdf",
                                     base="panda_link0", tip="panda_hand_tcp")
    for run in data["runs"]:
        assert len(run["t"]) == 2001 and run["t"][-1] == pytest.approx(2.0)
        for k in (0, -1):
            p, _ = chain.forward_kinematics(np.array(run["q"][k]))
            assert np.max(np.abs(p - run["p"][k])) < 1e-6
    assert data["robot"]["joints"] == chain.joint_names


def test_a_page_that_cannot_be_written_is_named(tmp_path):
    with pytest.raises(ValueError, match="html: cannot write"):
        zd.track(REPO / "scenarios" / "example1.toml", html=tmp_path / "no" / "such" / "run.html",
                 overrides={"duration": 0.5}, check=False)


def test_a_page_never_overwrites_what_the_run_reads(tmp_path):
    # A URDF named as a page would be: the page is refused, the URDF kept.
    urdf = tmp_path / "arm.html"
    urdf.write_text((REPO / "crates" / "zd-kinematics" / "robots" / "planar5.urdf").read_text())
    scenario = tmp_path / "s.toml"
    text = (REPO / "scenarios" / "example1.toml").read_text()
    scenario.write_text(text.replace("../crates/zd-kinematics/robots/planar5.urdf", "arm.html"))
    with pytest.raises(ValueError, match="one of the files this run reads"):
        zd.track(scenario, html=urdf, check=False, overrides={"duration": 0.5})
    assert urdf.read_text().startswith("<?xml") or "<robot" in urdf.read_text()[:200]
    with pytest.raises(ValueError, match="is not a page's name"):
        zd.track(scenario, html=scenario, check=False)
    with pytest.raises(ValueError, match="is not a page's name"):
        zd.track(scenario, html=tmp_path / "plot.png", check=False)
