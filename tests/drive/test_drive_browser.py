"""A person drives in a real browser (headless Chromium), exp2 in the shadow: the page's keys
move the robot as its trace records, and stopping the server leaves a run directory that
says who drove and which model ran beside them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from appraisal_flow.rundir import Trace
from tests.browser_support import browser_or_skip, chromium, console_errors, requested_urls
from tests.browser_support import wait_for as wait_in
from tests.drive.drives import run_json, started

pytestmark = pytest.mark.browser

FRAME_STEP = "return window.drive.frame && window.drive.frame.step"


def _hold(browser, key, seconds: float) -> int:
    """Hold ``key`` on the page for ``seconds``; the step the robot is at once it is let go
    and the wheels have stopped (a frame that says both commands are 0)."""
    from selenium.webdriver.common.action_chains import ActionChains

    ActionChains(browser).key_down(key).pause(seconds).key_up(key).perform()
    wait_in(browser, "const f = window.drive.frame; return f.left === 0 && f.right === 0")
    return browser.execute_script(FRAME_STEP)


def _press(browser, label: str, seconds: float) -> int:
    """Hold the on-screen button ``label`` with the mouse, as ``_hold`` holds a key."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    button = browser.find_element(By.CSS_SELECTOR, f"#pad button[aria-label='{label}']")
    ActionChains(browser).click_and_hold(button).pause(seconds).release().perform()
    wait_in(browser, "const f = window.drive.frame; return f.left === 0 && f.right === 0")
    return browser.execute_script(FRAME_STEP)


def test_arrow_keys_drive_the_robot_forward_and_turn_it_left(tmp_path):
    browser_or_skip()
    from selenium.webdriver.common.keys import Keys

    out = tmp_path / "drive"
    args = ("--graph", "exp2", "--world", "arena", "--steps", "100000", "--out", str(out))
    with started(*args, tmp=tmp_path) as d:
        with chromium() as browser:
            browser.get(d.url)
            wait_in(browser, "return window.drive.status === 'driving' && window.drive.frames > 3")
            start = browser.execute_script(FRAME_STEP)
            ahead = _hold(browser, Keys.ARROW_UP, 1.0)
            turned = _hold(browser, Keys.ARROW_LEFT, 1.0)
            back = _press(browser, "back", 0.5)
            errors = console_errors(browser)
            urls = requested_urls(browser)
        code = d.stop()
    assert errors == []
    fetched = [u for u in urls if not u.startswith(("chrome", "data:"))]  # the browser's own
    assert all(u.startswith(d.url) for u in fetched), fetched  # nothing from elsewhere
    assert code == 130  # Ctrl-C: the drive is interrupted, as a run is
    info = run_json(out)
    assert info["status"] == "interrupted"
    assert info["driver"] == {
        "kind": "person",
        "view": "robot",
        "left": "driver.left",
        "right": "driver.right",
        "shadow": {"graph": "exp2", "left": "decision.left", "right": "decision.right"},
    }
    assert (out / "checkpoint.npz").is_file() and (out / "report.html").is_file()
    columns = ["supervisor.x", "supervisor.y", "supervisor.theta", "driver.left", "decision.left"]
    trace = Trace(out).read(columns)
    x, y, theta = (trace[f"supervisor.{k}"] for k in ("x", "y", "theta"))
    # forward: along the heading it started with (80 mm/s: 8 cm in a second of real time,
    # fewer steps on a loaded machine)
    heading = theta[start - 1]
    moved = (x[ahead - 1] - x[start - 1]) * math.cos(heading)
    moved += (y[ahead - 1] - y[start - 1]) * math.sin(heading)
    assert moved > 0.02
    # left: counter-clockwise on the spot (1.5 rad/s)
    turn = math.remainder(theta[turned - 1] - theta[ahead - 1], 2 * math.pi)
    assert turn > 0.3
    assert math.hypot(x[turned - 1] - x[ahead - 1], y[turned - 1] - y[ahead - 1]) < 0.01
    assert trace["driver.left"].max() > 0 > trace["driver.left"].min()
    # the back button: both wheels backwards while held
    assert np.all(trace["driver.left"][turned : back - 2] <= 0)
    assert np.any(trace["driver.left"][turned:back] == -10)
    # the model ran in the shadow on the same readings, and would have driven otherwise
    assert np.any(trace["decision.left"] != trace["driver.left"])


