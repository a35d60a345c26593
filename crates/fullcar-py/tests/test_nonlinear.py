"""The nonlinear plant from Python (issue #23): simulate it, call its
right-hand side, and check it against a reference written here (scipy's
solve_ivp with event location at the contact points)."""

import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fullcar

G = 9.80665
# The thesis car's quarter: the front-left share of the body (m_s b / (2 (a + b))).
MS = 1136.0 * 1.65 / (2.0 * 2.8)
MU, KS, KT = 63.0, 36297.0, 182470.0
CC, RC = 0.03, 0.04  # bump-stop clearances (compression, rebound), m
KB, KB3 = 1.0e5, 2.0e8  # bump-stop law k delta + k3 delta^3
COMP = [[0.0, 0.0], [0.1, 300.0], [0.5, 900.0]]
REB = [[0.0, 0.0], [0.1, 900.0], [0.5, 2900.0]]
H, T0, W = 0.10, 0.2, 0.15  # bump height, start, width

VEHICLE = {
    "preset": "thesis",
    "bump_stop_front": {"compression_clearance_m": CC, "rebound_clearance_m": RC, "stiffness_n_per_m": KB, "cubic_n_per_m3": KB3},
    "damper_curve_front": {"compression": COMP, "rebound": REB},
}


def scenario(dt, plant="nonlinear", duration=1.0):
    return {"model": "quarter", "plant": plant, "vehicle": VEHICLE, "controller": {"kind": "passive"},
            "road": {"kind": "bump", "height_m": H, "start_s": T0, "width_s": W, "speed_mps": 10.0},
            "sim": {"duration_s": duration, "dt_s": dt}}


def curve(points, x):
    """Piecewise linear through points, extrapolated with the end slopes."""
    p = np.asarray(points)
    i = int(np.clip(np.searchsorted(p[:, 0], x, side="right"), 1, len(p) - 1)) - 1
    (x0, y0), (x1, y1) = p[i], p[i + 1]
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0)


def road(t):
    if T0 <= t <= T0 + W:
        return 0.5 * H * (1 - np.cos(2 * np.pi * (t - T0) / W))
    return 0.0


def forces(t, y):
    """Suspension force on the body (up), bump-stop force, total tyre load."""
    zs, zu, vs, vu = y
    d, v = zs - zu, vs - vu
    damper = curve(REB, v) if v >= 0 else -curve(COMP, -v)
    stop = 0.0
    if -d > CC:
        stop = KB * (-d - CC) + KB3 * (-d - CC) ** 3
    elif d > RC:
        stop = -(KB * (d - RC) + KB3 * (d - RC) ** 3)
    f0 = (MS + MU) * G
    tyre = max(0.0, f0 + KT * (road(t) - zu))
    return -KS * d - damper + stop, stop, tyre


def rhs(t, y):
    zs, zu, vs, vu = y
    f, _, tyre = forces(t, y)
    return [vs, vu, f / MS, (tyre - (MS + MU) * G - f) / MU]


def reference():
    """DOP853 between events, restarted at each one (the contacts, the
    damper's breakpoints, lift-off and the road's ends), so that no step
    integrates across a kink."""
    f0 = (MS + MU) * G
    events = [
        lambda t, y: (y[0] - y[1]) + CC,  # compression stop
        lambda t, y: (y[0] - y[1]) - RC,  # rebound stop
        lambda t, y: y[2] - y[3],  # damper: compression / rebound
        lambda t, y: y[2] - y[3] - 0.1,
        lambda t, y: y[2] - y[3] + 0.1,
        lambda t, y: f0 + KT * (road(t) - y[1]),  # lift-off / landing
    ]
    ts, ys, contacts = [0.0], [np.zeros(4)], []
    t, y, t_end = 0.0, np.zeros(4), 1.0
    stops = [T0, T0 + W, t_end]
    skip = None
    while t < t_end - 1e-12:
        until = min(s for s in stops if s > t + 1e-12)
        evs = [e for i, e in enumerate(events) if i != skip]
        for e in evs:
            e.terminal = True
        sol = solve_ivp(rhs, (t, until), y, method="DOP853", rtol=1e-11, atol=1e-13, events=evs, max_step=2e-4)
        ts.extend(sol.t[1:])
        ys.extend(sol.y.T[1:])
        skip = None
        if sol.status == 1:
            k = next(i for i, te in enumerate(sol.t_events) if len(te))
            skip = events.index(evs[k])
            t, y = sol.t_events[k][0], sol.y_events[k][0]
            ts.append(t)
            ys.append(y)
            if skip == 0:
                contacts.append(t)
        else:
            t, y = until, sol.y[:, -1]
    return np.array(ts), np.array(ys), contacts


