"""The picture on docs/explorer.md: a short exp2 run's report.html, opened in headless
Chromium at a 1,280 px window, its header, map and cursor panel, and first curves.

    python docs/explorer_picture.py            # writes docs/img/explorer.png

Rerun it when the explorer changes, from a checkout without uncommitted changes to the
code, graphs or sims (the header names the commit, and would say "+dirty"); the script
refuses otherwise. tests/test_browser.py runs it into a scratch folder, so it keeps working.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PICTURE = ROOT / "docs" / "img" / "explorer.png"
HEIGHT = 1500  # px of the page shown: the settings, the map beside the cursor, two curves


def make_run(folder: Path, steps: int = 1200) -> Path:
    """Run exp2 for ``steps`` steps into ``folder/exp2`` and write its report.html, whose
    header names the graph file as a reader's checkout holds it (``graphs/...``), not by
    this machine's absolute path."""
    sys.path.insert(0, str(ROOT))
    from appraisal_flow import rundir
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.reports.explorer import write_run_report
    from appraisal_flow.run import RunSettings, run_graph

    out = Path(folder) / "exp2"
    run_graph(assemble("exp2"), RunSettings(steps=steps, out=out, progress=False, report=False))
    info = rundir.read_json(out / rundir.RUN_JSON)
    info["graph_file"] = Path(info["graph_file"]).relative_to(ROOT).as_posix()
    rundir.write_run(out, info)
    write_run_report(out)
    return out


def make_picture(target: Path = PICTURE, steps: int = 1200) -> Path:
    """Run exp2 for ``steps`` steps in a scratch folder, open its report, screenshot it."""
    sys.path.insert(0, str(ROOT))
    from tests.browser_support import chromium, file_url, wait_for

    with tempfile.TemporaryDirectory() as folder:
        out = make_run(Path(folder), steps)
        with chromium() as driver:
            driver.set_window_size(1280, HEIGHT)
            driver.get(file_url(out / "report.html"))
            wait_for(driver, "return window.Bokeh && Bokeh.documents.length && "
                     "Bokeh.documents[0].is_idle")  # fmt: skip
            middle = steps // 2  # the cursor mid-run, the table around it
            driver.execute_script(
                f"Bokeh.documents[0].get_model_by_name('cursor').value = {middle}"
            )
            wait_for(driver, "return Bokeh.documents[0].get_model_by_name('cursor_panel')"
                     f".text.includes('step {middle:,}')")  # fmt: skip
            target.parent.mkdir(parents=True, exist_ok=True)
            driver.save_screenshot(str(target))
    return target


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    from appraisal_flow.rundir import source_commit

    commit = source_commit() or ""
    if commit.endswith("+dirty"):
        print(
            f"docs/explorer_picture.py: the checkout has uncommitted changes ({commit}); "
            "commit them first, so the picture's header names a commit",
            file=sys.stderr,
        )
        sys.exit(2)
    print(make_picture())
