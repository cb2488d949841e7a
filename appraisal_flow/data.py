"""Where the bundled graphs and robot/world files live, in a checkout or an installed wheel."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """``graphs`` or ``sims``: inside the wheel (``_data/``) or at the checkout's top level."""
    for candidate in (_PACKAGE / "_data" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"bundled folder {name!r} not found beside {_PACKAGE}")


def bundled(name: str, folder: str, suffix: str = ".yaml") -> Path | None:
    """The bundled file called ``name`` in ``folder`` (e.g. ``exp1`` in graphs), if any."""
    root = data_dir(folder)
    for path in (root / name, root / f"{name}{suffix}"):
        if path.is_file():
            return path
    return None
