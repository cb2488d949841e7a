"""Which way scheme-driven turns go: at each illusion's onset (a scheme matches after 60
steps without a match), where the matched colours are in the camera's row (schemes.where)
and whether the robot turns away from that side over the next 30 steps.

    python benchmarks/scheme_turns.py RUN_DIR [RUN_DIR ...]

A run of exp2 records schemes.where and schemes.matched; the heading is the supervisor's.
Colours within 0.33 of the row's centre count as ahead (schemes.front's default).
"""

from __future__ import annotations

import sys

import numpy as np

from appraisal_flow import rundir

FRONT, QUIET, AHEAD = 0.33, 60, 30


def turns(run) -> tuple[int, int, int]:
    """(turned away from the colour's side, turned towards it, colour ahead) in one run."""
    columns = rundir.Trace(run).read(["schemes.matched", "schemes.where", "supervisor.theta"])
    matched = columns["schemes.matched"].astype(bool)
    where, heading = columns["schemes.where"], np.unwrap(columns["supervisor.theta"])
    away = toward = ahead = 0
    last = -QUIET - 1
    for i in np.flatnonzero(matched).tolist():
        if i - last > QUIET and i + AHEAD < len(matched):
            turned = heading[i + AHEAD] - heading[i]  # > 0: to the left
            if abs(where[i]) < FRONT:
                ahead += 1
            elif (where[i] < 0) == (turned < 0):  # colour on the left, turning right
                away += 1
            else:
                toward += 1
        last = i
    return away, toward, ahead


def main(runs: list[str]) -> None:
    away, toward, ahead = (sum(t) for t in zip(*(turns(run) for run in runs)))
    aside = away + toward
    print(
        f"{len(runs)} runs, {aside + ahead} illusion onsets: colour ahead {ahead}; to a side "
        f"{aside}, turned away {away} ({away / max(aside, 1):.0%}), towards {toward}"
    )


if __name__ == "__main__":
    main(sys.argv[1:])
