"""A drive is a run: its graph is data saved with it (with the model in the shadow, its motor
connections cut), and a drive stopped by SIGTERM goes on with ``drive --resume`` (a socket
client drives here, no browser)."""

from __future__ import annotations

import asyncio
import json
import signal
from pathlib import Path

import aiohttp
import numpy as np
import pytest

from appraisal_flow.core.errors import UserError
from appraisal_flow.core.files import resolve
from appraisal_flow.core.spec import GraphSpec, load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.drive.graph import as_saved, drive_spec, outline
from appraisal_flow.rundir import Trace
from tests.drive.drives import run_json, started
from tests.support import cli

KHEPERA = resolve("khepera", "robot")


def test_the_drive_graph_wires_a_driver_to_the_motors_and_reloads_as_saved(tmp_path):
    spec, shadow = drive_spec(None, KHEPERA, "arena")
    spec = as_saved(spec, tmp_path)
    assert spec.source == str(tmp_path / "graph.yaml")
    graph = validate(spec)
    assert shadow is None and spec.world == "arena"
    assert {(c.source, c.target) for c in spec.connections} == {
        ("driver.left", "env.left"),
        ("driver.right", "env.right"),
    }
    assert graph.blocks["driver"].params.high == 20
    (tmp_path / "graph.yaml").write_text(spec.to_yaml())
    assert load_graph(tmp_path / "graph.yaml").to_yaml() == spec.to_yaml()


def test_a_model_in_the_shadow_keeps_its_blocks_but_no_longer_drives():
    model = load_graph(resolve("exp2", "graph"))
    spec, shadow = drive_spec(model, KHEPERA, None)
    validate(spec)
    assert (shadow.graph, shadow.left, shadow.right) == ("exp2", "decision.left", "decision.right")
    assert set(model.blocks) < set(spec.blocks)
    into_motors = [c.source for c in spec.connections if c.dst == "env"]
    assert into_motors == ["driver.left", "driver.right"]
    assert {"decision.left", "decision.right", "focus.goal", "driver.left"} <= set(spec.record)
    assert spec.world == model.world


def test_a_model_that_drives_no_motors_or_has_a_driver_is_refused():
    with pytest.raises(UserError, match="drives no env.left or env.right"):
        drive_spec(GraphSpec(name="idle").add("c", "constant", value=1.0), KHEPERA, None)
    clash = load_graph(resolve("braitenberg", "graph"))
    clash.blocks["driver"] = clash.blocks["vehicle"]
    with pytest.raises(UserError, match="the drive's own name"):
        drive_spec(clash, KHEPERA, None)


def test_the_page_draws_each_robot_s_own_sensors():
    epuck = outline(resolve("epuck", "robot"))
    khepera = outline(KHEPERA)
    assert epuck["diameter_mm"] == 70 and khepera["diameter_mm"] == 55
    assert [s["name"] for s in epuck["sensors"]][:2] == ["ps0", "ps1"]
    assert khepera["sensors"][0] == {"name": "l90", "x_mm": 12, "y_mm": 24.5, "heading_deg": 85}


@pytest.mark.parametrize(
    "args, said",
    [
        (["--port", "70000"], "<command line>: --port must be in 0..65535, got 70000"),
        (["--steps", "0"], "<command line>: --steps must be in 1.."),
        (["--graph", "exp9"], "exp9"),
        (["--world", "atlantis"], "atlantis"),
        (["--robot", "r2d2"], "r2d2"),
        (["--graph", "exp2", "--steps", "100"], "exp2_schemes.yaml:"),  # schemes' window
        (["--resume", "no/such/run"], "--resume no/such/run: no such folder"),
        (["--resume", ".", "--show-map"], "drop --show-map"),
    ],
)
def test_bad_input_is_a_located_error_with_exit_code_2(args, said, capsys):
    from appraisal_flow.cli import main

    assert main(["drive", *args]) == 2
    captured = capsys.readouterr()
    assert said in captured.err and "Traceback" not in captured.err
    assert "drive the robot at" not in captured.out  # no page was offered


async def _visible(url: str) -> tuple[int, int]:
    """Frames that come in half a second with the page hidden, then with it shown again."""
    async with aiohttp.ClientSession(timeout=aiohttp.ClientTimeout(total=60)) as client:
        async with client.ws_connect(url + "socket") as ws:
            await ws.receive(timeout=30)  # hello

            async def frames_within(seconds: float) -> int:
                count, end = 0, asyncio.get_running_loop().time() + seconds
                while (left := end - asyncio.get_running_loop().time()) > 0:
                    try:
                        message = json.loads((await ws.receive(timeout=left)).data)
                    except TimeoutError:
                        break
                    count += message["type"] == "frame"
                return count

            await ws.send_str(json.dumps({"type": "visibility", "visible": False}))
            await frames_within(0.1)  # a frame already under way
            hidden = await frames_within(0.5)
            await ws.send_str(json.dumps({"type": "visibility", "visible": True}))
            return hidden, await frames_within(0.5)


