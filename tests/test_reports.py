"""What a reader of a run sees: windows that say how many steps they hold, plots that
explain themselves, and report.html, the run explorer, with its bad-input lines."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.errors import GraphError
from appraisal_flow.reports.metrics import window_for, window_metrics
from appraisal_flow.run import RunSettings, run_graph
from appraisal_flow.sim import load_world
from tests.support import ROOT, cli


def test_metrics_csv_says_how_many_steps_each_window_holds():
    series = {"a.out": np.ones(25)}
    metrics = {"window": 10, "columns": {"n": {"of": "a.out", "agg": "sum"}}}
    table = window_metrics(series, metrics, 25)
    assert table["steps"].tolist() == [10, 10, 5]
    assert table["n"].tolist() == [10, 10, 5]  # counted, not scaled


def test_when_and_unless_pick_the_steps_a_column_counts():
    cells = np.array([1, 2, 2, 3, 4, 4, 5, 6])
    inside = np.array([0, 0, 1, 1, 0, 0, 0, 1], bool)
    series = {"s.cell": cells, "s.inside": inside}
    columns = {
        "cells": {"of": "s.cell", "agg": "distinct"},
        "outside": {"of": "s.cell", "agg": "distinct", "unless": "s.inside"},
        "inside": {"of": "s.cell", "agg": "distinct", "when": "s.inside"},
        "steps_out": {"of": "s.cell", "agg": "count_nonzero", "unless": "s.inside"},
    }
    table = window_metrics(series, {"window": 4, "columns": columns}, 8)
    assert table["cells"].tolist() == [3, 3]
    assert table["outside"].tolist() == [2, 2]  # {1, 2}, then {4, 5}
    assert table["inside"].tolist() == [2, 1]  # {2, 3}, then {6}
    assert table["steps_out"].tolist() == [2, 3]


def test_a_short_run_is_counted_in_windows_that_give_a_curve_ten_points():
    assert window_for(100_000, 1000) == 1000  # long enough: the declared window
    assert window_for(3000, 1000) == 200  # 15 points, not 3
    assert window_for(2500, 1000) == 200
    assert window_for(25, 10) == 2
    assert window_for(5, 1000) == 1


def graph_with(tmp_path, metrics: str, base: str = "demo.yaml"):
    path = tmp_path / "g.yaml"
    path.write_text(f"extends: {ROOT / 'graphs' / base}\nmetrics:\n{metrics}")
    return path


def test_plot_kinds_are_checked_against_the_recorded_series(tmp_path):
    path = graph_with(
        tmp_path,
        "  columns:\n"
        "    level: {of: acc.out, agg: mean, label: 1}\n"
        "    steps: {of: acc.out, agg: sum}\n"
        "  plots:\n"
        "    a: {kind: timeline, series: [nope.out], events: [acc.out]}\n"
        "    b: {kind: trajectory}\n"
        "    c: {kind: histogram, columns: [level]}\n",
    )
    result = cli("validate", path)
    assert result.returncode == 2
    err = result.stderr
    assert "'level': label must be text" in err
    assert "'steps' is taken by metrics.csv itself" in err
    assert "plot 'a': series: no port or supervisor column 'nope.out' to record" in err
    assert "plot 'a': event 'acc.out' is not a bool series" in err
    assert "plot 'b': a trajectory needs a simulator's pose" in err
    assert "plot 'c': kind must be one of window, timeline, trajectory" in err


def test_a_timeline_records_what_it_draws_and_draws_it(tmp_path):
    path = graph_with(
        tmp_path,
        "  plots:\n    inner: {kind: timeline, series: [leak.out], events: [full.out], last: 50}\n",
    )
    run = assemble(str(path))
    run.spec.record.clear()  # nothing recorded but what the plot asks for
    result = run_graph(run, RunSettings(steps=80, out=tmp_path / "run", progress=False))
    assert result.status == "completed"
    assert (tmp_path / "run" / "plots" / "inner.png").is_file()
    trace = pd.read_parquet(tmp_path / "run" / "trace.parquet")
    assert {"leak.out", "full.out"} <= set(trace.columns)


@pytest.fixture(scope="module")
def exp1_result(tmp_path_factory):
    """exp1 for 2,500 steps in the arena (walls and cylinders, no zones), counted in windows
    of 200 (too short for its 1,000): the last window is partial, 100 steps."""
    out = tmp_path_factory.mktemp("exp1") / "run"
    run = assemble("exp1", world="arena")
    run.spec.metrics["window"] = 1000
    settings = RunSettings(steps=2500, out=out, progress=False)
    result = run_graph(run, settings)
    assert result.status == "completed"
    return result


@pytest.fixture(scope="module")
def exp1_run(exp1_result):
    return exp1_result.directory


def test_a_partial_window_is_one_number_in_the_csv_the_pngs_the_explorer_and_summary(
    exp1_result,
):
    from appraisal_flow.reports.plots import window_figure

    out = exp1_result.directory
    info = json.loads((out / "run.json").read_text())
    table = pd.read_csv(out / "metrics.csv")
    assert info["metrics"]["window"] == 200 and table["steps"].tolist()[-2:] == [200, 100]
    last = table.iloc[-1]
    note = "last window partial: 100 of 200 steps, counted as is"
    for column in info["metrics"]["summary"]:
        assert (
            f"{column}: first window {table[column].iloc[0]:g}, last window {last[column]:g}"
            in (exp1_result.summary)
        )
    assert note in exp1_result.summary
    page = (out / "report.html").read_text(encoding="utf-8")
    assert note in page
    for name, plot in info["metrics"]["plots"].items():
        if plot.get("kind", "window") != "window":
            continue
        fig = window_figure(table, info["metrics"], plot, name, info["dt"])
        tails = [
            line.get_ydata()[-1] for line in fig.axes[0].get_lines() if line.get_marker() == "o"
        ]
        assert tails == [last[c] for c in plot["columns"]]  # the hollow dot, as counted
        assert fig.axes[0].get_xlabel() == "step (windows of 200 steps)"


def test_steps_per_second_after_a_resume_is_all_the_steps_over_all_their_time(tmp_path):
    out = tmp_path / "run"
    run_graph(assemble("demo"), RunSettings(steps=200, out=out, progress=False, report=False))
    from appraisal_flow.run import resume_run

    result = resume_run(out, RunSettings(steps=400, progress=False, report=False))
    info = json.loads((out / "run.json").read_text())
    assert info["steps_done"] == 400
    assert f"({info['steps_per_s']:,.0f} steps/s)" in result.summary
    assert f"400 steps in {info['wall_time_s']:.1f} s" in result.summary


def test_the_trajectory_legend_lists_only_what_occurred(exp1_run):
    from matplotlib.image import imread

    info = json.loads((exp1_run / "run.json").read_text())
    assert info["metrics"]["columns"]["hit_onsets"]["agg"] == "sum"
    assert imread(exp1_run / "plots" / "trajectory.png").shape[0] > 500
    from appraisal_flow.reports.plots import default_trajectory, trajectory_figure

    trace = pd.read_parquet(exp1_run / "trace.parquet")
    series = {c: trace[c].to_numpy() for c in trace.columns}
    plot = default_trajectory(info["metrics"], series)
    world = json.loads((exp1_run / "map.json").read_text())  # the world, as the run kept it
    fig = trajectory_figure(series, plot, "trajectory", 0.032, world)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    hits = int(trace["hits.onset"].sum())
    assert f"hit onsets ({hits:,})" in legend
    assert not any(t.startswith("zone entry") for t in legend)  # the arena has no zones
    assert fig.axes[-1].get_xlabel() == "step"  # the colour bar: by step, as the explorer


def test_report_is_one_offline_page_with_the_settings_and_the_range(exp1_run, tmp_path):
    page = (exp1_run / "report.html").read_text(encoding="utf-8")
    assert "<script src=" not in page and "cdn.bokeh.org" not in page
    assert "exp1: seed 0" in page and "steps 0 to 2,500" in page
    out = tmp_path / "part.html"
    result = cli("report", exp1_run, "--from", "1000", "--to", "1500", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "steps 1,000 to 1,500" in out.read_text(encoding="utf-8")


@pytest.mark.parametrize(
    "args, name",
    [
        (["--from", "1000", "--to", "1500"], "report-1000-1500.html"),
        (["--to", "2000"], "report-0-2000.html"),  # --from: 10,000 steps before, or 0
    ],
)
def test_a_range_report_goes_beside_the_runs_report_named_by_its_steps(
    exp1_run, tmp_path, args, name
):
    """report --from/--to replaced the whole run's report.html with the range's page."""
    run = tmp_path / "run"
    shutil.copytree(exp1_run, run)
    whole = (run / "report.html").read_bytes()
    result = cli("report", run, *args)
    assert result.returncode == 0, result.stderr
    assert f"wrote {run / name}" in result.stdout
    assert "steps" in (run / name).read_text(encoding="utf-8")
    assert (run / "report.html").read_bytes() == whole


def test_the_report_draws_the_map_from_the_run_directory_alone(exp1_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(exp1_run, run)
    page = (run / "report.html").read_text(encoding="utf-8")
    assert '"name":"ImageURL"' in page and "&lt;/span&gt;cylinder" in page  # keyed
    (run / "map.json").unlink()
    assert cli("report", run).returncode == 0
    page = (run / "report.html").read_text(encoding="utf-8")
    assert '"name":"ImageURL"' not in page and "holds no map.json" in page


@pytest.mark.parametrize(
    "args, message",
    [
        (["--from", "2000", "--to", "9000"], "is outside the run: it has steps 0 to 2,500"),
        (["--from", "-5"], "is outside the run"),
        (["--from", "900", "--to", "900"], "is outside the run"),
    ],
)
def test_report_refuses_a_range_outside_the_run(exp1_run, args, message):
    result = cli("report", exp1_run, *args, "-o", exp1_run / "x.html")
    assert result.returncode == 2 and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_report_on_no_run_or_a_broken_trace_is_one_line_and_exit_2(exp1_run, tmp_path):
    assert "holds no run" in cli("report", tmp_path).stderr
    broken = tmp_path / "broken"
    shutil.copytree(exp1_run, broken)
    (broken / "trace.parquet").write_bytes((broken / "trace.parquet").read_bytes()[:5000])
    result = cli("report", broken)
    assert result.returncode == 2 and "the trace is damaged" in result.stderr
    (broken / "trace.parquet").unlink()
    result = cli("report", broken)
    assert result.returncode == 2 and "the run has no trace" in result.stderr
    assert "Traceback" not in result.stderr


def test_an_interrupted_run_gets_a_page_marked_partial(exp1_run, tmp_path):
    partial = tmp_path / "partial"
    shutil.copytree(exp1_run, partial)
    info = json.loads((partial / "run.json").read_text())
    info.update(status="interrupted")
    (partial / "run.json").write_text(json.dumps(info))
    result = cli("report", partial)
    assert result.returncode == 0, result.stderr
    assert "Partial run" in (partial / "report.html").read_text(encoding="utf-8")


def test_no_report_writes_none(tmp_path):
    result = cli("run", "demo", "--steps", "20", "--out", tmp_path / "r", "--quiet", "--no-report")
    assert result.returncode == 0, result.stderr
    assert not (tmp_path / "r" / "report.html").exists()


def test_a_bad_metrics_section_keeps_its_problems_together():
    from appraisal_flow.reports.metrics import check_metrics

    with pytest.raises(GraphError) as caught:
        check_metrics({"plots": {"x": {"kind": "timeline", "last": 0, "series": []}}}, {}, "f")
    assert "last must be a whole number" in str(caught.value)


@pytest.mark.parametrize(
    ("radius", "shown"),
    [
        ("0", "0"),
        ("-1", "-1"),
        (".nan", "nan"),
        ("1.0e+9", "1000000000.0"),
        ("'0.15'", "'0.15'"),
        ("[0.15]", "[0.15]"),
        ("true", "True"),
    ],
)
def test_an_obstacle_radius_out_of_bounds_is_refused_at_its_line_and_nothing_is_written(
    tmp_path, capsys, radius, shown
):
    from appraisal_flow.cli import main

    graph = graph_with(tmp_path, f"  obstacle_radius: {radius}\n", base="braitenberg.yaml")
    out = tmp_path / "run"
    code = main(["run", str(graph), "--steps", "20", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    message = "metrics.obstacle_radius must be a distance in m, above 0 and at most 10"
    assert f"{graph}:3:3: {message}, got {shown}" in err.splitlines()
    assert not out.exists()


def test_a_run_counts_obstacles_within_its_radius_and_keeps_the_free_floors_count(tmp_path):
    graph = graph_with(tmp_path, "  obstacle_radius: 1\n", base="braitenberg.yaml")
    run = assemble(str(graph))
    result = run_graph(run, RunSettings(steps=20, out=tmp_path / "run", progress=False))
    assert result.status == "completed"
    kept = json.loads((tmp_path / "run" / "run.json").read_text())["metrics"]
    assert kept["obstacle_radius"] == 1.0 and kept["columns"]["obstacles_near"]["agg"] == "mean"
    world = load_world(run.spec.world)  # arena: the robot within 1 m of a wall anywhere
    assert 0 < kept["obstacles_uniform"] <= len(world.elements) + 4
    trace = pd.read_parquet(tmp_path / "run" / "trace.parquet")
    assert result.metrics["obstacles_near"].tolist() == [
        trace["supervisor.obstacles_near"][k : k + 2].mean() for k in range(0, 20, 2)
    ]  # the mean per window of the steps' counts


# 400 random poses per world: what reports.maps.place answered from the map data, when it
# was checked to agree with the simulator's own ray casts pose for pose (the backend's
# former place(), at commit 971f630): a digest of the answers and how often each kind came.
PLACES = {
    "city": ("72bb7e80bee2942d", {(None, None): 166, (None, "building"): 125, (None, "wall"): 48}),
    "arena": ("9a2c7483e163b999", {(None, None): 267, (None, "wall"): 114, (None, "box"): 9}),
}


@pytest.mark.parametrize("world", ["city", "arena"])
def test_a_place_read_from_the_map_data_is_the_simulators(world):
    import hashlib
    import json
    from collections import Counter

    from appraisal_flow.reports.maps import place
    from tests.sim.conftest import khepera_in

    env = khepera_in(world)
    data, (sx, sy) = env.world_map(), env.world.size
    env.close()
    rng = np.random.default_rng(3)
    answers = [
        place(data, x, y, theta)
        for x, y, theta in zip(
            rng.uniform(-sx / 2, sx / 2, 400),
            rng.uniform(-sy / 2, sy / 2, 400),
            rng.uniform(-np.pi, np.pi, 400),
        )
    ]
    digest, kinds = PLACES[world]
    tally = Counter((a["inside_kind"], a["ahead_kind"]) for a in answers)
    assert {k: tally[k] for k in kinds} == kinds
    assert hashlib.sha256(json.dumps(answers, sort_keys=True).encode()).hexdigest()[:16] == digest


def test_the_floor_class_the_reports_find_is_the_colour_blocks():
    import colorsys

    from appraisal_flow.blocks.colour import ColourFeatures, default_classes
    from appraisal_flow.reports.schemes import class_contains
    from appraisal_flow.testing import build_block

    block = build_block(ColourFeatures, {})
    block.reset(np.random.default_rng(0))
    classes = [c.model_dump(mode="json") for c in default_classes()]
    for r, g, b in np.random.default_rng(5).integers(0, 256, (500, 3)).tolist():
        h, s, v = colorsys.rgb_to_hsv(r / 255, g / 255, b / 255)
        found = next((k for k, c in enumerate(classes) if class_contains(c, h * 360, s, v)), -1)
        assert found == block._class((r << 16) | (g << 8) | b), (r, g, b)


def test_a_run_keeps_which_backend_columns_count_trapped_steps(exp1_run):
    columns = json.loads((exp1_run / "run.json").read_text())["metrics"]["columns"]
    trapped = sorted(name for name, c in columns.items() if c.get("trapped"))
    assert trapped == ["spin_steps", "stuck_steps"]  # what a sweep's member table reports


def test_a_map_legend_has_one_swatch_per_colour_drawn_walls_included():
    from appraisal_flow.core.files import resolve
    from appraisal_flow.reports.maps import legend_entries
    from appraisal_flow.sim.maps import world_map
    from appraisal_flow.sim.world import load_world

    for name in ("arena", "city", "town"):
        world = world_map(load_world(resolve(name, "world")))
        entries = legend_entries(world)
        drawn = {tuple(s["color"]) for s in world["shapes"]}
        assert sorted(tuple(s["color"]) for _, s in entries) == sorted(drawn), name
        assert len({label for label, _ in entries}) == len(entries), name
    arena = [label for label, _ in legend_entries(world_map(load_world(resolve("arena", "world"))))]
    assert {"outer wall", "inner wall"} <= set(arena)  # the brown walls too


def test_every_event_of_a_plot_has_its_own_colour_and_contact_is_red_everywhere():
    from appraisal_flow.reports.palette import event_style

    spec = assemble("exp2").spec
    events = [{"of": e["of"]} if isinstance(e, dict) else {"of": e} for e in
              spec.metrics["plots"]["inner"]["events"]]  # fmt: skip
    colours = [event_style(e, events)[1] for e in events]
    assert len(set(colours)) == len(colours)
    contact = {"of": "supervisor.contact_onset"}
    assert event_style(contact, events) == event_style(contact, [contact])


def test_a_band_of_counts_never_goes_below_zero(tmp_path):
    from matplotlib.image import imread

    from appraisal_flow.reports.bands import band_edges, band_table, floor_of, save_band_plots

    windows = pd.DataFrame(
        {
            "variant": ["a"] * 6 + ["b"] * 6,
            "member": [0, 0, 0, 1, 1, 1] * 2,
            "window": [0, 1, 2] * 4,
            "step_start": [0, 10, 20] * 4,
            "step_end": [10, 20, 30] * 4,
            "hits": [0, 0, 9, 0, 1, 0, 3, 3, 3, 3, 3, 3],
        }
    )
    table = band_table(windows, "hits")
    low, _ = band_edges(table, "sd", floor_of(windows, "hits"))
    assert (table["mean"] - table["std"] < 0).any() and (low >= 0).all()
    (path,) = save_band_plots(windows, ["hits"], tmp_path)
    assert imread(path).shape[1] > 700  # the legend beside the axes, inside the picture


# a count (onsets) that stays at zero, and a level (mean) that stays at zero, in 3 windows
FLAT = pd.DataFrame(
    {
        "window": [0, 1, 2],
        "step_start": [0, 10, 20],
        "step_end": [10, 20, 30],
        "steps": [10, 10, 10],
        "hits": [0, 0, 0],
        "level": [0.0, 0.0, 0.0],
    }
)
FLAT_INFO = {
    "window": 10,
    "columns": {"hits": {"of": "a.out", "agg": "onsets"}, "level": {"of": "a.out", "agg": "mean"}},
    "summary": ["hits", "level"],
}


def bokeh_named(page: Path) -> dict[str, dict]:
    """The attributes of each named model of a Bokeh page, as its document holds them, a
    figure's ``y_range`` resolved to its range's attributes (``start`` when one is set)."""
    import re

    (text,) = re.findall(
        r'<script type="application/json" id="[^"]+">\s*(.*?)\s*</script>',
        page.read_text(encoding="utf-8"),
        re.S,
    )
    models = {}

    def walk(node):
        if isinstance(node, dict):
            if node.get("type") == "object" and "id" in node:
                models[node["id"]] = node
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(json.loads(text))
    named = {}
    for model in list(models.values()):
        attributes = dict(model.get("attributes", {}))
        if "y_range" in attributes:
            y = attributes["y_range"]
            attributes["y_range"] = models.get(y.get("id"), y).get("attributes", {})
        if "name" in attributes:
            named[attributes["name"]] = attributes
    return named


def test_a_count_axis_starts_at_zero_and_other_axes_do_not():
    from appraisal_flow.reports.plots import window_figure

    counts = window_figure(FLAT, FLAT_INFO, {"columns": ["hits"]}, "hits", 0.032)
    assert counts.axes[0].get_ylim() == (0, 1)  # not -0.05 to 0.05
    level = window_figure(FLAT, FLAT_INFO, {"columns": ["level"]}, "level", 0.032)
    assert level.axes[0].get_ylim()[0] < 0  # not a count: padded both ways


def test_a_count_band_axis_starts_at_zero_and_other_axes_do_not():
    from appraisal_flow.reports.bands import band_figure

    windows = pd.concat([FLAT.assign(variant="a", member=m) for m in (0, 1)])
    assert band_figure(windows, "hits", info=FLAT_INFO).axes[0].get_ylim() == (0, 1)
    assert band_figure(windows, "level", info=FLAT_INFO).axes[0].get_ylim()[0] < 0


def test_the_explorer_starts_count_axes_at_zero(exp1_run, tmp_path):
    from appraisal_flow.reports.sweep_page import write_sweep_page

    named = bokeh_named(exp1_run / "report.html")
    assert named["curve_hits"]["y_range"].get("start") == 0  # hit onsets, hits per side
    assert "start" not in named["curve_behaviour"]["y_range"]  # shares of steps
    windows = pd.concat([FLAT.assign(variant="a", member=f"m{m}") for m in (0, 1)])
    summary = pd.DataFrame(
        {"member": ["m0", "m1"], "variant": "a", "seed": [0, 1], "status": "completed"}
    ).assign(steps_done=30)
    page = write_sweep_page(tmp_path, summary, windows, {"metrics": FLAT_INFO})
    named = bokeh_named(page)
    assert named["band_hits"]["y_range"].get("start") == 0
    assert "start" not in named["band_level"]["y_range"]


def long_windows(steps: int = 1_000_000, windows: int = 10) -> pd.DataFrame:
    """``windows`` windows over ``steps`` steps of FLAT_INFO's columns, two members."""
    size = steps // windows
    table = pd.DataFrame(
        {
            "window": range(windows),
            "step_start": range(0, steps, size),
            "step_end": range(size, steps + size, size),
            "steps": size,
            "hits": 3,
            "level": 0.5,
        }
    )
    return pd.concat([table.assign(variant="a", member=f"m{m}") for m in (0, 1)])


