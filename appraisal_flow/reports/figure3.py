"""Figure 3's claims, measured per member of an exp1 sweep.

The paper's Figure 3 says three things of the first model's hits: (a) obstacles at the
sides are learned before front and corner ones, (b) the curve falls in three plateaux,
(c) then slowly approaches zero (and never reaches it). Each is measured here per member,
by a method stated in the sweep file's ``claims`` section (checked where the sweep file is
read: an unknown method or key is an error at its line):

    claims:
      changepoint: piecewise-constant   # the only method: least squares, a penalty per change
      penalty: 3.0

Beside them, two measures of the paper's failures: the step from which the robot is
pinned for good (every later window fully stuck, with no hit) and the share of steps it
moves along a wall on one side (the non-uniform signal's "follows the walls").
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from appraisal_flow.core.environment import Truth, left_out_note, not_offered
from appraisal_flow.reports.parts import write_part

CHANGEPOINT_METHODS = ("piecewise-constant",)


class Claims(BaseModel):
    """A sweep file's ``claims`` section: how Figure 3's claims are measured."""

    model_config = ConfigDict(extra="forbid")

    changepoint: Literal["piecewise-constant"] = Field(
        "piecewise-constant",
        description="how plateaux are found in the hits per window: a least-squares fit of "
        "constant segments on the counts' square-root scale, each change costing penalty * "
        "noise variance * log(windows)",
    )
    penalty: float = Field(3.0, gt=0, le=1000, description="the cost of one more plateau")
    min_windows: int = Field(3, ge=1, le=1000, description="the shortest plateau, in windows")
    tail: float = Field(
        0.3, gt=0, lt=1, description="the share of the run, at its end, whose slope is the tail's"
    )
    near_zero: float = Field(
        0.1, ge=0, le=1, description="last block's share of the first that is near zero"
    )
    wall_mm: float = Field(
        30.0, gt=0, le=500, description="a wall this near the body's edge is followed"
    )


# -- plateaux: a piecewise-constant fit with a penalty per change -------------------------------


def noise_variance(values) -> float:
    """The noise variance of a series whose level changes now and then: from the median
    absolute deviation of its first differences (a level change moves only one of them)."""
    import numpy as np

    diffs = np.diff(np.asarray(values, dtype=float))
    if len(diffs) == 0:
        return 0.0
    mad = np.median(np.abs(diffs - np.median(diffs)))
    return float((1.4826 * mad) ** 2 / 2)


def plateaux(values, penalty: float, min_windows: int = 1) -> list[tuple[int, int, float]]:
    """The constant segments ``(start, stop, level)`` of counts ``values`` (hits per
    window): the fit by least squares on the counts' square-root scale (Anscombe's
    2 sqrt(x + 3/8), where a count's noise is about the same at 80 as at 20), each segment
    after the first costing ``penalty * noise variance * log(n)`` (a BIC-like cost, so
    more noise needs larger steps; the variance at least 1, a Poisson count's on that
    scale), each at least ``min_windows`` long; levels are the
    segments' means of ``values``. Optimal partitioning: exact, O(n^2), for the hundred
    windows of a run."""
    import numpy as np

    counts = np.asarray(values, dtype=float)
    x = 2 * np.sqrt(np.maximum(counts, 0) + 3 / 8)
    n = len(x)
    if n == 0:
        return []
    least = max(1, min(min_windows, n))
    # the noise's variance, at least a Poisson count's on this scale (1): a run pinned for
    # long, its windows all 0, would otherwise make every small change look real
    beta = penalty * max(noise_variance(x), 1.0) * np.log(max(n, 2))
    sums = np.concatenate([[0.0], np.cumsum(x)])
    squares = np.concatenate([[0.0], np.cumsum(x * x)])

    def cost(i: int, j: int) -> float:  # squared deviations of x[i:j] from its mean
        total = sums[j] - sums[i]
        return float(squares[j] - squares[i] - total * total / (j - i))

    best = [0.0] + [np.inf] * n  # best[j]: the cheapest fit of x[:j]
    cut = [0] * (n + 1)
    for j in range(least, n + 1):
        for i in [0, *range(least, j - least + 1)]:
            if best[i] == np.inf:
                continue
            value = best[i] + cost(i, j) + (beta if i else 0.0)
            if value < best[j] - 1e-9:
                best[j], cut[j] = value, i
    bounds, j = [], n
    while j > 0:
        bounds.append((cut[j], j))
        j = cut[j]
    return [(i, j, float(counts[i:j].mean())) for i, j in reversed(bounds)]


# -- the other claims, per member -----------------------------------------------------------


def halved_at(rate, ends, lead: int = 5) -> int | None:
    """The first window end at which the mean over the last ``lead`` windows of ``rate`` is
    at most half its mean over the first ``lead``; None when it never is (or there is
    nothing to halve)."""
    import numpy as np

    rate = np.asarray(rate, dtype=float)
    if len(rate) <= lead or rate[:lead].mean() <= 0:
        return None
    rolling = np.convolve(rate, np.ones(lead) / lead, mode="valid")  # rolling[k]: up to k+lead
    below = np.nonzero(rolling[1:] <= rate[:lead].mean() / 2)[0]
    return int(ends[below[0] + lead]) if len(below) else None


def tail_slope(values, share: float) -> tuple[float, float]:
    """The least-squares slope of the last ``share`` of ``values`` (per window) and its
    standard error."""
    import numpy as np

    y = np.asarray(values, dtype=float)
    y = y[len(y) - max(3, round(share * len(y))) :]
    t = np.arange(len(y), dtype=float)
    if len(y) < 3:
        return 0.0, 0.0
    slope, intercept = np.polyfit(t, y, 1)
    residual = y - (slope * t + intercept)
    se = np.sqrt(residual @ residual / (len(y) - 2) / ((t - t.mean()) @ (t - t.mean())))
    return float(slope), float(se)


def pinned(windows) -> tuple[int | None, int]:
    """When the robot is pinned for good: the first step after which every window is
    fully stuck (each of its steps) with no hit onset, or None; and how many windows in
    all were so pinned. ``windows``: a member's metrics rows, in order."""
    import numpy as np

    steps = (windows["step_end"] - windows["step_start"]).to_numpy()
    stuck = (windows["stuck_steps"].to_numpy() >= steps) & (windows["hit_onsets"].to_numpy() == 0)
    if not len(stuck) or not stuck[-1]:
        return None, int(stuck.sum())
    k = len(stuck) - 1
    while k > 0 and stuck[k - 1]:
        k -= 1
    return int(windows["step_start"].to_numpy()[k]), int(np.count_nonzero(stuck))


