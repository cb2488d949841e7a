"""The progress bar of a run's steps."""

from __future__ import annotations

import time


class StepProgress:
    """A rich progress bar over the steps, or nothing (``--quiet``, sweeps)."""

    def __init__(self, name: str, total: int, done: int, show: bool):
        self.name, self.total, self.first, self.show = name, total, done, show

    def __enter__(self) -> StepProgress:
        if self.show:
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                TextColumn("{task.completed:,.0f}/{task.total:,.0f} steps"),
                TextColumn("{task.fields[rate]:,.0f} steps/s"),
                TimeRemainingColumn(),
                transient=True,
            )
            self.bar.__enter__()
            self.task = self.bar.add_task(
                self.name, total=self.total, completed=self.first, rate=0.0
            )
        self.start = time.perf_counter()
        return self

    def update(self, done: int) -> None:
        if self.show:
            rate = (done - self.first) / max(time.perf_counter() - self.start, 1e-9)
            self.bar.update(self.task, completed=done, rate=rate)

    def __exit__(self, *exc) -> None:
        if self.show:
            self.bar.__exit__(*exc)
