"""Band plots for sweeps: per metric, each variant's mean over seeds and its spread, per window.

The band is either mean +- 1 standard deviation over seeds (``sd``) or the range from the
lowest to the highest seed (``minmax``); the legend says which.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from appraisal_flow.reports.plots import MARGINS  # noqa: E402

BANDS = {"sd": "mean +- 1 sd", "minmax": "min to max"}


def band_table(windows: pd.DataFrame, metric: str, group: str = "variant") -> pd.DataFrame:
    """Per group and window: mean, sd (0 for one seed), min, max, count and step_start."""
    grouped = windows.groupby([group, "window"], sort=False)
    table = grouped[metric].agg(["mean", "std", "min", "max", "count"])
    table["std"] = table["std"].fillna(0.0)
    table["step_start"] = grouped["step_start"].first()
    return table.reset_index().sort_values("window", kind="stable")


def save_band_plots(
    windows: pd.DataFrame,
    metrics: list[str],
    folder: Path,
    band: str = "sd",
    dt: float | None = None,
    group: str = "variant",
) -> list[Path]:
    """One ``<metric>.png`` per metric: a line (the mean) and a band per group."""
    if band not in BANDS:
        raise ValueError(f"band must be one of {', '.join(BANDS)}, got {band!r}")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for metric in metrics:
        table = band_table(windows, metric, group)
        fig, ax = plt.subplots(figsize=(7, 3.5), dpi=110)
        for label, rows in table.groupby(group, sort=False):
            x = rows["step_start"] * dt / 60.0 if dt else rows["step_start"]
            if band == "sd":
                low, high = rows["mean"] - rows["std"], rows["mean"] + rows["std"]
            else:
                low, high = rows["min"], rows["max"]
            (line,) = ax.plot(x, rows["mean"], lw=1.2, label=f"{label} (n={rows['count'].max()})")
            ax.fill_between(x, low, high, color=line.get_color(), alpha=0.25, lw=0)
        ax.set_xlabel("simulated time (min)" if dt else "step")
        ax.set_ylabel(metric)
        ax.set_title(f"{metric} per window over seeds")
        ax.grid(alpha=0.3)
        ax.legend(title=f"line: mean; band: {BANDS[band]}", fontsize=8, title_fontsize=8)
        fig.subplots_adjust(**MARGINS)  # fixed margins: tight_layout would draw twice
        path = folder / f"{metric.replace('/', '_')}.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written