def learned_by_side(trace: dict, increment: float, threshold: float, ceiling: float, motors: int):
    """Replay the association matrix from a run's trace (the previous step's sensor
    configuration, the reflex's motor configuration, the hit steps) and give, for each hit
    side (1 left, 0 front, -1 right), the steps at which a row became learned (its
    strongest weight passed ``threshold``), each row counted for the side of the hit that
    made it pass. None when the replay does not give the trace's own ``matrix.learned``
    at every hit step (another matrix than the plain integer one: graded, categories)."""
    import numpy as np

    config = np.asarray(trace["quantizer.config"])
    motor = np.asarray(trace["reflex.config"])
    side = np.asarray(trace["hits.side"])
    hits = np.flatnonzero(np.asarray(trace["hits.hit"]))
    previous = np.concatenate([[0], config[:-1]])  # the matrix reads it with a delay of 1
    weights: dict[int, np.ndarray] = {}
    crossed: list[tuple[int, int]] = []
    counts = np.zeros(len(hits), dtype=np.int64)
    for k, t in enumerate(hits):
        row = weights.setdefault(int(previous[t]), np.zeros(motors))
        before = row.max()
        row[motor[t]] = min(row[motor[t]] + round(increment), ceiling)
        if before <= threshold < row.max():
            crossed.append((int(t), int(side[t])))
        counts[k] = len(crossed)
    if not np.array_equal(counts, np.asarray(trace["matrix.learned"])[hits]):
        return None
    return {s: np.array([t for t, hit_side in crossed if hit_side == s]) for s in (1, 0, -1)}


