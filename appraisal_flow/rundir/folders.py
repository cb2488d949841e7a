"""Run and sweep directories as folders: found, made, and read by what they hold (run.json,
sweep.json, the members' member.json, metrics.csv)."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.rundir.files import (
    MAX_TABLE_BYTES,
    _exists,
    _read_model,
    _real_folder,
    _short,
    folder,
    opened,
    write_json,
)
from appraisal_flow.rundir.names import (
    MEMBER_JSON,
    METRICS,
    PLOTS,
    RUN_JSON,
    RUNS,
    SWEEP_JSON,
    WINDOW_COLUMNS,
)
from appraisal_flow.rundir.schemas import Member, RunInfo, SweepInfo


def given_folder(directory: Path, what: str) -> None:
    """Refuse a path given as ``what`` (a run's folder, ...) that is no folder: one that is
    not there, or a file, each said as it is."""
    if Path(directory).is_dir():
        return
    where = Location(str(directory))
    if _exists(Path(directory)):
        raise UserError(Problem(where, f"is a file, not a folder: expected {what}"))
    raise UserError(Problem(where, "no such folder"))


def run_folders(directory: Path) -> list[Path]:
    """The folders in ``directory`` that hold a run (a run.json), links left out: what a
    folder of runs (a study's drives) holds."""
    return _folders_holding(directory, RUN_JSON)


def _folders_holding(directory: Path, name: str) -> list[Path]:
    """The folders in ``directory`` (links left out) that hold a file ``name``, by name."""
    return [
        Path(entry.path)
        for entry in sorted(os.scandir(directory), key=lambda e: e.name)
        if entry.is_dir(follow_symlinks=False) and _exists(Path(entry.path) / name)
    ]


def read_run(directory: Path) -> RunInfo:
    """``directory``'s run.json, validated; a ``UserError`` naming it when it is missing,
    not a file of its own, or not what a run writes."""
    path = Path(directory) / RUN_JSON
    if not _exists(path):
        raise UserError(Problem(Location(str(directory)), "holds no run (no run.json)"))
    return _read_model(RunInfo, path, "run.json")


def maybe_run(directory: Path) -> RunInfo | None:
    """``read_run``, or None when the folder holds no run.json at all."""
    return read_run(directory) if _exists(Path(directory) / RUN_JSON) else None


def read_sweep(out: Path) -> SweepInfo | None:
    """sweep.json, validated; None when the folder has none."""
    path = Path(out) / SWEEP_JSON
    return _read_model(SweepInfo, path, "sweep.json") if _exists(path) else None


def read_member(run: Path) -> Member:
    return _read_model(Member, Path(run) / MEMBER_JSON, "member.json")


def sweep_members(out: Path) -> list[Member]:
    """The members, from sweep.json or else from every runs/*/member.json."""
    sweep = read_sweep(out)
    members = sweep.members if sweep is not None else []
    if not members:
        members = [read_member(run) for run in member_folders(out)]
    if not members:
        where = Location(str(out))
        raise UserError(
            Problem(where, "not a sweep directory: no sweep.json, no runs/*/member.json")
        )
    return members


def member_folders(out: Path) -> list[Path]:
    """The folders in ``out/runs`` that hold a member.json (links refused)."""
    runs = Path(out) / RUNS
    if not _exists(runs):
        return []
    _real_folder(runs)
    return _folders_holding(runs, MEMBER_JSON)


def member_run(out: Path, member_id: str) -> Path:
    """The run directory of a member: a real folder inside ``out/runs`` (or none yet)."""
    runs = Path(out) / RUNS
    if _exists(runs):
        _real_folder(runs)
    run = runs / member_id
    if _exists(run):
        _real_folder(run)
    return run


def read_metrics(directory: Path) -> Any:
    """metrics.csv as a table of numbers (pandas); an empty table when the run has none yet
    (a killed run writes it only at the end)."""
    import pandas as pd

    path = Path(directory) / METRICS
    if not _exists(path):
        return pd.DataFrame()
    where = Location(str(path))
    with opened(path, MAX_TABLE_BYTES) as f:
        try:
            table = pd.read_csv(f)
        except pd.errors.EmptyDataError:
            return pd.DataFrame()
        except (ValueError, OSError, pd.errors.ParserError) as exc:
            raise UserError(
                Problem(where, f"not a readable metrics table: {_short(exc)}")
            ) from None
    missing = [c for c in WINDOW_COLUMNS if c not in table]
    if missing:
        raise UserError(Problem(where, f"not a metrics table: no {', '.join(missing)} column"))
    wrong = [c for c in table if table[c].dtype.kind not in "biuf"]
    if wrong:
        raise UserError(Problem(where, f"column {wrong[0]!r} holds something other than numbers"))
    if not np.isfinite(table[list(WINDOW_COLUMNS)].to_numpy(dtype=float)).all():
        raise UserError(Problem(where, "its window columns hold empty or non-finite cells"))
    return table


# -- writing ------------------------------------------------------------------------------------


def run_dir_path(out: Path | None, spec: GraphSpec, seed: int) -> Path:
    """``out`` if given, else ``runs/<graph>-<time>-s<seed>``; never a folder that already
    holds a run, so no earlier results are overwritten."""
    if out is None:
        out = Path("runs") / f"{spec.name}-{time.strftime('%Y%m%d-%H%M%S')}-s{seed}"
    if _exists(out / RUN_JSON):
        raise UserError(
            Problem(Location(str(out)), "already holds a run (run.json): choose another --out")
        )
    return out


def make_run_dir(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    folder(out, PLOTS)
    return out


def write_run(directory: Path, info: dict[str, Any]) -> None:
    write_json(Path(directory) / RUN_JSON, info)
