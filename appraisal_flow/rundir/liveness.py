"""Whether a run whose run.json says "running" is still at work: its pid on its host, and
its heartbeat (which a running run writes at least every ``run.HEARTBEAT_S``)."""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path

from appraisal_flow.rundir.schemas import RunInfo

STALE_AFTER_S = 120.0  # a "running" run whose heartbeat is older than this is not running


def run_is_live(info: RunInfo) -> bool:
    """Whether a run.json that says "running" belongs to a process still at work."""
    if info.status != "running":
        return False
    heartbeat = info.heartbeat
    if info.host != socket.gethostname():
        return heartbeat is not None and time.time() - heartbeat < STALE_AFTER_S
    if info.pid is None or not _alive(info.pid):
        return False
    return heartbeat is None or time.time() - heartbeat < STALE_AFTER_S


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie (dead, not yet reaped)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True  # no /proc here: the signal test is all there is
    return stat.rpartition(")")[2].split()[:1] != ["Z"]


def killed(info: RunInfo) -> str:
    """How a run.json that says running, of a process that is gone, reads to a user."""
    beat, done = info.heartbeat, info.steps_done
    when = "never"
    if beat is not None and beat < 2**40:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(beat))
    at = f", at step {done:,}" if done is not None else ""
    return f"the run was killed (pid {info.pid} on {info.host} is gone; last heartbeat {when}{at})"
