"""The run directory: everything a run leaves behind, valid even when interrupted.

The one package that knows a run's (and a sweep's) file names and formats, and reads and
writes them; the run, its resume, the explorer, plots and ``sweep-report`` go through it,
by the names below (``rundir.read_run``, ``rundir.Trace``, ...), each defined in the
module of its concern:

names.py        the files' names
schemas.py      what the JSON files hold (``RunInfo``, ``SweepInfo``, ``Member``)
files.py        one file read (bounded) and written (atomically)
folders.py      run and sweep directories: found, made, their run.json and metrics.csv
checkpoints.py  named arrays: the blocks' state and the run's checkpoints
trace.py        the trace, written piece by piece
liveness.py     whether a run that says running is still at work (pid, heartbeat)
view.py         a run as its readers read it (``RunView``)
provenance.py   the graph's hash, the package versions and the git commit

What a run directory holds:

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

from appraisal_flow.rundir.checkpoints import (
    META,
    read_arrays,
    read_checkpoint,
    write_arrays,
    write_checkpoint,
    write_state,
)
from appraisal_flow.rundir.files import (
    folder,
    has,
    read_json,
    read_text,
    remove_tree,
    write_csv,
    write_json,
    write_parquet,
    write_pictures,
    write_text,
)
from appraisal_flow.rundir.folders import (
    given_folder,
    make_run_dir,
    maybe_run,
    member_folders,
    member_run,
    read_member,
    read_metrics,
    read_run,
    read_sweep,
    run_dir_path,
    run_folders,
    sweep_members,
    write_run,
)
from appraisal_flow.rundir.liveness import killed, run_is_live
from appraisal_flow.rundir.names import (
    CHECKPOINT,
    GRAPH,
    MAP,
    MEMBER_JSON,
    METRICS,
    PLOTS,
    REPORT,
    ROBOT,
    RUN_JSON,
    RUNS,
    STATE,
    SUMMARY,
    SWEEP_JSON,
    TRACE,
    WINDOW_COLUMNS,
    WINDOWS,
    range_report,
)
from appraisal_flow.rundir.provenance import (
    commit_fault,
    graph_hash,
    source_commit,
    versions,
)
from appraisal_flow.rundir.schemas import (
    MAX_STEPS,
    Driver,
    RunInfo,
    Shadow,
    SweepInfo,
)
from appraisal_flow.rundir.trace import Trace
from appraisal_flow.rundir.view import RunView

__all__ = [
    "CHECKPOINT",
    "Driver",
    "GRAPH",
    "MAP",
    "MAX_STEPS",
    "MEMBER_JSON",
    "META",
    "METRICS",
    "PLOTS",
    "REPORT",
    "ROBOT",
    "RUNS",
    "RUN_JSON",
    "RunInfo",
    "RunView",
    "STATE",
    "SUMMARY",
    "SWEEP_JSON",
    "Shadow",
    "SweepInfo",
    "TRACE",
    "Trace",
    "WINDOWS",
    "WINDOW_COLUMNS",
    "atomic",
    "commit_fault",
    "folder",
    "given_folder",
    "graph_hash",
    "has",
    "killed",
    "make_run_dir",
    "maybe_run",
    "member_folders",
    "member_run",
    "range_report",
    "read_arrays",
    "read_checkpoint",
    "read_json",
    "read_member",
    "read_metrics",
    "read_run",
    "read_sweep",
    "read_text",
    "remove_tree",
    "run_dir_path",
    "run_folders",
    "run_is_live",
    "source_commit",
    "sweep_members",
    "versions",
    "write_arrays",
    "write_checkpoint",
    "write_csv",
    "write_json",
    "write_parquet",
    "write_pictures",
    "write_run",
    "write_state",
    "write_text",
]
