"""Time and frequency responses, discretisation (python-control's ``timeresp``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _fullcar
from ._checks import _as_float_array, mat, real, vec
from .statesp import StateSpace, as_ss, require_continuous


@dataclass
class TimeResponse:
    """A forced response, shaped like python-control's ``TimeResponseData`` (not squeezed)."""

    time: np.ndarray
    """Time points, shape ``(nt,)``."""
    outputs: np.ndarray
    """Outputs, ``(ny, nt)``."""
    states: np.ndarray
    """States, ``(nx, nt)``."""
    inputs: np.ndarray
    """Inputs, ``(nu, nt)``."""


def forced_response(sys, T, U=0.0, X0=0.0, hold: str = "foh") -> TimeResponse:
    """Response of a system to inputs ``U`` at uniformly spaced times ``T``.

    Continuous time: exact (matrix exponential) for piecewise-linear inputs
    (``hold="foh"``, python-control's and scipy ``lsim``'s assumption) or
    piecewise-constant ones (``hold="zoh"``). Discrete time (``sys.dt`` set):
    the difference equation ``x[k+1] = A x[k] + B u[k]`` as python-control,
    ``T`` spaced by ``sys.dt`` (``hold`` does not apply).

    Examples
    --------
    >>> import fullcar, numpy as np
    >>> sys = fullcar.StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    >>> T = np.linspace(0, 5, 501)
    >>> r = fullcar.forced_response(sys, T, np.ones((1, 501)))
    >>> bool(abs(r.outputs[0, -1] - (1 - np.exp(-5))) < 1e-12)
    True
    """
    s = as_ss(sys)
    T = vec(T, "T")
    nt = T.size
    # (Complex, text or None: a TypeError, not a silent cast; scalars stay 0-D.)
    Ua = _as_float_array(U, "U").reshape(np.shape(U))
    if Ua.ndim == 0:
        Ua = np.full((s.ninputs, nt), float(Ua))
    elif Ua.ndim == 1 and s.ninputs == 1:
        Ua = Ua.reshape(1, -1)
    Ua = mat(Ua, "U", rows=s.ninputs, cols=nt)
    X0a = _as_float_array(X0, "X0").reshape(np.shape(X0))
    X0a = np.full(s.nstates, float(X0a)) if X0a.ndim == 0 else vec(X0a, "X0")
    states, outputs = _fullcar.forced_response(*s._abcd(), T, Ua, X0a, hold, s.dt)
    return TimeResponse(T, outputs, states, Ua)


def c2d(sys, dt: float) -> StateSpace:
    """Zero-order-hold discretisation with sample time ``dt`` (matrix exponential, Higham 2005)."""
    s = as_ss(sys)
    require_continuous(s, "c2d")
    dt = real(dt, "dt")
    # Only (A, B) change: C and D are copied here, not converted twice.
    a, b = _fullcar.c2d_ab(s.A, s.B, dt)
    # The core returns conforming finite arrays: no second validation.
    return StateSpace._from_core(a, b, s.C.copy(), s.D.copy(), s.state_names, s.input_names, s.output_names, dt=dt)


def freqresp(sys, omega) -> np.ndarray:
    """Complex frequency response ``C (j w I - A)^-1 B + D``, shape ``(ny, nu, len(omega))``.

    A discrete-time system is evaluated at ``z = exp(j w dt)``
    (python-control's ``frequency_response``), ``omega`` in rad/s.
    """
    s = as_ss(sys)
    return _fullcar.freqresp(*s._abcd(), vec(omega, "omega"), s.dt)
