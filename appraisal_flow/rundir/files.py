"""One file of a run directory, read and written safely: reading is bounded (a regular
file inside the folder, never a link, a FIFO or a device, opened without blocking, at
most so many bytes); writing goes to a temporary file created exclusively beside it, then
renamed, so a reader (or a kill) never meets half a file."""

from __future__ import annotations

import errno
import json
import os
import shutil
import stat
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.yamlio import decoded, model_of, parse_json
from appraisal_flow.rundir.names import PLOTS

MAX_JSON_BYTES = 16 << 20  # run.json, sweep.json, member.json (10,000 members: about 2 MiB)
MAX_TEXT_BYTES = 16 << 20  # graph.yaml as a run left it
MAX_TABLE_BYTES = 1 << 30  # metrics.csv


# -- reading files inside the folder ------------------------------------------------------------


def read_json(path: Path) -> dict[str, Any]:
    """A JSON mapping the run wrote (map.json, <block>.json), read as every run file is
    (inside the folder, bounded); ``{}`` when there is none, a ``UserError`` when it is
    not a JSON mapping."""
    if not _exists(path):
        return {}
    file = str(path)
    data = parse_json(decoded(_read_bytes(path, MAX_JSON_BYTES), file), file)
    if not isinstance(data, dict):
        raise UserError(Problem(Location(file), "not a JSON mapping"))
    return data


def _read_model(model, path: Path, what: str):
    raw = _read_bytes(path, MAX_JSON_BYTES)
    file = str(path)
    data = parse_json(decoded(raw, file), file)
    return model_of(model, data, file, what)


def _exists(path: Path) -> bool:
    """Whether anything (a link included) is at ``path``."""
    try:
        os.lstat(path)
    except OSError:
        return False
    return True


def _real_folder(path: Path) -> None:
    """Refuse a folder of the run directory that is a link (it would lead outside)."""
    try:
        info = os.lstat(path)
    except OSError as exc:
        raise UserError(Problem(Location(str(path)), f"cannot open: {exc.strerror}")) from None
    if stat.S_ISLNK(info.st_mode):
        message = "is a link: a run directory's folders are read and written only inside it"
        raise UserError(Problem(Location(str(path)), message))
    if not stat.S_ISDIR(info.st_mode):
        raise UserError(Problem(Location(str(path)), "is not a folder"))


@contextmanager
def opened(path: Path, limit: int) -> Iterator[IO[bytes]]:
    """``path`` open for reading: a regular file of at most ``limit`` bytes, not a link,
    opened without blocking (a FIFO is refused, never waited on)."""
    where = Location(str(path))
    flags = os.O_RDONLY | os.O_NONBLOCK | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise UserError(Problem(where, "file not found")) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            message = "is a link: a run directory's files are read only from inside it"
            raise UserError(Problem(where, message)) from None
        raise UserError(Problem(where, f"cannot open: {exc.strerror}")) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_size > limit:
        os.close(fd)
        what = "larger than {limit:,} bytes" if stat.S_ISREG(info.st_mode) else "not a regular file"
        raise UserError(Problem(where, what.format(limit=limit)))
    with os.fdopen(fd, "rb") as f:
        yield f


def _read_bytes(path: Path, limit: int) -> bytes:
    with opened(path, limit) as f:
        raw = f.read(limit + 1)
    if len(raw) > limit:
        raise UserError(Problem(Location(str(path)), f"larger than {limit:,} bytes"))
    return raw


def read_text(path: Path) -> str:
    """A text file of the run directory (graph.yaml), as UTF-8."""
    return decoded(_read_bytes(path, MAX_TEXT_BYTES), str(path))


def has(path: Path) -> bool:
    """Whether the run directory holds a file (of any kind, a link included) at ``path``."""
    return _exists(path)


# -- writing ------------------------------------------------------------------------------------


def folder(directory: Path, name: str) -> Path:
    """``directory/name``, made if missing: a real folder inside ``directory``, never a
    link (``OSError`` otherwise, as for any folder that cannot be written)."""
    path = Path(directory) / name
    try:
        path.mkdir()
    except FileExistsError:
        if stat.S_ISLNK(os.lstat(path).st_mode) or not path.is_dir():
            raise OSError(
                errno.ENOTDIR, "not a folder of the run directory (a link?)", str(path)
            ) from None
    return path


def write_pictures(directory: Path, draw: Callable[[Path], None]) -> None:
    """Pictures ``draw(folder)`` makes in a temporary folder, renamed into ``plots/`` one
    by one: a reader never meets half a picture, and none is written through a link."""
    drawing = Path(directory) / (PLOTS + ".tmp")
    remove_tree(drawing)
    try:
        draw(drawing)
        plots = folder(directory, PLOTS)
        for picture in sorted(drawing.iterdir()) if drawing.is_dir() else []:
            picture.replace(plots / picture.name)
    finally:
        remove_tree(drawing)


def remove_tree(path: Path) -> None:
    """Remove a folder of the run directory; a link there is removed, never followed."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return
    if stat.S_ISDIR(info.st_mode):
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


_CREATE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)


def atomic(path: Path, write: Callable[[IO[bytes]], None]) -> None:
    """``write`` the file's bytes to a temporary file created beside it (exclusively: a
    file or link already at that name is removed, never written through), then rename it
    into place; if anything fails the temporary file is removed and ``path`` is left as
    it was."""
    tmp = path.with_name(path.name + ".tmp")
    try:
        fd = os.open(tmp, _CREATE, 0o644)
    except FileExistsError:  # left by a kill, or planted: the name is ours
        tmp.unlink()
        fd = os.open(tmp, _CREATE, 0o644)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    atomic(path, lambda f: f.write(text.encode("utf-8")))


def write_csv(path: Path, table: Any) -> None:
    """A pandas table as CSV, written then renamed."""
    atomic(path, lambda f: f.write(table.to_csv(index=False).encode("utf-8")))


def write_parquet(path: Path, table: Any) -> None:
    """A pandas table as Parquet, written then renamed."""
    atomic(path, lambda f: table.to_parquet(f, index=False))


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write atomically, so a reader never sees half a file. On a full disk an existing
    file (run.json, a few hundred bytes) is overwritten in place instead, in the blocks it
    already has, so a run can still say how it ended."""
    text = (json.dumps(data, indent=2, default=_plain) + "\n").encode("utf-8")
    try:
        atomic(path, lambda f: f.write(text))
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT):
            raise
        try:
            fd = os.open(path, os.O_RDWR | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:
            raise exc from None
        with os.fdopen(fd, "r+b") as f:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise exc from None
            f.write(text)
            f.truncate()
            f.flush()
            os.fsync(f.fileno())


def _short(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}"
    return text if len(text) <= 160 else text[:157] + "..."


def _plain(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to run.json")
