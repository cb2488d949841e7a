"""The run directory: everything a run leaves behind, valid even when interrupted.

run.json      what ran (graph name and hash, world, seed, steps, dt, versions,
              wall time) and how it ended: completed | interrupted | failed
graph.yaml    the resolved graph (extends and includes flattened, --set applied)
metrics.csv   one row per window of steps (see appraisal_flow.reports.metrics)
trace.parquet recorded ports and supervisor columns, one row per step
state.npz     every block's final state (association matrix, ...)
plots/*.png   metric plots, and the trajectory for simulator runs
"""

from __future__ import annotations

import hashlib
import json
import platform
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import numpy as np

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.spec import GraphSpec

PACKAGES = ("appraisal-flow", "numpy", "pydantic", "networkx", "pybullet")


def run_dir_path(out: Path | None, spec: GraphSpec, seed: int) -> Path:
    """``out`` if given, else ``runs/<graph>-<time>-s<seed>``; never a folder that already
    holds a run, so no earlier results are overwritten."""
    if out is None:
        out = Path("runs") / f"{spec.name}-{time.strftime('%Y%m%d-%H%M%S')}-s{seed}"
    if (out / "run.json").exists():
        raise UserError(
            Problem(Location(str(out)), "already holds a run (run.json): choose another --out")
        )
    return out


def make_run_dir(out: Path) -> Path:
    (out / "plots").mkdir(parents=True, exist_ok=True)
    return out


def graph_hash(spec: GraphSpec) -> str:
    return hashlib.sha256(spec.to_yaml().encode()).hexdigest()[:16]


def versions() -> dict[str, str]:
    found = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            pass
    return found


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write atomically, so a reader never sees half a file."""
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=_plain) + "\n", encoding="utf-8")
    tmp.replace(path)


def write_trace(path: Path, series: dict[str, np.ndarray], steps: int) -> None:
    """A flat table: ``step`` then one column per scalar, ``name[i]`` per vector element."""
    import pandas as pd  # only runs write traces; keeps ``validate`` and ``blocks`` quick

    columns: dict[str, Any] = {"step": np.arange(steps)}
    for name, values in series.items():
        values = np.asarray(values)[:steps]
        if values.ndim == 1:
            columns[name] = values
        else:
            flat = values.reshape(len(values), -1)
            for k in range(flat.shape[1]):
                columns[f"{name}[{k}]"] = flat[:, k]
    pd.DataFrame(columns).to_parquet(path, index=False)


def write_state(path: Path, state: dict[str, np.ndarray]) -> None:
    np.savez_compressed(path, **state)


def _plain(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to run.json")
