"""The run explorer's figures: report.html of a long exp1 run, its size, how long writing it
takes, and how long it takes to open in headless Chromium (until Bokeh has drawn it).

    python benchmarks/bench_report.py                  # runs exp1 for 1,000,000 steps first
    python benchmarks/bench_report.py --run RUN_DIR    # an existing run instead
    python benchmarks/bench_report.py --repeat 5

Prints figures (medians over --repeat); asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--run", type=Path, help="an existing run directory")
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    run = args.run
    if run is None:
        run = Path(tempfile.mkdtemp(prefix="bench-report-")) / "exp1"
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "appraisal_flow", "run", "exp1", "--steps", str(args.steps),
             "--out", str(run), "--quiet", "--no-report"],
            check=True,
        )  # fmt: skip
        print(f"exp1, {args.steps:,} steps: ran in {time.perf_counter() - start:.0f} s")
    writes, page = [], run / "bench-report.html"
    for _ in range(args.repeat):
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "appraisal_flow", "report", str(run), "-o", str(page)],
            check=True,
            capture_output=True,
        )
        writes.append(time.perf_counter() - start)
    size = page.stat().st_size
    print(f"report.html of {run}: {size / 1e6:.2f} MB ({size:,} bytes)")
    print(f"appraisal-flow report (a fresh process, median of {args.repeat}): "
          f"{statistics.median(writes):.2f} s")  # fmt: skip
    opens = open_times(page, args.repeat)
    if opens:
        median, low, high = statistics.median(opens), min(opens), max(opens)
        print(f"open in headless Chromium until drawn (median of {args.repeat}): "
              f"{median:.2f} s (min {low:.2f}, max {high:.2f})")  # fmt: skip


def open_times(page: Path, repeat: int) -> list[float]:
    """Seconds from navigation start until the Bokeh document is idle (every figure drawn),
    in a fresh tab each time."""
    from tests.browser_support import chromium, file_url, missing, wait_for

    why = missing()
    if why:
        print(f"open time not measured: {why}")
        return []
    times = []
    with chromium() as driver:
        for _ in range(repeat):
            driver.get("about:blank")
            driver.get(file_url(page))
            wait_for(
                driver,
                "return window.Bokeh && Bokeh.documents.length && Bokeh.documents[0].is_idle",
                timeout=120,
            )
            times.append(driver.execute_script("return performance.now()") / 1000)
    return times


if __name__ == "__main__":
    main()
