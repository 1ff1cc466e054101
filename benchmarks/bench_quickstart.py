"""First contact: the CLI's first answer, and the README's quick start (command 1) on a fresh machine.

Two parts, in one run:

1. ``auvsym --help`` and ``auvsym COMMAND --help`` of every command, each a fresh process, median of
   ``--runs``, against the baseline measured in the same run, ``python -c "import numpy"`` (issue 15
   asks for at most 3x: the help imports no numerical library).
2. Unless ``--help-only``: quick start command 1 as a new user runs it, in a fresh clone of this
   repository's HEAD: a new virtual environment, ``pip install -e .`` (``--no-pip-cache``: pip downloads
   everything, as on a machine that never installed these packages), an empty compile cache (a private
   ``AUVSYM_CACHE_DIR``), then ``auvsym dock --plot docking_plots`` three times: the first run (CasADi's
   virtual machine while the C is compiled in the background), the wait for that build, the second run
   (compiled) and a third (warm). The README's quick start quotes this split.

Run: ``python benchmarks/bench_quickstart.py [--runs R] [--help-only] [--no-pip-cache]`` (needs the package
index for part 2).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(command: list[str], **kwargs) -> tuple[float, str]:
    """Wall time [s] of ``command`` and what it printed (both streams); a failed command stops the benchmark."""
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False, **kwargs)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    return elapsed, done.stdout + done.stderr


def commands() -> list[str]:
    """The CLI's subcommands, from its command table (importing it loads no numerical library)."""
    sys.path.insert(0, str(ROOT))
    from auvsym.cli import COMMANDS

    return sorted(COMMANDS)


def help_part(python: str, runs: int) -> None:
    """Median wall time of each ``--help`` against ``import numpy``."""
    baseline = statistics.median(timed([python, "-c", "import numpy"])[0] for _ in range(runs))
    print(f"CLI help, median of {runs} fresh processes (load average {os.getloadavg()[0]:.1f}); "
          f"baseline python -c 'import numpy' {baseline:.3f} s")
    for args in ([], *([name] for name in commands())):
        median = statistics.median(timed([python, "-m", "auvsym", *args, "--help"])[0] for _ in range(runs))
        label = " ".join(["auvsym", *args, "--help"])
        print(f"  {label:32s} {median:.3f} s ({median / baseline:.2f}x the baseline)")


def quickstart_part(no_pip_cache: bool) -> None:
    """Quick start command 1 in a fresh clone, split into install, first run, build wait, later runs."""
    with tempfile.TemporaryDirectory(prefix="bench-quickstart-") as folder:
        clone = Path(folder) / "auvsym"
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        env = {**os.environ, "AUVSYM_CACHE_DIR": str(Path(folder) / "cache"), "MPLBACKEND": "Agg"}
        env.pop("PYTHONPATH", None)
        if no_pip_cache:
            env["PIP_NO_CACHE_DIR"] = "1"
        venv_time, _ = timed([sys.executable, "-m", "venv", ".venv"], cwd=clone, env=env)
        python = str(clone / ".venv" / "bin" / "python")
        install_time, _ = timed([python, "-m", "pip", "install", "-q", "-e", "."], cwd=clone, env=env)
        dock = [str(clone / ".venv" / "bin" / "auvsym"), "dock", "--plot", "docking_plots"]
        first, first_out = timed(dock, cwd=clone, env=env)
        wait = _wait_for_background_build(Path(env["AUVSYM_CACHE_DIR"]))
        second, _ = timed(dock, cwd=clone, env=env)
        third, _ = timed(dock, cwd=clone, env=env)
        said = [line for line in first_out.splitlines() if "background" in line or "virtual machine" in line]
        print(f"quick start command 1, fresh clone, empty compile cache, pip cache {'off' if no_pip_cache else 'on'} "
              f"(load average {os.getloadavg()[0]:.1f} at the end)")
        print(f"  venv + pip install -e .     {venv_time + install_time:6.1f} s")
        print(f"  first auvsym dock (figures) {first:6.1f} s")
        print(f"  = command 1 end to end      {venv_time + install_time + first:6.1f} s")
        print(f"  background build, after it  {wait:6.1f} s more")
        print(f"  second run (compiled)       {second:6.1f} s")
        print(f"  third run (warm)            {third:6.1f} s")
        for line in said:
            print(f"  first run said: {line.strip()}")


def _wait_for_background_build(cache: Path, timeout: float = 900.0) -> float:
    """Seconds until no background build holds a lock in ``cache`` (the first run's build finished)."""
    start = time.perf_counter()
    while any(cache.glob("*/.building-*")) and time.perf_counter() - start < timeout:
        time.sleep(0.2)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="fresh processes per --help (default 5)")
    parser.add_argument("--help-only", action="store_true", help="time the CLI's help only (no install)")
    parser.add_argument("--no-pip-cache", action="store_true", help="pip downloads every package")
    args = parser.parse_args()
    help_part(sys.executable, args.runs)
    if not args.help_only:
        quickstart_part(args.no_pip_cache)


if __name__ == "__main__":
    main()
