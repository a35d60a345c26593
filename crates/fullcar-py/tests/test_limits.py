"""Documented limits: a size beyond its limit is a ValueError at once, never an
abort of the interpreter or a minute-long call that ignores Ctrl-C."""

import time

import numpy as np
import pytest

import fullcar

N = 3000  # above the dense-solver limit (500); n = 1000 used to take 27 s


def _quick(call, match):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        call()
    assert time.perf_counter() - start < 5.0


@pytest.mark.parametrize("name,call", [
    ("care", lambda A, B: fullcar.care(A, B, np.eye(N), np.eye(1))),
    ("lyap", lambda A, B: fullcar.lyap(A, np.eye(N))),
    ("dlyap", lambda A, B: fullcar.dlyap(0.5 * np.eye(N), np.eye(N))),
    ("hsvd", lambda A, B: fullcar.hsvd(fullcar.StateSpace(A, B, np.ones((1, N)), np.zeros((1, 1))))),
])
def test_dense_solvers_refuse_orders_above_the_limit(name, call):
    A = -np.eye(N)
    B = np.ones((N, 1))
    _quick(lambda: call(A, B), r"at most 500 rows and columns")


def test_the_limit_itself_is_accepted():
    n = 500
    X = fullcar.lyap(-np.eye(n), 2.0 * np.eye(n))
    # A X + X A' + Q = 0 with A = -I, Q = 2 I: X = I.
    np.testing.assert_allclose(X, np.eye(n), atol=1e-10)


def test_iso8608_refuses_a_step_that_needs_terabytes():
    # dx_m = 1e-12 asked for 800 TB and aborted the interpreter.
    _quick(lambda: fullcar.road.iso8608("C", 100.0, 20.0, dx_m=1e-12), r"dx_m .*at most 16777216")


def test_a_huge_mpc_horizon_is_refused():
    scenario = {"road": {"kind": "bump", "height_m": 0.05, "width_s": 0.1, "speed_mps": 10.0},
                "controller": {"kind": "mpc", "horizon": 2**31}, "sim": {"duration_s": 0.1}}
    _quick(lambda: fullcar.simulate(scenario), r"controller.horizon must be between 1 and 500, got 2147483648")


def test_a_degenerate_bump_width_is_a_value_error_not_an_internal_error():
    scenario = {"road": {"kind": "bump", "height_m": 0.05, "width_s": 5e-324, "speed_mps": 10.0},
                "controller": {"kind": "skyhook", "semi_active": True, "c_max_ns_per_m": 5000.0},
                "sim": {"duration_s": 0.1}}
    with pytest.raises(ValueError, match=r"road.width_s must be >= 1e-6 s, got 5e-324") as e:
        fullcar.simulate(scenario)
    assert "internal error" not in str(e.value)


def test_a_run_above_the_memory_budget_is_refused_before_it_runs():
    scenario = {"road": {"kind": "bump", "height_m": 0.05, "width_s": 0.1, "speed_mps": 10.0},
                "controller": {"kind": "passive"}, "sim": {"duration_s": 50000.0}}
    _quick(lambda: fullcar.simulate(scenario), r"GiB.*at most 4 GiB")