def test_png_step_axes_write_steps_out_never_an_offset_or_a_power():
    from appraisal_flow.reports.bands import band_figure
    from appraisal_flow.reports.plots import window_figure

    windows = long_windows()
    info = {**FLAT_INFO, "window": 100_000}
    for fig in (
        window_figure(windows[windows["member"] == "m0"], info, {"columns": ["hits"]}, "h", 0.032),
        band_figure(windows, "hits", info=info),
    ):
        fig.canvas.draw()
        axis = fig.axes[0].xaxis
        labels = [t.get_text() for t in axis.get_ticklabels()]
        assert "1,000,000" in labels and "200,000" in labels, labels
        assert axis.get_offset_text().get_text() == ""  # no "1e6" at the end


def test_every_step_axis_of_the_explorer_writes_steps_out(exp1_run):
    from appraisal_flow.reports.explorer_figures import STEP_TICKS

    named = bokeh_named(exp1_run / "report.html")
    figures = [n for n, a in named.items() if "below" in a and n.startswith(("curve_", "trace_"))]
    assert any(n.startswith("curve_") for n in figures)
    assert any(n.startswith("trace_") for n in figures)
    for name in figures:
        (axis,) = named[name]["below"]
        formatter = axis["attributes"]["formatter"]
        assert formatter["name"] == "NumeralTickFormatter", name
        assert formatter["attributes"]["format"] == STEP_TICKS, name


def test_coded_series_carry_the_names_of_their_values(exp1_run):
    labels = json.loads((exp1_run / "run.json").read_text())["labels"]
    assert labels["selector.source"]["labels"] == ["reflex", "learned", "forward"]
    assert labels["hits.side"] == {"low": -1, "labels": ["right", "front", "left"]}


def test_the_explorer_picture_of_the_docs_names_no_absolute_path(tmp_path):
    import importlib.util

    found = importlib.util.spec_from_file_location("pic", ROOT / "docs" / "explorer_picture.py")
    script = importlib.util.module_from_spec(found)
    found.loader.exec_module(script)
    out = script.make_run(tmp_path, steps=300)
    header = bokeh_named(out / "report.html")["header"]["text"]
    assert "(graphs/exp2_schemes.yaml, hash" in header
    assert str(ROOT) not in header and str(tmp_path) not in header
