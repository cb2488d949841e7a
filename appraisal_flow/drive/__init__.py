"""Drive the robot yourself, in a browser, through its own sensors and motors
(``appraisal-flow drive``; docs/drive.md).

A drive is a run (``appraisal_flow.run``): its graph is a ``commands`` block named ``driver``
wired to the motors (``graph.drive_spec``), with a model in the shadow if asked; the run
takes its steps one a control period at the page's commands (``session.Drive``), and the
page and its socket are served by ``server.Server``. It leaves an ordinary run directory
whose ``run.json`` names the driver (a person), the view they had, and the shadow model.
"""

from __future__ import annotations

import logging
import sys
import webbrowser
from dataclasses import dataclass
from pathlib import Path

from appraisal_flow import rundir
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.defaults import find_robot
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.drive.graph import as_saved, drive_spec, motor_range, outline
from appraisal_flow.drive.server import Server
from appraisal_flow.drive.session import MAX_LAG_S, Drive, Session, log
from appraisal_flow.run import RunResult, RunSettings, resume_run, run_graph

DEFAULT_MINUTES = 5  # simulated time of a drive without --steps
CHECKPOINT_S = 30.0  # simulated seconds between a drive's checkpoints


@dataclass
class DriveSettings:
    graph: str | None = None  # a model run in the shadow (a bundled name or a file)
    steps: int | None = None  # None: five minutes of simulated time (with --resume: its own)
    seed: int = 0
    world: str | None = None
    robot: str | None = None
    out: Path | None = None
    port: int = 0  # 0: any free port
    open: bool = False  # open the page in the default browser
    show_map: bool = False
    resume: Path | None = None
    report: bool = True  # write report.html at the end (--no-report: not)
    left_after_s: float | None = None  # None: session.LEFT_AFTER_S


def drive(settings: DriveSettings, announce=print) -> RunResult:
    """Serve the page, print its URL (``announce``), run the drive until its steps are done,
    the driver is gone for good or a signal stops it, and return the run's result. The
    graph, robot and world are found, and the graph checked, before the page is offered."""
    _log_to_stderr()
    if settings.resume is not None:
        info = rundir.read_run(settings.resume)
        where = Location(str(settings.resume / rundir.RUN_JSON))
        if info.driver is None or info.driver.kind != "person":
            raise UserError(Problem(where, "not a drive (no person drove it): use run --resume"))
        if info.robot is None or info.dt is None:
            raise UserError(Problem(where, "names no robot or dt: it cannot be driven on"))
        robot, dt, show_map = Path(info.robot), info.dt, info.driver.view == "map"
        target = settings.steps or info.steps
    else:
        model = None
        if settings.graph is not None:  # the model's files first, each where it was named
            model = assemble(settings.graph, settings.robot, settings.world)
        robot = model.robot if model is not None and model.robot else find_robot(settings.robot)
        out = rundir.run_dir_path(settings.out, GraphSpec(name="drive"), settings.seed)
        composed, shadow = drive_spec(model and model.spec, robot, settings.world)
        dt, show_map = composed.dt, settings.show_map
        target = settings.steps or round(DEFAULT_MINUTES * 60 / dt)
        # checked at the model's lines, then as the run saves it (its graph.yaml)
        assemble(composed, robot, settings.world, steps=target)
        saved = assemble(as_saved(composed, out), robot, settings.world)
        view = "map" if show_map else "robot"
        driver = rundir.Driver(kind="person", view=view, shadow=shadow)
    low, high = motor_range(robot)
    session = Session(low, high, **_given(left_after_s=settings.left_after_s))
    stepping = Drive(session, dt, show_map, outline(robot), target)
    server = Server(session, settings.port)
    try:
        url = server.start()
    except OSError as exc:
        raise UserError(Problem(Location("<command line>"), f"--port: {exc.strerror}")) from None
    try:
        announce(f"drive the robot at {url}  (Ctrl-C ends the drive)")
        if settings.open:
            webbrowser.open(url)
        every = max(1, round(CHECKPOINT_S / dt))  # a killed drive loses at most this
        run = RunSettings(
            steps=target, progress=False, report=settings.report, checkpoint_every=every
        )
        if settings.resume is not None:
            result = resume_run(settings.resume, run, stepping)
        else:
            run.seed, run.out, run.driver = settings.seed, out, driver
            result = run_graph(saved, run, stepping)
        server.tell({"type": "finished", "status": result.status, "steps": result.steps_done})
        if stepping.late:
            log.warning("fell behind real time %d times (by over %g s)", stepping.late, MAX_LAG_S)
        return result
    finally:
        server.stop()


def _given(**values):
    return {k: v for k, v in values.items() if v is not None}


class _Stderr(logging.StreamHandler):
    """Writes to ``sys.stderr`` as it is at each line, not as it was at the drive's first:
    a server thread that outlives a redirect (a test's capture) would write to a closed
    file."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass


def _log_to_stderr() -> None:
    """The drive's log (refused messages, drivers coming and going) on stderr."""
    if not log.handlers:
        handler = _Stderr()
        handler.setFormatter(logging.Formatter("drive: %(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
        log.propagate = False
