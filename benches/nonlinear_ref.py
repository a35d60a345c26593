"""fullcar's nonlinear full car written independently in numpy, for ``compare.py``.

From the equations in the rustdoc of ``fullcar_core::model::nonlinear``
(not by calling fullcar): states are deviations from static equilibrium,
``x = [heave, pitch, roll, wheel_z_fl..rr, their rates]``; per corner the
suspension deflection ``d = z - x_c theta + y_c phi - z_w`` (body minus
wheel, positive in extension) and its rate ``v``, the tyre deflection
``e = road - z_w``::

    f_c = F_act,c - k_s d_c - c_s v_c + F_stop(d_c, v_c) - F_bar,c   (on the body, up)
    F_tyre,c = max(0, F_t0,c + k_t e_c) - F_t0,c                       (on the wheel, up)
    M q'' = S' f + W' F_tyre

with bump stops ``F = max(0, k delta + k3 delta^3 + c delta')`` beyond the
clearances (positive in compression, negative in rebound), anti-roll bars
``k (d_l - d_r)`` on the left corner and minus that on the right, and the
static tyre load ``F_t0`` of each corner from the mass distribution.
Ideal actuators (the force is the input); no tyre damping (the thesis car).
"""

from __future__ import annotations

import numpy as np

G = 9.80665
"""Standard gravity, m/s^2."""


class NonlinearFullCar:
    """The nonlinear full car of a vehicle parameter dict (``fullcar.vehicle_params`` keys).

    ``stop`` is the bump-stop law ``(k N/m, k3 N/m^3, c N s/m)`` on every
    corner, clearances ``rattle_space_m`` both ways (the thesis preset's
    default stops); ``lift_off`` makes the tyres unilateral.
    """

    def __init__(self, v: dict, stop=(5e4, 1e9, 500.0), lift_off: bool = True):
        a, b = v["cg_to_front_axle_m"], v["cg_to_rear_axle_m"]
        tf, tr = v["half_track_front_m"], v["half_track_rear_m"]
        ms = v["sprung_mass_kg"]
        # Corners fl, fr, rl, rr at (x_c, y_c): x forward from the centre of mass, y to the left.
        xc = np.array([a, a, -b, -b])
        yc = np.array([tf, -tf, tr, -tr])
        self.gain = np.column_stack([np.ones(4), -xc, yc])  # body point height per (heave, pitch, roll)
        self.body_mass = np.array([ms, v["pitch_inertia_kgm2"], v["roll_inertia_kgm2"]])
        mu = np.array([v["unsprung_mass_front_kg"]] * 2 + [v["unsprung_mass_rear_kg"]] * 2)
        self.wheel_mass = mu
        self.ks = np.array([v["spring_front_n_per_m"]] * 2 + [v["spring_rear_n_per_m"]] * 2)
        self.cs = np.array([v["damper_front_ns_per_m"]] * 2 + [v["damper_rear_ns_per_m"]] * 2)
        self.kt = np.array([v["tyre_stiffness_front_n_per_m"]] * 2 + [v["tyre_stiffness_rear_n_per_m"]] * 2)
        share = ms * np.array([b, b, a, a]) / (2.0 * (a + b))  # each corner's share of the sprung mass
        self.static_tyre_load_n = (share + mu) * G
        # Anti-roll bars as wheel-rates: roll stiffness / (2 half-track)^2, front then rear.
        self.bars = [(0, 1, v["anti_roll_front_nm_per_rad"] / (4 * tf * tf)),
                     (2, 3, v["anti_roll_rear_nm_per_rad"] / (4 * tr * tr))]
        self.stop = stop
        self.clearance = v["rattle_space_m"]
        self.lift_off = lift_off

    def forces(self, x, force, road):
        """``(f on the body per corner, bump-stop force, dynamic tyre force)`` at state ``x``."""
        q, qd = x[:7], x[7:]
        d = self.gain @ q[:3] - q[3:]
        v = self.gain @ qd[:3] - qd[3:]
        k, k3, c = self.stop
        comp, reb = -d - self.clearance, d - self.clearance
        stop = np.where(comp > 0, np.maximum(0.0, comp * (k + k3 * comp * comp) - c * v), 0.0)
        stop = stop - np.where(reb > 0, np.maximum(0.0, reb * (k + k3 * reb * reb) + c * v), 0.0)
        f = force - self.ks * d - self.cs * v + stop
        for left, right, rate in self.bars:
            fb = rate * (d[left] - d[right])
            f[left] -= fb
            f[right] += fb
        load = self.static_tyre_load_n + self.kt * (road - q[3:])
        if self.lift_off:
            load = np.maximum(load, 0.0)
        return f, stop, load - self.static_tyre_load_n

    def rhs(self, x, force, road):
        """``dx/dt`` with actuator forces ``force`` and road heights ``road`` (per corner)."""
        f, _, tyre = self.forces(x, force, road)
        dx = np.empty(14)
        dx[:7] = x[7:]
        dx[7:10] = (self.gain.T @ f) / self.body_mass
        dx[10:] = (tyre - f) / self.wheel_mass
        return dx


def wheel_bumps(bumps):
    """Road heights per corner (fl, fr, rl, rr) at time ``t`` of the ``wheel_bumps`` road: a
    ``height_m (1 - cos 2 pi (t - start) / width) / 2`` bump under each listed wheel."""
    order = {"fl": 0, "fr": 1, "rl": 2, "rr": 3}
    spec = [(order[b["wheel"]], b["height_m"], b["start_s"], b["width_s"]) for b in bumps]

    def road(t):
        h = np.zeros(4)
        for i, height, start, width in spec:
            if start <= t <= start + width:
                h[i] += 0.5 * height * (1.0 - np.cos(2.0 * np.pi * (t - start) / width))
        return h
    return road
