"""The reproduction report (``python -m fullcar.report --fast``): structure, figures, and numbers
cross-checked against numpy / scipy / python-control rather than against the report's own code."""

import re
import subprocess
import sys
import warnings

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


def test_report_has_eight_sections_in_order(report):
    _, md = report
    pos = [md.index(f"\n## {n}. ") for n in range(1, 9)]
    assert pos == sorted(pos)
    for title in ("The model", "Order reduction", "Controllability", "four bump scenarios", "comparison scenario",
                  "Beyond the thesis", "The nonlinear plant", "does not reproduce"):
        assert title in md
    # Section 8 lists at least the Appendix A instability and one item per other finding.
    gaps = [line for line in _section(md, 8).splitlines() if line.startswith("- ")]
    assert len(gaps) >= 5


def test_figures_exist_and_are_nonempty_pngs(report):
    out, md = report
    refs = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    expected = {"hsv", "full_vs_reduced", "poles", "comparison", "iso8608_speed", "transmissibility",
                "nonlinear_comparison"} | {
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


G = 9.80665
CORNERS = ("fl", "fr", "rl", "rr")


def _static_loads():
    """Static total load of each corner's tyre, N, from the thesis car's masses and axle distances."""
    v = fullcar.vehicle_params("thesis")
    a, b, ms = v["cg_to_front_axle_m"], v["cg_to_rear_axle_m"], v["sprung_mass_kg"]
    front = (ms * b / (a + b) / 2 + v["unsprung_mass_front_kg"]) * G
    rear = (ms * a / (a + b) / 2 + v["unsprung_mass_rear_kg"]) * G
    return np.array([front, front, rear, rear]), v["rattle_space_m"]


def _cell_close(cell: str, value: float, what: str):
    # Cells carry 3 significant digits.
    assert float(cell) == pytest.approx(value, rel=6e-3, abs=1e-12), what


@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
def test_nonlinear_section_limits_follow_from_the_signals(report, plant):
    """The section's limit cells of thesis-comparison with the LQR, recomputed with numpy from the
    run's recorded signals: travel, time beyond the stops, stop contact and force, airborne time, tyre load."""
    _, md = report
    rows = _table_after(_section(md, 7), "### thesis-comparison")
    header = ["scenario", "controller", "plant", "wk", "accel", "travel", "contact", "stop", "airborne", "ratio",
              "validity"]
    row = dict(zip(header, next(r for r in rows if r[1] == "lqr" and r[2] == plant)))
    sc = builtin_scenario("thesis-comparison")
    sc.update(plant=plant, controller={"kind": "lqr"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = fullcar.simulate(sc)
    dt = float(np.diff(r.time).mean())
    f0, rattle = _static_loads()
    d = np.array([r.signals[f"susp_defl_{c}"] for c in CORNERS])
    load = np.array([r.signals[f"tyre_force_{c}"] for c in CORNERS]) + f0[:, None]
    _cell_close(row["travel"], np.abs(d).max(), "travel peak")
    _cell_close(row["accel"], np.abs(r.signals["heave_accel"]).max(), "heave acceleration peak")
    if plant == "linear":
        beyond = (np.abs(d) > rattle).any(axis=0)
        assert beyond.any(), "the linear LQR run leaves the rattle space (issue #23)"
        m = re.fullmatch(r"travel beyond the stops ([0-9.e-]+) s from t = ([0-9.e-]+) s(; .*)?", row["validity"])
        assert m, row["validity"]
        _cell_close(m.group(1), beyond.sum() * dt, "time beyond the stops")
        _cell_close(m.group(2), r.time[np.argmax(beyond)], "first time beyond the stops")
        assert (m.group(3) is not None) == bool((load < 0).any())
        _cell_close(row["ratio"], (load / f0[:, None]).min(), "min tyre load ratio")
        assert row["contact"] == row["stop"] == row["airborne"] == "-"
    else:
        stop = np.array([r.signals[f"bump_stop_force_{c}"] for c in CORNERS])
        assert (np.abs(d).max() > rattle) == (stop != 0).any()
        _cell_close(row["contact"], (stop != 0).any(axis=0).sum() * dt, "time on the stops")
        _cell_close(row["stop"], np.abs(stop).max(), "stop force peak")
        airborne = (load <= 1e-9 * f0[:, None]).any(axis=0)
        _cell_close(row["airborne"], airborne.sum() * dt, "airborne time")
        assert airborne.any() and row["ratio"] == "0"
        assert row["validity"] == "-"


def test_nonlinear_section_prose_counts_its_tables(report):
    """Each group's sentence on how many linear runs break counts the table's own validity cells."""
    _, md = report
    s7 = _section(md, 7)
    for block in s7.split("\n### ")[1:]:
        rows = _table_after("### " + block, "### ")
        linear = [r for r in rows if r[2] == "linear"]
        broken = [r for r in linear if r[-1] != "valid"]
        assert f"Of the {len(linear)} linear runs, {len(broken)} leave the range" in block
        pulls = [r for r in linear if "a tyre pulls" in r[-1]]
        assert all(float(r[9]) < 0 for r in pulls) and all(float(r[9]) >= 0 for r in linear if r not in pulls)
        for r in rows:
            if r[2] == "nonlinear":
                assert float(r[9]) >= 0  # lift-off: a tyre never pulls
