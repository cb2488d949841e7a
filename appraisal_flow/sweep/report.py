"""A sweep's tables and plots, made from its run directories alone (``sweep-report DIR``).

sweep.json       the sweep definition and its members
runs/<member>/   each member's ordinary run directory, plus member.json (id, overrides, seed)
summary.csv      one row per member: overrides, seed, status, wall time, steps/s, error,
                 and the last window of every metric as ``final_<metric>``
windows.parquet  every member's metrics.csv windows in one long table, with member,
                 variant, overrides, seed and status columns
plots/*.png      per metric: mean and band over seeds, per variant, over windows
report.html      the same as an offline page, with a link to each member's report.html

``--markdown PAGE`` also writes the sweep's tables and figure into PAGE (a reproduction
page), stamped with the code they came from (see ``write_markdown``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from appraisal_flow import rundir
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.reports.bands import save_band_plots
from appraisal_flow.reports.metrics import EXTENSIVE, WINDOW_COLUMNS
from appraisal_flow.reports.parts import write_part


def sweep_members(out: Path) -> list[dict[str, Any]]:
    """The members, from ``sweep.json`` or else from every ``runs/*/member.json``, checked
    (``rundir.sweep_members``), as plain data."""
    return [member.model_dump() for member in rundir.sweep_members(out)]


def member_info(out: Path, member: dict[str, Any]) -> dict[str, Any]:
    """A member's run.json as plain data (nothing set left out); {} for one not started."""
    info = rundir.maybe_run(rundir.member_run(out, member["id"]))
    return info.model_dump(exclude_none=True) if info is not None else {}


def write_report(out: Path, band: str = "sd") -> pd.DataFrame:
    """Write summary.csv, windows.parquet and plots/; returns the summary."""
    members = sweep_members(out)
    keys = list(dict.fromkeys(k for m in members for k in m["overrides"]))
    rows, tables, first = [], [], {}
    for member in members:
        run = rundir.member_run(out, member["id"])
        info = member_info(out, member)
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
        metrics = rundir.read_metrics(run) if rundir.has(run) else pd.DataFrame()
        if len(metrics):
            last = metrics.iloc[-1]
            row.update({f"final_{c}": last[c] for c in metrics if c not in WINDOW_COLUMNS})
            tables.append(
                pd.concat(
                    [pd.DataFrame([{**ids, "status": row["status"]}] * len(metrics)), metrics],
                    axis=1,
                )
            )
        if not first and info.get("status") == "completed":
            first = info
        rows.append(row)

    summary = pd.DataFrame(rows)
    rundir.write_csv(out / rundir.SUMMARY, summary)
    id_columns = ["member", "variant", *keys, "seed", "status"]
    windows = (
        pd.concat(tables, ignore_index=True)
        if tables
        else pd.DataFrame(columns=[*id_columns, *WINDOW_COLUMNS])
    )
    for key in keys:
        windows[key] = _one_type(windows[key])
    rundir.write_parquet(out / rundir.WINDOWS, windows)
    names = [c for c in windows if c not in id_columns and c not in WINDOW_COLUMNS]
    completed = windows[windows["status"] == "completed"]
    if len(completed):  # windows as counted, as in a run's plots and metrics.csv
        rundir.write_pictures(
            out,
            lambda drawing: save_band_plots(
                completed, names, drawing, band=band, info=first.get("metrics")
            ),
        )
    from appraisal_flow.reports.sweep_page import write_sweep_page

    write_sweep_page(out, summary, completed, first or member_info(out, members[0]), band)
    return summary


def describe(summary: pd.DataFrame, out: Path) -> str:
    """A few lines for the terminal: counts by status, failures with their errors."""
    counts = summary["status"].value_counts()
    lines = [f"{len(summary)} members: " + ", ".join(f"{n} {s}" for s, n in counts.items())]
    for _, row in summary[summary["status"] == "failed"].iterrows():
        lines.append(f"  failed {row['member']}: {row['error']}")
    lines.append(
        f"-> {out / 'summary.csv'}, {out / 'windows.parquet'}, {out / 'plots'}, "
        f"{out / 'report.html'}"
    )
    return "\n".join(lines)


def _cell(value: Any) -> Any:
    """An override as one table cell: lists and mappings as JSON text."""
    return json.dumps(value) if isinstance(value, (list, dict)) else value


def _one_type(column: pd.Series) -> pd.Series:
    """Parquet needs one type per column: mixed numbers and text become text."""
    kinds = {type(v) for v in column.dropna()}
    if len(kinds) <= 1 or kinds <= {int, float}:
        return column
    return column.map(lambda v: v if v is None else str(v))


# -- a reproduction page's generated part ------------------------------------------------------


def code_faults(out: Path) -> list[tuple[str, str]]:
    """Each started member whose run.json names code a page cannot stand on, as (that
    run.json, why): no commit, uncommitted changes (``+dirty``), or a commit not in the
    history of this checkout's HEAD (``rundir.commit_fault``)."""
    faults = []
    for member in sweep_members(out):
        info = member_info(out, member)
        if not info:
            continue  # never started: nothing of it is on the page
        commit = (info.get("versions") or {}).get("commit")
        if not commit:
            why = "names no commit (made outside a git checkout, or before runs named theirs)"
        elif commit.endswith("+dirty"):
            why = f"ran on commit {commit.removesuffix('+dirty')} with uncommitted changes"
        else:
            fault = rundir.commit_fault(commit)
            why = fault and f"names commit {commit}, which {fault}"
        if why:
            run_json = rundir.member_run(out, member["id"]) / rundir.RUN_JSON
            faults.append((str(run_json), why))
    return faults


def checked_code(out: Path, allow_dirty: bool = False) -> list[tuple[str, str]]:
    """``code_faults``, refused (a ``UserError`` at each member's run.json) unless
    ``allow_dirty``: a page's figures come from clean commits of this repository's history."""
    faults = code_faults(out)
    if faults and not allow_dirty:
        raise UserError(
            [
                Problem(
                    Location(run_json),
                    f"versions.commit: {why}; a page's figures come from a clean commit on "
                    "main (--allow-dirty writes the page anyway, saying so)",
                )
                for run_json, why in faults
            ]
        )
    return faults


def _code_note(faults: list[tuple[str, str]]) -> list[str]:
    """The page's note of the members let through with ``--allow-dirty``, grouped by what
    their run.json says of their code."""
    members: dict[str, list[str]] = {}
    for run_json, why in faults:
        members.setdefault(why, []).append(Path(run_json).parent.name)
    if not members:
        return []
    parts = [f"{len(ids)} member(s) {why} ({', '.join(ids)})" for why, ids in members.items()]
    note = "; ".join(parts)
    return [f"**Not from clean commits on main** (written with `--allow-dirty`): {note}.", ""]


TRAPPED = 0.9  # share of a window's steps in a trapped column that counts as trapped
NEAR = "obstacles_near"  # the simulator's obstacle count, read against the free floor's


def write_markdown(
    out: Path,
    page: Path,
    golden_steps: int = 100_000,
    blocks: int = 10,
    allow_dirty: bool = False,
) -> str:
    """Write the sweep's part of a reproduction page into ``page``, between the markers
    ``<!-- sweep-report NAME -->`` and ``<!-- /sweep-report NAME -->`` (appended when the
    page has none; the page is made when missing). The part: a stamp of the code and
    package versions the members ran with, the band figure of the first summary column, the
    means over ``blocks`` blocks of windows, a table per member (first and last block,
    their ratio, from when it stayed trapped: each ``trapped`` metrics column), and the first
    member's first ``golden_steps`` steps, window by window, which a test runs again.

    Members from code that is not a clean commit of this checkout's history are refused
    before anything is written (``checked_code``); ``allow_dirty`` writes the page with a
    note naming them and their commits."""
    faults = checked_code(out, allow_dirty)
    summary = write_report(out)
    windows = pd.read_parquet(out / "windows.parquet")
    members = sweep_members(out)
    name = out.name
    infos = {m["id"]: member_info(out, m) for m in members}
    done = [m for m in members if infos[m["id"]].get("status") == "completed"]
    if not done:
        raise UserError(Problem(Location(str(out)), "no completed member to report"))
    info = infos[done[0]["id"]]
    metrics = info.get("metrics") or _graph_metrics(rundir.member_run(out, done[0]["id"]))
    columns = _page_columns(windows, metrics)
    first = columns[0]
    drawn = windows[windows["status"] == "completed"]
    first_figure = _band_figure(out, page, first)

    n = int(drawn["window"].max()) + 1
    size = max(1, -(-n // blocks))  # windows per block
    window = int(drawn["step_end"].iloc[0] - drawn["step_start"].iloc[0])
    drawn = drawn.assign(block=drawn["window"] // size)
    variants = list(dict.fromkeys(m["variant"] for m in members))
    if len(variants) > 1:  # variants side by side, over the last quarter of the run
        reference = (rundir.read_sweep(out) or rundir.SweepInfo()).reference
        steps = int(info.get("steps") or drawn["step_end"].max())
        others = [  # the band plots of the other summary columns
            c
            for c in metrics.get("summary") or []
            if c != first and (out / rundir.PLOTS / f"{c}.png").is_file()
        ]
        comparison = [
            f"Over the last quarter of the run (steps {_k(steps - steps // 4)}-{_k(steps)}), "
            f"mean and standard deviation over each variant's completed members"
            + (f", and as a share of `{reference}`'s mean:" if reference else ":"),
            "",
            _variant_table(drawn, variants, columns, steps - steps // 4, reference, metrics),
            "",
            *_near_note(
                drawn[drawn["step_start"] >= steps - steps // 4], "the last quarter", infos, done
            ),
            *_scheme_table(out, done),
            "The other summary columns per window, mean and band over each variant's seeds:",
            "",
            *[line for column in others for line in (_band_figure(out, page, column), "")],
        ]
    else:
        comparison = [
            f"Means over the {len(done)} completed members, per block of {size * window:,} steps:",
            "",
            _block_table(drawn, columns, size * window, metrics),
            "",
            *_near_note(drawn, "the whole run", infos, done),
        ]
    lines = [
        f"<!-- sweep-report {name}: made by `appraisal-flow sweep-report {name} --markdown "
        f"{page.name}`; edit the text around it, not this part -->",
        "",
        _stamp(name, members, infos, done),
        "",
        *_code_note(faults),
        first_figure,
        "",
        *comparison,
        f"Per member ({_words(first)}: mean per window over the first and the last block; "
        f"for good: from the first window after which every window is at least "
        f"{TRAPPED:.0%} such steps):",
        "",
        _member_table(summary, windows, members, first, size, window, _trapped(metrics)),
        "",
        _golden(done[0], infos[done[0]["id"]], windows, columns, golden_steps),
        f"<!-- /sweep-report {name} -->",
    ]
    part = "\n".join(lines)
    begin, end = f"<!-- sweep-report {name}:", f"<!-- /sweep-report {name} -->"  # not exp2_town's
    write_part(page, begin, end, part)
    return part


def _graph_metrics(run: Path) -> dict[str, Any]:
    """The metrics section of a run's graph.yaml (runs from before run.json kept it)."""
    from appraisal_flow.core.yamlio import parse_yaml

    path = run / rundir.GRAPH
    data = parse_yaml(rundir.read_text(path), str(path)) if rundir.has(path) else {}
    metrics = data.get("metrics") if isinstance(data, dict) else None
    return metrics if isinstance(metrics, dict) else {}


def _page_columns(windows: pd.DataFrame, metrics: dict) -> list[str]:
    """The summary columns, those of the graph's first window plot and ``obstacles_near``,
    those present in windows."""
    plots = [
        p for p in (metrics.get("plots") or {}).values() if p.get("kind", "window") == "window"
    ]
    names = list(metrics.get("summary") or [])
    names = names[:1] + (plots[0]["columns"] if plots else []) + names[1:] + [NEAR]
    return [c for c in dict.fromkeys(names) if c in windows]


def _stamp(name: str, members: list, infos: dict, done: list) -> str:
    info = infos[done[0]["id"]]
    commits = sorted(
        {(i.get("versions") or {}).get("commit", "unknown") for i in infos.values() if i}
    )
    versions = ", ".join(
        f"{k} {v}" for k, v in (info.get("versions") or {}).items() if k != "commit"
    )
    seeds = sorted({m["seed"] for m in members})
    dates = sorted(i.get("started", "")[:10] for i in infos.values() if i.get("started"))
    return (
        f"*Generated from the sweep `{name}`: graph `{info.get('graph')}` on "
        f"`{info.get('world')}`, "
        f"{len(members)} members (seeds {seeds[0]}-{seeds[-1]}), {info.get('steps'):,} steps each, "
        f"run {dates[0] if dates else '?'}; code at commit `{', '.join(commits)}`; {versions}.*"
    )


def _block_table(drawn: pd.DataFrame, columns: list[str], span: int, metrics: dict) -> str:
    means = drawn.groupby("block")[columns].mean()
    head = (
        "| steps | "
        + " | ".join(f"{_k(b * span)}-{_k((b + 1) * span)}" for b in means.index)
        + " |"
    )
    rule = "|---" * (len(means.index) + 1) + "|"
    rows = [
        f"| {_words(c)} | " + " | ".join(f"{v:.{_digits(c, metrics)}f}" for v in means[c]) + " |"
        for c in columns
    ]
    return "\n".join([head, rule, *rows])


def _digits(column: str, metrics: dict[str, Any]) -> int:
    """Decimals a table gives a column: two for a mean per step (obstacles near, a share),
    one for the counts and the rest."""
    agg = ((metrics.get("columns") or {}).get(column) or {}).get("agg", "sum")
    return 2 if agg in ("mean", "share") else 1


def _near_note(rows: pd.DataFrame, span: str, infos: dict, done: list[dict]) -> list[str]:
    """What ``obstacles_near`` is, and each variant's mean over ``rows`` (the windows
    ``span`` names) against the same count over the free floor (run.json's
    ``obstacles_uniform``); nothing for runs that did not count obstacles."""
    found = {}
    for member in done if NEAR in rows else []:
        info = infos[member["id"]]
        kept = info.get("metrics") or {}
        if kept.get("obstacles_uniform") is not None:
            found[(info.get("world"), kept.get("obstacle_radius"))] = kept["obstacles_uniform"]
    if not found:
        return []
    radii = sorted({radius for _, radius in found})
    floors = "; ".join(
        f"{uniform:.2f} on `{world}`" + (f" within {radius:g} m" if len(radii) > 1 else "")
        for (world, radius), uniform in found.items()
    )
    text = (
        f"*obstacles near*: how many obstacles (solids, and the forbidden zones) lie within "
        f"{', '.join(f'{r:g}' for r in radii)} m of the robot's centre, the mean over the "
        f"steps; a robot placed uniformly over the free floor (wherever it fits, outside the "
        f"forbidden zones) has {floors}"
    )
    if len(found) == 1:
        [uniform] = found.values()
        means = rows.groupby(["variant", "member"])[NEAR].mean().groupby("variant").mean()
        order = list(dict.fromkeys(m["variant"] for m in done))
        shares = [
            f"`{v}` {means[v]:.2f} ({means[v] / uniform:.0%})"
            for v in order
            if v in means.index and not pd.isna(means[v])
        ]
        if shares and uniform:
            text += f"; over {span}, and as a share of the free floor's: " + ", ".join(shares)
    return [text + ".", ""]


def _band_figure(out: Path, page: Path, column: str) -> str:
    """The sweep's band plot of ``column``, copied beside ``page``: its image line."""
    import shutil

    image = page.parent / "img" / f"{out.name}_{column}.png"
    image.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(out / rundir.PLOTS / f"{column}.png", image)
    return f"![{column} per window, mean and band over seeds](img/{image.name})"


def _variant_table(
    drawn: pd.DataFrame,
    variants: list[str],
    columns: list[str],
    start: int,
    reference: str | None,
    metrics: dict[str, Any],
) -> str:
    """Per variant and column: mean +- sd over members of the column over the windows from
    ``start`` on (summed if it counts, else averaged), and the share of ``reference``'s mean."""
    last = drawn[drawn["step_start"] >= start]
    aggs = metrics.get("columns") or {}  # run.json's: the backend's default columns too
    how = {c: "sum" if aggs.get(c, {}).get("agg", "sum") in EXTENSIVE else "mean" for c in columns}
    per_member = last.groupby(["variant", "member"])[columns].agg(how)
    counts = last.groupby(["variant", "member"]).size()
    head = "| variant | members | " + " | ".join(_words(c) for c in columns) + " |"
    lines = [head, "|---" * (len(columns) + 2) + "|"]
    base = per_member.loc[reference].mean() if reference in per_member.index else None
    for variant in variants:
        if variant not in per_member.index:
            lines.append(f"| {variant} | 0 |" + " |" * len(columns))
            continue
        rows = per_member.loc[variant]
        cells = []
        for c in columns:
            mean, sd = spread(rows[c])
            if pd.isna(mean):  # a column this variant's graph does not have
                cells.append("-")
                continue
            digits = _digits(c, metrics)
            cell = f"{mean:.{digits}f} ± {sd:.{digits}f}"
            if base is not None and variant != reference and base[c] and not pd.isna(base[c]):
                cell += f" ({mean / base[c]:.0%})"
            cells.append(cell)
        lines.append(f"| {variant} | {len(counts.loc[variant])} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def spread(values) -> tuple[float, float]:
    """The mean and standard deviation over members (0 for a single one, NaN for none)."""
    values = pd.Series(values, dtype=float)
    return values.mean(), values.std(ddof=1) if len(values) > 1 else 0.0


def _scheme_table(out: Path, done: list[dict[str, Any]]) -> list[str]:
    """Per variant: the kept schemes at the end of the runs by where the supervisor says
    they were created, and how many the bare floor matches (none when no scheme is kept)."""
    from appraisal_flow.reports.schemes import STREET, scheme_truth

    found: dict[str, list[dict[str, Any]]] = {}
    for member in done:
        found.setdefault(member["variant"], [])
        found[member["variant"]] += scheme_truth(rundir.member_run(out, member["id"]))
    kinds = sorted({t["kind"] for ts in found.values() for t in ts} - {STREET}) + [STREET]
    if not any(found.values()):
        return []
    lines = [
        "Kept schemes at the end of the runs, by where the robot was when each was created "
        "(inside or facing an element of that kind, as the supervisor saw it), and how many "
        "of them the bare floor matches (the floor's colour covers enough of the pattern):",
        "",
        "| variant | kept | " + " | ".join(kinds) + " | floor matches |",
        "|---" * (len(kinds) + 3) + "|",
    ]
    for variant, truths in found.items():
        n = len(truths)
        if not n:
            continue
        share = [sum(t["kind"] == k for t in truths) for k in kinds]
        on_floor = sum(t["on_floor"] for t in truths)
        lines.append(
            f"| {variant} | {n} | "
            + " | ".join(f"{k} ({k / n:.0%})" for k in share)
            + f" | {on_floor} ({on_floor / n:.0%}) |"
        )
    return [*lines, ""]


def _trapped(metrics: dict[str, Any]) -> list[str]:
    """The metrics columns marked ``trapped`` (the backend's stuck and spinning steps)."""
    return [name for name, c in (metrics.get("columns") or {}).items() if c.get("trapped")]


def _member_table(summary, windows, members, first, size, window, trapped) -> str:
    heads = ["member", "seed", "status", "first", "last", "ratio"]
    heads += [f"{_words(c)} for good from" for c in trapped]
    lines = ["| " + " | ".join(heads) + " |", "|---" * len(heads) + "|"]
    for member in members:
        rows = windows[windows["member"] == member["id"]].sort_values("window")
        status = summary.loc[summary["member"] == member["id"], "status"].iloc[0]
        if not len(rows):
            lines.append(
                f"| {member['id']} | {member['seed']} | {status} |" + " |" * (len(heads) - 3)
            )
            continue
        head = rows[first].iloc[:size].mean()
        tail = rows[first].iloc[-size:].mean()
        ratio = f"{tail / head:.2f}" if head else ""
        cells = [
            f"{head:.1f}",
            f"{tail:.1f}",
            ratio,
            *(_for_good(rows, c, window) for c in trapped),
        ]
        lines.append(
            f"| {member['id']} | {member['seed']} | {status} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)


def _for_good(rows: pd.DataFrame, column: str, window: int) -> str:
    """The step from which every window is at least TRAPPED ``column``, or a dash."""
    if column not in rows:
        return ""
    trapped = (rows[column] / window >= TRAPPED).to_numpy()
    if not trapped[-1]:
        return "-"
    k = len(trapped) - 1
    while k > 0 and trapped[k - 1]:
        k -= 1
    return f"{int(rows['step_start'].iloc[k]):,}"


def _golden(member: dict, info: dict, windows: pd.DataFrame, columns: list[str], steps: int) -> str:
    ran = windows[windows["member"] == member["id"]]
    steps = min(steps, int(ran["step_end"].max())) if len(ran) else steps  # not past its run
    rows = ran[ran["step_end"] <= steps]
    keep = [*columns, *[c for c in ("distance_m",) if c in windows and c not in columns]]
    window = int(rows["step_end"].iloc[0] - rows["step_start"].iloc[0]) if len(rows) else steps
    command = {
        "graph": info.get("graph"),
        "world": info.get("world"),
        "seed": member["seed"],
        "steps": steps,
        "set": member["overrides"],
        "window": window,  # the member's: a short run would count in smaller ones
    }
    if member.get("robot_set"):  # the member's own robot file, kept in the sweep
        command["robot_set"] = member["robot_set"]
    sets = "".join(f" --set {k}={json.dumps(v)}" for k, v in member["overrides"].items())
    robot = f" --robot runs/{member['id']}/robot.yaml" if member.get("robot_set") else ""
    lines = [
        f"Numbers to check a reproduction against: member `{member['id']}`'s first "
        f"{steps:,} steps, which `appraisal-flow run {info.get('graph')}{robot} "
        f"--world {info.get('world')} --seed "
        f"{member['seed']} --steps {steps} --window {window}{sets}`"
        + " gives again, window by window (tests/models/test_reproduction.py runs it and "
        "fails when a change of the code changes them):",
        "",
        f"<!-- golden {json.dumps(command)} -->",
        "",
        "| step_start | " + " | ".join(keep) + " |",
        "|---" * (len(keep) + 1) + "|",
    ]
    for _, row in rows.iterrows():
        cells = [_golden_cell(row[c]) for c in keep]
        lines.append(f"| {int(row['step_start'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _golden_cell(value: float) -> str:
    return f"{int(value)}" if float(value).is_integer() else f"{value:.4f}"


def _words(column: str) -> str:
    return column.replace("_", " ")


def _k(step: int) -> str:
    return f"{step // 1000}k" if step < 1_000_000 else f"{step / 1e6:g}M"
