"""The names of a run directory's files, and of a sweep directory's."""

from __future__ import annotations

# the files of a run directory
RUN_JSON = "run.json"
GRAPH = "graph.yaml"
METRICS = "metrics.csv"
TRACE = "trace.parquet"
TRACE_PARTS = "trace-parts"
CHECKPOINT = "checkpoint.npz"
STATE = "state.npz"
PLOTS = "plots"
REPORT = "report.html"
MAP = "map.json"  # the world's map, for the reports
ROBOT = "robot.yaml"  # a sweep member's robot file, made with its variant's robot_set
# and of a sweep directory
SWEEP_JSON = "sweep.json"
MEMBER_JSON = "member.json"
RUNS = "runs"
SUMMARY = "summary.csv"
WINDOWS = "windows.parquet"
WINDOW_COLUMNS = ("window", "step_start", "step_end", "steps")  # metrics.csv's own columns


def range_report(start: int, stop: int) -> str:
    """The name of the explorer's page of steps ``start`` to ``stop`` (``report --from
    --to``), kept beside the run's own ``report.html``."""
    return f"report-{start}-{stop}.html"
