"""Named arrays as one .npz file: the blocks' state (state.npz) and the whole run state at
a checkpoint (checkpoint.npz), each array's size checked before it is loaded."""

from __future__ import annotations

import hashlib
import json
import math
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.yamlio import decoded, parse_json
from appraisal_flow.rundir.files import _plain, _short, atomic, opened
from appraisal_flow.rundir.names import CHECKPOINT

MAX_ARRAY_BYTES = 4 << 30  # the arrays of one checkpoint or state file, uncompressed
META = "__meta__"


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
