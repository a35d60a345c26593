"""The named state-space system (python-control's ``StateSpace`` vocabulary)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from . import _fullcar
from ._checks import mat, real


class StateSpace:
    r"""A continuous-time (``dt=None``) or discrete-time LTI system

    .. math:: \dot x = A x + B u, \qquad y = C x + D u

    with a name for every state, input and output.

    Parameters
    ----------
    A, B, C, D : array_like
        System matrices (``nx x nx``, ``nx x nu``, ``ny x nx``, ``ny x nu``).
    state_names, input_names, output_names : sequence of str, optional
        Default ``x0..``, ``u0..``, ``y0..``.
    dt : float, optional
        Sample time of a discrete-time system, s (finite, > 0). ``None`` or
        ``0`` (python-control's continuous-time value): continuous time.
        python-control's ``dt=True`` (discrete time with an unspecified
        sample time) is refused with a TypeError: discrete responses need
        the sample time.

    Examples
    --------
    >>> import fullcar
    >>> sys = fullcar.StateSpace([[0, 1], [-4, -0.4]], [[0], [1]], [[1, 0]], [[0]])
    >>> sys.nstates, sys.ninputs, sys.noutputs
    (2, 1, 1)
    >>> bool(abs(abs(sys.poles()[0]) - 2.0) < 1e-12)
    True
    """

    def __init__(self, A, B, C, D, state_names: Sequence[str] | None = None,
                 input_names: Sequence[str] | None = None,
                 output_names: Sequence[str] | None = None, dt: float | None = None):
        self.dt = _sample_time(dt)
        self.A = mat(A, "A")
        n = self.A.shape[0]
        if self.A.shape != (n, n):
            raise ValueError(f"A must be square, got shape {self.A.shape}")
        # (An empty B or C of a conforming 2-D shape keeps it: a 0-state
        # system still has its inputs and outputs.)
        self.B = mat(B, "B", rows=n) if np.size(B) or np.shape(B)[:1] == (n,) and np.ndim(B) == 2 else np.zeros((n, 0))
        self.C = mat(C, "C", cols=n) if np.size(C) or np.shape(C)[1:] == (n,) and np.ndim(C) == 2 else np.zeros((0, n))
        m, p = self.B.shape[1], self.C.shape[0]
        self.D = mat(D, "D", rows=p, cols=m) if np.size(D) else np.zeros((p, m))
        self.state_names = list(state_names) if state_names is not None else [f"x{i}" for i in range(n)]
        self.input_names = list(input_names) if input_names is not None else [f"u{i}" for i in range(m)]
        self.output_names = list(output_names) if output_names is not None else [f"y{i}" for i in range(p)]
        for what, names, k in (("state_names", self.state_names, n), ("input_names", self.input_names, m),
                               ("output_names", self.output_names, p)):
            if len(names) != k:
                raise ValueError(f"{what} has {len(names)} names for {k} signals")

    @classmethod
    def _from_core(cls, A, B, C, D, state_names, input_names, output_names, dt=None) -> "StateSpace":
        """A system from arrays the Rust core returned (float64, conforming,
        finite, names of the right lengths): no re-validation, which would
        cost more than a small reduction itself."""
        self = cls.__new__(cls)
        self.A, self.B, self.C, self.D = A, B, C, D
        self.state_names, self.input_names, self.output_names = list(state_names), list(input_names), list(output_names)
        self.dt = dt
        return self

    @property
    def nstates(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        """Number of inputs."""
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        """Number of outputs."""
        return self.C.shape[0]

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` (computed after balancing)."""
        return _fullcar.poles(self.A)

    def _abcd(self):
        return self.A, self.B, self.C, self.D

    def select(self, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None) -> "StateSpace":
        """The subsystem from the named inputs to the named outputs (in the given order)."""
        ii = [self._index(self.input_names, n, "input") for n in (inputs if inputs is not None else self.input_names)]
        oo = [self._index(self.output_names, n, "output") for n in (outputs if outputs is not None else self.output_names)]
        return StateSpace(self.A, self.B[:, ii], self.C[oo, :], self.D[np.ix_(oo, ii)], self.state_names,
                          [self.input_names[i] for i in ii], [self.output_names[o] for o in oo], self.dt)

    @staticmethod
    def _index(names, name, what):
        try:
            return names.index(name)
        except ValueError:
            raise ValueError(f"unknown {what} '{name}' (expected one of: {', '.join(names)})") from None

    def to_control(self):
        """This system as a ``control.StateSpace`` (needs python-control)."""
        import control
        kw = {} if self.dt is None else {"dt": self.dt}
        return control.ss(self.A, self.B, self.C, self.D, states=self.state_names, inputs=self.input_names,
                          outputs=self.output_names, **kw)

    @classmethod
    def from_control(cls, sys) -> "StateSpace":
        """A ``StateSpace`` from a ``control.StateSpace``."""
        names = lambda attr: list(getattr(sys, attr)) if getattr(sys, attr, None) is not None else None
        dt = getattr(sys, "dt", None)
        # python-control: 0 continuous, None unspecified (taken as
        # continuous); True (unspecified sample time) is refused below
        dt = None if dt is None or (dt is not True and not isinstance(dt, (bool, np.bool_)) and dt == 0) else dt
        return cls(sys.A, sys.B, sys.C, sys.D, names("state_labels"), names("input_labels"), names("output_labels"), dt)

    def __repr__(self) -> str:
        kind = "continuous" if self.dt is None else f"discrete (dt={self.dt})"
        return f"<StateSpace {kind}: {self.nstates} states, {self.ninputs} inputs, {self.noutputs} outputs>"


def _sample_time(dt) -> float | None:
    """``dt`` as a sample time: ``None`` (or ``0``) continuous, else finite and > 0."""
    if dt is None:
        return None
    if isinstance(dt, (bool, np.bool_)):
        raise TypeError(f"dt must be a sample time in seconds or None, got {dt!r} (python-control's "
                        "dt=True, a discrete system without a sample time, is not supported: give the sample time)")
    v = real(dt, "dt")
    if v == 0.0:
        return None
    if v < 0.0:
        raise ValueError(f"dt must be > 0 (a sample time in seconds) or None, got {v}")
    return v


def require_continuous(s: StateSpace, function: str, instead: str | None = None) -> None:
    """Refuses a discrete-time ``s`` for ``function`` (ValueError naming it and ``dt``)."""
    if s.dt is not None:
        hint = f" (use {instead})" if instead else ""
        raise ValueError(f"{function} needs a continuous-time system, got a discrete one with dt = {s.dt}{hint}")


def require_discrete(s: StateSpace, function: str, instead: str | None = None) -> None:
    """Refuses a continuous-time ``s`` for ``function`` (ValueError naming it)."""
    if s.dt is None:
        hint = f" (use {instead})" if instead else ""
        raise ValueError(f"{function} needs a discrete-time system, got a continuous one (dt = None){hint}")


def as_ss(sys) -> StateSpace:
    """A fullcar ``StateSpace`` from ours or python-control's."""
    if isinstance(sys, StateSpace):
        return sys
    if hasattr(sys, "A") and hasattr(sys, "B") and hasattr(sys, "C") and hasattr(sys, "D"):
        return StateSpace.from_control(sys)
    raise TypeError(f"expected a StateSpace, got {type(sys).__name__}")
