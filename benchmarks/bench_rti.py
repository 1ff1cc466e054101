"""Issue 19's real-time iteration at N = 100: the active-set feedback against the plain HPIPM feedback, paired.

Three schemes (:class:`auvsym.ocp.realtime.RealTimeIteration`: ``predictor=False``, the plain HPIPM feedback;
``predictor=True, expect=False``, the active-set feedback from the shifted last active set; and the default,
``expect=True``, its active set repaired in the preparation for the expected measurement) take the
same samples in the same run, interleaved sample by sample so that the machine's load falls on all alike:
one iteration per sample from the shifted optimum of D1 and D2 (N = 100), the measurement 5 cm / 0.5 deg
off, ``SAMPLES`` samples (default 20) repeated ``REPEATS`` times (default 3) from a fresh scheme. Printed:
the medians of the preparation, the feedback and their sum (the whole iteration), the QP iterations (HPIPM's,
or the active sets tried), the feedbacks answered without HPIPM and the fallbacks, every time's ratio
plain / active-set, and the load average before and after.

OpenBLAS runs on one thread here (``OPENBLAS_NUM_THREADS=1`` unless set): a real-time process owns one
core, and on two shared cores OpenBLAS's second thread makes the banded Cholesky ~4x slower (0.7 ms against
3 ms measured). Run: ``PYTHONPATH=. python benchmarks/bench_rti.py [D1] [D2]``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads OpenBLAS (module docstring)

import math  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402

from auvsym import ocp  # noqa: E402
from auvsym.ocp import library  # noqa: E402
from auvsym.ocp.guess import autopilot_guess  # noqa: E402
from auvsym.ocp.realtime import RealTimeIteration  # noqa: E402
from auvsym.ocp.verify import resampled  # noqa: E402

SAMPLES = int(os.environ.get("SAMPLES", 20))
REPEATS = int(os.environ.get("REPEATS", 3))


def _load() -> str:
    return "load average {:.2f} / {:.2f} / {:.2f} (1/5/15 min, 2 shared cores)".format(*os.getloadavg())


def cases():
    """D1 and D2 at N = 100, as bench_ocp.py's I19 builds them."""
    base = ocp.load_scenario("default")
    yield "D1", base.with_changes(initial={"vertical": 0.0}, discretisation={"intervals": 100})
    yield "D2", base.with_changes(limits={"pitch_max": math.radians(30)}, discretisation={"intervals": 100})


def measurements(problem, plan):
    """The samples: (shifted plan, measured state) pairs, the measurement 5 cm deeper and 0.5 deg off."""
    nx = problem.dyn.nx
    for k in range(SAMPLES):
        shifted = resampled(problem, plan, 0.5 + 0.05 * k)
        x0 = shifted.X[0, :nx].copy()
        x0[problem.index("z")] += 0.05
        if "psi" in problem.dyn.state_names:
            x0[problem.index("psi")] += math.radians(0.5)
        yield shifted, x0


SCHEMES = {"plain HPIPM feedback": dict(predictor=False),
           "active-set, shifted set": dict(predictor=True, expect=False),
           "active-set, expected": dict(predictor=True, expect=True)}


def paired(problem, plan):
    """The schemes over the samples, interleaved; per scheme the rows (preparation, feedback, QP iterations,
    answered without HPIPM) and the largest difference of the active-set iterates to the plain ones (relative
    to the step)."""
    nx = problem.dyn.nx
    rows = {label: [] for label in SCHEMES}
    difference = 0.0
    for _ in range(REPEATS):
        schemes = {label: RealTimeIteration(problem, **options) for label, options in SCHEMES.items()}
        for shifted, x0 in measurements(problem, plan):
            steps = {}
            for label, rti in schemes.items():
                prepared = rti.prepare(shifted.w, shifted.w, plan.current, shift=0.05)
                step = rti.feedback(prepared, x0, shifted.X[0, nx:], shifted.T)
                rows[label].append((step.preparation_time, step.feedback_time, step.qp_iterations, step.predicted))
                steps[label] = step
            plain = steps["plain HPIPM feedback"]
            difference = max(difference, *(float(np.max(np.abs(s.w - plain.w))) / plain.step for s in steps.values()))
    return {k: np.array(v, float) for k, v in rows.items()}, difference


def report(rows, difference):
    """Print the medians, the ratios plain / active-set and the fallbacks."""
    medians = {label: (np.median(r[:, 0]), np.median(r[:, 1]), np.median(r[:, 0] + r[:, 1]), np.median(r[:, 2]))
               for label, r in rows.items()}
    plain = medians["plain HPIPM feedback"]
    for label, r in rows.items():
        prep, feedback, whole, its = medians[label]
        print(f"    {label:24s} preparation {prep * 1e3:6.2f} ms, feedback {feedback * 1e3:6.2f} ms (p90 "
              f"{np.percentile(r[:, 1], 90) * 1e3:5.1f}), whole iteration {whole * 1e3:6.2f} ms, QP iterations "
              f"{its:3.0f}")
        if label != "plain HPIPM feedback":
            answered = int(r[:, 3].sum())
            print(f"    {'':24s} {answered}/{len(r)} feedbacks without HPIPM, {len(r) - answered} HPIPM fallbacks; "
                  f"plain / this: preparation "
                  f"{plain[0] / prep:.2f}x, feedback {plain[1] / feedback:.1f}x, whole iteration "
                  f"{plain[2] / whole:.2f}x")
    print(f"    largest iterate difference to the plain feedback {difference:.1e} of the step (HPIPM's tolerance)")


def main(selected):
    print(f"bench_rti start ({SAMPLES} samples x {REPEATS} repeats, OPENBLAS_NUM_THREADS="
          f"{os.environ['OPENBLAS_NUM_THREADS']}): {_load()}")
    for name, scenario in cases():
        if selected and name not in selected:
            continue
        problem = library._problem(scenario)  # the problem (and compiled derivatives) the library path uses
        plan = ocp.Solver(problem, "ipopt").solve(autopilot_guess(problem), check=False)
        print(f"{name} (N = {problem.N}), {_load()}")
        report(*paired(problem, plan))
    print(f"bench_rti end: {_load()}")


if __name__ == "__main__":
    main(sys.argv[1:])
