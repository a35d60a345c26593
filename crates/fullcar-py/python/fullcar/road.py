"""Road profiles."""

from __future__ import annotations

import numpy as np

from . import _fullcar


def iso8608(cls: str, length_m: float, speed_mps: float, seed: int = 0, dx_m: float = 0.05):
    """An ISO 8608 random road of class ``"A"`` .. ``"H"``: ``(distance_m, left_m, right_m)``.

    Seeded and reproducible; left/right coherence as documented in the Rust
    ``road`` module.

    Examples
    --------
    >>> import fullcar
    >>> x, l, r = fullcar.road.iso8608("C", 100.0, 20.0, seed=1)
    >>> len(x) == len(l) == len(r) == 2001
    True
    """
    return _fullcar.iso8608(str(cls), float(length_m), float(speed_mps), int(seed), float(dx_m))