READOUT = """
const box = (element) => element.getBoundingClientRect();
const middle = (b) => (b.left + b.right) / 2;
const seen = {};
for (const side of ["left", "right"]) {
  const bar = document.getElementById(side + "-bar");
  const track = box(bar);
  const zero = box(bar.querySelector(".zero"));
  const fill = box(bar.querySelector(".fill"));
  seen[side] = {
    left: track.left, right: track.right, top: track.top, width: track.width,
    zero: middle(zero), zero_height: zero.height,
    fill_left: fill.left, fill_right: fill.right, fill_width: fill.width,
  };
}
seen.zero_label = middle(box(document.querySelector("#motors .at-zero")));
seen.camera = box(document.getElementById("camera"));
seen.sides = [...document.querySelectorAll("#camera-sides span")].map(
  (e) => ({ text: e.textContent, left: box(e).left, right: box(e).right, top: box(e).top })
);
const legend = document.getElementById("ir-legend");
seen.legend = { text: legend.innerText, height: box(legend).height };
return seen;
"""


def _commanded(browser, key, left: float) -> dict:
    """The readout while ``key`` is held, once the page shows the robot at ``left``."""
    from selenium.webdriver.common.action_chains import ActionChains

    ActionChains(browser).key_down(key).perform()
    try:
        wait_in(browser, f"const f = window.drive.frame; return f.left === {left}")
        wait_in(browser, f"return document.getElementById('left').textContent === '{left:.1f}'")
        return browser.execute_script(READOUT)
    finally:
        ActionChains(browser).key_up(key).perform()


def test_the_readout_marks_zero_on_aligned_meters_and_labels_the_rays_and_the_camera(tmp_path):
    browser_or_skip()
    from selenium.webdriver.common.keys import Keys

    args = ("--world", "arena", "--steps", "100000", "--out", str(tmp_path / "d"), "--no-report")
    with started(*args, tmp=tmp_path) as d:
        with chromium() as browser:
            browser.get(d.url)
            wait_in(browser, "return window.drive.status === 'driving' && window.drive.frames > 3")
            stopped = browser.execute_script(READOUT)
            back = _commanded(browser, Keys.ARROW_DOWN, -10)
            ahead = _commanded(browser, Keys.ARROW_UP, 10)
            browser.save_screenshot(str(tmp_path / "drive-readout.png"))
            errors = console_errors(browser)
    assert errors == []
    left, right = stopped["left"], stopped["right"]
    # aligned: one track's ends are the other's, one above the other
    assert left["left"] == pytest.approx(right["left"], abs=0.5)
    assert left["width"] == pytest.approx(right["width"], abs=0.5) and right["top"] > left["top"]
    for meter in (left, right):  # 0 of the Khepera's -20..20 is each track's middle, marked
        assert meter["zero"] == pytest.approx((meter["left"] + meter["right"]) / 2, abs=1.5)
        assert meter["zero_height"] > 0
        assert meter["fill_width"] < 1  # a stopped robot shows no bar at all
    assert stopped["zero_label"] == pytest.approx(left["zero"], abs=1.5)
    for readout, forward in ((back, False), (ahead, True)):  # -10 and 10: a quarter each way
        for side in ("left", "right"):
            m = readout[side]
            assert m["fill_width"] == pytest.approx(m["width"] / 4, abs=2)
            if forward:
                assert m["fill_left"] == pytest.approx(m["zero"], abs=1.5)
            else:
                assert m["fill_right"] == pytest.approx(m["zero"], abs=1.5)
    legend = stopped["legend"]
    assert "a longer, redder ray: something nearer" in legend["text"] and legend["height"] > 0
    camera, (on_left, on_right) = stopped["camera"], stopped["sides"]
    assert "left" in on_left["text"] and "right" in on_right["text"]
    assert on_left["left"] == pytest.approx(camera["left"], abs=2)
    assert on_right["right"] == pytest.approx(camera["right"], abs=2)
    assert on_left["top"] >= camera["bottom"] - 1  # just under the strip