def test_quarter_car_with_stop_and_asymmetric_damper_matches_solve_ivp():
    t, y, contacts = reference()
    d = y[:, 0] - y[:, 1]
    stop_ref = np.array([forces(ti, yi)[1] for ti, yi in zip(t, y)])
    accel_ref = np.array([rhs(ti, yi)[2] for ti, yi in zip(t, y)])
    r = fullcar.simulate(scenario(1e-4))
    s = r.signals
    stop = s["bump_stop_force_fl"]
    assert stop_ref.max() > 1000.0, "the reference run reaches the stop"
    # Peaks within 0.5 %.
    for name, got, want in [
        ("compression", -s["susp_defl_fl"].min(), -d.min()),
        ("rebound", s["susp_defl_fl"].max(), d.max()),
        ("stop force", stop.max(), stop_ref.max()),
        ("body acceleration", np.abs(s["heave_accel"]).max(), np.abs(accel_ref).max()),
        ("heave", np.abs(s["heave"]).max(), np.abs(y[:, 0]).max()),
    ]:
        assert got == pytest.approx(want, rel=5e-3), name
    # Contact starts and ends within 1 ms: the first sample on the stop and
    # the first one off it, against the located events.
    on = stop > 0
    starts = r.time[1:][on[1:] & ~on[:-1]]
    ends = r.time[1:][~on[1:] & on[:-1]]
    in_ref = stop_ref > 0
    ref_starts = t[1:][in_ref[1:] & ~in_ref[:-1]]
    ref_ends = t[1:][~in_ref[1:] & in_ref[:-1]]
    assert len(starts) == len(ref_starts) >= 1 and len(ends) == len(ref_ends)
    assert np.abs(starts - ref_starts).max() < 1e-3
    assert np.abs(ends - ref_ends).max() < 1e-3
    assert contacts and abs(contacts[0] - starts[0]) < 1e-3
    # The summary's contact time (either stop) agrees with the reference's.
    touching = stop_ref != 0
    ref_contact = float(np.sum(np.diff(t)[touching[:-1]]))
    assert r.metrics["bump_stop_force_fl"]["contact_s"] == pytest.approx(ref_contact, abs=2e-3)
    assert r.metrics["overall"]["bump_stop_contact_s"] == r.metrics["bump_stop_force_fl"]["contact_s"]


def test_plant_rhs_is_the_reference_rhs():
    plant = fullcar.NonlinearPlant(VEHICLE, kind="quarter")
    assert plant.state_names == ["heave", "wheel_z_fl", "heave_rate", "wheel_vel_fl"]
    assert plant.static_tyre_load_n[0] == pytest.approx((MS + MU) * G, rel=1e-12)
    rng = np.random.default_rng(3)
    for _ in range(200):
        x = rng.normal(0, [0.05, 0.05, 0.8, 0.8])
        r = rng.uniform(-0.03, 0.03)
        got = plant.rhs(x, np.array([0.0, r]))
        # The reference at road height r (the reference's road is a function of time).
        f, _, tyre = forces(0.0, x)
        tyre = max(0.0, (MS + MU) * G + KT * (r - x[1]))
        want = [x[2], x[3], f / MS, (tyre - (MS + MU) * G - f) / MU]
        assert got == pytest.approx(want, rel=1e-10, abs=1e-9)
    assert fullcar.plant_rhs(np.zeros(4), np.zeros(2), VEHICLE, kind="quarter") == pytest.approx(np.zeros(4), abs=0)
    with pytest.raises(fullcar.FullcarError, match="x has 3 entries"):
        plant.rhs(np.zeros(3), np.zeros(2))
    with pytest.raises(fullcar.FullcarError, match="must be finite"):
        plant.rhs(np.array([np.nan, 0, 0, 0]), np.zeros(2))


def test_a_linear_run_beyond_its_limits_warns_and_says_where():
    with pytest.warns(fullcar.sim.ValidityWarning, match=r"validity\.travel_beyond_clearance_s = .* s from t = 0\.2"):
        r = fullcar.simulate(scenario(1e-3, plant="linear"))
    v = r.metrics["validity"]
    assert v["travel_beyond_clearance_s"] > 0.0 and 0.2 < v["travel_beyond_clearance_first_s"] < 0.4
    # The nonlinear run of the same scenario has no validity entry, and no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = fullcar.simulate(scenario(1e-3))
    assert "validity" not in r.metrics


def test_bad_element_tables_raise_a_clear_error():
    bad = dict(VEHICLE, damper_curve_front={"compression": COMP, "rebound": [[0.0, 0.0], [0.1, 900.0], [0.5, 800.0]]})
    with pytest.raises(fullcar.FullcarError, match=r"vehicle\.damper_curve_front\.rebound\[2\] force_n must not decrease \(previous 900\), got 800"):
        fullcar.simulate(dict(scenario(1e-3), vehicle=bad))
    with pytest.raises(ValueError, match=r"vehicle\.bump_stop_front\.compression_clearance_m must be > 0, got -0\.01"):
        fullcar.NonlinearPlant(dict(VEHICLE, bump_stop_front={"compression_clearance_m": -0.01, "stiffness_n_per_m": 1.0}), kind="quarter")


def _deep_compression_state(penetration):
    """The quarter car with the body pushed down onto the front stop (wheel
    at the road), at rest."""
    return np.array([-(CC + penetration), 0.0, 0.0, 0.0])


