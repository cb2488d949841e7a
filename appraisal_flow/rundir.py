"""The run directory: everything a run leaves behind, valid even when interrupted.

The one module that knows a run's (and a sweep's) file names and formats, and reads and
writes them; the run, its resume, the explorer, plots and ``sweep-report`` go through it.

run.json        what ran (graph name and hash, world, seed, overrides, steps, dt, package
                versions and the git commit, wall time, pid and heartbeat) and how it
                ended: completed | interrupted | failed (with the error); "running" while
                it runs (``RunInfo``)
graph.yaml      the resolved graph (extends and includes flattened, --set applied)
metrics.csv     one row per window of steps (see appraisal_flow.reports.metrics)
trace.parquet   recorded ports and supervisor columns, one row per step
trace-parts/    while running: the trace written piece by piece, merged into trace.parquet
                when the run ends (a killed run keeps its pieces, and --resume uses them)
checkpoint.npz  the whole run state at its last checkpoint (see ``write_checkpoint``)
state.npz       every block's final state (association matrix, ...), for --load-state
plots/*.png     metric plots, and the trajectory for simulator runs
map.json        the world as plain data, for the reports' maps (simulator runs)
robot.yaml      a sweep member's own robot file, when its variant sets robot keys
                (``robot_set``): the robot it ran on, which run.json's robot names
<block>.json    what a block leaves at the end (``Block.leaves``: a scheme store's records)
report.html     the run explorer (``appraisal_flow.reports.explorer``), unless --no-report

A sweep directory holds sweep.json (``SweepInfo``), runs/<member>/ (each an ordinary run
directory plus member.json, ``Member``), summary.csv, windows.parquet, plots/, report.html.

Reading is total: every file read is a regular file inside the folder (never a link, a
FIFO or a device), opened without blocking and bounded in size; JSON files are parsed
within the YAML reader's bounds and validated as pydantic models; any fault is a
``UserError`` naming the file. Writing goes to a temporary file created exclusively inside
the folder, then renamed, so a reader (or a kill) never meets half a file, no write goes
through a link, and a write that fails (a full disk) leaves the file it was to replace as
it was. Nothing outside the folder is read, written or deleted.
"""

from __future__ import annotations

import errno
import functools
import hashlib
import json
import math
import os
import platform
import re
import shutil
import stat
import subprocess
import time
import zipfile
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import IO, Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from appraisal_flow.core.defaults import MAX_STEPS
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.core.yamlio import MAX_INT, decoded, model_of, parse_json

PACKAGES = ("appraisal-flow", "numpy", "pydantic", "networkx", "pybullet")

# the files of a run directory
RUN_JSON = "run.json"
GRAPH = "graph.yaml"
METRICS = "metrics.csv"
TRACE = "trace.parquet"
TRACE_PARTS = "trace-parts"
CHECKPOINT = "checkpoint.npz"
STATE = "state.npz"
PLOTS = "plots"
REPORT = "report.html"
MAP = "map.json"  # the world's map, for the reports
ROBOT = "robot.yaml"  # a sweep member's robot file, made with its variant's robot_set
# and of a sweep directory
SWEEP_JSON = "sweep.json"
MEMBER_JSON = "member.json"
RUNS = "runs"
SUMMARY = "summary.csv"
WINDOWS = "windows.parquet"
WINDOW_COLUMNS = ("window", "step_start", "step_end", "steps")  # metrics.csv's own columns

MAX_JSON_BYTES = 16 << 20  # run.json, sweep.json, member.json (10,000 members: about 2 MiB)
MAX_TEXT_BYTES = 16 << 20  # graph.yaml as a run left it
MAX_TABLE_BYTES = 1 << 30  # metrics.csv
MAX_ARRAY_BYTES = 4 << 30  # the arrays of one checkpoint or state file, uncompressed
PIECE = re.compile(r"\d{12}\.parquet")


def range_report(start: int, stop: int) -> str:
    """The name of the explorer's page of steps ``start`` to ``stop`` (``report --from
    --to``), kept beside the run's own ``report.html``."""
    return f"report-{start}-{stop}.html"


# -- what the JSON files hold ------------------------------------------------------------------

