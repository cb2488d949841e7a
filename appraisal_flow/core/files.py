"""Where files are: the bundled graphs, sweeps, worlds and robots (in a checkout or an
installed wheel), the one resolver of the names a user gives for them, and output paths
checked before anything is written to them."""

from __future__ import annotations

import difflib
import os
from pathlib import Path

from appraisal_flow.core.errors import COMMAND_LINE, Location, Problem, UserError
from appraisal_flow.core.yamlio import SUFFIXES, check_path_name, checked_file

_PACKAGE = Path(__file__).resolve().parents[1]  # appraisal_flow/

# kind -> (bundled folder, subfolder, how a bundled name is written)
KINDS = {
    "graph": ("graphs", "", "{}"),
    "sweep": ("graphs", "sweeps", "sweeps/{}"),
    "world": ("sims", "worlds", "{}"),
    "robot": ("sims", "robots", "{}"),
}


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
    if "\0" in name or ".." in Path(name).parts:
        return None
    for path in (root / name, root / f"{name}{suffix}"):
        if path.suffix in SUFFIXES and path.is_file():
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


def bundled_of(kind: str, listed: bool = False) -> dict[str, Path]:
    """The bundled files of a kind (``graph``, ``sweep``, ``world``) by every name that finds
    them: the file's stem and the ``name:`` it declares (with ``listed``, only the names
    a user is shown: the declared one where there is one)."""
    folder, sub, written = KINDS[kind]
    root = data_dir(folder) / sub if sub else data_dir(folder)
    declared = {} if sub else bundled_names(folder)
    named = set(declared.values())
    found = {written.format(p.stem): p for p in sorted(root.glob("*.yaml"))}
    if listed:
        found = {n: p for n, p in found.items() if p not in named}
    return {**found, **declared}


def resolve(
    name: object,
    kind: str | tuple[str, ...],
    where: Location = COMMAND_LINE,
    beside: Path | None = None,
) -> Path:
    """The file a user means by ``name``: the name of a bundled ``kind`` (``exp1``,
    ``sweeps/fig3``, ``city``; a tuple of kinds takes any of them) or a path, first beside
    the file ``beside`` when given, then from the working directory. Else a ``UserError``
    at ``where`` that lists what is bundled and says which name was perhaps meant."""
    kinds = (kind,) if isinstance(kind, str) else kind
    what = " or ".join(kinds)
    if not isinstance(name, str) or not name.strip():
        raise UserError(Problem(where, f"expected a {what}: a file or a bundled name"))
    listed: dict[str, Path] = {}
    known: dict[str, Path] = {}
    for k in kinds:
        listed.update({n: p for n, p in bundled_of(k, listed=True).items() if n not in listed})
        known.update({n: p for n, p in bundled_of(k).items() if n not in known})
    for n, p in list(known.items()):  # sweeps/fig3 as fig3 too, unless a graph is called so
        known.setdefault(n.removeprefix("sweeps/"), p)
    bare = Path(name).suffix.lower() not in SUFFIXES  # a name, unless it is a file
    if bare and name in known:
        return known[name]
    candidates = [beside.parent / name] if beside is not None else []
    for candidate in [*candidates, Path(name)]:
        if path_exists(candidate):
            return checked_file(str(candidate), where, f"{what} file")
    if name in known:
        return known[name]
    if not bare:
        return checked_file(name, where, f"{what} file")  # says why: not found, too long, ...
    near = difflib.get_close_matches(name, list(known), n=1)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    shown = ", ".join(sorted(listed))
    message = f"no {what} file or bundled {what} {name!r}{hint} (bundled: {shown})"
    raise UserError(Problem(where, message))


def path_exists(path: Path) -> bool:
    """Whether ``path`` exists; False for a name no file can have (too long, a NUL)."""
    try:
        return path.exists()
    except (OSError, ValueError):  # a name too long, a NUL: checked_file says which
        return False


def output_path(text: object, flag: str, folder: bool = False) -> Path:
    """An output path from the command line, checked before anything is written: not a
    folder where a file goes (nor a file where a folder goes), and its nearest existing
    folder writable. A ``UserError`` naming ``flag`` otherwise."""
    where = COMMAND_LINE
    name = str(text)
    if not name.strip():
        raise UserError(Problem(where, f"{flag}: expected a path"))
    check_path_name(name, where, flag)
    path = Path(name)
    if folder and path.exists() and not path.is_dir():
        raise UserError(Problem(where, f"{flag} {name}: is a file, not a folder"))
    if not folder and path.is_dir():
        raise UserError(Problem(where, f"{flag} {name}: is a folder, not a file"))
    parent = path if folder else path.parent
    while not parent.exists() and parent != parent.parent:
        if not folder:
            raise UserError(Problem(where, f"{flag} {name}: no folder {str(parent)!r}"))
        parent = parent.parent
    if not parent.is_dir():
        raise UserError(Problem(where, f"{flag} {name}: {str(parent)!r} is not a folder"))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(Problem(where, f"{flag} {name}: cannot write in {str(parent)!r}"))
    return path
