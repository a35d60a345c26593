"""Accuracy of fullcar.care vs scipy.linalg.solve_continuous_are on
ill-conditioned CARE families with closed-form solutions (CAREX-style,
cases in crates/fullcar-py/tests/carex_cases.py).

    python benches/carex.py            # Markdown table on stdout
    python benches/carex.py --machine  # also the machine description

Columns: the family and its parameter; fullcar's condition estimate (the
`condition` of its RiccatiSolution); for each solver the relative residual
(recomputed here by one formula for both) and the relative error against
the closed form, or the error it raised.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import numpy as np
import scipy
import scipy.linalg

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "fullcar-py", "tests"))

import fullcar  # noqa: E402
from fullcar import _fullcar  # noqa: E402
from carex_cases import FAMILIES, rel_error, residual  # noqa: E402


def fmt(v: float) -> str:
    return f"{v:.1e}"


def run_fullcar(A, B, Q, R, X_true):
    try:
        X, _L, _G, _res, cond, _method = _fullcar.care(A, B, Q, R, None)
    except ValueError as e:
        return None, f"error: {str(e)[:60]}", ""
    return cond, fmt(residual(A, B, Q, R, X)), fmt(rel_error(X, X_true))


def run_scipy(A, B, Q, R, X_true):
    try:
        X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (ValueError, np.linalg.LinAlgError) as e:
        return f"error: {str(e)[:60]}", ""
    if not np.all(np.isfinite(X)):
        return "non-finite X", ""
    return fmt(residual(A, B, Q, R, X)), fmt(rel_error(X, X_true))


def machine() -> str:
    lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    keep = ("Model name", "CPU(s)", "Thread(s) per core", "L2 cache", "L3 cache")
    cpu = "; ".join(" ".join(l.split()) for l in lscpu.splitlines() if l.split(":")[0].strip() in keep)
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    return (
        f"- CPU: {cpu}\n"
        f"- OS: {platform.platform()}\n"
        f"- Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"fullcar {fullcar.__version__} ({rustc})\n"
    )


def main() -> None:
    if "--machine" in sys.argv:
        print(machine())
    print("| family | parameter | condition (fullcar) | fullcar residual | fullcar rel. error | scipy residual | scipy rel. error |")
    print("|---|---|---|---|---|---|---|")
    for name, pname, make, values in FAMILIES:
        for v in values:
            A, B, Q, R, X_true = make(v)
            cond, f_res, f_err = run_fullcar(A, B, Q, R, X_true)
            s_res, s_err = run_scipy(A, B, Q, R, X_true)
            c = fmt(cond) if cond is not None else "-"
            print(f"| {name} | {pname} = {v:g} | {c} | {f_res} | {f_err} | {s_res} | {s_err} |")


if __name__ == "__main__":
    main()
