"""Where a result came from: the graph's hash, the package versions and the git commit of
the checkout the package runs from."""

from __future__ import annotations

import functools
import hashlib
import platform
import re
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from appraisal_flow.core.spec import GraphSpec

PACKAGES = ("appraisal-flow", "numpy", "pydantic", "networkx", "pybullet")


def graph_hash(spec: GraphSpec) -> str:
    return hashlib.sha256(spec.to_yaml().encode()).hexdigest()[:16]


def versions() -> dict[str, str]:
    """Python's and the main packages' versions, and the git commit of the checkout the
    package runs from (``commit``), so a result can name the code it came from."""
    found = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            pass
    commit = source_commit()
    if commit:
        found["commit"] = commit
    return found


CHECKOUT = Path(__file__).resolve().parents[2]  # the git checkout the package runs from, if any


def _git(*args: str) -> str | None:
    """What a git command in the package's checkout prints, or None when it fails (or
    git is missing, or takes over 10 s)."""
    try:
        done = subprocess.run(
            ["git", "-C", str(CHECKOUT), *args], capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def source_commit() -> str | None:
    """The commit of the git checkout this package runs from, with ``+dirty`` when the
    package, graphs or sims have uncommitted changes; None outside a checkout (a wheel)."""
    if not (CHECKOUT / ".git").exists():
        return None
    head = _git("rev-parse", "--short=12", "HEAD")
    if not head:
        return None
    changes = _git("status", "--porcelain", "--", "appraisal_flow", "graphs", "sims")
    return f"{head}+dirty" if changes else head


@functools.lru_cache(maxsize=256)
def commit_fault(commit: str) -> str | None:
    """Why ``commit`` (as run.json's ``versions.commit`` names it) is not a commit in the
    history of the package's checkout's HEAD, or None when it is, or when there is no
    checkout to look in (a wheel: then only a missing or ``+dirty`` commit can be told).
    Asked once per commit in a process: a sweep's members share a few commits, and the
    check before a page is written and the page's own note ask the same."""
    if not re.fullmatch(r"[0-9a-f]{7,40}", commit):
        return "is not a commit id"
    if not (CHECKOUT / ".git").exists() or _git("rev-parse", "HEAD") is None:
        return None
    if _git("cat-file", "-e", f"{commit}^{{commit}}") is None:
        return f"is not a commit of the repository at {CHECKOUT}"
    if _git("merge-base", "--is-ancestor", commit, "HEAD") is None:
        head = _git("rev-parse", "--short=12", "HEAD")
        return f"is not in the history of {CHECKOUT}'s HEAD ({head})"
    return None
