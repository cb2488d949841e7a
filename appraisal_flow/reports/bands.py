"""Band plots for sweeps: per metric, each variant's mean over seeds and its spread, per window.

The band is either mean +- 1 standard deviation over seeds (``sd``) or the range from the
lowest to the highest seed (``minmax``); the legend says which. A band of a metric that
never goes below zero (a count) is clipped at zero: no seed counted less than nothing.
A group with no member that holds the metric is left out, not drawn as "n=0".
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from appraisal_flow.reports.palette import BAND_ALPHA, series_colour  # noqa: E402
from appraisal_flow.reports.plots import (  # noqa: E402
    MARGINS,
    counts_only,
    floor_at_zero,
    step_ticks,
)

BANDS = {"sd": "mean +- 1 sd", "minmax": "min to max"}


def band_table(windows: pd.DataFrame, metric: str, group: str = "variant") -> pd.DataFrame:
    """Per group and window: mean, sd (0 for one seed), min, max, count and step_start."""
    grouped = windows.groupby([group, "window"], sort=False)
    table = grouped[metric].agg(["mean", "std", "min", "max", "count"])
    table["std"] = table["std"].fillna(0.0)
    table["step_start"] = grouped["step_start"].first()
    table["step_end"] = grouped["step_end"].first()
    table = table.reset_index().sort_values("window", kind="stable")
    return table[table.groupby(group)["count"].transform("max") > 0]


def band_edges(rows: pd.DataFrame, band: str, floor: float | None) -> tuple[pd.Series, pd.Series]:
    """The band's low and high edges for one group's rows; ``floor`` (0 for a metric that
    is never negative) clips the low edge."""
    if band == "sd":
        low, high = rows["mean"] - rows["std"], rows["mean"] + rows["std"]
    else:
        low, high = rows["min"], rows["max"]
    return (low if floor is None else low.clip(lower=floor)), high


def floor_of(windows: pd.DataFrame, metric: str) -> float | None:
    """0 when no window of any member holds a negative value of ``metric`` (a count)."""
    values = windows[metric].dropna()
    return 0.0 if len(values) and (values >= 0).all() else None


def save_band_plots(
    windows: pd.DataFrame,
    metrics: list[str],
    folder: Path,
    band: str = "sd",
    group: str = "variant",
    info: dict[str, Any] | None = None,
) -> list[Path]:
    """One ``<metric>.png`` per metric: a line (the mean) and a band per group. ``info``
    (a member's metrics, as run.json keeps them) says which metrics count: their axes
    start at 0."""
    if band not in BANDS:
        raise ValueError(f"band must be one of {', '.join(BANDS)}, got {band!r}")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for metric in metrics:
        fig = band_figure(windows, metric, band, group, info)
        path = folder / f"{metric.replace('/', '_')}.png"
        fig.savefig(path, bbox_inches="tight")  # the legend is beside the axes
        plt.close(fig)
        written.append(path)
    return written


def band_figure(
    windows: pd.DataFrame,
    metric: str,
    band: str = "sd",
    group: str = "variant",
    info: dict[str, Any] | None = None,
):
    """One metric's figure: per group, the mean over seeds per window and its band."""
    table = band_table(windows, metric, group)
    floor = floor_of(windows, metric)
    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=110)
    for k, (label, rows) in enumerate(table.groupby(group, sort=False)):
        x = (rows["step_start"] + rows["step_end"]) / 2
        low, high = band_edges(rows, band, floor)
        colour = series_colour(k)
        ax.plot(x, rows["mean"], lw=1.4, color=colour, label=f"{label} (n={rows['count'].max()})")
        ax.fill_between(x, low, high, color=colour, alpha=BAND_ALPHA, lw=0)
    window = int((table["step_end"] - table["step_start"]).max()) if len(table) else 0
    ax.set_xlabel(f"step (windows of {window:,} steps)")
    step_ticks(ax.xaxis)
    ax.set_ylabel(metric)
    ax.set_title(f"{metric} per window over seeds")
    ax.grid(alpha=0.3)
    if counts_only(info or {}, [metric], [windows[metric]]):
        floor_at_zero(ax)
    ax.legend(
        title=f"line: mean; band: {BANDS[band]}",
        fontsize=8,
        title_fontsize=8,
        loc="upper left",
        bbox_to_anchor=(1.01, 1),
    )
    fig.subplots_adjust(**MARGINS)  # fixed margins: tight_layout would draw twice
    return fig
