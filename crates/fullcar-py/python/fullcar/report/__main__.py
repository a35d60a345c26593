"""``python -m fullcar.report OUTDIR [--fast]``: regenerate the thesis reproduction report."""

from __future__ import annotations

import argparse
import sys

HELP = """\
Regenerate the reproduction report of the thesis (Amertet 2019, LQR for a
full-car active suspension using reduced order): OUTDIR/reproduction.md and
OUTDIR/figures/*.png.

Sections: 1 the model (modes of the passive car; the thesis's Appendix A
matrix and why it is unstable), 2 order reduction (HSVs, bound, full vs
reduced on the single bump, minreal), 3 controllability, observability,
closed-loop stability and a Lyapunov check, 4 the four bump scenarios
(LQR designed without vs with actuator dynamics, thesis tables beside ours),
5 the comparison scenario (passive, PID, fuzzy, skyhook, LQR, LQG, MPC;
Tables 4.18/4.19; ISO 2631 comfort), 6 ISO 8608 roads and transmissibility,
7 the nonlinear plant (bump stops, tyre lift-off): thesis-comparison, the
four bumps and ISO 8608 roads C-E at 20 m/s on the linear vs the nonlinear
plant for passive, LQR and MPC, and where the linear results break,
8 what does not reproduce.

Every number is computed at generation time; the thesis's claims are quoted
from fullcar/report/thesis_values.py. A full run takes a few minutes (MPC
dominates); --fast takes seconds and is what the test suite runs.

examples:
  python -m fullcar.report docs/
  python -m fullcar.report --fast /tmp/report
"""


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m fullcar.report", description=HELP,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("outdir", help="output directory (created if missing); the report is OUTDIR/reproduction.md")
    p.add_argument("--fast", action="store_true",
                   help="short runs (2 s ISO roads, 2 speeds, coarser steps, MPC with 20 ms samples, one scenario per "
                        "group in section 7), small figures")
    p.add_argument("--dpi", type=int, default=100, help="figure resolution (default 100; fast mode uses 50)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    a = p.parse_args(argv)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("error: the report needs matplotlib (pip install 'fullcar[report]')", file=sys.stderr)
        return 2
    from .build import build
    try:
        build(a.outdir, fast=a.fast, dpi=a.dpi, log=(lambda *_: None) if a.quiet else print)
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
