"""Section 7: the nonlinear plant -- the same runs on the linear and the nonlinear plant, and where the
linear results break (travel beyond the bump stops, a tyre that would pull its wheel down)."""

from __future__ import annotations

import warnings

from .. import FullcarError, simulate
from ..sim import ValidityWarning
from .common import Context, builtin_scenario, improvement_pct, num, pct, table

CONTROLLERS = ["passive", "lqr", "mpc"]
PLANTS = ["linear", "nonlinear"]
BUMPS = ["single-bump-up", "double-bump-up", "single-bump-down", "double-bump-down"]
ROADS = ["iso8608-c", "iso8608-d", "iso8608-e"]
ROAD_SPEED_MPS = 20.0
"""The ISO 8608 roads' speed (72 km/h: a country road)."""
CORNERS = ("fl", "fr", "rl", "rr")
HEADERS = ["scenario", "controller", "plant", "Wk RMS [m/s^2]", "heave accel peak [m/s^2]", "travel peak [m]",
           "on the stops [s]", "stop force peak [N]", "airborne [s]", "min tyre load ratio", "linear validity"]


def groups(fast: bool) -> list[tuple[str, list[str]]]:
    """(title, scenarios) of the tables; fast mode keeps one scenario per group."""
    if fast:
        return [("thesis-comparison", ["thesis-comparison"]), ("The bump scenarios", BUMPS[:1]),
                ("ISO 8608 roads", ROADS[1:2])]
    return [("thesis-comparison", ["thesis-comparison"]), ("The bump scenarios", BUMPS), ("ISO 8608 roads", ROADS)]


def scenario(name: str, controller: str, plant: str, fast: bool) -> dict:
    """The built-in ``name`` with ``controller`` on ``plant`` (fast: 2 s roads, coarser MPC)."""
    sc = builtin_scenario(name)
    sc["plant"] = plant
    sc["controller"] = {"kind": controller}
    if controller == "mpc" and fast:
        sc["controller"].update({"sample_time_s": 0.02, "horizon": 10})
    if name.startswith("iso8608"):
        sc["road"]["speed_mps"] = ROAD_SPEED_MPS
        if fast:
            sc["sim"]["duration_s"] = 2.0
    return sc


def run(name: str, controller: str, plant: str, fast: bool):
    """``(SimResult or None, error message or None)``; a linear run's validity warning is expected here
    (the report shows its ``validity`` entry), so it is not shown."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            r = simulate(scenario(name, controller, plant, fast))
        return r, None
    except FullcarError as e:  # a run that fails is reported, not hidden
        return None, str(e)


def facts(r) -> dict:
    """The limit metrics of one run (None where the plant has none)."""
    m, ov = r.metrics, r.metrics["overall"]
    stops = [m[f"bump_stop_force_{c}"]["peak_abs"] for c in CORNERS if f"bump_stop_force_{c}" in m]
    return {"wk": m["heave_accel"]["wk_rms"], "accel_peak": m["heave_accel"]["peak_abs"],
            "travel": ov["susp_travel_peak"], "rattle": ov["rattle_space_m"], "contact": ov.get("bump_stop_contact_s"),
            "stop_peak": max(stops) if stops else None, "airborne": ov.get("airborne_s"),
            "min_ratio": ov.get("min_tyre_load_ratio"), "validity": dict(m.get("validity", {}))}


def validity_cell(v: dict) -> str:
    """The linear run's ``validity`` entries in words ('valid' when it has none)."""
    parts = []
    for key, what in (("travel_beyond_clearance", "travel beyond the stops"), ("negative_tyre_load", "a tyre pulls")):
        if v.get(f"{key}_s", 0.0) > 0.0:
            parts.append(f"{what} {num(v[key + '_s'])} s from t = {num(v[key + '_first_s'])} s")
    return "; ".join(parts) if parts else "valid"


def _range(xs, fmt) -> str:
    lo, hi = min(xs), max(xs)
    return fmt(lo) if fmt(lo) == fmt(hi) else f"{fmt(lo)} to {fmt(hi)}"


