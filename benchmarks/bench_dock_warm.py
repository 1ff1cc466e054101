"""The warm main job: ``auvsym dock`` (default scenario) end to end, with and without its figures.

Every run is a fresh process, as a user's second run is: the compiled stage derivatives and loops are
in the cache (a first run with ``--wait-for-build`` puts them there, untimed), nothing else carries
over but the plan that first run remembered (``ocp.recall``), which the two default configurations
start from; the third solves from the autopilot guess (``--cold``), as for a request never planned
before. Each configuration runs ``RUNS`` times (default 3); printed are the median wall time of the
process, measured from outside, and the median of each phase that ``auvsym dock --timings`` reports.
The baseline, measured in the same run, is ``python -c "import numpy"``: on a shared machine the ratio
says more than the seconds. Run: ``PYTHONPATH=. python benchmarks/bench_dock_warm.py [RUNS]``.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time


def wall(command: list[str]) -> tuple[float, str]:
    """Wall time [s] of ``command`` and its standard output; a failed run stops the benchmark."""
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return elapsed, done.stdout


def phases(output: str) -> dict[str, float]:
    """The ``--timings`` block of a dock run: phase -> seconds."""
    block = output[output.index("timings (wall):"):].splitlines()[1:]
    return {line.split()[0]: float(line.split()[1]) for line in block}


def main(runs: int) -> None:
    dock = [sys.executable, "-m", "auvsym", "dock", "--timings"]
    with tempfile.TemporaryDirectory(prefix="bench-dock-") as folder:
        plots = os.path.join(folder, "plots")
        wall([*dock, "--wait-for-build", "--plot", plots])  # untimed: fills the cache if it is not warm
        baseline = statistics.median(wall([sys.executable, "-c", "import numpy"])[0] for _ in range(runs))
        print(f"warm auvsym dock, default scenario, median of {runs} runs (2 shared cores; load average "
              f"{os.getloadavg()[0]:.1f} at the start)")
        print(f"baseline python -c 'import numpy': {baseline:.2f} s")
        for label, extra in (("no plots (--no-plot)", ["--no-plot"]), ("with plots", []),
                             ("cold, no plots", ["--cold", "--no-plot"])):
            walls, splits = [], []
            for _ in range(runs):
                elapsed, output = wall([*dock, *extra, "--plot", plots])
                walls.append(elapsed)
                splits.append(phases(output))
            median = statistics.median(walls)
            split = ", ".join(f"{name} {statistics.median(s[name] for s in splits):.2f}" for name in splits[0])
            print(f"{label:21s} {median:5.2f} s wall ({median / baseline:4.1f}x the baseline; runs "
                  f"{', '.join(f'{w:.2f}' for w in walls)})")
            print(f"{'':21s} split [s]: {split}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