def test_a_bump_stop_force_table_from_python():
    # A table of the stop's law: 1 kN at 1 cm, 4 kN at 2 cm, 300 kN/m beyond.
    table = [[0.0, 0.0], [0.01, 1000.0], [0.02, 4000.0]]
    v = dict(VEHICLE, bump_stop_front={"compression_clearance_m": CC, "rebound_clearance_m": RC, "force_table": table})
    plant = fullcar.NonlinearPlant(v, kind="quarter")
    for pen, want in [(0.005, 500.0), (0.015, 2500.0), (0.03, 7000.0)]:
        x = _deep_compression_state(pen)
        got = plant.rhs(x, np.zeros(2))
        # Body: spring (k_s * compression, up) plus the stop's force, over MS.
        assert got[2] * MS == pytest.approx(KS * (CC + pen) + want, rel=1e-12), pen
    # A table of a linear law is that polynomial law: the same runs, bit for bit.
    lin_table = dict(VEHICLE, bump_stop_front={"compression_clearance_m": CC, "rebound_clearance_m": RC, "force_table": [[0.0, 0.0], [1.0, KB]]})
    lin_poly = dict(VEHICLE, bump_stop_front={"compression_clearance_m": CC, "rebound_clearance_m": RC, "stiffness_n_per_m": KB})
    a = fullcar.simulate(dict(scenario(1e-3), vehicle=lin_table))
    b = fullcar.simulate(dict(scenario(1e-3), vehicle=lin_poly))
    assert a.signals["bump_stop_force_fl"].max() > 1000.0
    for name in ("heave", "susp_defl_fl", "bump_stop_force_fl", "tyre_force_fl"):
        np.testing.assert_array_equal(a.signals[name], b.signals[name])


def test_switching_the_preset_stops_off_from_python():
    v = dict(VEHICLE, bump_stop_front=False)
    plant = fullcar.NonlinearPlant(v, kind="quarter")
    got = plant.rhs(_deep_compression_state(0.05), np.zeros(2))
    assert got[2] * MS == pytest.approx(KS * (CC + 0.05), rel=1e-12)  # the spring alone
    r = fullcar.simulate(dict(scenario(1e-3), vehicle=v))
    assert -r.signals["susp_defl_fl"].min() > 1.2 * CC  # beyond where the stop was
    assert r.metrics["overall"]["bump_stop_contact_s"] == 0.0
    with pytest.raises(ValueError, match="true names no stop"):
        fullcar.NonlinearPlant(dict(VEHICLE, bump_stop_front=True), kind="quarter")


def test_anti_roll_bar_as_a_wheel_rate_from_python():
    # K = k_w T^2: the moment of the two forces k_w (d_l - d_r) = 2 k_w t phi,
    # t either side of the centre line, per radian: 4 k_w t^2.
    p = fullcar.vehicle_params({"anti_roll_front_wheel_rate_n_per_m": 1.0e4})
    assert p["anti_roll_front_nm_per_rad"] == pytest.approx(4 * 1.0e4 * 0.505**2, rel=1e-12)
    with pytest.raises(ValueError, match=r"vehicle\.anti_roll_front_wheel_rate_n_per_m is the same bar as anti_roll_front_nm_per_rad"):
        fullcar.vehicle_params({"anti_roll_front_wheel_rate_n_per_m": 1.0e4, "anti_roll_front_nm_per_rad": 2.0e4})
    with pytest.raises(ValueError, match=r"vehicle\.anti_roll_rear_wheel_rate_n_per_m must be >= 0, got -1"):
        fullcar.vehicle_params({"anti_roll_rear_wheel_rate_n_per_m": -1.0})


def test_bad_bump_stop_tables_and_steps_raise_value_error():
    def with_table(table):
        return dict(VEHICLE, bump_stop_front={"force_table": table})
    with pytest.raises(ValueError, match=r"vehicle\.bump_stop_front\.force_table\[2\] force_n must not decrease \(previous 1000\), got 900"):
        fullcar.simulate(dict(scenario(1e-3), vehicle=with_table([[0.0, 0.0], [0.01, 1000.0], [0.02, 900.0]])))
    with pytest.raises(ValueError, match=r"vehicle\.bump_stop_front\.force_table\[0\] penetration_m must be 0 \(the curve starts at \(0, 0\)\), got 0\.01"):
        fullcar.NonlinearPlant(with_table([[0.01, 0.0], [0.02, 1000.0]]), kind="quarter")
    with pytest.raises(ValueError, match=r"vehicle\.bump_stop_front\.force_table\[1\] penetration_m must increase"):
        fullcar.NonlinearPlant(with_table([[0.0, 0.0], [0.0, 1000.0]]), kind="quarter")
    stiff = dict(VEHICLE, bump_stop_front={"stiffness_n_per_m": 1e8})
    with pytest.raises(ValueError, match=r"sim\.dt_s is an unstable RK4 step for the nonlinear plant at vehicle\.bump_stop_front"):
        fullcar.simulate(dict(scenario(5e-3), vehicle=stiff))