Whole = Annotated[int, Field(strict=True, ge=0, le=MAX_INT)]
Count = Annotated[int, Field(strict=True, ge=1, le=MAX_STEPS)]
Real = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]
Text = Annotated[str, Field(strict=True)]
Name = Annotated[str, Field(strict=True, pattern=r"^[A-Za-z0-9_=,+-][A-Za-z0-9._=,+-]{0,254}$")]


class _Model(BaseModel):
    """A JSON file's content: known keys typed, other keys kept as they are."""

    model_config = ConfigDict(extra="allow")

    def plain(self) -> dict[str, Any]:
        """The content as JSON data again, as it was written (only the keys it had)."""
        return self.model_dump(exclude_unset=True)


class ColumnInfo(_Model):
    of: Text
    agg: Text = "sum"
    label: Text | None = None
    unit: Text | None = None
    names: list[Text] | None = None


class EventInfo(_Model):
    of: Text
    label: Text = ""


class PlotInfo(_Model):
    kind: Text = "window"
    columns: list[Text] = []
    events: list[EventInfo] = []


class MetricsInfo(_Model):
    """What a run keeps of its resolved metrics (``reports.metrics.column_info``)."""

    window: Count = 1000
    columns: dict[Text, ColumnInfo] = {}
    plots: dict[Text, PlotInfo] = {}
    summary: list[Text] = []
    obstacle_radius: Real | None = None  # m: what obstacles_near counts within
    obstacles_uniform: Real | None = None  # the same count over the free floor


class LabelsInfo(_Model):
    low: Annotated[int, Field(strict=True, ge=-MAX_INT - 1, le=MAX_INT)] = 0
    labels: list[Text] = []


class Resumed(_Model):
    from_step: Whole
    at: Text = ""


class Shadow(_Model):
    """A model stepped beside the driver on the same readings, recorded but not driving."""

    graph: Text  # the model's graph, by name
    left: Text  # the endpoints whose values would have driven the motors
    right: Text


class Driver(_Model):
    """Who drove the robot when the graph's own blocks did not: a person (``drive``) or a
    learning agent, through a ``commands`` block whose outputs are ``left`` and ``right``."""

    kind: Literal["person", "agent"]
    view: Literal["robot", "map"] | None = None  # a person's: the robot's senses, or the map too
    left: Text = "driver.left"
    right: Text = "driver.right"
    shadow: Shadow | None = None


class RunInfo(_Model):
    """run.json. Every key is optional (a sweep member that never started has a few);
    ``resume_run`` asks for the ones it needs."""

    graph: Text | None = None
    graph_hash: Text | None = None
    graph_file: Text | None = None
    world: Text | None = None
    robot: Text | None = None
    seed: Whole | None = None
    overrides: dict[Text, Any] = {}
    robot_set: dict[Text, Any] = {}  # robot file keys a sweep variant set (robot names the file)
    record: list[Text] = []
    steps: Count | None = None
    checkpoint_every: Count | None = None
    dt: Annotated[float, Field(strict=True, gt=0, le=10)] | None = None
    started: Text | None = None
    versions: dict[Text, Text] = {}
    identity: dict[Text, Text] | None = None
    status: Literal["running", "completed", "interrupted", "failed"] | None = None
    pid: Annotated[int, Field(strict=True, ge=1, le=2**31 - 1)] | None = None
    host: Text | None = None
    heartbeat: Real | None = None
    steps_done: Whole | None = None
    wall_time_s: Real | None = None
    steps_per_s: Real | None = None
    error: Text | None = None
    resumed: list[Resumed] = []
    metrics: MetricsInfo | None = None
    labels: dict[Text, LabelsInfo] = {}
    trace_ports: dict[Text, list[Text]] = {}
    driver: Driver | None = None  # absent: the graph drove


class Member(_Model):
    """member.json, and one entry of sweep.json's members."""

    id: Name
    variant: Text
    overrides: dict[Text, Any] = {}
    seed: Whole
    robot_set: dict[Text, Any] = {}


class SweepInfo(_Model):
    """sweep.json: the sweep definition and its members."""

    members: list[Member] = []
    reference: Text | None = None
    steps: Count | None = None


def given_folder(directory: Path, what: str) -> None:
    """Refuse a path given as ``what`` (a run's folder, ...) that is no folder: one that is
    not there, or a file, each said as it is."""
    if Path(directory).is_dir():
        return
    where = Location(str(directory))
    if _exists(Path(directory)):
        raise UserError(Problem(where, f"is a file, not a folder: expected {what}"))
    raise UserError(Problem(where, "no such folder"))


