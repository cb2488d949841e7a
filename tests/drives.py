"""Run directories as ``appraisal-flow drive`` leaves them, made without its server: a
person's commands (a fixed schedule) drive the robot through a ``commands`` block, and a
Braitenberg vehicle runs beside them on the same readings without driving (the shadow)."""

from __future__ import annotations

from pathlib import Path
from unittest import mock

from appraisal_flow import rundir
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import parse_graph
from appraisal_flow.reports.explorer import write_run_report
from appraisal_flow.run import RunSettings, run_graph

DRIVEN = """
name: driven
dt: 0.032
world: {world}
blocks:
  driver: {{type: commands}}
  vehicle: {{type: braitenberg, params: {{forward_speed: 10}}}}
connections:
  - driver.left -> env.left
  - driver.right -> env.right
  - env.ir -> vehicle.ir
record: [driver.left, driver.right, vehicle.left, vehicle.right]
"""


def command_at(step: int) -> tuple[float, float]:
    """The person's keys: ahead, then a turn on the spot, then ahead again."""
    if step % 200 < 120:
        return 10.0, 10.0
    return -8.0, 8.0


def make_drive(
    out: Path,
    steps: int = 400,
    view: str = "robot",
    shadow: bool = True,
    world: str = "arena",
    report: bool = True,
) -> Path:
    """A completed drive of ``steps`` steps in ``out``; run.json says a person drove with
    ``view`` (and, with ``shadow``, that the vehicle ran in the shadow); with ``report``,
    report.html is written after it says so."""
    assembly = assemble(parse_graph(DRIVEN.format(world=world)))
    run = Runner.run

    def driven(runner, n, *args, **kwargs):  # the commands change between chunks
        done = 0
        while done < n:
            runner.blocks["driver"].set(*command_at(runner.steps_done))
            done += run(runner, min(n - done, 10), *args, **kwargs)
        return done

    settings = RunSettings(steps=steps, out=out, progress=False, checkpoint_every=100, report=False)
    with mock.patch.object(Runner, "run", driven):
        result = run_graph(assembly, settings)
    assert result.status == "completed", result.summary
    info = rundir.read_run(out).plain()
    info["driver"] = {"kind": "person", "view": view}
    if shadow:
        info["driver"]["shadow"] = {
            "graph": "braitenberg",
            "left": "vehicle.left",
            "right": "vehicle.right",
        }
    rundir.write_run(out, info)
    if report:  # the page after run.json says who drove, as drive writes it
        write_run_report(out)
    return out
