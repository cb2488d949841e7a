"""Without the optional extras (the README's ``.[test]`` or ``.[docs]`` install): every
bundled graph validates, what needs an extra said as a note, and the docs pages build. The
extras are hidden in a fresh process (``sys.modules[name] = None``), not uninstalled."""

from __future__ import annotations

import subprocess
import sys

from tests.support import ROOT

RL_EXTRA = ("stable_baselines3", "torch", "gymnasium")
HIDE = f"import sys\nfor name in {RL_EXTRA!r}:\n    sys.modules[name] = None\n"


def without_rl(code: str) -> subprocess.CompletedProcess:
    """``code`` run by Python in the checkout's top, the rl extra not importable."""
    return subprocess.run(
        [sys.executable, "-c", HIDE + code],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )


def appraisal_flow_without_rl(*args: str) -> subprocess.CompletedProcess:
    return without_rl(f"from appraisal_flow.cli import main\nsys.exit(main({list(args)!r}))")


def test_every_bundled_graph_validates_without_the_rl_extra_with_a_note_for_rl_policy():
    graphs = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "graphs").glob("*.yaml"))
    done = appraisal_flow_without_rl("validate", *graphs)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    assert "graphs/rl_policy.yaml: ok" in done.stdout
    notes = [line for line in done.stdout.splitlines() if ": note: " in line]
    assert len(notes) == 1, done.stdout
    assert notes[0].startswith("graphs/rl_policy.yaml:10:3: note: block 'pilot':")
    assert "'stable_baselines3', not installed" in notes[0]
    assert "pip install -e '.[rl]'" in notes[0]


def test_a_graph_that_needs_the_rl_extra_is_still_refused_by_run_without_it(tmp_path):
    done = appraisal_flow_without_rl(
        "run", "graphs/rl_policy.yaml", "--steps", "2", "--out", str(tmp_path / "run")
    )
    assert done.returncode == 2, done.stdout + done.stderr
    assert "graphs/rl_policy.yaml:10:3: block 'pilot': a model file needs" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "run").exists()


def test_the_docs_model_pages_are_made_without_the_rl_extra():
    code = (
        f"sys.path.insert(0, {str(ROOT / 'docs')!r})\n"
        "import pages\n"
        "assert '## `rl-policy`' in pages.models_page()\n"
        "assert 'rl-policy' in pages.model_pages()\n"
        "assert 'policy' in pages.blocks_page()\n"
    )
    done = without_rl(code)
    assert done.returncode == 0, done.stderr