def run_folders(directory: Path) -> list[Path]:
    """The folders in ``directory`` that hold a run (a run.json), links left out: what a
    folder of runs (a study's drives) holds."""
    return _folders_holding(directory, RUN_JSON)


def _folders_holding(directory: Path, name: str) -> list[Path]:
    """The folders in ``directory`` (links left out) that hold a file ``name``, by name."""
    return [
        Path(entry.path)
        for entry in sorted(os.scandir(directory), key=lambda e: e.name)
        if entry.is_dir(follow_symlinks=False) and _exists(Path(entry.path) / name)
    ]


def read_run(directory: Path) -> RunInfo:
    """``directory``'s run.json, validated; a ``UserError`` naming it when it is missing,
    not a file of its own, or not what a run writes."""
    path = Path(directory) / RUN_JSON
    if not _exists(path):
        raise UserError(Problem(Location(str(directory)), "holds no run (no run.json)"))
    return _read_model(RunInfo, path, "run.json")


def maybe_run(directory: Path) -> RunInfo | None:
    """``read_run``, or None when the folder holds no run.json at all."""
    return read_run(directory) if _exists(Path(directory) / RUN_JSON) else None


def read_sweep(out: Path) -> SweepInfo | None:
    """sweep.json, validated; None when the folder has none."""
    path = Path(out) / SWEEP_JSON
    return _read_model(SweepInfo, path, "sweep.json") if _exists(path) else None


def read_member(run: Path) -> Member:
    return _read_model(Member, Path(run) / MEMBER_JSON, "member.json")


def sweep_members(out: Path) -> list[Member]:
    """The members, from sweep.json or else from every runs/*/member.json."""
    sweep = read_sweep(out)
    members = sweep.members if sweep is not None else []
    if not members:
        members = [read_member(run) for run in member_folders(out)]
    if not members:
        where = Location(str(out))
        raise UserError(
            Problem(where, "not a sweep directory: no sweep.json, no runs/*/member.json")
        )
    return members


def member_folders(out: Path) -> list[Path]:
    """The folders in ``out/runs`` that hold a member.json (links refused)."""
    runs = Path(out) / RUNS
    if not _exists(runs):
        return []
    _real_folder(runs)
    return _folders_holding(runs, MEMBER_JSON)


def member_run(out: Path, member_id: str) -> Path:
    """The run directory of a member: a real folder inside ``out/runs`` (or none yet)."""
    runs = Path(out) / RUNS
    if _exists(runs):
        _real_folder(runs)
    run = runs / member_id
    if _exists(run):
        _real_folder(run)
    return run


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


# -- reading files inside the folder ------------------------------------------------------------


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


def read_metrics(directory: Path) -> Any:
    """metrics.csv as a table of numbers (pandas); an empty table when the run has none yet
    (a killed run writes it only at the end)."""
    import pandas as pd

    path = Path(directory) / METRICS
    if not _exists(path):
        return pd.DataFrame()
    where = Location(str(path))
    with opened(path, MAX_TABLE_BYTES) as f:
        try:
            table = pd.read_csv(f)
        except pd.errors.EmptyDataError:
            return pd.DataFrame()
        except (ValueError, OSError, pd.errors.ParserError) as exc:
            raise UserError(
                Problem(where, f"not a readable metrics table: {_short(exc)}")
            ) from None
    missing = [c for c in WINDOW_COLUMNS if c not in table]
    if missing:
        raise UserError(Problem(where, f"not a metrics table: no {', '.join(missing)} column"))
    wrong = [c for c in table if table[c].dtype.kind not in "biuf"]
    if wrong:
        raise UserError(Problem(where, f"column {wrong[0]!r} holds something other than numbers"))
    if not np.isfinite(table[list(WINDOW_COLUMNS)].to_numpy(dtype=float)).all():
        raise UserError(Problem(where, "its window columns hold empty or non-finite cells"))
    return table


# -- writing ------------------------------------------------------------------------------------


