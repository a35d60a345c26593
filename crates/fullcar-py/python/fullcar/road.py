"""Road profiles."""

from __future__ import annotations

import numpy as np

from . import _fullcar
from ._checks import integer, real

MIN_SPEED_MPS: float = _fullcar.MIN_SPEED_MPS
"""Lowest road speed the engine accepts, m/s (the core's documented limit,
``fullcar_core::limits::MIN_SPEED_MPS``; near zero the time of a point,
distance / speed, overflows)."""


def iso8608(cls: str, length_m: float, speed_mps: float, seed: int = 0, dx_m: float = 0.05):
    """An ISO 8608 random road of class ``"A"`` .. ``"H"``: ``(distance_m, left_m, right_m)``.

    Seeded and reproducible; left/right coherence as documented in the Rust
    ``road`` module. ``speed_mps >= MIN_SPEED_MPS``; at most 2**24 samples (``length_m / dx_m + 1``): a
    smaller ``dx_m`` is a ValueError (the documented limits: README, Limits).

    Examples
    --------
    >>> import fullcar
    >>> x, l, r = fullcar.road.iso8608("C", 100.0, 20.0, seed=1)
    >>> len(x) == len(l) == len(r) == 2001
    True
    """
    if not isinstance(cls, str):
        raise TypeError(f"cls must be a class letter, got {type(cls).__name__}")
    return _fullcar.iso8608(cls, real(length_m, "length_m"), real(speed_mps, "speed_mps"),
                            integer(seed, "seed", 0, 2**64 - 1), real(dx_m, "dx_m"))
