"""Generated-code benchmark: compiled RHS, Jacobians, a 100,000-step rollout, cold and warm builds.

Run ``python benchmarks/bench_codegen.py`` (or ``auvsym bench``). Every figure is printed next to its
target and, where one exists, to the plain-numpy baseline (:class:`auvsym.codegen.benchmark.NumpyModel`)
timed in the same run.
"""

from auvsym.codegen.benchmark import format_report, run_benchmarks

if __name__ == "__main__":
    for dof in (6, 3):
        print(format_report(run_benchmarks("remus100_cavr", dof=dof)))
        print()
