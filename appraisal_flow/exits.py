"""How every command ends: exit codes, and what Ctrl-C and SIGTERM do.

Exit codes: 0 ok, 1 failed (a run or a sweep member failed, a write failed: disk full),
2 bad input (a file, an argument, an output path), 130 interrupted (Ctrl-C or SIGTERM),
141 the output pipe closed (``appraisal-flow blocks | head``).

``command(run)`` turns what a command raises into one of these, with one clear line per
problem and never a traceback. ``Signals`` is how long work (a run, a sweep) takes signals:
the first asks it to stop where it may, a second stops it at once, and while its files are
written (``held()``) signals wait, so no file is left half written.
"""

from __future__ import annotations

import _thread
import errno
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from appraisal_flow.core.errors import UserError

OK, FAILED, BAD_INPUT, INTERRUPTED, CLOSED_PIPE = 0, 1, 2, 130, 141
OF_STATUS = {"completed": OK, "interrupted": INTERRUPTED, "failed": FAILED}
SIGNALS = (signal.SIGINT, signal.SIGTERM)
# an output path the user gave that cannot be written: bad input, not a failure
BAD_PATH = {
    errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOTDIR, errno.EISDIR, errno.ENOENT,
    errno.ENAMETOOLONG, errno.EEXIST, errno.ELOOP,
}  # fmt: skip


def command(run: Callable[[], int]) -> int:
    """Run a command and return its exit code; every way it can end is one clear line."""
    try:
        with _sigterm_as_interrupt():
            return run()
    except UserError as exc:
        for problem in exc.problems:
            print(problem, file=sys.stderr)
        return BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:
        _stdout_to_devnull()
        return CLOSED_PIPE
    except OSError as exc:
        print(f"error: {describe(exc)}", file=sys.stderr)
        return BAD_INPUT if exc.errno in BAD_PATH else FAILED
    except Exception as exc:
        if not _interrupted(exc):
            raise
        print("interrupted", file=sys.stderr)
        return INTERRUPTED


def _interrupted(exc: BaseException | None) -> bool:
    """Whether a Ctrl-C is behind ``exc``: Python 3.11 wraps one that hits a class being
    made (an import under way) in a RuntimeError."""
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def describe(exc: OSError) -> str:
    """An operating system error in one line: what went wrong, with which file."""
    what = exc.strerror or type(exc).__name__
    return f"{what}: {exc.filename}" if exc.filename else what


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Ctrl-C, and SIGTERM as Ctrl-C, raise ``KeyboardInterrupt`` for the whole command."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.signal(sig, signal.default_int_handler) for sig in SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _stdout_to_devnull() -> None:
    """After a closed pipe, send what is left on stdout nowhere (no error at exit)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


class Signals:
    """SIGINT and SIGTERM while long work runs (in the main thread; elsewhere a no-op).

    The first signal calls ``on_first`` (a run: stop at the end of the step under way), or
    without one raises ``KeyboardInterrupt``; every later one raises ``KeyboardInterrupt``.
    Inside ``held()`` a signal waits: it is counted, and when the outermost held block ends
    a waiting signal asks to stop (``on_first``), so the work stops at its next chance
    without cutting a write short. ``count`` says how many signals came in all.

    A ``KeyboardInterrupt`` raised where Python cannot pass it on (a signal that lands in
    a weakref callback or a ``__del__`` while the garbage collector runs) would be printed
    as "Exception ignored" with a traceback and lost; it is raised again instead, as soon
    as the interpreter is back in ordinary code.
    """

    def __init__(self, on_first: Callable[[], None] | None = None):
        self.on_first = on_first
        self.count = 0
        self.waiting = 0
        self.holding = 0
        self.again = 0  # interrupts lost in a callback, to raise once more
        self.in_hook = False
        self.previous: dict[int, Any] = {}
        self.previous_hook: Callable[[Any], Any] | None = None

    def __enter__(self) -> Signals:
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                self.previous[sig] = signal.signal(sig, self._handle)
            self.previous_hook, sys.unraisablehook = sys.unraisablehook, self._unraisable
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        if self.previous_hook is not None:
            sys.unraisablehook, self.previous_hook = self.previous_hook, None

    def _handle(self, signum: int, frame: object) -> None:
        again = self.again > 0  # not a new signal: an interrupt a callback swallowed
        if again and self.in_hook:  # too soon: it would be swallowed where it was
            self._raise_later()
            return
        if again:
            self.again -= 1
        else:
            self.count += 1
        if self.holding:
            self.waiting += 1
        elif self.count == 1 and self.on_first is not None and not again:
            self.on_first()
        else:
            raise KeyboardInterrupt

    def _unraisable(self, unraisable: Any) -> None:
        if issubclass(unraisable.exc_type, KeyboardInterrupt):
            self.in_hook = True
            try:
                self.again += 1
                self._raise_later()
            finally:
                self.in_hook = False
        elif self.previous_hook is not None:
            self.previous_hook(unraisable)

    def _raise_later(self) -> None:
        """The interrupt again in a moment, from another thread (now it would land here)."""
        timer = threading.Timer(0.001, _thread.interrupt_main, (signal.SIGINT,))
        timer.daemon = True
        timer.start()

    def stop_with(self, on_first: Callable[[], None]) -> None:
        """From now on the first signal calls ``on_first``; if one came already, now."""
        self.on_first = on_first
        if self.count:
            on_first()

    @contextmanager
    def held(self) -> Iterator[None]:
        """Signals wait until this block ends (writes that must not be cut short)."""
        self.holding += 1
        try:
            yield
        finally:
            self.holding -= 1
            if not self.holding and self.waiting:
                self.waiting = 0
                if self.on_first is not None:
                    self.on_first()
