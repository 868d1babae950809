import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))

import kcgmm  # noqa: E402  (PYTHONPATH=<build>/python, set by CTest)


@pytest.fixture(scope="session")
def hand():
    return kcgmm.load_model("hand")


@pytest.fixture
def rng():
    return np.random.default_rng(20240607)
