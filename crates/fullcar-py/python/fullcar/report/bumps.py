"""Section 4: the four bump scenarios -- LQR designed without vs with actuator dynamics, on a plant with them."""

from __future__ import annotations

from .. import simulate
from . import thesis_values as tv
from .common import NOISE_FLOOR, Context, builtin_scenario, improvement_pct, num, pct, table

SCENARIOS = ["single-bump-up", "double-bump-up", "single-bump-down", "double-bump-down"]
# Thesis quantity -> our output (front/rear force: the left corners; both sides see the same road).
OUTPUT = {"bounce position": "heave", "bounce velocity": "heave_rate", "pitch angle": "pitch", "pitch rate": "pitch_rate",
          "roll angle": "roll", "roll rate": "roll_rate", "front force": "actuator_force_fl",
          "rear force": "actuator_force_rl"}
METRICS = [("peak", "peak_abs"), ("settling time [s]", "settling_time_s"), ("rise time [s]", "rise_time_s")]


def runs(name: str, actuator: str, fast: bool) -> dict:
    """Passive, LQR without and LQR with actuator dynamics on ``name`` with an ``actuator`` plant."""
    out = {}
    for key, ctrl in (("passive", {"kind": "passive"}),
                      ("without", {"kind": "lqr", "include_actuator_dynamics": False}),
                      ("with", {"kind": "lqr", "include_actuator_dynamics": True})):
        sc = builtin_scenario(name)
        sc["actuator"] = {"model": actuator}
        sc["controller"] = ctrl
        if fast:
            sc["sim"]["dt_s"] = 2e-3
        out[key] = simulate(sc)
    return out


def _metric(r, output: str, metric: str):
    return r.metrics.get(output, {}).get(metric)


def _settled(r, output: str):
    """The settling time, or None when the signal is still moving at the end of the record."""
    t = _metric(r, output, "settling_time_s")
    return None if t is None or t >= r.time[-1] - 0.05 else t


def _settle_cell(r, output: str) -> str:
    t = _settled(r, output)
    return num(t) if t is not None else f"not settled in {num(r.time[-1])} s"


def _figure(ctx: Context, name: str, r: dict, actuator: str) -> str:
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 2, sharex=True, figsize=ctx.figsize(10, 9))
    for ax, (q, o) in zip(axes.flat, OUTPUT.items()):
        ax.plot(r["passive"].time, r["passive"].signals[o], color="0.6", lw=1, label="passive")
        ax.plot(r["without"].time, r["without"].signals[o], label="LQR without actuator dynamics")
        ax.plot(r["with"].time, r["with"].signals[o], "--", label="LQR with actuator dynamics")
        ax.set_ylabel(f"{q} [{tv.UNITS[q]}]", fontsize="small")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize="x-small")
    fig.suptitle(f"{name}, {actuator} plant")
    fig.tight_layout()
    return ctx.save(fig, f"bump_{name}", f"{name}: time responses on the {actuator} plant (cf. thesis Figs. 4.4-4.22)")


