"""The run explorer: ``report.html``, one self-contained page to explore a run, offline.

Bokeh with inline resources: one file, no server, no network. Bokeh rather than Plotly
because its script is about a third the size (1.3 MB against plotly.js's 4.6 MB, which
leaves the room of the 10 MB budget to the trace), figures share one range object so the
curves are linked on one time axis, and a slider with a small ``CustomJS`` moves the
cursor through the trace without any server.

What the page holds (sizes stay bounded however long the run is):

- the run's settings and summary (run.json), marked partial unless it completed;
- the metric curves from the windows of metrics.csv, one figure per ``window`` plot,
  linked on one step axis, a partial last window drawn hollow, as counted;
- the path on the world map (drawn from the run's ``map.json``, ``reports.maps``), the whole run
  thinned to ``OVERVIEW_POINTS`` and the chosen range coloured by step;
- the trace for a chosen range of steps only (default the last ``DEFAULT_RANGE``), drawn as
  the graph's timelines (or every recorded series), and a cursor: moving it (the slider, or
  a click on any figure) shows the robot's pose on the map and every recorded series at that
  step with ``AROUND`` steps either side.

The figures and their cursor are built in ``reports.explorer_figures``, the page's styles
and scripts are the package files ``reports/static/explorer.css``, ``cursor.js`` and
``tap.js``, a sweep's page is ``reports.sweep_page``, and the run is read through
``rundir.RunView``.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np
import pandas as pd

from appraisal_flow import rundir
from appraisal_flow.core.environment import POSE, not_offered
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.reports.explorer_figures import (
    CSS,
    Cursor,
    curve_figures,
    map_figure,
    shadow_figures,
    timeline_figures,
)
from appraisal_flow.reports.metrics import label_of, partial_note
from appraisal_flow.reports.plots import truth_note
from appraisal_flow.rundir import RunView

DEFAULT_RANGE = 10_000  # trace steps on the page unless --from/--to say otherwise


def choose_range(files: RunView, start: int | None, stop: int | None) -> tuple[int, int]:
    """The trace range to show: ``--from``/``--to`` if given, else the last DEFAULT_RANGE."""
    n = files.steps
    stop = n if stop is None else stop
    start = max(0, stop - DEFAULT_RANGE) if start is None else start
    if not 0 <= start < stop <= n:
        raise UserError(
            Problem(
                Location(str(files.directory)),
                f"--from {start} --to {stop} is outside the run: it has steps 0 to {n:,} "
                f"(--from >= 0, --to <= {n}, --from < --to)",
            )
        )
    return start, stop


# -- the page ---------------------------------------------------------------------------------


def write_run_report(
    directory: Path,
    start: int | None = None,
    stop: int | None = None,
    out: Path | None = None,
) -> Path:
    """Write ``report.html`` (or ``out``) for the run in ``directory``, its world map drawn
    from its ``map.json`` (without one, the path on a blank floor, with a note saying so).
    A range chosen with ``start`` or ``stop`` goes beside it as ``report-START-STOP.html``
    (``rundir.range_report``), leaving the run's own report as it was."""
    from bokeh.document import Document
    from bokeh.embed import file_html
    from bokeh.events import DocumentReady
    from bokeh.layouts import column, row
    from bokeh.resources import INLINE

    files = RunView(directory)
    chosen = start is not None or stop is not None
    start, stop = choose_range(files, start, stop)
    info, metrics = files.info, files.info.get("metrics") or {}
    dt = float(info.get("dt") or 0.032)
    labels = info.get("labels") or {}
    table = rundir.read_metrics(files.directory)
    data = _compact(files.read(files.columns, start, stop))
    cursor = Cursor(start, stop, dt)
    curves = curve_figures(table, metrics, files.steps, cursor)
    ports = info.get("trace_ports") or {}
    timelines = timeline_figures(data, metrics, labels, ports, start, stop, cursor)
    trace_x = timelines[0].x_range if timelines else None
    shadow = shadow_figures(info, data, start, stop, cursor, trace_x)
    has_pose = not not_offered(POSE, files.columns)
    map_view = map_figure(files, data, start, stop, cursor) if has_pose else None
    panel = cursor.panel(data, labels, has_pose, map_view)
    parts = [_header(files, start, stop, table, metrics)]
    parts.append(row(map_view[0], panel) if map_view else panel)
    parts += shadow + curves + timelines
    document = Document()
    document.add_root(column(*parts, sizing_mode="stretch_width"))
    document.js_on_event(DocumentReady, cursor.ready)  # fill the panel at the first step
    page = file_html(document, INLINE, title=f"{info.get('graph', 'run')}: run report")
    name = rundir.range_report(start, stop) if chosen else rundir.REPORT
    target = out or files.directory / name
    rundir.write_text(target, page)
    return target


