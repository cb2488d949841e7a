"""A sweep's tables and plots, made from its run directories alone (``sweep-report DIR``).

sweep.json       the sweep definition and its members
runs/<member>/   each member's ordinary run directory, plus member.json (id, overrides, seed)
summary.csv      one row per member: overrides, seed, status, wall time, steps/s, error,
                 and the last window of every metric as ``final_<metric>``
windows.parquet  every member's metrics.csv windows in one long table, with member,
                 variant, overrides, seed and status columns
plots/*.png      per metric: mean and band over seeds, per variant, over windows
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.reports.bands import save_band_plots
from appraisal_flow.sweep.execute import read_json

WINDOW_COLUMNS = ("window", "step_start", "step_end")


def sweep_members(out: Path) -> list[dict[str, Any]]:
    """The members, from ``sweep.json`` or else from every ``runs/*/member.json``."""
    members = read_json(out / "sweep.json").get("members")
    if not members:
        members = [read_json(p) for p in sorted((out / "runs").glob("*/member.json"))]
    if not members:
        raise UserError(
            Problem(
                Location(str(out)), "not a sweep directory: no sweep.json and no runs/*/member.json"
            )
        )
    return members


def write_report(out: Path, band: str = "sd") -> pd.DataFrame:
    """Write summary.csv, windows.parquet and plots/; returns the summary."""
    members = sweep_members(out)
    keys = list(dict.fromkeys(k for m in members for k in m["overrides"]))
    rows, tables, dt = [], [], None
    for member in members:
        run = out / "runs" / member["id"]
        info = read_json(run / "run.json")
        ids = {
            "member": member["id"],
            "variant": member["variant"],
            **{k: _cell(member["overrides"].get(k)) for k in keys},
            "seed": member["seed"],
        }
        row = {
            **ids,
            "status": info.get("status", "pending"),
            "steps_done": info.get("steps_done", 0),
            "wall_time_s": info.get("wall_time_s"),
            "steps_per_s": info.get("steps_per_s"),
            "error": (info.get("error") or "").strip().partition("\n")[0],
        }
        metrics = _metrics(run / "metrics.csv")
        if len(metrics):
            last = metrics.iloc[-1]
            row.update({f"final_{c}": last[c] for c in metrics if c not in WINDOW_COLUMNS})
            tables.append(
                pd.concat(
                    [pd.DataFrame([{**ids, "status": row["status"]}] * len(metrics)), metrics],
                    axis=1,
                )
            )
        if dt is None and info.get("status") == "completed":
            dt = info.get("dt")
        rows.append(row)

    summary = pd.DataFrame(rows)
    summary.to_csv(out / "summary.csv", index=False)
    id_columns = ["member", "variant", *keys, "seed", "status"]
    windows = (
        pd.concat(tables, ignore_index=True)
        if tables
        else pd.DataFrame(columns=[*id_columns, *WINDOW_COLUMNS])
    )
    for key in keys:
        windows[key] = _one_type(windows[key])
    windows.to_parquet(out / "windows.parquet", index=False)
    names = [c for c in windows if c not in id_columns and c not in WINDOW_COLUMNS]
    completed = windows[windows["status"] == "completed"]
    if len(completed):
        save_band_plots(completed, names, out / "plots", band=band, dt=dt)
    return summary


def describe(summary: pd.DataFrame, out: Path) -> str:
    """A few lines for the terminal: counts by status, failures with their errors."""
    counts = summary["status"].value_counts()
    lines = [f"{len(summary)} members: " + ", ".join(f"{n} {s}" for s, n in counts.items())]
    for _, row in summary[summary["status"] == "failed"].iterrows():
        lines.append(f"  failed {row['member']}: {row['error']}")
    lines.append(f"-> {out / 'summary.csv'}, {out / 'windows.parquet'}, {out / 'plots'}")
    return "\n".join(lines)


def _metrics(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except (OSError, ValueError):  # missing, or empty (a member that failed before any window)
        return pd.DataFrame()


def _cell(value: Any) -> Any:
    """An override as one table cell: lists and mappings as JSON text."""
    return json.dumps(value) if isinstance(value, (list, dict)) else value


def _one_type(column: pd.Series) -> pd.Series:
    """Parquet needs one type per column: mixed numbers and text become text."""
    kinds = {type(v) for v in column.dropna()}
    if len(kinds) <= 1 or kinds <= {int, float}:
        return column
    return column.map(lambda v: v if v is None else str(v))
