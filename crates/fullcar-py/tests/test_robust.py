"""Hypothesis: every array-, scalar- and dict-taking function, fed arbitrary
shapes, dtypes, memory layouts, NaN/Inf and nonsense, either returns or
raises ValueError / TypeError; never a crash, PanicException (a
BaseException, so it would escape the ``except`` below) or OverflowError.

test_errors.py has the named error messages and a first fuzz of the matrix
equations; this file covers every other entry point and the layouts.
"""

import json
import math

import numpy as np
import pytest

import fullcar

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.int8, np.bool_, np.complex128, np.uint16])


@st.composite
def arrays(draw, max_dims=3, max_side=4):
    """Arrays of any dtype and shape, possibly non-contiguous / Fortran order."""
    dtype = draw(dtypes)
    shape = draw(hnp.array_shapes(min_dims=0, max_dims=max_dims, min_side=0, max_side=max_side))
    # float64 gets NaN/Inf and extremes; other dtypes their hypothesis defaults.
    a = draw(hnp.arrays(dtype, shape, elements=floats if dtype is np.float64 else None))
    layout = draw(st.sampled_from(["c", "f", "strided", "transposed", "list"]))
    if layout == "f":
        a = np.asfortranarray(a)
    elif layout == "strided" and a.ndim >= 1:
        a = np.repeat(a, 2, axis=0)[::2]
    elif layout == "transposed":
        a = a.T
    elif layout == "list":
        return a.tolist()
    return a


nonsense = st.one_of(st.none(), st.text(max_size=5), st.just(object()), st.just([[1.0], [1.0, 2.0]]), st.just({"a": 1}))
anything = st.one_of(arrays(), nonsense, floats, st.integers(min_value=-(2**70), max_value=2**70))


def survive(f, *args, **kw):
    try:
        f(*args, **kw)
    except (ValueError, TypeError):
        pass


def square_system(n=3):
    rng = np.random.default_rng(n)
    return fullcar.StateSpace(-np.eye(n) + 0.1 * rng.standard_normal((n, n)), rng.standard_normal((n, 1)),
                              rng.standard_normal((1, n)), [[0.0]])


SYS = square_system()


@FAST
@given(a=anything, b=anything, q=anything, r=anything, s=anything)
def test_riccati_and_lqr_accept_anything(a, b, q, r, s):
    for f in (fullcar.care, fullcar.dare):
        survive(f, a, b, q, r, s)
        survive(f, a, b, q)
    survive(fullcar.lqr, a, b, q, r)
    survive(fullcar.dlqr, a, b, q, r, s)
    survive(fullcar.lqr, SYS, q, r)


@FAST
@given(a=anything, b=anything)
def test_matrix_functions_accept_anything(a, b):
    for f in (fullcar.lyap, fullcar.dlyap, fullcar.ctrb, fullcar.obsv):
        survive(f, a, b)


@FAST
@given(a=anything, b=anything, c=anything, d=anything)
def test_statespace_and_its_users_accept_anything(a, b, c, d):
    try:
        sys = fullcar.StateSpace(a, b, c, d)
    except (ValueError, TypeError):
        return
    for f in (lambda: sys.poles(), lambda: fullcar.hsvd(sys), lambda: fullcar.balred(sys, 1),
              lambda: fullcar.minreal(sys), lambda: fullcar.gram(sys, "c"), lambda: fullcar.gram(sys, "o"),
              lambda: fullcar.c2d(sys, 0.01), lambda: fullcar.freqresp(sys, [0.0, 1.0]),
              lambda: fullcar.forced_response(sys, np.linspace(0, 1, 5))):
        survive(f)


@FAST
@given(x=anything, y=anything, z=anything)
def test_system_functions_accept_any_second_argument(x, y, z):
    survive(fullcar.c2d, SYS, x)
    survive(fullcar.freqresp, SYS, x)
    survive(fullcar.forced_response, SYS, x, y, z)
    survive(fullcar.forced_response, SYS, np.linspace(0, 1, 4), x)
    survive(fullcar.balred, SYS, x)
    survive(fullcar.minreal, SYS, x)
    survive(fullcar.gram, SYS, x)
    survive(fullcar.hsvd, x)
    survive(fullcar.c2d, x, 0.1)


@FAST
@given(f=anything, fs=anything, w=st.one_of(st.sampled_from(["wk", "wd", "we"]), st.text(max_size=3), st.none()))
def test_iso2631_accepts_anything(f, fs, w):
    survive(fullcar.iso2631.weighting, f, w)
    survive(fullcar.iso2631.weighted_rms, f, fs, w)
    survive(fullcar.iso2631.weighted_rms, np.ones(64), fs)


small = st.one_of(floats, st.integers(min_value=-(2**70), max_value=2**70), nonsense)


@settings(max_examples=40, deadline=None)
@given(cls=st.one_of(st.sampled_from(list("ABCDEFGH")), st.text(max_size=2), st.none()), length=small, speed=small,
       seed=small, dx=small)
