"""The command line's entry, for ``python -m appraisal_flow`` and the ``appraisal-flow``
script. Until the command line is imported, a Ctrl-C or SIGTERM ends the process quietly
with 130 (``_signal``, not ``signal``: that one imports enum, which takes its time); once
the command has its exit code, later signals are ignored while the interpreter shuts down
(it would otherwise put back the default action, and die of the signal)."""

import _signal
import sys


def _stopped(signum, frame):
    raise SystemExit(130)


def run() -> None:
    _signal.signal(_signal.SIGINT, _stopped)
    _signal.signal(_signal.SIGTERM, _stopped)
    from appraisal_flow.cli import main

    code = main()
    _signal.signal(_signal.SIGINT, _signal.SIG_IGN)
    _signal.signal(_signal.SIGTERM, _signal.SIG_IGN)
    # CPython 3.11 remembers a Ctrl-C that hit exec'd text (a dataclass being made during an
    # import) even once it was caught, and kills itself with SIGINT at exit (-2, not 130);
    # running any text again clears that
    exec("")
    sys.exit(code)


if __name__ == "__main__":
    run()
