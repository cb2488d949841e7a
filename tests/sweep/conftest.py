"""Sweep tests: real processes, real Ray. ``failing_blocks`` is importable as a user's module."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))  # spawned workers inherit sys.path; Ray gets it as PYTHONPATH


@pytest.fixture
def noisy() -> Path:
    """A seeded graph with a test-only block that can fail, crash or sleep on request."""
    return HERE / "noisy.yaml"


@pytest.fixture
def sweep():
    """``appraisal-flow sweep ...`` in this process; returns the exit code."""
    from appraisal_flow.cli import main

    return lambda *args: main([str(a) for a in args])


@pytest.fixture
def env() -> dict[str, str]:
    """The environment for a CLI subprocess that must find ``failing_blocks``."""
    path = os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
    return {**os.environ, "PYTHONPATH": path}
