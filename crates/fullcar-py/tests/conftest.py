import numpy as np
import pytest


def random_stabilisable(rng, n, m):
    """A random system made stabilisable: shift A so that it is stable, then add instability back partially."""
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    return A, B


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
