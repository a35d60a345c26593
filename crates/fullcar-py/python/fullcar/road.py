"""Road profiles."""

from __future__ import annotations

import numpy as np

from . import _fullcar
from ._checks import integer, real

MIN_SPEED_MPS = 0.1
"""Lowest speed :func:`iso8608` accepts, m/s (0.36 km/h: a creeping car;
slower "speeds" are not a driven road, and near zero the time of a point,
distance / speed, overflows)."""


def iso8608(cls: str, length_m: float, speed_mps: float, seed: int = 0, dx_m: float = 0.05):
    """An ISO 8608 random road of class ``"A"`` .. ``"H"``: ``(distance_m, left_m, right_m)``.

    Seeded and reproducible; left/right coherence as documented in the Rust
    ``road`` module. ``speed_mps >= MIN_SPEED_MPS`` (0.1 m/s).

    Examples
    --------
    >>> import fullcar
    >>> x, l, r = fullcar.road.iso8608("C", 100.0, 20.0, seed=1)
    >>> len(x) == len(l) == len(r) == 2001
    True
    """
    if not isinstance(cls, str):
        raise TypeError(f"cls must be a class letter, got {type(cls).__name__}")
    speed = real(speed_mps, "speed_mps")
    if 0.0 < speed < MIN_SPEED_MPS:  # (speed <= 0: the engine's own error)
        raise ValueError(f"speed_mps must be >= {MIN_SPEED_MPS} m/s, got {speed}")
    return _fullcar.iso8608(cls, real(length_m, "length_m"), speed,
                            integer(seed, "seed", 0, 2**64 - 1), real(dx_m, "dx_m"))
