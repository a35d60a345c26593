"""Bad input raises ValueError / TypeError with the engine's message; never a panic."""

import numpy as np
import pytest

import fullcar

try:
    from hypothesis import given, settings, strategies as st
    from hypothesis.extra import numpy as hnp
except ImportError:  # pragma: no cover
    given = None


def test_fullcar_error_is_a_value_error():
    assert issubclass(fullcar.FullcarError, ValueError)
    with pytest.raises(fullcar.FullcarError, match="not stabilisable"):
        fullcar.lqr([[0, 1], [0, 0]], [[0], [0]], np.eye(2), [[1]])


@pytest.mark.parametrize("call,msg", [
    (lambda: fullcar.care([[np.nan]], [[1]], [[1]], [[1]]), "NaN"),
    (lambda: fullcar.care(np.eye(2), [[1]], np.eye(2), [[1]]), "rows"),
    (lambda: fullcar.care(np.eye(2), np.ones((2, 1)), [[1, 2], [0, 1]], [[1]]), "symmetric"),
    (lambda: fullcar.care(-np.eye(2), np.ones((2, 1)), np.eye(2), [[-1]]), "positive definite"),
    (lambda: fullcar.lyap(np.ones((2, 3)), np.eye(2)), "rows|square|columns"),
    (lambda: fullcar.model(vehicle={"sprung_mass_kg": -5}), "vehicle.sprung_mass_kg must be > 0, got -5"),
    (lambda: fullcar.model(kind="bus"), "unknown model kind 'bus'"),
    (lambda: fullcar.model(actuator="first_order", bandwidth_hz=0), "actuator.bandwidth_hz must be > 0"),
    (lambda: fullcar.simulate("no-such-scenario"), "unknown built-in scenario"),
    (lambda: fullcar.simulate({"sim": {"duration_s": 1}}), "missing field `road`"),
    (lambda: fullcar.balred(fullcar.model(), 99), "order"),
    (lambda: fullcar.c2d(fullcar.model(kind="quarter"), -1.0), "dt_s"),
    (lambda: fullcar.iso2631.weighted_rms([1.0, 2.0], -5.0), "must be > 0"),
    (lambda: fullcar.road.iso8608("Z", 10, 10), "Z"),
])
def test_bad_input_raises_value_error(call, msg):
    with pytest.raises(ValueError, match=msg):
        call()


@pytest.mark.parametrize("bad", ["text", [["a"]], np.array([[1 + 1j]]), None, object()])
def test_wrong_dtypes_raise_type_error(bad):
    with pytest.raises((TypeError, ValueError)):
        fullcar.lyap(bad, [[1.0]])


def test_non_contiguous_arrays_work():
    A = np.asfortranarray(-np.eye(3) + 0.1 * np.arange(9).reshape(3, 3))[:, ::1]
    Q = np.eye(6)[::2, ::2]
    X = fullcar.lyap(A, Q)
    assert np.allclose(A @ X + X @ A.T + Q, 0, atol=1e-10)


if given is not None:
    arrays = hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
                        elements=st.floats(allow_nan=True, allow_infinity=True, width=64))

    @settings(max_examples=150, deadline=None)
    @given(a=arrays, b=arrays, q=arrays)
    def test_fuzzed_arrays_never_crash(a, b, q):
        for f in (lambda: fullcar.care(a, b, q, None), lambda: fullcar.lyap(a, q), lambda: fullcar.dlyap(a, q),
                  lambda: fullcar.ctrb(a, b), lambda: fullcar.StateSpace(a, b, q, q).poles()):
            try:
                f()
            except (ValueError, TypeError):
                pass
