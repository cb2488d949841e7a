"""Helpers shared by the tests that drive the command line as a user does."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cli(*args, env=None, timeout=300, **kwargs) -> subprocess.CompletedProcess:
    """``python -m appraisal_flow ARGS`` in a fresh process, from the checkout's top."""
    return subprocess.run(
        [sys.executable, "-m", "appraisal_flow", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=timeout,
        **kwargs,
    )
