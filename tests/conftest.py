import hashlib

import pytest
from hypothesis import settings

import auvsym

# The fuzz tests draw the same examples on every run, so the suite passes or fails the same way on every
# machine; `pytest --hypothesis-profile=explore` draws new ones (that is how the loader bugs were found).
settings.register_profile("deterministic", derandomize=True)
settings.register_profile("explore", derandomize=False, max_examples=1000)
settings.load_profile("deterministic")

#: True in the fast lane (``pytest -m "not slow"``): the fuzz tests draw fewer examples there.
FAST_LANE = False


def pytest_configure(config):
    global FAST_LANE
    FAST_LANE = "not slow" in (config.getoption("markexpr") or "")


def fuzz_examples(count: int) -> int:
    """How many examples a fuzz test draws: ``count``, or an eighth of it (at least 10) in the fast lane."""
    return max(10, count // 8) if FAST_LANE else count


@pytest.fixture(autouse=True)
def _no_remembered_plans(request, tmp_path_factory, monkeypatch):
    """Every test starts without the plans earlier runs of `auvsym dock` remembered (ocp.recall), in a folder
    of its own: a test of the cold path must not pass or fail by what ran before it."""
    folder = tmp_path_factory.getbasetemp() / "records" / hashlib.sha256(request.node.nodeid.encode()).hexdigest()
    monkeypatch.setattr("auvsym.ocp.recall.records_dir", lambda: folder)


@pytest.fixture(scope="session")
def cavr():
    return auvsym.load_vehicle("remus100_cavr")


@pytest.fixture(scope="session")
def prestero():
    return auvsym.load_vehicle("remus100_prestero")


@pytest.fixture(scope="session")
def model6(cavr):
    return auvsym.build_model(cavr, dof=6)


@pytest.fixture(scope="session")
def model3(cavr):
    return auvsym.build_model(cavr, dof=3)
