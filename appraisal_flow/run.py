"""One run of a graph: build the environment, step the graph, write the run directory.

Used by ``appraisal-flow run`` and by sweeps, so a member of a sweep is exactly a run.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from appraisal_flow import rundir
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.runner import BlockFailure, Runner
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.core.validate import Graph
from appraisal_flow.reports.metrics import check_metrics, metric_sources, window_metrics

# supervisor columns summarised in every simulator run: metric name -> (column, agg)
SUPERVISOR_METRICS = {
    "contacts": ("supervisor.contact_onset", "sum"),
    "contact_steps": ("supervisor.contact", "sum"),
    "stuck_steps": ("supervisor.stuck", "sum"),
    "danger_entries": ("supervisor.zone_entry", "sum"),
    "danger_steps": ("supervisor.danger", "sum"),
    "distance_m": ("supervisor.distance", "sum"),
    "spin_steps": ("supervisor.spinning", "sum"),
}


@dataclass
class RunSettings:
    steps: int
    seed: int = 0
    world: str | None = None
    out: Path | None = None
    gui: bool = False
    debug: bool = False
    record: list[str] = field(default_factory=list)
    progress: bool = True
    initial_state: Path | None = None  # a state.npz to start the blocks from


@dataclass
class RunResult:
    directory: Path
    status: str  # completed | interrupted | failed
    steps_done: int
    wall_time: float
    metrics: Any  # pandas DataFrame
    summary: str


def run_graph(spec: GraphSpec, graph: Graph, settings: RunSettings) -> RunResult:
    """Run ``graph`` for ``settings.steps`` steps and leave a complete run directory."""
    out = rundir.run_dir_path(settings.out, spec, settings.seed)
    env = _environment(spec, graph, settings)
    try:
        return _run(spec, graph, settings, env, out)
    finally:
        if env is not None:
            env.close()


def _environment(spec: GraphSpec, graph: Graph, settings: RunSettings):
    if graph.environment is None:
        return None
    world = settings.world or spec.world
    if world is None:
        raise UserError(
            Problem(
                Location(spec.source, 1, 1),
                "the graph uses simulator blocks but names no world: add 'world:' or pass --world",
            )
        )
    from appraisal_flow.sim import make_environment

    return make_environment(world, dt=spec.dt, gui=settings.gui)


def check_run_metrics(spec: GraphSpec, graph: Graph) -> dict[str, Any]:
    """The graph's metrics, checked, with the supervisor's added for simulator graphs."""
    ports = graph.output_ports
    simulated = graph.environment is not None
    supervisor = {c for c, _ in SUPERVISOR_METRICS.values()} if simulated else set()
    check_metrics(spec.metrics, ports | supervisor, spec.source)
    metrics = dict(spec.metrics)
    columns = dict(metrics.get("columns") or {})
    if simulated:
        for name, (column, agg) in SUPERVISOR_METRICS.items():
            columns.setdefault(name, {"of": column, "agg": agg})
    metrics["columns"] = columns
    return metrics


def _run(spec, graph, settings, env, out) -> RunResult:
    metrics = check_run_metrics(spec, graph)
    columns = metrics["columns"]
    ports = graph.output_ports
    record = list(
        dict.fromkeys(
            [*spec.record, *settings.record, *(s for s in metric_sources(metrics) if s in ports)]
        )
    )
    runner = Runner(graph, env, record=record, debug=settings.debug)
    runner.reset(settings.seed)
    if settings.initial_state is not None:
        runner.load_state(_read_state(settings.initial_state, runner))

    rundir.make_run_dir(out)
    spec.dump(out / "graph.yaml")
    info: dict[str, Any] = {
        "graph": spec.name,
        "graph_hash": rundir.graph_hash(spec),
        "graph_file": spec.source,
        "world": (settings.world or spec.world) if env is not None else None,
        "seed": settings.seed,
        "steps": settings.steps,
        "dt": spec.dt,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "versions": rundir.versions(),
        "status": "running",
    }
    rundir.write_json(out / "run.json", info)

    status, error = "completed", None
    start = time.perf_counter()
    try:
        _step_with_progress(runner, settings)
    except KeyboardInterrupt:
        status = "interrupted"
    except BlockFailure as exc:
        status, error = "failed", str(exc)
    except Exception as exc:  # a bug or a simulator failure: the run failed, keep what ran
        status, error = "failed", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"
    wall = time.perf_counter() - start

    steps = runner.steps_done
    series = dict(runner.trace())
    if env is not None:
        series.update({f"supervisor.{k}": v for k, v in env.ground_truth().items()})
    table = window_metrics(
        series,
        {**metrics, "columns": {k: c for k, c in columns.items() if c["of"] in series}},
        steps,
    )
    table.to_csv(out / "metrics.csv", index=False)
    rundir.write_trace(out / "trace.parquet", series, steps)
    rundir.write_state(out / "state.npz", runner.state_dict())
    _plots(out, table, metrics, spec, env, series, steps)

    info.update(
        status=status,
        steps_done=steps,
        wall_time_s=round(wall, 3),
        steps_per_s=round(steps / wall, 1) if wall > 0 else None,
    )
    if error:
        info["error"] = error
    rundir.write_json(out / "run.json", info)
    summary = _summary(spec, status, steps, wall, table, out, error)
    return RunResult(out, status, steps, wall, table, summary)


def _read_state(path: Path, runner: Runner) -> dict[str, Any]:
    """A run's ``state.npz``, checked against the graph's blocks, as a bad input if not."""
    import numpy as np

    where = Location(str(path))
    try:
        with np.load(path) as data:
            state = {key: data[key] for key in data.files}
    except (OSError, ValueError) as exc:
        raise UserError(Problem(where, f"cannot read block state: {exc}")) from None
    expected = runner.state_dict()
    problems = [
        Problem(where, f"state {key!r}: no such block state in this graph")
        for key in state
        if key not in expected
    ]
    problems += [
        Problem(
            where,
            f"state {key!r}: shape {state[key].shape}, the graph's block "
            f"holds {expected[key].shape}",
        )
        for key in state
        if key in expected and state[key].shape != expected[key].shape
    ]
    if problems:
        raise UserError(problems)
    return state


def _step_with_progress(runner: Runner, settings: RunSettings) -> None:
    chunk = max(1, min(10_000, settings.steps // 100 or 1))
    if not settings.progress:
        runner.run(settings.steps, chunk=chunk)
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed:,.0f}/{task.total:,.0f} steps"),
        TextColumn("{task.fields[rate]:,.0f} steps/s"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, transient=True) as bar:
        task = bar.add_task(runner.graph.spec.name, total=settings.steps, rate=0.0)
        start = time.perf_counter()

        def update(done: int) -> None:
            bar.update(task, completed=done, rate=done / max(time.perf_counter() - start, 1e-9))

        runner.run(settings.steps, chunk=chunk, on_chunk=update)


def _plots(out, table, metrics, spec, env, series, steps) -> None:
    from appraisal_flow.reports.plots import save_metric_plots

    save_metric_plots(table, metrics, out / "plots", spec.dt)
    if env is not None and steps:
        from appraisal_flow.reports.maps import save_trajectory

        ground_truth = {
            k.removeprefix("supervisor."): v
            for k, v in series.items()
            if k.startswith("supervisor.")
        }
        save_trajectory(env.world, ground_truth, out / "plots" / "trajectory.png")


def _summary(spec, status, steps, wall, table, out, error) -> str:
    rate = steps / wall if wall > 0 else 0.0
    parts = [f"{spec.name}: {status}, {steps:,} steps in {wall:.1f} s ({rate:,.0f} steps/s)"]
    summary_columns = [c for c in spec.metrics.get("summary", []) if c in table]
    if len(table) and summary_columns:
        first, last = table.iloc[0], table.iloc[-1]
        parts += [
            f"{c}: first window {first[c]:g}, last window {last[c]:g}" for c in summary_columns
        ]
    parts.append(f"-> {out}")
    if error:
        parts.append(f"error: {error.splitlines()[0]}")
    return "; ".join(parts)
