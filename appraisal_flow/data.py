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
    """The bundled file called ``name`` in ``folder``: by file name, or by the ``name:``
    it declares (``exp1`` is ``graphs/exp1_reflex_association.yaml``)."""
    root = data_dir(folder)
    for path in (root / name, root / f"{name}{suffix}"):
        if path.is_file():
            return path
    return bundled_names(folder, suffix).get(name)


def bundled_names(folder: str, suffix: str = ".yaml") -> dict[str, Path]:
    """Every bundled file of ``folder`` by the ``name:`` on its first lines."""
    names = {}
    for path in sorted(data_dir(folder).glob(f"*{suffix}")):
        for line in path.read_text(encoding="utf-8").splitlines()[:5]:
            if line.startswith("name:"):
                names[line.partition(":")[2].strip().strip("'\"")] = path
                break
    return names
