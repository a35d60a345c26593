"""The named state-space system (python-control's ``StateSpace`` vocabulary)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from . import _fullcar
from ._checks import mat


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
        Sample time of a discrete-time system.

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
        self.A = mat(A, "A")
        n = self.A.shape[0]
        if self.A.shape != (n, n):
            raise ValueError(f"A must be square, got shape {self.A.shape}")
        self.B = mat(B, "B", rows=n) if np.size(B) else np.zeros((n, 0))
        self.C = mat(C, "C", cols=n) if np.size(C) else np.zeros((0, n))
        m, p = self.B.shape[1], self.C.shape[0]
        self.D = mat(D, "D", rows=p, cols=m) if np.size(D) else np.zeros((p, m))
        self.state_names = list(state_names) if state_names is not None else [f"x{i}" for i in range(n)]
        self.input_names = list(input_names) if input_names is not None else [f"u{i}" for i in range(m)]
        self.output_names = list(output_names) if output_names is not None else [f"y{i}" for i in range(p)]
        for what, names, k in (("state_names", self.state_names, n), ("input_names", self.input_names, m),
                               ("output_names", self.output_names, p)):
            if len(names) != k:
                raise ValueError(f"{what} has {len(names)} names for {k} signals")
        self.dt = dt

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
        dt = sys.dt if getattr(sys, "dt", 0) not in (0, None, False) else None
        return cls(sys.A, sys.B, sys.C, sys.D, names("state_labels"), names("input_labels"), names("output_labels"), dt)

    def __repr__(self) -> str:
        kind = "continuous" if self.dt is None else f"discrete (dt={self.dt})"
        return f"<StateSpace {kind}: {self.nstates} states, {self.ninputs} inputs, {self.noutputs} outputs>"


def as_ss(sys) -> StateSpace:
    """A fullcar ``StateSpace`` from ours or python-control's."""
    if isinstance(sys, StateSpace):
        return sys
    if hasattr(sys, "A") and hasattr(sys, "B") and hasattr(sys, "C") and hasattr(sys, "D"):
        return StateSpace.from_control(sys)
    raise TypeError(f"expected a StateSpace, got {type(sys).__name__}")