def wall_following(pose: dict, shapes: list[dict], radius: float, wall: float):
    """The shares of steps the robot moves along a solid on its left and on its right: the
    nearest point of any solid within ``wall`` of the body's edge (``radius`` from its
    centre, m), seen 60 to 120 degrees off its heading to one side, on a step it drove at
    least 0.5 mm and did not spin. ``pose``: the trace's supervisor.x, .y, .theta,
    .distance, .spinning arrays; ``shapes``: a run's map.json shapes."""
    import numpy as np

    x, y = np.asarray(pose[Truth.X.column]), np.asarray(pose[Truth.Y.column])
    theta = np.asarray(pose[Truth.THETA.column])
    n = len(x)
    if not n:
        return 0.0, 0.0
    near = np.full(n, np.inf)
    nx, ny = np.zeros(n), np.zeros(n)
    for shape in (s for s in shapes if s.get("solid")):
        cx, cy = shape["center"]
        dx, dy = x - cx, y - cy
        if shape.get("radius") is not None:  # a cylinder: along the ray from its axis
            d = np.maximum(np.hypot(dx, dy), 1e-12)
            qx, qy = cx + dx / d * shape["radius"], cy + dy / d * shape["radius"]
        else:  # a box: clamp into its rectangle, in its own frame
            yaw = np.radians(shape.get("yaw_deg") or 0.0)
            c, s = np.cos(yaw), np.sin(yaw)
            u, v = c * dx + s * dy, -s * dx + c * dy
            u = np.clip(u, -shape["size"][0] / 2, shape["size"][0] / 2)
            v = np.clip(v, -shape["size"][1] / 2, shape["size"][1] / 2)
            qx, qy = cx + c * u - s * v, cy + s * u + c * v
        d = np.hypot(qx - x, qy - y)
        closer = d < near
        near[closer], nx[closer], ny[closer] = d[closer], qx[closer], qy[closer]
    bearing = np.degrees(np.angle(np.exp(1j * (np.arctan2(ny - y, nx - x) - theta))))
    moving = (np.asarray(pose[Truth.DISTANCE.column]) >= 0.0005) & ~np.asarray(
        pose[Truth.SPINNING.column], dtype=bool
    )
    along = moving & (near - radius <= wall)
    left = along & (bearing >= 60) & (bearing <= 120)
    right = along & (bearing <= -60) & (bearing >= -120)
    return float(left.mean()), float(right.mean())


# -- a member, a sweep, a page ----------------------------------------------------------------

REPLAYED = ["quantizer.config", "reflex.config", "hits.hit", "hits.side", "matrix.learned"]
# what wall following is measured from
POSE = [t.column for t in (Truth.X, Truth.Y, Truth.THETA, Truth.DISTANCE, Truth.SPINNING)]
KHEPERA_RADIUS = 0.0275  # m: the robot of a run whose map.json does not give its radius


def _matrix(run) -> dict | None:
    """The association matrix's params in a run's graph.yaml, when the replay can follow it
    (an integer matrix whose increment is not scaled by an ``amount``); else None."""
    from appraisal_flow import rundir
    from appraisal_flow.core.yamlio import parse_yaml

    path = run / rundir.GRAPH
    data = parse_yaml(rundir.read_text(path), str(path)) if rundir.has(path) else {}
    block = ((data or {}).get("blocks") or {}).get("matrix") or {}
    params = {"dtype": "uint16", "increment": 1.0, "threshold": 50.0, "motor_configs": 25}
    params.update(block.get("params") or {})
    wired = [
        str(c.get("to", "")) if isinstance(c, dict) else str(c)
        for c in data.get("connections") or []
    ]
    if block.get("type") != "association_matrix" or not params["dtype"].startswith("uint"):
        return None
    if any(c.replace(" ", "").endswith("->matrix.amount") or c == "matrix.amount" for c in wired):
        return None
    import numpy as np

    top = float(np.iinfo(params["dtype"]).max)
    params["ceiling"] = min(float(params.get("saturate") or top), top)
    return params