def section(ctx: Context, actuator: str, extra_actuators: list[str]) -> str:
    out = ["## 4. The four bump scenarios\n"]
    out.append(
        "The built-in scenarios `single-bump-up`, `double-bump-up`, `single-bump-down`, `double-bump-down` follow the "
        "thesis's timings (ch. 3.3, 4.2; the heights, not given by the thesis, are 5 cm; see "
        "`fullcar scenarios --show NAME`). Each runs on a plant with actuator dynamics "
        f"(`actuator.model = \"{actuator}\"`) with the passive suspension and with two LQRs (ride cost, full "
        "design model): one designed on a model **without** the actuator dynamics "
        "(`include_actuator_dynamics = false`, an ideal actuator assumed), one **with** them.\n\n"
        "Percent change is computed correctly: `(without - with) / without`, positive when the design with "
        f"actuator dynamics gives the smaller value. The thesis prints its formula as {tv.PERCENT_FORMULA['value']} "
        f"({tv.PERCENT_FORMULA['ref']}), i.e. it divides by the value *with* actuator dynamics; the column "
        "'thesis, recomputed' applies the correct formula to the thesis's own two numbers.\n\n"
        "Definitions differ: our settling time is the time (from the start of the record) after which the signal "
        "stays within 2 % of its peak around its final value, as the thesis's values seem to be; our rise time is "
        "the 10 %-90 % duration of the first excursion, whereas the thesis's 'rise times' (4 s, 5.05 s on a bump "
        "at 4 s) are instants, so rise times are not comparable.\n")
    worse, ratios = [], []
    wk_better = compared = 0
    for name in SCENARIOS:
        r = runs(name, actuator, ctx.fast)
        thesis = tv.BUMP_TABLES[name]
        rows = []
        for q, o in OUTPUT.items():
            claimed = thesis["rows"][q]
            noise = max(_metric(r[k], o, "peak_abs") for k in ("without", "with")) < NOISE_FLOOR
            for (label, key), cl in zip(METRICS, claimed):
                wo, wi = _metric(r["without"], o, key), _metric(r["with"], o, key)
                if key == "settling_time_s":
                    wo, wi = _settled(r["without"], o), _settled(r["with"], o)
                if noise:  # zero in exact arithmetic: timings of rounding noise mean nothing
                    wo, wi = (0.0, 0.0) if key == "peak_abs" else (None, None)
                ours = improvement_pct(wo, wi)
                rows.append((q if key == "peak_abs" else "", f"{label} [{tv.UNITS[q]}]" if key == "peak_abs" else label,
                             num(cl[0]) if cl else "-", num(cl[1]) if cl else "-", pct(cl[2]) if cl else "-",
                             pct(improvement_pct(cl[0], cl[1])) if cl else "-", num(wo), num(wi), pct(ours)))
                if key == "peak_abs" and ours is not None and ours < 0:
                    worse.append(f"{name} {q}")
        out.append(f"\n### {name}\n\nThesis: {thesis['ref']}.\n\n")
        out.append(table(["quantity", "metric", "thesis without", "thesis with", "thesis %", "thesis, recomputed",
                          "ours without", "ours with", "ours %"], rows))
        summary = [(k, num(_metric(v, "heave", "peak_abs")), num(_metric(v, "heave_accel", "wk_rms")),
                    num(_metric(v, "overall", "susp_travel_peak")), num(_metric(v, "overall", "actuator_force_peak")))
                   for k, v in r.items()]
        out.append("\nRide summary of the same runs (the thesis calls the passive peak infinite):\n\n")
        out.append(table(["controller", "heave peak [m]", "heave accel Wk RMS [m/s^2]", "travel peak [m]",
                          "force peak [N]"], summary))
        wk = [_metric(r[k], "heave_accel", "wk_rms") for k in ("without", "with")]
        tr = [_metric(r[k], "overall", "susp_travel_peak") for k in ("without", "with")]
        out.append(f"\nThe design with actuator dynamics lowers the heave-acceleration Wk RMS by "
                   f"{pct(improvement_pct(*wk))} and changes the peak travel by {pct(-improvement_pct(*tr))}: the ride "
                   "cost weighs body accelerations, suspension and tyre deflections and force, not body displacement, "
                   "so a design that knows the actuator lag buys comfort with displacement.\n")
        out.append("\n" + _figure(ctx, name, r, actuator))
        ratios.append((name, _metric(r["with"], "heave", "peak_abs") / thesis["rows"]["bounce position"][0][1]))
        wk_better += int(improvement_pct(*wk) > 0)
        compared += sum(1 for q, o in OUTPUT.items() if _metric(r["with"], o, "peak_abs") >= NOISE_FLOOR)
    thesis_peaks = [tv.BUMP_TABLES[n]["rows"]["bounce position"][0][k] for n in SCENARIOS for k in (0, 1)]
    ctx.gap("Bump response magnitudes: our heave peaks (LQR with actuator dynamics, 5 cm bumps) are "
            + ", ".join(f"{num(x, 2)} times ({n})" for n, x in ratios) + " the thesis's, whose bounce peaks are "
            f"{num(min(thesis_peaks))} to {num(max(thesis_peaks))} m; the thesis states no bump height, and "
            "responses that small need a bump of micrometres.")
    if worse:
        ctx.gap(f"Including the actuator dynamics in the design does not lower every peak, as the thesis claims: on "
                f"the {actuator} plant the peak is larger with them in {len(worse)} of the {compared} non-zero "
                f"peaks of the four scenarios, while the heave-acceleration Wk RMS is lower with them in "
                f"{wk_better} of the {len(SCENARIOS)} scenarios (comfort bought with displacement, see section 4).")
    roll = [tv.BUMP_TABLES[n]["rows"]["roll angle"][0][k] for n in SCENARIOS for k in (0, 1)]
    ctx.gap(f"Roll on the bump scenarios is zero in our runs (both sides hit together, symmetric car; peaks below "
            f"{num(NOISE_FLOOR)} rad are rounding, shown as 0); the thesis reports roll-angle peaks of "
            f"{num(min(roll))} to {num(max(roll))} rad, which follow from its asymmetric matrix.")
    for act in extra_actuators:
        rows = []
        for name in SCENARIOS:
            r = runs(name, act, ctx.fast)
            for k in ("passive", "without", "with"):
                v = r[k]
                rows.append((name if k == "passive" else "", k, num(_metric(v, "heave", "peak_abs")),
                             num(_metric(v, "heave_accel", "wk_rms")), num(_metric(v, "overall", "susp_travel_peak")),
                             num(_metric(v, "overall", "actuator_force_peak")),
                             _settle_cell(v, "heave")))
        first = runs(SCENARIOS[0], act, ctx.fast)
        wk = {k: _metric(v, "heave_accel", "wk_rms") for k, v in first.items()}
        base = builtin_scenario(SCENARIOS[0])
        base["controller"] = {"kind": "passive"}
        if ctx.fast:
            base["sim"]["dt_s"] = 2e-3
        ideal = _metric(simulate(base), "heave_accel", "wk_rms")
        out.append(f"\n### The same scenarios on the {act} plant\n\nThe linearised servo-valve and cylinder "
                   "(Alleyne & Hedrick parameters) with a bypass between the chambers "
                   "(`bypass_leakage_m3_per_s_pa`, see `ElectroHydraulicParams`): with zero command the actuator is "
                   "a damper of 2000 N s/m per corner in series with the 5 MN/m hydraulic spring. (Without the "
                   "bypass the closed valve locks the cylinder, the suspension is nearly rigid and the body rings "
                   "on the tyres.) On "
                   f"`{SCENARIOS[0]}` the heave-acceleration Wk RMS is {num(wk['passive'])} m/s^2 with zero command "
                   f"({num(ideal)} for the passive car with the ideal actuator), "
                   f"{num(wk['without'])} with the LQR designed without and {num(wk['with'])} with the actuator "
                   "dynamics (section 3 lists the closed-loop damping).\n\n")
        travel = {k: _metric(v, "overall", "susp_travel_peak") for k, v in first.items()}
        rattle = _metric(first["with"], "overall", "rattle_space_m")
        over = [k for k in ("without", "with") if travel[k] is not None and rattle is not None and travel[k] > rattle]
        if over:
            ctx.gap(f"On the {act} plant the LQR designed {' and '.join(over)} the actuator dynamics buys its comfort "
                    f"with suspension travel beyond the rattle space on {SCENARIOS[0]} (peak "
                    + ", ".join(f"{num(travel[k])} m {k}" for k in over) + f" vs {num(rattle)} m): the linear "
                    "model has no bump stop, so that ride is not reachable on a real car.")
        if min(wk["without"], wk["with"]) >= wk["passive"]:
            ctx.gap(f"On the {act} plant neither LQR improves on the zero-command ride (Wk RMS {num(wk['without'])} "
                    f"and {num(wk['with'])} m/s^2 on {SCENARIOS[0]}, zero command {num(wk['passive'])}).")
        elif wk["with"] >= wk["without"]:
            ctx.gap(f"On the {act} plant the LQR designed with the actuator dynamics is not better than the one "
                    f"designed without them (Wk RMS {num(wk['with'])} vs {num(wk['without'])} m/s^2 on "
                    f"{SCENARIOS[0]}), against the thesis's claim that including them makes the LQR clearly better.")
        out.append(table(["scenario", "controller", "heave peak [m]", "Wk RMS [m/s^2]", "travel peak [m]",
                          "force peak [N]", "heave settling [s]"], rows))
    return "\n".join(out)
