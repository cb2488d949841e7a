"""The trace of a run (trace.parquet), written piece by piece as the run goes."""

from __future__ import annotations

import hashlib
import os
import re
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import numpy as np

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.rundir.files import (
    _exists,
    _real_folder,
    _short,
    atomic,
    folder,
    opened,
    remove_tree,
)
from appraisal_flow.rundir.names import TRACE, TRACE_PARTS

PIECE = re.compile(r"\d{12}\.parquet")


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
