import matplotlib
import pytest

matplotlib.use("Agg")

from wingctl import WingParams


@pytest.fixture(scope="session")
def params() -> WingParams:
    return WingParams()
