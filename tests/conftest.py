import numpy as np
import pytest

import robots


@pytest.fixture(scope="session")
def cora() -> robots.Robot:
    return robots.load("cora")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