def run_dir_path(out: Path | None, spec: GraphSpec, seed: int) -> Path:
    """``out`` if given, else ``runs/<graph>-<time>-s<seed>``; never a folder that already
    holds a run, so no earlier results are overwritten."""
    if out is None:
        out = Path("runs") / f"{spec.name}-{time.strftime('%Y%m%d-%H%M%S')}-s{seed}"
    if _exists(out / RUN_JSON):
        raise UserError(
            Problem(Location(str(out)), "already holds a run (run.json): choose another --out")
        )
    return out


def make_run_dir(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    folder(out, PLOTS)
    return out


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


CHECKOUT = Path(__file__).resolve().parents[1]  # the git checkout the package runs from, if any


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


def write_run(directory: Path, info: dict[str, Any]) -> None:
    write_json(Path(directory) / RUN_JSON, info)


# -- arrays: block state and checkpoints ---------------------------------------------------


def write_arrays(path: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any] | None = None):
    """Named arrays (and JSON metadata) as one compressed .npz, written then renamed: an
    interrupted write leaves the previous file as it was."""
    content = dict(arrays)
    if meta is not None:
        content[META] = np.frombuffer(json.dumps(meta, default=_plain).encode(), np.uint8)
    atomic(path, lambda f: np.savez_compressed(f, **content))


def read_arrays(path: Path, listed: bool = False) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """What ``write_arrays`` wrote: (arrays, metadata); any fault is a ``UserError``. Each
    array's size is read from its header and checked before the array is loaded: against
    what the file holds, against ``MAX_ARRAY_BYTES`` in all and, with ``listed``, against
    the shapes the metadata lists (``write_checkpoint``)."""
    where = Location(str(path))
    try:
        with opened(path, MAX_ARRAY_BYTES) as f, zipfile.ZipFile(f) as archive:
            entries = {i.filename.removesuffix(".npy"): i for i in archive.infolist()}
            if sum(i.file_size for i in entries.values()) > MAX_ARRAY_BYTES:
                raise UserError(Problem(where, f"holds more than {MAX_ARRAY_BYTES:,} bytes"))
            meta = {}
            if META in entries:
                with archive.open(entries.pop(META)) as m:
                    raw = np.lib.format.read_array(m, allow_pickle=False)
                meta = parse_json(decoded(raw.tobytes(), str(path)), str(path), max_int=2**256)
            if not isinstance(meta, dict):
                raise UserError(Problem(where, "not a readable state file: bad metadata"))
            shapes = {key: _header(archive, info, where) for key, info in entries.items()}
            if listed and "arrays" not in meta:
                message = "made by an older version (it lists no arrays, has no digest)"
                raise UserError(Problem(where, f"{message}: it cannot be continued"))
            if listed and meta.get("arrays") != shapes:
                raise UserError(
                    Problem(where, "damaged: its arrays are not the ones its metadata lists")
                )
            arrays = {}
            for key, info in entries.items():
                with archive.open(info) as m:
                    arrays[key] = np.lib.format.read_array(m, allow_pickle=False)
    except UserError:
        raise
    except (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        raise UserError(Problem(where, f"not a readable state file: {_short(exc)}")) from None
    return arrays, meta


def _header(archive: zipfile.ZipFile, info: zipfile.ZipInfo, where: Location) -> list:
    """An array's [dtype, shape] from its .npy header, refused when it says more bytes
    than the file holds."""
    with archive.open(info) as m:
        major, _ = np.lib.format.read_magic(m)
        read = (
            np.lib.format.read_array_header_1_0
            if major == 1
            else np.lib.format.read_array_header_2_0
        )
        shape, _, dtype = read(m)
    if dtype.hasobject or math.prod(shape) * dtype.itemsize > info.file_size:
        raise UserError(Problem(where, f"damaged: array {info.filename!r} is not what it says"))
    return [dtype.str, list(shape)]


def write_state(path: Path, state: dict[str, np.ndarray]) -> None:
    """The blocks' state (``Runner.state_dict``), for ``run --load-state``."""
    write_arrays(path, state)


def write_checkpoint(directory: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]):
    """checkpoint.npz: the runner's arrays and metadata (``Runner.checkpoint``), which the
    run adds the graph's hash, overrides, recorded ports and trace rows to; this lists
    every array's dtype and shape and adds a digest over the whole content, which
    ``read_checkpoint`` checks."""
    meta = {**meta, "arrays": {k: [v.dtype.str, list(v.shape)] for k, v in arrays.items()}}
    meta = json.loads(json.dumps(meta, default=_plain))  # as it will be read back
    meta["digest"] = _digest(arrays, meta)
    write_arrays(Path(directory) / CHECKPOINT, arrays, meta)


