"""Compiler flags of the docking stage derivatives: compile time and solve time side by side.

The first ``auvsym dock`` on a machine compiles the stage derivatives (``ocp/derivatives.py``); the flags
trade that one-off compile against every later solve. For each flag set, in a fresh process with an
empty compile cache of its own: the compile of the default scenario's stage derivatives (N = 100, the
horizon ``auvsym dock`` sizes for it), then ``--solves`` cold IPOPT solves from the autopilot guess
(median CPU-bound wall time; iterations and cost must agree between flag sets, the code is the same).
Printed: compile, solve, and the first run's total (compile + one solve), each as a ratio to the
flags the library uses (``auvsym.codegen.build.FAST_BUILD_FLAGS``), measured in the same run.

Run: ``python benchmarks/bench_build_flags.py [O0 O1 O2 ...] [--solves K]`` (about a minute per flag
set; -O3 several).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def child(level: str, solves: int) -> None:
    """Compile and solve with ``level`` in this process; print one JSON line."""
    from auvsym.codegen import build
    from auvsym.ocp import derivatives, load_scenario
    from auvsym.ocp.guess import autopilot_guess
    from auvsym.ocp.problem import DockingProblem
    from auvsym.ocp.solve import Solver

    derivatives.FAST_BUILD_FLAGS = (level, *build.FAST_BUILD_FLAGS[1:])  # read when the build runs
    problem = DockingProblem(load_scenario("default"), intervals=100)
    start = time.perf_counter()
    derivatives.compiled_stage_derivatives(problem)
    compile_time = time.perf_counter() - start
    solver = Solver(problem)
    guess = autopilot_guess(problem)
    runs = [solver.solve(guess) for _ in range(solves)]
    print(json.dumps({"compile": compile_time, "solve": statistics.median(r.solve_time for r in runs),
                      "iterations": runs[0].iterations, "cost": runs[0].cost}))


def measure(level: str, solves: int) -> dict:
    """One flag set in a fresh process with an empty cache of its own."""
    with tempfile.TemporaryDirectory(prefix="bench-flags-") as cache:
        env = {**os.environ, "AUVSYM_CACHE_DIR": cache}
        done = subprocess.run([sys.executable, __file__, f"--child={level}", "--solves", str(solves)],
                              capture_output=True, text=True, env=env, check=False)
    if done.returncode != 0:
        sys.exit(f"{level}: failed ({done.returncode})\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("levels", nargs="*", default=["O0", "O1", "O2"],
                        help="optimisation levels, without the dash (O0 O1 O2 O3 Os)")
    parser.add_argument("--solves", type=int, default=3, help="cold solves per flag set (default 3)")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child, args.solves)
        return
    from auvsym.codegen.build import FAST_BUILD_FLAGS

    reference = FAST_BUILD_FLAGS[0]
    levels = list(dict.fromkeys([reference, *(f"-{level.lstrip('-')}" for level in args.levels)]))
    print(f"stage derivatives of the default scenario, N = 100: compile (empty cache) and median of {args.solves} "
          f"cold IPOPT solves; 2 shared cores, load average {os.getloadavg()[0]:.1f} at the start; "
          f"ratios to {reference} (the library's flags), same run")
    results = {level: measure(level, args.solves) for level in levels}
    base = results[reference]
    print(f"{'flags':6s} {'compile':>16s} {'solve':>16s} {'first run':>16s}  iterations, cost")
    for level, r in results.items():
        first, base_first = r["compile"] + r["solve"], base["compile"] + base["solve"]
        print(f"{level:6s} {r['compile']:7.1f} s ({r['compile'] / base['compile']:4.2f}x) "
              f"{r['solve']:7.3f} s ({r['solve'] / base['solve']:4.2f}x) "
              f"{first:7.1f} s ({first / base_first:4.2f}x)  {r['iterations']}, {r['cost']:.6f}")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
