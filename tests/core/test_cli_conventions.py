"""Command-line conventions: --version, defaults in --help, "did you mean", a closed pipe,
and a clean error (exit 2, no traceback) for every bad argument."""

from __future__ import annotations

import subprocess
import sys

import pytest
from support import ROOT, cli

from appraisal_flow.cli import main


def test_version_names_the_package(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("appraisal-flow ")


def test_help_shows_the_defaults(capsys):
    assert main(["run", "--help"]) == 0
    out = capsys.readouterr().out
    assert "(default: 0)" in out  # --seed
    assert main(["render", "--help"]) == 0
    assert "(default: mermaid)" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args, meant",
    [
        (["rnu", "demo"], "did you mean 'run'?"),
        (["render", "demo", "--format", "svgg"], "did you mean 'svg'?"),
        (["validate", "exp11"], "did you mean 'exp1'?"),
        (["run", "braitenberg", "--world", "ciyt"], "did you mean 'city'?"),
        (["sweep", "sweeps/fgi3"], "did you mean 'sweeps/fig3'?"),
        (["world", "show", "aerna"], "did you mean 'arena'?"),
    ],
)
def test_a_mistyped_name_gets_a_did_you_mean(args, meant, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert meant in err and "Traceback" not in err


BAD_ARGUMENTS = [
    (["run", "demo", "--seed", "-1"], "--seed must be in 0..2**63-1"),
    (["run", "demo", "--seed", str(2**70)], "--seed must be in 0..2**63-1"),
    (["run", "demo", "--steps", "0"], "--steps must be in 1.."),
    (["run", "demo", "--steps", str(10**13)], "--steps must be in 1.."),
    (["run", "demo", "--steps", "many"], "invalid int value"),
    (["run", "demo", "--window", "0"], "--window must be in 1.."),
    (["run", "demo", "--record", "nope.out"], "--record nope.out: not an output port"),
    (["run", "exp1", "--record", "env.ir.\u00b2"], "--record env.ir.\u00b2: not an output"),
    (["run", "exp1", "--set", "reflex.left_sensors.\u00b2=l90"], "'\u00b2' is not an index"),
    (["sweep", "demo", "--seeds", "\u00b2"], "expected a range like 0-9"),
    (["run", "demo", "--set", "leak.k=!!python/object:os.system x"], "is not allowed"),
    (["run", "demo", "--set", "leak.k=[&a [*a]]"], "cannot read the value"),
    (["run", "demo", "--load-state", "nowhere.npz"], "file not found"),
    (["run", "--resume", "nowhere"], "holds no run"),
    (["render", "demo", "-o", "/no/such/folder/g.mmd"], "no folder"),
    (["render", "demo", "-o", "/tmp"], "is a folder, not a file"),
    (["world", "show", "arena", "-o", "/no/such/folder/m.png"], "no folder"),
    (["run", "demo", "--out", "/etc/hostname"], "is a file, not a folder"),
    (["sweep", "demo", "--out", "/etc/hostname"], "is a file, not a folder"),
    (["sweep", "demo", "--seeds", "0-999999999"], "a sweep has at most 10,000"),
    (["sweep", "demo", "--seeds", "0-99999999999999999999999"], "out of range"),
    (["sweep", "demo", "--set", "leak.k=" + ",".join(["1"] * 20_000)], "at most 10,000"),
    (["sweep", "demo", "--workers", "100000"], "--workers must be in 1..256"),
    (["validate", "x\0y.yaml"], "NUL"),
    (["validate", "a" * 300 + ".yaml"], "too long"),
    (["validate", "/etc/passwd"], "must end in .yaml or .yml"),
]


@pytest.mark.parametrize(
    "args, words", BAD_ARGUMENTS, ids=[" ".join(a)[:40] for a, _ in BAD_ARGUMENTS]
)
def test_every_bad_argument_is_one_clean_error_with_exit_2(
    args, words, capsys, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)  # nothing may be written, and surely not in the checkout
    assert main(args) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err, err
    assert not list(tmp_path.iterdir())


def test_a_closed_pipe_ends_the_command_quietly():
    process = subprocess.Popen(
        [sys.executable, "-m", "appraisal_flow", "blocks"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    process.stdout.close()  # as `appraisal-flow blocks | head -1` does, once it has its line
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=60) == 141
    assert stderr == ""


def test_a_block_module_that_exits_on_import_is_a_located_error(tmp_path):
    (tmp_path / "quitter.py").write_text("raise SystemExit(0)\n")
    graph = tmp_path / "g.yaml"
    graph.write_text("blocks:\n  q: {type: 'quitter:Block'}\n")
    result = cli("validate", graph)
    assert result.returncode == 2, result.stdout
    assert result.stderr.startswith(f"{graph}:2:") and "cannot import module 'quitter'" in (
        result.stderr
    )


def test_the_readme_names_every_bundled_graph_and_world():
    from appraisal_flow.core.files import bundled_of

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for kind in ("graph", "world"):
        for name in bundled_of(kind, listed=True):
            assert f"`{name}`" in readme, f"README.md does not name the bundled {kind} {name}"
