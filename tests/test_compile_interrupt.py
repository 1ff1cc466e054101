"""Ctrl-C during a compile acts at once: the compiler processes (the driver and what it started) are
killed, the process exits, and no cache entry is left. A real SIGINT interrupts a real compile, made
slow and observable by a fake compiler (``$CC``) that records its process ids and waits on a child, as
``cc`` waits on ``cc1``."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(os.name != "posix", reason="POSIX signals and process groups")

#: Far longer than the generous bound below: an implementation that waits for the compiler fails.
COMPILE_SECONDS = 60
#: A generous bound on the exit after SIGINT (the target is 2 s; waiting for a compile takes 60 s).
EXIT_BOUND = 15.0

_FAKE_CC = """\
#!/bin/sh
if [ "$1" = "--version" ]; then echo "slowcc 1.0 (auvsym test)"; exit 0; fi
echo $$ >> "$SLOWCC_PIDS"
sleep {seconds} &
echo $! >> "$SLOWCC_PIDS"
wait
"""

_COMPILE_FUNCTIONS = """\
import casadi as ca
from auvsym.codegen import compile_functions
x = ca.SX.sym("x", 2)
compile_functions([ca.Function(f"probe{k}", [x], [k * ca.sin(x)]) for k in range(4)])
"""


def _running(pid: int) -> bool:
    """True while ``pid`` is a live process (a zombie waiting for its parent counts as gone)."""
    try:
        status = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    except OSError:  # no /proc: ask the kernel
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True
    return status.rsplit(")", 1)[1].split()[0] != "Z"


def _interrupt(tmp_path: Path, argv: list[str], compilers: int) -> tuple[subprocess.CompletedProcess, float, list[int]]:
    """Start ``argv`` with the fake compiler, send SIGINT once ``compilers`` compiles run, and wait for
    the exit. Returns (the finished process, seconds from SIGINT to exit, the compiler process ids)."""
    cc = tmp_path / "slowcc"
    cc.write_text(_FAKE_CC.format(seconds=COMPILE_SECONDS))
    cc.chmod(0o755)
    pids_file = tmp_path / "pids"
    env = {**os.environ, "CC": str(cc), "SLOWCC_PIDS": str(pids_file), "AUVSYM_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": str(REPO)}
    # SIGINT back to its default in the child, as on a terminal: a suite started as a background job (``&``
    # in a script) inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler
    child = subprocess.Popen(argv, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))

    def pids():
        return [int(line) for line in pids_file.read_text().split()] if pids_file.exists() else []

    try:
        deadline = time.monotonic() + 120
        while len(pids()) < 2 * compilers:  # each compile: the driver and its child
            assert child.poll() is None, child.communicate()
            assert time.monotonic() < deadline, "the compiles never started"
            time.sleep(0.05)
        time.sleep(0.2)  # well inside the compile
        os.kill(child.pid, signal.SIGINT)
        start = time.monotonic()
        try:
            out, err = child.communicate(timeout=EXIT_BOUND)
        except subprocess.TimeoutExpired:
            pytest.fail(f"still running {EXIT_BOUND} s after Ctrl-C")
        elapsed = time.monotonic() - start
        deadline = time.monotonic() + 5  # what the driver started may take a moment to be reaped
        while any(_running(pid) for pid in pids()) and time.monotonic() < deadline:
            time.sleep(0.05)
        return subprocess.CompletedProcess(argv, child.returncode, out, err), elapsed, pids()
    finally:
        for pid in [child.pid, *pids()]:
            try:
                os.killpg(pid, signal.SIGKILL)
            except OSError:
                pass
        child.wait()


def _assert_no_entry(cache: Path) -> None:
    left = sorted(str(p.relative_to(cache)) for p in cache.rglob("*") if p.is_file() or p.name.startswith(".build"))
    assert left == [], f"partial cache entries left: {left}"


@pytest.mark.slow
def test_ctrl_c_stops_compiles_running_in_threads(tmp_path):
    run, elapsed, pids = _interrupt(tmp_path, [sys.executable, "-c", _COMPILE_FUNCTIONS], compilers=2)
    assert run.returncode == -signal.SIGINT and "KeyboardInterrupt" in run.stderr
    assert len(pids) == 4, "the compiles queued behind the running two must not start"
    assert [pid for pid in pids if _running(pid)] == []
    assert elapsed < EXIT_BOUND
    _assert_no_entry(tmp_path / "cache")


@pytest.mark.slow
def test_ctrl_c_during_auvsym_generate_exits_130_and_kills_the_compiler(tmp_path):
    argv = [sys.executable, "-m", "auvsym", "generate", "remus100_prestero", "--dof", "3", "--out", "gen"]
    run, elapsed, pids = _interrupt(tmp_path, argv, compilers=1)
    assert run.returncode == 130 and run.stderr.strip().splitlines()[-1] == "auvsym generate: interrupted"
    assert [pid for pid in pids if _running(pid)] == []  # the driver's child too, not only the driver
    assert elapsed < EXIT_BOUND
    _assert_no_entry(tmp_path / "cache")


def test_a_set_stop_event_kills_a_compile_in_a_thread(tmp_path, monkeypatch):
    import threading

    from auvsym.codegen.cache import CompileStopped, cached_library

    cc = tmp_path / "slowcc"
    cc.write_text(_FAKE_CC.format(seconds=COMPILE_SECONDS))
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("SLOWCC_PIDS", str(tmp_path / "pids"))
    stop, failures = threading.Event(), []

    def compile_in_a_thread():
        try:
            cached_library("int f(void) { return 1; }", tmp_path / "cache", stop=stop)
        except CompileStopped as exc:
            failures.append(exc)

    worker = threading.Thread(target=compile_in_a_thread)
    worker.start()
    while len((tmp_path / "pids").read_text().split() if (tmp_path / "pids").exists() else []) < 2:
        time.sleep(0.02)
    stop.set()
    worker.join(timeout=EXIT_BOUND)
    assert not worker.is_alive() and len(failures) == 1
    pids = [int(p) for p in (tmp_path / "pids").read_text().split()]
    deadline = time.monotonic() + 5
    while any(_running(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert [pid for pid in pids if _running(pid)] == []
    _assert_no_entry(tmp_path / "cache")
    with pytest.raises(CompileStopped):  # a stopped compile does not start another compiler
        cached_library("int g(void) { return 2; }", tmp_path / "cache", stop=stop)
