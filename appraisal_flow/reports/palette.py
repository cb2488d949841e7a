"""The reports' colours, one per meaning, in one place: the PNGs (matplotlib) and the run
explorer and sweep pages (Bokeh) take theirs from here, so "contact" is the same red, and
a goal the same colour, on every picture of a run.

- ``SERIES``: curves and the values of an int series, in order (``series_colour``);
- ``event_style``: an event's marker and colour, fixed for the supervisor's events
  (contact, zone entry, the path's start) and, for the others, by their place in the
  plot's list of events, from colours no fixed event uses;
- ``PATH``: the robot's path drawn over a map, dark with a light outline, so it shows
  on any floor colour.
"""

from __future__ import annotations

from typing import Any

from appraisal_flow.core.environment import Truth

# matplotlib's tab10, as #rrggbb: told apart by most readers, and matplotlib's own default
SERIES = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
]  # fmt: skip
FIXED_EVENTS = {  # series -> (marker, colour): the same meaning drawn the same everywhere
    Truth.CONTACT_ONSET.column: ("x", "#d62728"),
    Truth.ZONE_ENTRY.column: ("o", "#ff7f0e"),
}
# the other events, by their place in a plot's events: no colour a fixed event has
OTHER_EVENTS = [
    ("v", "#9467bd"),
    ("s", "#17becf"),
    ("D", "#8c564b"),
    ("*", "#000000"),
    ("^", "#e377c2"),
    ("P", "#bcbd22"),
]
START = ("o", "#000000")  # where the path starts
PATH = {"colour": "#202020", "outline": "#ffffff"}  # the whole path over a map
BAND_ALPHA = 0.18  # a sweep's spread around each mean, light enough to overlap


def series_colour(k: int) -> str:
    """The colour of the k-th curve of a figure, or of an int series' k-th value."""
    return SERIES[k % len(SERIES)]


def value_colour(value: int, labels: dict[str, Any] | None) -> str:
    """The colour of one value of an int series (a goal), the same in every plot of a run."""
    return series_colour(int(value) - (labels or {}).get("low", 0))


def event_style(entry: dict[str, Any], events: list[dict[str, Any]]) -> tuple[str, str]:
    """An event's (marker, colour): fixed for the supervisor's events, else by its place
    among the plot's other events (whether or not the others occurred)."""
    if entry["of"] in FIXED_EVENTS:
        return FIXED_EVENTS[entry["of"]]
    others = [e["of"] for e in events if e["of"] not in FIXED_EVENTS]
    k = others.index(entry["of"]) if entry["of"] in others else len(others)
    return OTHER_EVENTS[k % len(OTHER_EVENTS)]


# matplotlib marker -> Bokeh marker, for the explorer's map
BOKEH_MARKERS = {
    "x": "x", "o": "circle", "v": "inverted_triangle", "s": "square", "D": "diamond",
    "*": "star", "^": "triangle", "P": "plus",
}  # fmt: skip
