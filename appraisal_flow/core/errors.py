"""Errors a user can cause, each pinned to a place in a file they wrote."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class Location:
    """A place in a source file; line and col count from 1, 0 when unknown."""

    file: str
    line: int = 0
    col: int = 0

    def __str__(self) -> str:
        if not self.line:
            return self.file
        return f"{self.file}:{self.line}:{self.col}"


COMMAND_LINE = Location("<command line>")  # where an argument's problem is


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a user's input, printed as ``FILE:LINE:COL: message``."""

    location: Location
    message: str

    def __str__(self) -> str:
        return f"{self.location}: {self.message}"


class UserError(Exception):
    """Bad input (graph, world, arguments): reported without a traceback, exit code 2."""

    def __init__(self, problems: list[Problem] | Problem | str):
        if isinstance(problems, str):
            problems = [Problem(Location("<input>"), problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems: list[Problem] = sorted(problems, key=lambda p: (p.location, p.message))
        super().__init__("\n".join(str(p) for p in self.problems))


class GraphError(UserError):
    """A graph (or a file it extends or includes) is not valid."""


class Problems:
    """Collects problems across a validation stage, so every error is reported at once.

    With ``notes`` (a list), what a stage could not check here is noted there instead of
    being a problem; without it, it stays a problem."""

    def __init__(self, notes: list[Problem] | None = None) -> None:
        self.items: list[Problem] = []
        self.notes = notes

    def add(self, location: Location, message: str) -> None:
        self.items.append(Problem(location, message))

    def note(self, location: Location, message: str) -> None:
        """A check left out here (``notes`` must be given), said beside the result."""
        self.notes.append(Problem(location, message))

    def __bool__(self) -> bool:
        return bool(self.items)

    def raise_if_any(self, error_type: type[UserError] = GraphError) -> None:
        if self.items:
            raise error_type(list(dict.fromkeys(self.items)))