def _prose(res: dict, names: list[str]) -> str:
    """What the numbers of one group say: where the linear runs break and how far apart the plants are."""
    pairs = [(n, c, res[(n, c, "linear")], res[(n, c, "nonlinear")]) for n in names for c in CONTROLLERS
             if res[(n, c, "linear")] is not None and res[(n, c, "nonlinear")] is not None]
    if not pairs:
        return "No controller ran on both plants.\n"
    beyond = [(n, c, lin, nl) for n, c, lin, nl in pairs if lin["validity"].get("travel_beyond_clearance_s", 0.0) > 0.0]
    pulls = [(n, c, lin, nl) for n, c, lin, nl in pairs if lin["validity"].get("negative_tyre_load_s", 0.0) > 0.0]
    broken = [p for p in pairs if p[2]["validity"]]
    valid = [p for p in pairs if not p[2]["validity"]]
    label = (lambda n, c: c) if len(names) == 1 else (lambda n, c: f"{n} {c}")
    out = [f"Of the {len(pairs)} linear runs, {len(broken)} leave the range where the linear model holds"]
    if broken:
        out[0] += ": "
        what = []
        if beyond:
            what.append(f"travel beyond the stops ({num(beyond[0][2]['rattle'])} m) in {len(beyond)} ("
                        + ", ".join(f"{label(n, c)} {num(lin['travel'])} m for {num(lin['validity']['travel_beyond_clearance_s'])} s"
                                    for n, c, lin, _ in beyond) + ")")
        if pulls:
            what.append(f"a tyre that would pull its wheel down in {len(pulls)} (lowest total load "
                        + ", ".join(f"{label(n, c)} {num(lin['min_ratio'])}" for n, c, lin, _ in pulls)
                        + " times the static load)")
        out[0] += " and ".join(what)
    out[0] += "."
    if broken:
        dwk = [-improvement_pct(lin["wk"], nl["wk"]) for _, _, lin, nl in broken]
        acc = [nl["accel_peak"] / lin["accel_peak"] for _, _, lin, nl in broken]
        out.append(f"Where they do, the nonlinear plant's Wk RMS is {_range(dwk, lambda x: pct(x))} above the linear "
                   f"one's (negative: below) and its peak heave acceleration {_range(acc, lambda x: num(x, 2))} times "
                   "the linear one's")
        if beyond:
            out[-1] += (f"; on the nonlinear plant the runs that went beyond the stops travel "
                        f"{_range([nl['travel'] for _, _, _, nl in beyond], num)} m at most")
            on = [nl for _, _, _, nl in beyond if nl["contact"]]
            if on:
                out[-1] += (f", {len(on)} of the {len(beyond)} reach the stops (peak stop forces "
                            f"{_range([nl['stop_peak'] / 1e3 for nl in on], num)} kN, "
                            f"{_range([nl['contact'] for nl in on], num)} s of contact)")
        air = [(n, c, nl["airborne"]) for n, c, _, nl in broken if nl["airborne"]]
        if air:
            out[-1] += ("; wheels leave the road for " + ", ".join(f"{num(a)} s ({label(n, c)})" for n, c, a in air))
        out[-1] += "."
    if valid:
        rel = [abs(nl["wk"] - lin["wk"]) / lin["wk"] for _, _, lin, nl in valid]
        calm = all(not nl["contact"] and not nl["airborne"] for _, _, _, nl in valid)
        out.append(f"Where the linear run stays valid ({', '.join(label(n, c) for n, c, _, _ in valid)}) the two "
                   f"plants' Wk RMS agree to a relative {num(max(rel), 2)} or better"
                   + (" (the nonlinear runs reach no stop and lift no wheel: the plant is the linear one there, up "
                      "to RK4 against exact ZOH)." if calm else "."))
    for n in names:
        ranks = {}
        for plant in PLANTS:
            ok = [(res[(n, c, plant)]["wk"], c) for c in CONTROLLERS if res[(n, c, plant)] is not None]
            ranks[plant] = [c for _, c in sorted(ok)]
        if len(names) == 1 or ranks["linear"] != ranks["nonlinear"]:
            out.append(f"{'Ranked' if len(names) == 1 else n + ', ranked'} by Wk RMS: "
                       + "; ".join(f"{p} plant {' < '.join(ranks[p])}" for p in PLANTS)
                       + (" (the same order)" if ranks["linear"] == ranks["nonlinear"] else " (the order changes)") + ".")
    return " ".join(out) + "\n"


