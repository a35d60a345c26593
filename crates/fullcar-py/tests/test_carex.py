"""fullcar.care on ill-conditioned CAREX-style families against their closed
forms (carex_cases.py; the full table is benches/carex.py -> BENCHMARKS.md).
The tolerance, 1e-13 relative (about 500 eps), is a fixed target for a
backward-stable, well-scaled solver on these well-posed cases; scipy's
solve_continuous_are misses it on carex-4.1 for eps <= 1e-5 (BENCHMARKS.md)."""

import numpy as np
import pytest

import fullcar
from carex_cases import badly_scaled, carex_4_1, cheap_control, near_axis, rel_error, residual


@pytest.mark.parametrize("make,param", [
    (carex_4_1, 1e-2), (carex_4_1, 1e-4), (carex_4_1, 1e-6),
    (cheap_control, 1e-4), (cheap_control, 1e-8), (cheap_control, 1e-12),
    (near_axis, 1e-6), (near_axis, 1e-12),
    (badly_scaled, 4), (badly_scaled, 8), (badly_scaled, 12),
])
def test_care_matches_the_closed_form(make, param):
    A, B, Q, R, X_true = make(param)
    X, L, G = fullcar.care(A, B, Q, R)
    assert rel_error(X, X_true) < 1e-13
    assert residual(A, B, Q, R, X) < 1e-13
    assert np.all(np.real(L) < 0)
    assert np.allclose(G, np.linalg.solve(R, B.T @ X), rtol=1e-10, atol=0)


def test_beyond_working_precision_is_a_clear_error_not_a_wrong_answer():
    # R = 1e-16: B R^-1 B' is 1e16 against Q = I; scipy refuses it too.
    A, B, Q, R, X_true = cheap_control(1e-16)
    try:
        X, _, _ = fullcar.care(A, B, Q, R)
    except fullcar.FullcarError as e:
        # the Hamiltonian eigenvalue -1 is within 1e-8 ||H|| of the axis only
        # because ||H|| is 1.6e8: reported as bad scaling, not as an axis mode
        assert "badly scaled" in str(e)
    else:
        assert rel_error(X, X_true) < 1e-8