def _pinned_where(run, trace) -> str:
    """Where a pinned robot ends: what it touches, its position and heading."""
    import numpy as np

    from appraisal_flow import rundir

    last = trace.rows() - 1
    truths = (Truth.X, Truth.Y, Truth.THETA, Truth.CONTACT_ELEMENT)
    missing = not_offered(truths, trace.columns())
    if missing:
        return f"({left_out_note(missing, 'where it ends')})"
    pose = trace.read([t.column for t in truths], last, last + 1)
    x, y, theta, element = (pose[t.column][0] for t in truths)
    heading, element = float(np.degrees(theta)), int(element)
    labels = rundir.read_run(run).labels.get(Truth.CONTACT_ELEMENT.column)
    touching = ""
    if labels is not None and 0 <= element - labels.low < len(labels.labels):
        touching = labels.labels[element - labels.low] + " "
    return f"{touching}({x:.2f}, {y:.2f}), {heading:.0f} deg"


def member_claims(run, claims: Claims) -> dict:
    """Figure 3's claims and the failure measures for one completed run directory."""
    import math

    import numpy as np

    from appraisal_flow import rundir

    metrics = rundir.read_metrics(run)
    hits = metrics["hit_onsets"].to_numpy(dtype=float)
    ends = metrics["step_end"].to_numpy()
    block = max(1, len(hits) // 10)
    first, last = hits[:block].mean(), hits[-block:].mean()
    side = (metrics["hits_left"] + metrics["hits_right"]).to_numpy(dtype=float)
    side_halved = halved_at(side, ends)
    front_halved = halved_at(metrics["hits_front"].to_numpy(dtype=float), ends)
    segments = plateaux(hits, claims.penalty, claims.min_windows)
    slope, se = tail_slope(hits, claims.tail)
    per_100k = 100_000 / max(1, int(ends[0] - metrics["step_start"].iloc[0]))
    pinned_from, pinned_windows = pinned(metrics)
    trace = rundir.Trace(run)
    columns = trace.columns()
    learned = None
    matrix = _matrix(run)
    if matrix is not None and all(c in columns for c in REPLAYED):
        learned = learned_by_side(
            trace.read(REPLAYED),
            matrix["increment"],
            matrix["threshold"],
            matrix["ceiling"],
            int(matrix["motor_configs"]),
        )
    halves = {}
    if learned is not None:
        for name, times in (
            ("side", np.sort(np.concatenate([learned[1], learned[-1]]))),
            ("front", learned[0]),
        ):
            halves[name] = int(times[math.ceil(len(times) / 2) - 1]) if len(times) else None
    walls = (None, None)
    if all(c in columns for c in POSE):
        world = rundir.read_json(run / rundir.MAP)
        radius = world.get("robot_radius", KHEPERA_RADIUS)  # a run before maps kept it
        shapes = world.get("shapes") or []
        walls = wall_following(trace.read(POSE), shapes, radius, claims.wall_mm / 1000)
    learned_at = {"side": None, "front": None}  # rows learned by each window's end
    if learned is not None:
        both = np.sort(np.concatenate([learned[1], learned[-1]]))
        learned_at = {
            "side": np.searchsorted(both, ends, side="left"),
            "front": np.searchsorted(np.sort(learned[0]), ends, side="left"),
        }
    where = _pinned_where(run, trace) if pinned_from is not None else None
    falling = slope + 2 * se < 0
    near_zero = 0 < last <= claims.near_zero * first
    return {
        "first": first,
        "last": last,
        "side_halved": side_halved,
        "front_halved": front_halved,
        "side_learned": halves.get("side"),
        "front_learned": halves.get("front"),
        "learned_side": None if learned is None else len(learned[1]) + len(learned[-1]),
        "learned_front": None if learned is None else len(learned[0]),
        "side_first": side_halved is not None
        and (front_halved is None or side_halved < front_halved),
        "plateaux": len(segments),
        "three_plateaux": len(segments) == 3
        and segments[0][2] > segments[1][2] > segments[2][2]
        and pinned_from is None,
        "tail_slope": slope * per_100k,
        "falling": bool(falling),
        "near_zero": bool(near_zero),
        "slowly_to_zero": bool(falling and near_zero),
        "pinned_from": pinned_from,
        "pinned_windows": pinned_windows,
        "pinned_at": where,
        "wall_left": walls[0],
        "wall_right": walls[1],
        "series": {
            "ends": ends,
            "side": side,
            "front": metrics["hits_front"].to_numpy(float),
            "learned_side": learned_at["side"],
            "learned_front": learned_at["front"],
        },
    }


def sweep_claims(out) -> Claims | None:
    """The claims section sweep.json keeps (from the sweep file), checked; None without."""
    from appraisal_flow import rundir
    from appraisal_flow.core.yamlio import model_of

    path = Path(out) / rundir.SWEEP_JSON
    data = rundir.read_json(path).get("claims")
    if data is None:
        return None
    return model_of(Claims, data, str(path), "claims")


def claims_rows(out, claims: Claims) -> list[dict]:
    """One row per completed member: its id, variant, seed and ``member_claims``."""
    from appraisal_flow import rundir

    rows = []
    for member in rundir.sweep_members(out):
        run = rundir.member_run(out, member.id)
        info = rundir.maybe_run(run)
        if info is None or info.status != "completed":
            continue
        rows.append(
            {
                "member": member.id,
                "variant": member.variant,
                "seed": member.seed,
                **member_claims(run, claims),
            }
        )
    return rows


def _step(value) -> str:
    return "-" if value is None else f"{value / 1000:,.0f}k"


def _yes(value: bool) -> str:
    return "yes" if value else "no"


def _share(value) -> str:
    return "" if value is None else f"{value:.2f}"


def claims_markdown(name: str, page_name: str, rows: list[dict], claims: Claims) -> str:
    """The claims part of a reproduction page: a table per member, then per variant."""
    import numpy as np

    lines = [
        f"<!-- claims {name}: made by `appraisal-flow sweep-report {name} --markdown "
        f"{page_name}`; edit the text around it, not this part -->",
        "",
        f"Figure 3's claims per member of `{name}` (reports/figure3.py). Hits: hit onsets "
        "per window, mean over the first and the last tenth of the run. (a) side before "
        "front: the side hits (left and right) fall to half their rate over the first 5 "
        "windows (a rolling mean of 5 windows) before the front hits do; beside it, the "
        "step by which half of the rows learned by the end for each side were learned "
        "(replayed from the trace, each row counted for the side of the hit that made it "
        "pass the threshold). (b) plateaux: constant segments of the hits per window, "
        f"fitted by least squares on the counts' square-root scale ({claims.changepoint}, "
        "each change costing "
        f"{claims.penalty:g} x the noise variance x log(windows), at least "
        f"{claims.min_windows} windows each); the claim holds for three, each lower than the "
        "one before, the robot not pinned for good. (c) slowly to zero: over the last "
        f"{claims.tail:.0%} of the run the hits still fall (slope and two standard errors "
        f"below 0; hits per window per 100,000 steps) and the last tenth holds at most "
        f"{claims.near_zero:.0%} of the first's hits, but not none. Pinned for good: from "
        "the first of the windows, to the end, with every step stuck and no hit (at: what "
        "it touches at the end, where, heading). Along a "
        f"wall: the share of steps moving with a solid within {claims.wall_mm:g} mm of the "
        "body's edge, 60-120 degrees to its left / right.",
        "",
        "| member | hits first | last | (a) side halved by | front halved by | side rows "
        "half learned by | front | (a) | (b) plateaux | (b) | (c) tail slope | (c) | "
        "pinned for good from | windows pinned | pinned at | along a wall left / right |",
        "|---" * 16 + "|",
    ]
    for r in rows:
        learned = [_step(r["side_learned"]), _step(r["front_learned"])]
        if r["learned_side"] is None:
            learned = ["", ""]
        walls = "" if r["wall_left"] is None else f"{r['wall_left']:.2f} / {r['wall_right']:.2f}"
        cells = [
            r["member"],
            f"{r['first']:.1f}",
            f"{r['last']:.1f}",
            _step(r["side_halved"]),
            _step(r["front_halved"]),
            *learned,
            _yes(r["side_first"]),
            str(r["plateaux"]),
            _yes(r["three_plateaux"]),
            f"{r['tail_slope']:+.2f}",
            _yes(r["slowly_to_zero"]),
            _step(r["pinned_from"]),
            str(r["pinned_windows"]),
            r["pinned_at"] or "",
            walls,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "Per variant, members for which each claim holds:",
        "",
        "| variant | members | hits last / first (median) | (a) side before front | "
        "(b) three plateaux | plateaux (median, range) | (c) slowly to zero | "
        "pinned for good | along a wall left / right (median) |",
        "|---" * 9 + "|",
    ]
    for variant in dict.fromkeys(r["variant"] for r in rows):
        mine = [r for r in rows if r["variant"] == variant]
        n = len(mine)
        ratio = np.median([r["last"] / r["first"] if r["first"] else np.nan for r in mine])
        counts = [r["plateaux"] for r in mine]
        walls = [r for r in mine if r["wall_left"] is not None]
        wall = (
            f"{np.median([r['wall_left'] for r in walls]):.2f} / "
            f"{np.median([r['wall_right'] for r in walls]):.2f}"
            if walls
            else ""
        )
        cells = [
            variant,
            str(n),
            f"{ratio:.2f}",
            f"{sum(r['side_first'] for r in mine)} of {n}",
            f"{sum(r['three_plateaux'] for r in mine)} of {n}",
            f"{np.median(counts):g} ({min(counts)}-{max(counts)})",
            f"{sum(r['slowly_to_zero'] for r in mine)} of {n}",
            f"{sum(r['pinned_from'] is not None for r in mine)} of {n}",
            wall,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append(f"<!-- /claims {name} -->")
    return "\n".join(lines)


def save_sides(rows: list[dict], path: Path) -> bool:
    """Claim (a)'s picture, for the first variant's members: side (left and right) and
    front hit onsets per window, mean over the members, and the rows learned by each side
    (replayed) by each window's end. False when there is nothing to draw."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.ticker import MaxNLocator

    from appraisal_flow.reports.plots import floor_at_zero, save_figure, step_ticks

    if not rows:
        return False
    mine = [r for r in rows if r["variant"] == rows[0]["variant"]]
    n = min(len(r["series"]["ends"]) for r in mine)
    ends = mine[0]["series"]["ends"][:n]
    fig, (hits, learned) = plt.subplots(1, 2, figsize=(10, 3.6))
    for key, label in (("side", "side (left + right)"), ("front", "front")):
        hits.plot(ends, np.mean([r["series"][key][:n] for r in mine], axis=0), label=label)
        replayed = [r["series"][f"learned_{key}"] for r in mine]
        if all(x is not None for x in replayed):
            learned.plot(ends, np.mean([x[:n] for x in replayed], axis=0), label=label)
    hits.set(title="Hit onsets per window, by side", xlabel="step", ylabel="hit onsets")
    learned.set(
        title="Rows learned, by the side that taught them", xlabel="step", ylabel="learned rows"
    )
    for ax in (hits, learned):
        ax.xaxis.set_major_locator(MaxNLocator(5))
        step_ticks(ax.xaxis)
        floor_at_zero(ax)
        ax.legend(title=f"mean of {len(mine)} ({mine[0]['variant']})", fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return True


def write_claims(out, page, claims: Claims) -> str:
    """Write the claims part of sweep ``out`` into ``page``: after the sweep's own
    sweep-report part, or in place of the claims part already there."""
    out, page = Path(out), Path(page)
    rows = claims_rows(out, claims)
    part = claims_markdown(out.name, page.name, rows, claims)
    image = page.parent / "img" / f"{out.name}_sides.png"
    if save_sides(rows, image):
        figure = f"![side and front hits and learned rows per window](img/{image.name})"
        head, tail = part.split("\n\n", 1)
        part = f"{head}\n\n{figure}\n\n{tail}"
    begin, end = f"<!-- claims {out.name}:", f"<!-- /claims {out.name} -->"
    write_part(page, begin, end, part, after=f"<!-- /sweep-report {out.name} -->")
    return part