def _figure(ctx: Context, runs: dict) -> str:
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=ctx.figsize(9, 7))
    for c, color in (("passive", "0.5"), ("lqr", "C0"), ("mpc", "C1")):
        for plant, ls in (("linear", "--"), ("nonlinear", "-")):
            r = runs.get((c, plant))
            if r is None:
                continue
            kw = dict(color=color, ls=ls, lw=1, label=f"{c} {plant}")
            axes[0].plot(r.time, r.signals["susp_defl_fl"], **kw)
            axes[1].plot(r.time, r.signals["heave_accel"], **kw)
            if plant == "nonlinear":
                axes[2].plot(r.time, r.signals["bump_stop_force_fl"] / 1e3, **kw)
    rattle = next(iter(runs.values())).metrics["overall"]["rattle_space_m"]
    for y in (-rattle, rattle):
        axes[0].axhline(y, color="k", lw=0.6, ls=":")
    for ax, lab in zip(axes, ["susp_defl_fl [m]", "heave_accel [m/s^2]", "bump_stop_force_fl [kN]"]):
        ax.set_ylabel(lab, fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="x-small", ncol=3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title("thesis-comparison: linear (dashed) vs nonlinear (solid) plant; dotted: the stops")
    return ctx.save(fig, "nonlinear_comparison", "thesis-comparison on the linear and the nonlinear plant: "
                    "front-left travel, heave acceleration, front-left bump-stop force")


def section(ctx: Context) -> str:
    out = ["## 7. The nonlinear plant: where the linear results break\n"]
    mpc_note = " (fast mode: MPC with a 20 ms sample time and a 10-step horizon; ISO roads 2 s)" if ctx.fast else ""
    out.append(
        "Every scenario below runs twice per controller: on the linear model (`plant = \"linear\"`, exact ZOH, "
        "what sections 1-6 use) and on the nonlinear plant (`plant = \"nonlinear\"`, fixed-step RK4) of the same "
        "`thesis` preset, which has bump stops at the rattle space both ways (`VehicleParams::default_bump_stop`: "
        "5e4 N/m plus 1e9 N/m^3 of penetration, 500 N s/m of contact damping) and tyres that leave the road "
        "(`tyre_lift_off`). Controllers are designed on the linear model either way. The ISO 8608 roads (seed 1) run "
        f"at {num(ROAD_SPEED_MPS)} m/s{mpc_note}. Columns: the ISO 2631-1 Wk-weighted RMS and the peak of the heave "
        "acceleration, the peak suspension travel over the corners, the time with any corner on a stop and its "
        "peak force, the time with any wheel in the air, the lowest total tyre load over the static load, and the "
        "linear run's `validity` entries (time beyond the stops and with a pulling tyre, from their first "
        "instant). The linear plant has no stops and a tyre that pulls, so its contact and airborne cells are "
        "empty and its tyre load ratio can go below 0.\n")
    res, runs, failed = {}, {}, []
    for title, names in groups(ctx.fast):
        rows = []
        for n in names:
            for c in CONTROLLERS:
                for p in PLANTS:
                    r, err = run(n, c, p, ctx.fast)
                    if n == "thesis-comparison":
                        runs[(c, p)] = r
                    if r is None:
                        failed.append(f"{n} {c} on the {p} plant: {err}")
                        res[(n, c, p)] = None
                        rows.append((n, c, p, f"failed: {err}", *[""] * (len(HEADERS) - 4)))
                        continue
                    f = res[(n, c, p)] = facts(r)
                    lin = p == "linear"
                    rows.append((n, c, p, num(f["wk"]), num(f["accel_peak"]), num(f["travel"]),
                                 "-" if lin else num(f["contact"]), "-" if lin else num(f["stop_peak"]),
                                 "-" if lin else num(f["airborne"]), num(f["min_ratio"]),
                                 validity_cell(f["validity"]) if lin else "-"))
        rattle = next((v["rattle"] for v in res.values() if v is not None), None)
        out.append(f"\n### {title}\n\nRattle space (stop clearance) {num(rattle)} m.\n\n")
        out.append(table(HEADERS, rows))
        out.append("\n" + _prose(res, names))
    if failed:
        out.append("\nRuns that failed: " + "; ".join(failed) + ".\n")
    if any(v is not None for v in runs.values()):
        out.append("\n" + _figure(ctx, {k: v for k, v in runs.items() if v is not None}))
    lin = res.get(("thesis-comparison", "lqr", "linear"))
    nl = res.get(("thesis-comparison", "lqr", "nonlinear"))
    if lin is not None and nl is not None and lin["validity"]:
        ctx.gap(f"The thesis's comparison road (0.20-0.30 m bumps) is beyond the linear model: the ride LQR's linear "
                f"run travels {num(lin['travel'])} m in a {num(lin['rattle'])} m rattle space ({validity_cell(lin['validity'])}); "
                f"on the nonlinear plant the stops take {num(nl['stop_peak'] / 1e3 if nl['stop_peak'] else None)} kN and "
                f"its Wk RMS is {num(nl['wk'])} against {num(lin['wk'])} m/s^2 (section 7).")
    return "\n".join(out)
