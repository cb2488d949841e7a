"""A run directory as its readers (the explorer, ``compare``) read it: run.json as plain
data, the trace (merged, or the pieces a killed run left) and its columns."""

from __future__ import annotations

from pathlib import Path

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.rundir.folders import read_run
from appraisal_flow.rundir.trace import Trace


class RunView:
    """A run directory as the page reads it (through ``rundir``): run.json as plain data,
    the trace (merged, or the pieces a killed run left) and the windows of metrics.csv."""

    def __init__(self, directory: Path):
        self.directory = Path(directory)
        where = Location(str(directory))
        run = read_run(self.directory)
        self.info = run.model_dump(exclude_none=True)
        self.trace = Trace(self.directory)
        self.steps = self.trace.rows()
        if not self.trace.files():
            raise UserError(
                Problem(where, "the run has no trace (no trace.parquet, no trace-parts/)")
            )
        if run.steps_done is not None and self.steps < run.steps_done:
            raise UserError(
                Problem(
                    where,
                    f"the trace is truncated: it holds {self.steps:,} steps, run.json "
                    f"says {run.steps_done:,} ran",
                )
            )
        self.columns = self.trace.columns()
        status = self.info.get("status", "unknown")
        # "killed" for one that says running (a run writes its page after its final
        # status, and ``report`` refuses a run that is still live)
        self.status = "killed" if status == "running" else status

    def read(self, columns: list[str], start: int = 0, stop: int | None = None) -> dict:
        return self.trace.read(columns, start, stop)
