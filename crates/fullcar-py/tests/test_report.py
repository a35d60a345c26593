"""The reproduction report (``python -m fullcar.report --fast``): structure, figures, and numbers
cross-checked against numpy / scipy / python-control rather than against the report's own code."""

import re
import subprocess
import sys

import control
import numpy as np
import pytest
import scipy.linalg as sla

pytest.importorskip("matplotlib")

import fullcar  # noqa: E402
from fullcar.report import thesis_values as tv  # noqa: E402
from fullcar.report.common import builtin_scenario, improvement_pct  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    r = subprocess.run([sys.executable, "-m", "fullcar.report", "--fast", "--quiet", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return out, (out / "reproduction.md").read_text(encoding="utf-8")


def _section(md: str, n: int) -> str:
    start = md.index(f"\n## {n}. ")
    end = md.find(f"\n## {n + 1}. ", start + 1)
    return md[start:] if end < 0 else md[start:end]


def _table_after(md: str, heading: str) -> list[list[str]]:
    """Rows (cells) of the first markdown table after ``heading``."""
    lines = md[md.index(heading):].splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[i + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_report_has_seven_sections_in_order(report):
    _, md = report
    pos = [md.index(f"\n## {n}. ") for n in range(1, 8)]
    assert pos == sorted(pos)
    for title in ("The model", "Order reduction", "Controllability", "four bump scenarios", "comparison scenario",
                  "Beyond the thesis", "does not reproduce"):
        assert title in md
    # Section 7 lists at least the Appendix A instability and one item per other finding.
    gaps = [line for line in _section(md, 7).splitlines() if line.startswith("- ")]
    assert len(gaps) >= 5


def test_figures_exist_and_are_nonempty_pngs(report):
    out, md = report
    refs = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    expected = {"hsv", "full_vs_reduced", "poles", "comparison", "iso8608_speed", "transmissibility"} | {
        f"bump_{s}" for s in ("single-bump-up", "double-bump-up", "single-bump-down", "double-bump-down")}
    assert {r.split("/")[1][:-4] for r in refs} == expected
    for r in refs:
        data = (out / r).read_bytes()
        assert data.startswith(PNG) and len(data) > 1000, r


def test_natural_frequencies_match_numpy_eigenvalues(report):
    _, md = report
    rows = _table_after(_section(md, 1), "### Natural frequencies")
    reported = sorted(float(r[2]) for r in rows)
    ev = np.linalg.eigvals(fullcar.model().A)
    # One entry per real pole or complex pair.
    ev = ev[ev.imag >= 0]
    expected = sorted(abs(ev) / (2 * np.pi))
    assert len(reported) == len(expected)
    assert np.allclose(reported, expected, rtol=2e-3)
    # Every mode of the passive car is damped.
    assert all(float(r[3]) > 0 for r in rows)


def test_appendix_a_is_unstable_per_numpy_and_the_report_says_so(report):
    _, md = report
    ev = np.linalg.eigvals(tv.appendix_a_matrix())
    unstable = ev[ev.real > 0]
    assert len(unstable) == 2 and np.isclose(unstable.real.max(), 7.19, atol=0.01)
    s1 = _section(md, 1)
    assert f"**{len(unstable)} eigenvalues have a positive real part** (largest {unstable.real.max():.3f}" in s1
    # Our own model is stable per numpy, as the report states.
    assert np.linalg.eigvals(fullcar.model().A).real.max() < 0
    assert "asymptotically stable" in s1


def test_percent_change_is_baseline_relative():
    # Thesis Table 4.2(a): 2.5e-5 without, 1.5e-5 with actuator dynamics; it prints 66.67 %.
    assert improvement_pct(2.5e-5, 1.5e-5) == pytest.approx(40.0)
    claimed = tv.BUMP_TABLES["single-bump-up"]["rows"]["bounce position"][0]
    assert claimed[2] == pytest.approx(100 * (claimed[0] - claimed[1]) / claimed[1], abs=0.01)


def test_bump_table_percentages_follow_from_its_numbers(report):
    _, md = report
    rows = _table_after(_section(md, 4), "### single-bump-up")
    first = rows[0]
    assert first[0] == "bounce position" and first[5] == "40.0 %"
    for r in rows:
        if r[6] not in ("-", "0") and r[7] != "-" and r[8] != "-":
            wo, wi = float(r[6]), float(r[7])
            # Cells carry 3 significant digits (relative error <= 0.5 % each): the percentage is known
            # to within 100 * (wi / wo) * 1 % plus its own rounding.
            assert float(r[8].rstrip(" %")) == pytest.approx(100 * (wo - wi) / wo, abs=0.06 + abs(wi / wo))


def test_lyapunov_check_agrees_with_scipy(report):
    _, md = report
    s3 = _section(md, 3)
    for act in ("first_order", "electro_hydraulic"):
        for inc in (False, True):
            sc = builtin_scenario("single-bump-up")
            sc["actuator"] = {"model": act}
            sc["controller"] = {"kind": "lqr", "include_actuator_dynamics": inc}
            acl = fullcar.lqr_design(sc).closed_loop().A
            P = sla.solve_continuous_lyapunov(acl.T, -np.eye(acl.shape[0]))
            stable = np.linalg.eigvals(acl).real.max() < 0
            assert stable == bool(np.linalg.eigvalsh((P + P.T) / 2).min() > 0)
            row = next(r for r in _table_after(s3, "### Closed-loop stability")
                       if r[0] == act and r[1] == ("with" if inc else "without"))
            assert row[-1].startswith("**yes**") == stable


def test_lqr_design_gain_matches_python_control():
    sc = builtin_scenario("single-bump-up")
    sc["actuator"] = {"model": "first_order"}
    d = fullcar.lqr_design(sc)
    s = d.lqr_sys
    b = s.B[:, [i for i, n in enumerate(s.input_names) if n.startswith(("cmd_", "force_"))]]
    K, S, _ = control.lqr(s.A, b, d.Q, d.R, d.N)
    assert np.allclose(d.K, K, rtol=1e-6, atol=1e-9 * np.abs(K).max())
    assert np.allclose(d.K_plant, d.K)  # full design with the plant's own actuator: same states


def test_help_teaches_the_command():
    r = subprocess.run([sys.executable, "-m", "fullcar.report", "--help"], capture_output=True, text=True)
    assert r.returncode == 0
    assert "--fast" in r.stdout and "python -m fullcar.report docs/" in r.stdout
