import pytest

import auvsym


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
