"""The Monte-Carlo study on a Dask cluster (a LocalCluster here) gives the runs the local path gives."""

import pytest
from dask.distributed import LocalCluster

from auvsym import ocp
from auvsym.ocp.study import StudyOptions, run_study


@pytest.fixture(scope="module")
def small():
    return ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})


@pytest.mark.slow  # a local cluster starts: a few seconds
def test_dask_study_matches_the_local_study(small):
    options = StudyOptions(range=(15.0, 20.0), depth_offset=1.0, speed=(0.8, 1.0), current_speed=0.05)
    local = run_study(small, runs=2, seed=11, options=options)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        remote = run_study(small, runs=2, seed=11, options=options, dask_address=cluster.scheduler_address)
    assert [c["index"] for c in remote.cases] == [c["index"] for c in local.cases]
    for a, b in zip(local.cases, remote.cases, strict=True):
        # The same seeded case, solved and verified the same way on a worker: same outcome, same numbers.
        for key in ("range", "depth_offset", "converged", "captured", "iterations"):
            assert a[key] == b[key], key
        assert a["radial"] == pytest.approx(b["radial"], rel=1e-9, abs=1e-12)
    assert remote.capture_probability == local.capture_probability


@pytest.mark.slow
def test_dask_study_interrupted_keeps_the_finished_runs(small, monkeypatch):
    import dask.distributed

    options = StudyOptions(range=(15.0, 20.0), depth_offset=1.0, speed=(0.8, 1.0), current_speed=0.05)
    real_as_completed, first = dask.distributed.as_completed, []

    def ctrl_c_after_the_first_run(futures):  # the Ctrl-C lands while the client waits for the second run
        for future in real_as_completed(futures):
            first.append(future.result()["index"])
            yield future
            raise KeyboardInterrupt

    monkeypatch.setattr(dask.distributed, "as_completed", ctrl_c_after_the_first_run)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        result = run_study(small, runs=3, seed=11, options=options, dask_address=cluster.scheduler_address)
    indices = [c["index"] for c in result.cases]
    assert result.interrupted and first[0] in indices
    assert indices == sorted(set(indices)) and len(indices) < 3  # one worker thread: the last case was cancelled