def test_iso8608_road_accepts_anything(cls, length, speed, seed, dx):
    # Keep valid calls small: the profile has length / dx samples.
    if isinstance(length, (int, float)) and isinstance(dx, (int, float)) and not isinstance(length, bool):
        try:
            if abs(float(length)) > 1e4 * max(abs(float(dx)), 1e-3):
                length = 100.0
        except OverflowError:
            pass
    survive(fullcar.road.iso8608, cls, length, speed, seed, dx)


VEHICLE_KEYS = ["preset", "file", "sprung_mass_kg", "roll_inertia_kgm2", "pitch_inertia_kgm2", "wheelbase_m", "track_front_m",
                "spring_front_n_per_m", "tyre_stiffness_n_per_m", "rattle_space_m", "no_such_key"]
json_values = st.one_of(floats, st.integers(min_value=-(2**70), max_value=2**70), st.text(max_size=4), st.none(),
                        st.booleans(), st.lists(st.floats(width=32), max_size=2))


@FAST
@given(vehicle=st.dictionaries(st.sampled_from(VEHICLE_KEYS), json_values, max_size=4),
       kind=st.one_of(st.sampled_from(["quarter", "half", "full"]), st.text(max_size=3)),
       actuator=st.one_of(st.sampled_from(["ideal", "first_order", "electro_hydraulic"]), st.text(max_size=3)),
       extra=st.dictionaries(st.sampled_from(["bandwidth_hz", "force_limit_n", "gamma", "bogus"]), json_values, max_size=2))
def test_model_and_vehicle_dicts_accept_anything(vehicle, kind, actuator, extra):
    survive(fullcar.model, vehicle, kind, actuator, **extra)
    survive(fullcar.vehicle_params, vehicle)


ROAD_KEYS = ["kind", "height_m", "start_s", "width_s", "speed_mps", "amplitude_m", "frequency_hz", "class", "seed",
             "length_m", "file", "bumps"]
CONTROLLER_KEYS = ["kind", "design_model", "reduced_order", "weights", "kp", "ki", "kd", "horizon", "c_sky_ns_per_m",
                   "hybrid_alpha", "semi_active", "sensors"]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(road=st.dictionaries(st.sampled_from(ROAD_KEYS), st.one_of(json_values, st.sampled_from(["bump", "step", "sine", "csv"])), max_size=6),
       controller=st.dictionaries(st.sampled_from(CONTROLLER_KEYS),
                                  st.one_of(json_values, st.sampled_from(["passive", "lqr", "pid", "skyhook", "reduced"])), max_size=3),
       model=st.one_of(st.none(), st.sampled_from(["quarter", "half", "full"]), st.integers()))
def test_simulate_dicts_accept_anything(road, controller, model):
    scenario = {"road": road, "controller": controller,
                "sim": {"duration_s": 0.05, "dt_s": 0.01, "log_rate_hz": 100.0}}
    if model is not None:
        scenario["model"] = model
    if road.get("kind") not in ("bump", "step", "sine"):
        road.pop("length_m", None)  # never ask for a huge random road
    try:
        json.dumps(scenario)
    except (ValueError, TypeError):
        return
    survive(fullcar.simulate, scenario)


@pytest.mark.parametrize("call", [
    lambda: fullcar.c2d(SYS, 10**400),
    lambda: fullcar.c2d(SYS, True),
    lambda: fullcar.road.iso8608("C", 100.0, 20.0, seed=-1),
    lambda: fullcar.road.iso8608("C", 100.0, 20.0, seed=2**70),
    lambda: fullcar.road.iso8608("C", 10**400, 20.0),
    lambda: fullcar.balred(SYS, -1),
    lambda: fullcar.balred(SYS, 2**70),
    lambda: fullcar.balred(SYS, 1.5),
    lambda: fullcar.minreal(SYS, 10**400),
    lambda: fullcar.iso2631.weighted_rms(np.ones(8), 10**400),
    lambda: fullcar.iso2631.weighted_rms(np.ones(8), math.nan),
    lambda: fullcar.iso2631.weighted_rms(np.ones(64), 170944676),
])
def test_out_of_range_scalars_are_value_or_type_errors(call):
    with pytest.raises((ValueError, TypeError)) as e:
        call()
    assert not isinstance(e.value, OverflowError)


def test_layouts_give_identical_answers():
    """Fortran order, strided views, int dtype and lists are converted, not misread."""
    rng = np.random.default_rng(3)
    A = -2 * np.eye(4) + 0.3 * rng.standard_normal((4, 4))
    B = rng.standard_normal((4, 2))
    X = fullcar.care(A, B, np.eye(4), np.eye(2))[0]
    big = np.zeros((8, 8))
    big[::2, ::2] = A
    for a in (np.asfortranarray(A), big[::2, ::2], A.T.copy().T, A.tolist()):
        assert np.array_equal(fullcar.care(a, B, np.eye(4), np.eye(2))[0], X)
    Xi = fullcar.lyap(-np.eye(3, dtype=np.int64) * 2, np.eye(3, dtype=np.int8))
    assert np.allclose(Xi, np.eye(3) / 4, atol=1e-15)
