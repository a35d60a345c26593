"""ISO 2631-1 frequency weightings of whole-body vibration."""

from __future__ import annotations

import numpy as np

from . import _fullcar
from ._checks import real, vec


def weighting(f, weighting: str = "wk") -> np.ndarray:
    """Complex response of the ISO 2631-1 weighting ``"wk"`` (vertical), ``"wd"`` (horizontal) or ``"we"`` (rotational) at ``f`` Hz."""
    return _fullcar.weighting(vec(np.atleast_1d(f), "f"), weighting)


def weighted_rms(signal, fs: float, weighting: str = "wk") -> float:
    """Frequency-weighted RMS of an acceleration signal sampled at ``fs`` Hz.

    Examples
    --------
    >>> import fullcar, numpy as np
    >>> t = np.arange(0, 100, 1e-3)
    >>> a = np.sin(2 * np.pi * 5 * t)
    >>> w = abs(fullcar.iso2631.weighting(5.0)[0])
    >>> bool(abs(fullcar.iso2631.weighted_rms(a, 1000.0) - w / 2 ** 0.5) < 0.01 * w)
    True
    """
    return _fullcar.weighted_rms(vec(signal, "signal"), real(fs, "fs"), weighting)