def _compact(data: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Trace columns in the smallest types the page needs (float32, int32, uint8)."""
    out = {}
    for name, values in data.items():
        values = np.asarray(values)
        if values.dtype == bool:
            out[name] = values.astype(np.uint8)
        elif np.issubdtype(values.dtype, np.integer):
            out[name] = values.astype(np.int32)
        elif name in [t.column for t in POSE]:
            out[name] = values.astype(np.float64)  # the pose, as the supervisor gave it
        else:
            out[name] = values.astype(np.float32)
    return out


def _header(files: RunView, start: int, stop: int, table: pd.DataFrame, metrics: dict):
    from bokeh.models import Div

    info = files.info
    dt = float(info.get("dt") or 0.032)
    status = files.status
    rows = [
        ("graph", f"{info.get('graph')} ({info.get('graph_file')}, hash {info.get('graph_hash')})"),
        ("world", info.get("world") or "none"),
        ("seed", info.get("seed")),
        ("driver", driver_text(info)),
        (
            "steps",
            f"{files.steps:,} of {info.get('steps', 0):,} asked "
            f"({_clock(files.steps * dt)} simulated, dt {dt * 1000:g} ms)",
        ),
        ("status", status),
        ("wall time", f"{info.get('wall_time_s')} s ({info.get('steps_per_s')} steps/s)"),
        ("started", info.get("started")),
        ("overrides", json.dumps(info.get("overrides") or {})),
        ("versions", ", ".join(f"{k} {v}" for k, v in (info.get("versions") or {}).items())),
        ("trace on this page", f"steps {start:,} to {stop:,} (report --from/--to for others)"),
    ]
    left_out = truth_note(files.columns)
    if left_out:
        rows.append(("ground truth", left_out))
    banner = ""
    if status != "completed":
        driven = (info.get("driver") or {}).get("kind") == "person"  # its driver goes on
        command = "drive --resume" if driven else "run --resume"
        banner = (
            f'<p class="af-partial"><b>Partial run</b>: '
            f"{html.escape(status)} after {files.steps:,} of {info.get('steps', 0):,} steps. "
            f"The page shows what it has; `appraisal-flow {command}` continues it.</p>"
        )
    settings = "".join(f"<tr><th>{k}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
    summary = _summary_rows(table, metrics)
    links = " &middot; ".join(
        f'<a href="{html.escape(p)}">{html.escape(p)}</a>'
        for p in [rundir.METRICS, rundir.TRACE, rundir.RUN_JSON, rundir.GRAPH]
        + sorted(f"plots/{p.name}" for p in (files.directory / rundir.PLOTS).glob("*.png"))
        if (files.directory / p).exists()
    )
    text = (
        f"{CSS}<div class='af'><h1>{html.escape(str(info.get('graph')))}: seed {info.get('seed')}"
        f"</h1>{banner}<table>{settings}</table>{summary}"
        f"<p>Files: {links}</p><p>Move the step slider, or click any figure, to see the pose "
        "and the recorded series at that step.</p></div>"
    )
    return Div(text=text, sizing_mode="stretch_width", name="header")


def _summary_rows(table: pd.DataFrame, metrics: dict) -> str:
    """The summary columns' first and last windows as metrics.csv counts them (the words
    under the table say when the last is partial), and their total over the whole run."""
    names = [c for c in metrics.get("summary") or [] if c in table]
    if not len(table) or not names:
        return ""
    window = int(metrics.get("window") or table["steps"].iloc[0])
    cells = "".join(
        f"<tr><td>{html.escape(label_of(c, metrics))}</td><td>{table[c].iloc[0]:g}</td>"
        f"<td>{table[c].iloc[-1]:g}</td><td>{table[c].sum():g}</td></tr>"
        for c in names
    )
    note = partial_note(table, window) or f"windows of {window:,} steps"
    return (
        "<table style='font-size:13px;margin-top:8px'><tr><th style='text-align:left'>summary"
        "</th><th>first window</th><th>last window</th><th>whole run</th></tr>"
        f"{cells}</table><p style='font-size:13px'>{html.escape(note)}</p>"
    )


def _clock(seconds: float) -> str:
    hours, rest = divmod(seconds, 3600)
    return f"{int(hours)} h {rest / 60:.1f} min" if hours else f"{seconds / 60:.1f} min"


VIEWS = {
    "robot": ", seeing what the robot senses",
    "map": ", seeing the robot's senses and the map",
}


def driver_text(info: dict) -> str:
    """Who drove, for the page's header: the graph, a person (and what they saw), an
    agent; and the model that ran in the shadow, if one did."""
    driver = info.get("driver")
    if not driver:
        return f"the model: the graph {info.get('graph')}'s own blocks drove the motors"
    who = {"person": "a person", "agent": "a learning agent"}[driver["kind"]]
    saw = VIEWS.get(driver.get("view") or "", "")
    text = f"{who}{saw} (commands {driver['left']}, {driver['right']})"
    shadow = driver.get("shadow")
    if shadow:
        text += (
            f"; the model {shadow['graph']} ran in the shadow on the same readings "
            f"(its commands {shadow['left']}, {shadow['right']})"
        )
    return text
