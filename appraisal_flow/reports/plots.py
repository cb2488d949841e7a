"""Metric plots for a run directory: one PNG per plot declared in the graph's metrics."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

# room for the axis labels of a 7 x 3.5 in figure; shared by every metric plot
MARGINS = {"left": 0.1, "right": 0.97, "top": 0.9, "bottom": 0.15}


def save_metric_plots(
    table: pd.DataFrame, metrics: dict[str, Any], folder: Path, dt: float
) -> list[Path]:
    """Draw each ``metrics.plots`` entry: its columns per window over simulated time."""
    written = []
    minutes = table["step_start"] * dt / 60.0
    for name, plot in (metrics.get("plots") or {}).items():
        fig, ax = plt.subplots(figsize=(7, 3.5), dpi=110)
        for column in plot["columns"]:
            ax.plot(minutes, table[column], label=column, lw=1.2)
        ax.set_xlabel("simulated time (min)")
        ax.set_ylabel(plot.get("ylabel", f"per window of {metrics.get('window', 1000)} steps"))
        ax.set_title(plot.get("title", name))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.subplots_adjust(**MARGINS)  # fixed margins: tight_layout would draw twice
        path = folder / f"{name}.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written
