"""Section 2: order reduction -- HSVs, chosen order and bound, full vs reduced on the single bump, minreal."""

from __future__ import annotations

import numpy as np

from .. import balred, forced_response, lqr_design, minreal, model, simulate
from . import thesis_values as tv
from .common import NOISE_FLOOR, Context, builtin_scenario, num, table

ORDER = tv.REDUCED_ORDER["value"]
ROADS = ["road_fl", "road_fr", "road_rl", "road_rr"]
RESPONSE_OUTPUTS = ["heave", "pitch", "roll"]


def section(ctx: Context) -> str:
    import matplotlib.pyplot as plt

    out = ["## 2. Order reduction\n"]
    sc = builtin_scenario("single-bump-up")
    sc["controller"] = {"kind": "lqr", "design_model": "reduced", "reduced_order": ORDER}
    d = lqr_design(sc)
    hsv = d.hsv
    out.append(
        f"The thesis reduces its model from 14 to {ORDER} states ({tv.REDUCED_ORDER['ref']}). We reduce by balanced "
        "truncation (`fullcar.balred`), the reduction a `design_model = \"reduced\"` LQR uses: the map from "
        "the commands and road inputs to the ride outputs (body accelerations, suspension and tyre deflections), "
        "each scaled by its ride-cost scale so that the Hankel singular values (HSVs) compare like with like. "
        f"HSVs of the passive model (`lqr_design(...).hsv`, {len(hsv)} values):\n\n"
        + ", ".join(f"`{num(h, 3)}`" for h in hsv) + "\n")
    bounds = [(n, 2 * float(np.sum(hsv[n:]))) for n in range(1, len(hsv))]
    out.append("\nThe H-infinity error bound of truncating to `n` states is `2 * sum(HSV[n:])` "
               "(relative to the largest HSV in the last column):\n\n")
    out.append(table(["order n", "error bound", "bound / HSV[0]"],
                     [(n, num(b), num(b / hsv[0])) for n, b in bounds if n >= 6]))
    out.append(f"\n**Chosen order: {d.order}** (the thesis's), error bound {num(d.error_bound)} "
               f"({num(100 * d.error_bound / hsv[0], 3)} % of the largest HSV). The HSVs decay slowly "
               f"(HSV[{ORDER}] / HSV[0] = {num(hsv[ORDER] / hsv[0])}): seen from four commands and four road inputs, "
               "all 14 states matter for the ride outputs, so a 10-state design model is a real approximation.\n")
    fig, ax = plt.subplots(figsize=ctx.figsize(7, 3.2))
    ax.bar(np.arange(1, len(hsv) + 1), hsv, color=["C0" if i < ORDER else "C3" for i in range(len(hsv))])
    ax.set_yscale("log")
    ax.axvline(ORDER + 0.5, color="k", ls="--", lw=1)
    ax.set_xlabel("state index")
    ax.set_ylabel("Hankel singular value")
    ax.set_title(f"HSVs of the scaled ride map; kept {ORDER} (blue), discarded (red)")
    ax.grid(True, axis="y", alpha=0.3)
    out.append("\n" + ctx.save(fig, "hsv", "Hankel singular values and the chosen order"))

    # Full vs reduced on the single bump (the thesis's Fig. 3.10): road inputs -> heave, pitch, roll.
    passive = simulate("single-bump-up", "passive")
    t = passive.time
    u = np.vstack([passive.signals[r] for r in ROADS])
    full = model("thesis").select(inputs=ROADS, outputs=RESPONSE_OUTPUTS)
    red, info = balred(full, ORDER, return_info=True)
    yf = forced_response(full, t, u).outputs
    yr = forced_response(red, t, u).outputs
    rows = []
    for i, o in enumerate(RESPONSE_OUTPUTS):
        peak = float(np.abs(yf[i]).max())
        err = float(np.abs(yf[i] - yr[i]).max())
        if peak < NOISE_FLOOR:
            rows.append((o, f"0 (rounding: {num(peak)})", num(err), "- (no response)"))
        else:
            rows.append((o, num(peak), num(err), num(100 * err / peak, 3) + " %"))
    out.append(
        f"\n### Full vs reduced responses on the single bump (thesis Fig. 3.10)\n\nThe passive car, road heights "
        f"of `single-bump-up` in, heave/pitch/roll out; the {full.nstates}-state model against its {red.nstates}-state "
        f"balanced truncation (`fullcar.balred(sys, {ORDER})`, bound {num(info.error_bound)}):\n\n")
    out.append(table(["output", "peak (full)", "max abs difference", "relative"], rows))
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=ctx.figsize(7, 4.5))
    for ax, i, unit in ((axes[0], 0, "m"), (axes[1], 1, "rad")):
        ax.plot(t, yf[i], label=f"full ({full.nstates} states)")
        ax.plot(t, yr[i], "--", label=f"reduced ({red.nstates} states)")
        ax.set_ylabel(f"{RESPONSE_OUTPUTS[i]} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title("single bump up: full vs reduced model (cf. thesis Fig. 3.10)")
    out.append("\n" + ctx.save(fig, "full_vs_reduced", "Full vs reduced model on the single bump (cf. thesis Fig. 3.10)"))
    out.append("\nRoll is exactly zero on this road: both sides of the car meet the bump together and the car is "
               "left-right symmetric.\n")

    # minreal's verdict.
    m14 = model("thesis")
    r_all, i_all = minreal(m14, return_info=True)
    hp = m14.select(outputs=["heave", "pitch"])
    r_hp, i_hp = minreal(hp, return_info=True)
    out.append(
        f"\n### Minimal realisation\n\n`fullcar.minreal` on the 14-state model with all its inputs and "
        f"{m14.noutputs} outputs keeps **{r_all.nstates} states** (removed {len(i_all['removed_uncontrollable'])} "
        f"uncontrollable and {len(i_all['removed_unobservable'])} unobservable modes, tolerance "
        f"{num(i_all['tol_used'])}): the model is already minimal, and no exact 'minimal realisation' can shrink "
        f"it to {ORDER}. Only by looking at fewer outputs does structure disappear: with heave and pitch as the "
        f"only outputs (the thesis's `C` has 2 rows), minreal keeps {r_hp.nstates} states, because the roll and "
        "anti-symmetric wheel-hop modes of a symmetric car are unobservable from heave and pitch. Neither "
        f"count is {ORDER}; the thesis's {ORDER}-state model is an approximation (or, as Appendix B's pole list "
        "shows, a reduction of its unstable matrix), not a minimal realisation.\n")
    if r_all.nstates != ORDER:
        ctx.gap(f"'Minimal realisation 14 -> {ORDER}': our 14-state model is minimal (minreal keeps "
                f"{r_all.nstates} states; {r_hp.nstates} with heave and pitch as the only outputs). A {ORDER}-state "
                f"model can only be an approximation; ours (balanced truncation) has error bound "
                f"{num(d.error_bound)} on the scaled ride map.")
    return "\n".join(out)