async def _drive(url: str, left: float, right: float, frames: int | None) -> list[dict]:
    """Connect as the driver, send one command and take ``frames`` frames (None: every
    message until the drive is finished)."""
    async with aiohttp.ClientSession(timeout=aiohttp.ClientTimeout(total=60)) as client:
        async with client.ws_connect(url + "socket") as ws:
            hello = json.loads((await ws.receive(timeout=30)).data)
            await ws.send_str(json.dumps({"type": "command", "left": left, "right": right}))
            got = [hello]
            while frames is None or len(got) <= frames:
                message = json.loads((await ws.receive(timeout=30)).data)
                if message["type"] == "frame" or frames is None:
                    got.append(message)
                if message["type"] == "finished":
                    break
            return got


def test_sigterm_leaves_an_interrupted_drive_that_resume_finishes(tmp_path):
    out = tmp_path / "drive"
    args = ("--world", "arena", "--steps", "120", "--out", str(out), "--show-map", "--no-report")
    with started(*args, tmp=tmp_path) as d:
        hello, *frames = asyncio.run(_drive(d.url, 12.0, 12.0, 40))
        hidden, shown = asyncio.run(_visible(d.url))
        code = d.stop(signal.SIGTERM)
    assert hidden == 0 and shown > 5  # a hidden page pauses the simulation
    assert code == 130
    assert hello["view"] == "map" and hello["map"]["shapes"] and hello["low"] == -20
    assert all(f["left"] == 12.0 for f in frames[3:]) and "pose" in frames[-1]
    assert len(hello["robot"]["sensors"]) == len(frames[-1]["ir"]) == 8
    info = run_json(out)
    assert info["status"] == "interrupted" and 40 <= info["steps_done"] < 120
    assert info["driver"]["view"] == "map"
    assert info["driver"]["shadow"] is None
    assert Path(info["graph_file"]) == out / "graph.yaml"

    refused = cli("drive", "--resume", str(out), "--world", "town")
    assert refused.returncode == 2 and "drop --world" in refused.stderr

    with started("--resume", str(out), "--no-report", tmp=tmp_path) as d:
        *_, finished = asyncio.run(_drive(d.url, -6.0, 6.0, None))
        assert d.process.wait(90) == 0  # the drive reached its 120 steps and ended
    assert finished == {"type": "finished", "status": "completed", "steps": 120}
    info = run_json(out)
    assert info["status"] == "completed" and info["steps_done"] == 120
    assert info["resumed"][0]["from_step"] >= 40
    left = Trace(out).read(["driver.left"])["driver.left"]
    assert len(left) == 120 and set(np.unique(left)) <= {0.0, 12.0, -6.0} and left[-1] == -6.0


def test_a_driver_gone_for_good_ends_the_drive_interrupted_with_a_checkpoint(tmp_path):
    import threading

    from appraisal_flow.drive import DriveSettings, drive

    out = tmp_path / "drive"
    settings = DriveSettings(steps=100_000, world="arena", out=out, left_after_s=0.5, report=False)
    urls, results = [], []
    worker = threading.Thread(target=lambda: results.append(drive(settings, announce=urls.append)))
    worker.start()
    try:
        for _ in range(600):
            if urls:
                break
            worker.join(0.05)
        url = urls[0].split()[4]
        asyncio.run(_drive(url, 8.0, 8.0, 10))  # drives a little, then closes the tab
    finally:
        worker.join(120)
    assert results[0].status == "interrupted"
    info = run_json(out)
    assert info["status"] == "interrupted" and info["steps_done"] >= 10
    assert (out / "checkpoint.npz").is_file()


def test_an_interrupted_drive_says_drive_resume_goes_on_and_run_resume_refuses_it(tmp_path, capsys):
    from appraisal_flow import rundir
    from appraisal_flow.cli import main
    from appraisal_flow.reports.explorer import write_run_report
    from tests.drives import make_drive

    out = make_drive(tmp_path / "alice", 200, report=False)
    info = rundir.read_run(out).plain()
    info.update(status="interrupted", steps=400)  # as Ctrl-C leaves a drive
    rundir.write_run(out, info)
    write_run_report(out)
    page = (out / "report.html").read_text()
    assert "`appraisal-flow drive --resume` continues it" in page and "run --resume" not in page

    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    said = f"{out / 'run.json'}: a person drove this run: go on with appraisal-flow drive --resume"
    assert said in err and "Traceback" not in err
    assert rundir.read_run(out).status == "interrupted"  # nothing ran
