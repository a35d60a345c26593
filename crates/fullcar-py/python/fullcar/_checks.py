"""Input validation shared by every public function: clear errors before Rust."""

from __future__ import annotations

import numpy as np

from ._fullcar import FullcarError


def is_plain(x) -> bool:
    """Whether ``x`` is already a C-contiguous 2-D float64 ndarray (what :func:`mat` returns)."""
    return is_float_matrix(x) and x.flags.c_contiguous


def is_float_matrix(x) -> bool:
    """Whether ``x`` is an aligned 2-D float64 ndarray of any memory layout
    (slices, transposes, Fortran order): what the engine's bindings read
    directly (a misaligned view, e.g. a field of a packed record array, is
    copied by :func:`mat` first)."""
    return type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == 2 and x.flags.aligned


def mat(x, name: str, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    """``x`` as a C-contiguous 2-D float64 array (a scalar becomes 1x1).

    Raises TypeError for non-numeric or complex data, ValueError for a wrong
    number of dimensions, a wrong shape or non-finite entries.
    """
    if is_plain(x):
        a = x  # already what is wanted: skip the conversions (hot path)
    else:
        a = _as_float_array(x, name)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2:
        raise ValueError(f"{name} must be 2-D, got {a.ndim}-D with shape {a.shape}")
    if rows is not None and a.shape[0] != rows:
        raise ValueError(f"{name} must have {rows} rows, got shape {a.shape}")
    if cols is not None and a.shape[1] != cols:
        raise ValueError(f"{name} must have {cols} columns, got shape {a.shape}")
    if not _all_finite(a):
        raise ValueError(f"{name} contains NaN or infinity")
    return a


def _as_float_array(x, name: str) -> np.ndarray:
    """``x`` as a C-contiguous float64 array of any dimension (type checks of :func:`mat`)."""
    if x is None:
        raise TypeError(f"{name} must be an array, got None")
    try:
        raw = np.asarray(x)
    except Exception as e:  # ragged nested lists and the like
        raise ValueError(f"{name} is not a valid array: {e}") from None
    _require_numeric(raw, name)
    return np.ascontiguousarray(raw, dtype=np.float64)


def _require_numeric(raw: np.ndarray, name: str) -> None:
    """TypeError unless ``raw`` holds real numbers: not objects, text, raw
    bytes, dates or durations (datetime64 / timedelta64 would otherwise be
    taken as their integer counts), nor complex numbers."""
    if raw.dtype == object or raw.dtype.kind in "USVmM":
        raise TypeError(f"{name} must be numeric, got dtype {raw.dtype}")
    if np.iscomplexobj(raw):
        raise TypeError(f"{name} must be real, got a complex array")


def _all_finite(a: np.ndarray) -> bool:
    """Whether every entry is finite, element by element. (A sum would be a
    little cheaper, but numpy warns when it meets inf and -inf, or when
    finite entries overflow it: a RuntimeWarning on a valid input.)"""
    return bool(np.isfinite(a).all())


def vec(x, name: str) -> np.ndarray:
    """``x`` as a contiguous 1-D float64 array of finite values."""
    if x is None:
        raise TypeError(f"{name} must be an array, got None")
    raw = np.asarray(x)
    _require_numeric(raw, name)
    a = np.ascontiguousarray(raw, dtype=np.float64).reshape(-1) if raw.ndim <= 1 else None
    if a is None:
        raise ValueError(f"{name} must be 1-D, got shape {raw.shape}")
    if not _all_finite(a):
        raise ValueError(f"{name} contains NaN or infinity")
    return a


def real(x, name: str) -> float:
    """``x`` as a finite float; TypeError for non-numbers, ValueError for NaN,
    infinity or an int too large for a float (never OverflowError)."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(x).__name__}")
    try:
        v = float(x)
    except OverflowError:
        raise ValueError(f"{name} is too large for a float, got an integer of {len(str(abs(x)))} digits") from None
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


def integer(x, name: str, lo: int = 0, hi: int = 2**63 - 1) -> int:
    """``x`` as an int in ``[lo, hi]``; TypeError for non-integers, ValueError
    out of range (never OverflowError)."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(x).__name__}")
    v = int(x)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {v}")
    return v


__all__ = ["mat", "vec", "real", "integer", "FullcarError"]