def read_checkpoint(directory: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """checkpoint.npz, its array sizes checked before they are loaded and its digest after."""
    path = Path(directory) / CHECKPOINT
    arrays, meta = read_arrays(path, listed=True)
    digest = meta.pop("digest", None)
    if digest != _digest(arrays, meta):
        raise UserError(
            Problem(
                Location(str(path)), "damaged or changed: its content does not match its digest"
            )
        )
    return arrays, meta


def _digest(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> str:
    digest = hashlib.sha256(json.dumps(meta, sort_keys=True).encode())
    for key in sorted(arrays):
        value = np.ascontiguousarray(arrays[key])
        digest.update(f"\0{key}\0{value.dtype.str}\0{value.shape}\0".encode())
        digest.update(value.tobytes())
    return digest.hexdigest()


META = "__meta__"


def _short(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}"
    return text if len(text) <= 160 else text[:157] + "..."


# -- the trace, written piece by piece -------------------------------------------------------


class Trace:
    """``trace.parquet``, built from pieces in ``trace-parts/`` as a run goes; the one
    reader of a run's trace, merged or in pieces.

    A flat table: ``step``, then one column per scalar port, ``port.field`` per named
    entry, ``port[k]`` per other entry, and the supervisor's ``supervisor.<column>``.
    A digest over every column's values (``digest``) is kept as pieces are written, so a
    checkpoint can name the rows it continues and a resume check them.
    """

    def __init__(self, directory: Path):
        self.directory = Path(directory)
        self.path = self.directory / TRACE
        self.parts = self.directory / TRACE_PARTS
        self._hashes: dict[str, Any] = {}

    # -- writing --------------------------------------------------------------------------
    def append(self, columns: dict[str, np.ndarray], start: int) -> None:
        """One piece: rows for steps ``start``, ``start + 1``, ..."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        n = len(next(iter(columns.values()))) if columns else 0
        if not n:
            return
        folder(self.directory, TRACE_PARTS)
        table = pa.table({"step": np.arange(start, start + n), **columns})
        atomic(self.parts / f"{start:012d}.parquet", lambda f: pq.write_table(table, f))
        for name, values in columns.items():
            self._hash(name, np.asarray(values))

    def digest(self) -> str:
        """The digest of every row written (or checked by ``continue_from``) so far."""
        digest = hashlib.sha256()
        for name, h in self._hashes.items():
            digest.update(name.encode() + b"\0" + h.digest())
        return digest.hexdigest()

    def continue_from(self, step: int, digest: Any) -> None:
        """Check that the trace's first ``step`` rows are the ones a checkpoint names
        (``digest``), then forget every row from ``step`` on (pieces written after it)."""
        where = Location(str(self.path if _exists(self.path) else self.parts))
        files = self.files()
        rows = sum(n for _, _, n in files)
        if rows < step:
            message = f"holds {rows:,} steps, fewer than the {step:,} the checkpoint continues"
            raise UserError(Problem(where, f"the trace is missing or cut short: it {message}"))
        self._hashes = {}
        for path, first, _ in files:
            if first >= step:
                break
            with self._open(path) as f:
                for batch in f.iter_batches(batch_size=65_536):
                    take = min(batch.num_rows, step - first)
                    for name in batch.schema.names[1:]:
                        self._hash(
                            name, batch.column(name).slice(0, take).to_numpy(zero_copy_only=False)
                        )
                    first += batch.num_rows
                    if first >= step:
                        break
        if self.digest() != digest:
            message = "the trace is not the one the checkpoint continues (another run's?)"
            raise UserError(Problem(where, message))
        self._cut(step, files)

    def _hash(self, name: str, values: np.ndarray) -> None:
        h = self._hashes.setdefault(name, hashlib.sha256())
        h.update(np.ascontiguousarray(values).tobytes())

    def _cut(self, step: int, files: list[tuple[Path, int, int]]) -> None:
        import pyarrow.parquet as pq

        for path, first, n in files:
            if first + n <= step:
                continue
            if path == self.path or first < step:
                with self._open(path) as f:
                    table = f.read().slice(0, step - first)
                atomic(path, lambda out, table=table: pq.write_table(table, out))
            else:
                path.unlink()  # past the checkpoint
        for path in self._pieces():
            if path not in {p for p, _, _ in files}:
                path.unlink()  # already in trace.parquet

    def finish(self) -> None:
        """Merge ``trace.parquet`` and the pieces, in step order, into ``trace.parquet``."""
        import pyarrow.parquet as pq

        files = self.files()
        if not any(path != self.path for path, _, _ in files):
            if _exists(self.parts):
                remove_tree(self.parts)
            return

        def merge(f: IO[bytes]) -> None:
            writer = None
            try:
                for source, _, _ in files:
                    with self._open(source) as part:
                        table = part.read()
                    if writer is None:
                        writer = pq.ParquetWriter(f, table.schema)
                    # a run resumed across versions may hold int32 pieces and int64 ones
                    writer.write_table(table.cast(writer.schema))
            finally:
                if writer is not None:
                    writer.close()

        atomic(self.path, merge)
        remove_tree(self.parts)

    # -- reading --------------------------------------------------------------------------
    def files(self) -> list[tuple[Path, int, int]]:
        """(file, first step, rows) of the merged trace and then the pieces after it, each
        checked: readable, one after the other, with the same columns."""
        found, end, names = [], 0, None
        candidates = [self.path] if _exists(self.path) else []
        for path in candidates + self._pieces():
            first = 0 if path == self.path else int(path.stem)
            with self._open(path) as f:
                n, columns = f.metadata.num_rows, f.schema_arrow.names
            if path != self.path and first + n <= end and found:
                continue  # a piece already merged (a run killed while it merged them)
            if first != end or (names is not None and columns != names) or columns[:1] != ["step"]:
                raise UserError(
                    Problem(
                        Location(str(path)),
                        f"the trace is damaged: expected steps from {end:,} "
                        "with the columns of the pieces before it",
                    )
                )
            found.append((path, first, n))
            end, names = first + n, columns
        return found

    def rows(self) -> int:
        """Steps in the trace (0 when there is none)."""
        return sum(n for _, _, n in self.files())

    def columns(self) -> list[str]:
        """The trace's columns but ``step``."""
        files = self.files()
        if not files:
            return []
        with self._open(files[0][0]) as f:
            return f.schema_arrow.names[1:]

    def read(self, columns: list[str] | None = None, start: int = 0, stop: int | None = None):
        """Columns (all by default; those the trace lacks are left out) for steps ``start``
        to ``stop``, one array each, reading only the row groups needed."""
        import pyarrow as pa

        files = self.files()
        if not files:
            return {}
        available = self.columns()
        wanted = [c for c in columns if c in available] if columns is not None else available
        stop = sum(n for _, _, n in files) if stop is None else stop
        tables = []
        for path, first, n in files:
            if not (first < stop and first + n > start):
                continue
            with self._open(path) as f:
                groups, offset, lo = [], first, None
                for g in range(f.num_row_groups):
                    size = f.metadata.row_group(g).num_rows
                    if offset < stop and offset + size > start:
                        groups.append(g)
                        lo = offset if lo is None else lo
                    offset += size
                table = f.read_row_groups(groups, columns=wanted)
            a, b = max(start, lo) - lo, min(stop, lo + table.num_rows) - lo
            tables.append(table.slice(a, b - a))
        if not tables:
            return {c: np.zeros(0) for c in wanted}
        table = pa.concat_tables(tables)
        return {c: table.column(c).to_numpy() for c in wanted}

    @contextmanager
    def _open(self, path: Path):
        """A trace file as a ``pyarrow.parquet.ParquetFile``; any fault a ``UserError``."""
        import pyarrow.parquet as pq

        with opened(path, 1 << 62) as f:
            try:
                yield pq.ParquetFile(f)
            except UserError:
                raise
            except Exception as exc:  # pyarrow's errors for a cut or foreign file vary
                raise UserError(
                    Problem(Location(str(path)), f"the trace is damaged: {_short(exc)}")
                ) from None

    def _pieces(self) -> list[Path]:
        if not _exists(self.parts):
            return []
        _real_folder(self.parts)
        return sorted(
            Path(e.path)
            for e in os.scandir(self.parts)
            if PIECE.fullmatch(e.name) and not e.is_dir(follow_symlinks=False)
        )


def _plain(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to run.json")
