"""Section 3: controllability, observability, closed-loop stability and the Lyapunov check."""

from __future__ import annotations

import numpy as np

from .. import ctrb, lqr_design, lyap, obsv, simulate
from . import thesis_values as tv
from .common import Context, builtin_scenario, improvement_pct, num, pct, table

# The LQG's default sensors: four suspension deflections and the three body accelerations.
SENSORS = ["susp_defl_fl", "susp_defl_fr", "susp_defl_rl", "susp_defl_rr", "heave_accel", "pitch_accel", "roll_accel"]



def lyapunov_verdict(p_min: float, lhs_max: float, rounding: float) -> str:
    """The Lyapunov check's verdict: ``P > 0`` and ``A'P + PA < 0``; the second
    test is undecidable in double precision below ``rounding`` (the error of
    forming ``A'P + PA``), which the verdict then says."""
    if p_min > 0 and lhs_max < 0:
        return "**yes**"
    if p_min > 0 and lhs_max < rounding:
        return "**yes** (P > 0; A'P+PA < 0 only to rounding)"
    return "no"

def design_scenario(actuator: str, include_actuator_dynamics: bool, base: str = "single-bump-up") -> dict:
    """A built-in bump scenario on a plant with ``actuator``, LQR designed with or without its dynamics."""
    sc = builtin_scenario(base)
    sc["actuator"] = {"model": actuator}
    sc["controller"] = {"kind": "lqr", "include_actuator_dynamics": include_actuator_dynamics}
    return sc


def modal_margin(a: np.ndarray, b: np.ndarray, dual: bool = False) -> float:
    """PBH eigenvector test: the smallest ``|w^H B| / (|w| |B|)`` over the left eigenvectors ``w`` of ``A``.

    Zero means a mode the inputs cannot move (with ``dual``: a mode the outputs ``C = b`` cannot see,
    tested on ``A^T``, ``C^T``). Insensitive to the scale of the inputs, unlike the Krylov matrix's rank.
    """
    if dual:
        a, b = a.T, b.T
    _, w = np.linalg.eig(a.T)  # columns: left eigenvectors of a
    nb = np.linalg.norm(b, 2)
    return min(float(np.linalg.norm(w[:, i].conj() @ b) / (np.linalg.norm(w[:, i]) * nb)) for i in range(w.shape[1]))


def thesis_weights(ctx: Context) -> str:
    """The thesis's Q = 10000 I, R = 0.01 I on our (ideal-actuator, full) model, against the passive car."""
    sc = builtin_scenario("single-bump-up")
    n, m = 14, 4
    sc["controller"] = {"kind": "lqr", "weights": {"q": (1e4 * np.eye(n)).tolist(), "r": (0.01 * np.eye(m)).tolist()}}
    d = lqr_design(sc)
    r_thesis, r_passive, r_ride = simulate(sc), simulate("single-bump-up", "passive"), simulate("single-bump-up")
    rows = [(label, num(r.metrics["heave"]["peak_abs"]), num(r.metrics["heave_accel"]["wk_rms"]),
             num(r.metrics["overall"]["actuator_force_peak"])) for label, r in
            (("passive", r_passive), ("LQR, thesis weights", r_thesis), ("LQR, ride cost", r_ride))]
    wk = [r.metrics["heave_accel"]["wk_rms"] for r in (r_passive, r_thesis)]
    ctx.gap(f"The thesis's weights ({tv.LQR_WEIGHTS['value']}) on SI states and newton forces make force expensive: "
            f"on our model the gain's largest entry is {num(np.abs(d.K).max())} and the Wk RMS on single-bump-up "
            f"changes by only {pct(improvement_pct(*wk))} against passive. We use an output-weighted ride cost "
            "(body accelerations, suspension and tyre deflections, forces), which is where the cross term N of eq. "
            "3.27 comes from.")
    return (f"\n### The thesis's weights\n\nThe thesis's `{tv.LQR_WEIGHTS['value']}` ({tv.LQR_WEIGHTS['ref']}) as "
            f"explicit weights on our 14-state model (ideal actuator), on `single-bump-up`; largest gain entry "
            f"{num(np.abs(d.K).max())} (N per m or rad or m/s):\n\n"
            + table(["controller", "heave peak [m]", "Wk RMS [m/s^2]", "force peak [N]"], rows))


def section(ctx: Context, actuators: list[str]) -> str:
    import matplotlib.pyplot as plt

    out = ["## 3. Controllability, observability, closed-loop stability\n"]
    rows = []
    for act in ["ideal"] + actuators:
        d = lqr_design(design_scenario(act, True))
        p = d.plant
        bc = p.B[:, d.command_inputs]
        cs = p.select(outputs=SENSORS).C
        rc = int(np.linalg.matrix_rank(ctrb(p.A, bc)))
        ro = int(np.linalg.matrix_rank(obsv(p.A, cs)))
        rows.append((act, p.nstates, f"{rc}", num(modal_margin(p.A, bc), 2), f"{ro}",
                     num(modal_margin(p.A, cs, dual=True), 2)))
    out.append(
        f"The thesis reports a controllability rank of {tv.CONTROLLABILITY_RANK['value']} for its reduced model "
        f"({tv.CONTROLLABILITY_RANK['ref']}). For our plants, from the four actuator commands "
        "(`fullcar.ctrb`) and to the LQG's seven sensors (`fullcar.obsv`: four suspension deflections, three body "
        "accelerations). The numerical rank of the Krylov matrices (`numpy.linalg.matrix_rank`) is fragile: "
        "powers of `A` up to `A^(n-1)` span many decades, so it reports less than full rank for systems that are "
        "controllable. The PBH eigenvector test is scale-robust: for every mode, the cosine between its left "
        "eigenvector and the input space, `|w^H B| / (|w| |B|)` (for observability the right eigenvector and "
        "`C`); its smallest value over the modes is shown, zero would mean a mode the commands cannot move or the "
        "sensors cannot see:\n\n")
    out.append(table(["plant actuator", "states", "Krylov rank ctrb", "PBH min cosine (ctrb)", "Krylov rank obsv",
                      "PBH min cosine (obsv)"], rows))

    out.append("\n### Closed-loop stability and the Lyapunov check\n\n"
               "LQR with the ride cost (`weights = \"ride\"`), designed on the full model with or without the "
               "actuator dynamics, closed around the plant with actuator dynamics (`LqrDesign.closed_loop()`: "
               "`A - B K` with the gain mapped onto the plant's states by name, zero on states the design does not "
               "have). The Lyapunov check solves `A_cl^T P + P A_cl = -I` (`fullcar.lyap`) and tests `P > 0` and "
               "`A_cl^T P + P A_cl < 0` by their eigenvalues, the second up to the rounding error of forming it in "
               "double precision (`n eps ||A_cl|| ||P||`, Frobenius norms; with the electro-hydraulic actuator "
               "`||A_cl|| ||P||` is about 1e20, so that error exceeds the `-I` being checked):\n\n")
    rows, ric_rows = [], []
    figdata = []
    for act in actuators:
        for inc in (False, True):
            d = lqr_design(design_scenario(act, inc))
            acl = d.closed_loop().A
            poles = d.closed_loop().poles()
            n = acl.shape[0]
            P = lyap(acl.T, np.eye(n))
            lhs = acl.T @ P + P @ acl
            peig = np.linalg.eigvalsh((P + P.T) / 2)
            leig = np.linalg.eigvalsh((lhs + lhs.T) / 2)
            resid = float(np.linalg.norm(lhs + np.eye(n)) / np.sqrt(n))
            rounding = n * np.finfo(float).eps * np.linalg.norm(acl) * np.linalg.norm(P)
            # The LQR's own certificate: the Riccati solution on its design model.
            cmd = [i for i, nm in enumerate(d.lqr_sys.input_names) if nm.startswith(("cmd_", "force_"))]
            ad = d.lqr_sys.A - d.lqr_sys.B[:, cmd] @ d.K
            ric = ad.T @ d.P + d.P @ ad
            ric_rows.append((act, "with" if inc else "without", d.lqr_sys.nstates,
                             num(np.linalg.eigvalsh((d.P + d.P.T) / 2).min()),
                             num(np.linalg.eigvalsh((ric + ric.T) / 2).max())))
            slow = poles[np.argmax(poles.real)]
            zeta = [-z.real / abs(z) for z in poles if abs(z) > 0]
            rows.append((act, "with" if inc else "without", num(poles.real.max(), 4), num(slow, 4), num(min(zeta), 3),
                         num(peig.min()), num(leig.max(), 4), num(resid, 2),
                         lyapunov_verdict(peig.min(), leig.max(), rounding)))
            figdata.append((act, inc, d.plant.poles(), poles))
    out.append(table(["plant actuator", "LQR designed ... actuator dynamics", "max Re(pole) [1/s]",
                      "slowest pole", "min damping ratio", "min eig P", "max eig(A'P+PA)", "residual", "Lyapunov stable"],
                     rows))
    out.append("\nWith `Q = I` the second condition holds by construction (to the residual shown, and where "
               "`n eps ||A_cl|| ||P||` exceeds 1 only to rounding: such rows say so); the content of "
               "the check is `P > 0`, which a Lyapunov solution has only for a stable `A_cl`. A certificate that is "
               "not built in is the LQR's own: its Riccati solution `P` on the design model, with "
               "`A_d = A - B K` of that model, must give `P > 0` and `A_d^T P + P A_d <= 0`:\n\n")
    out.append(table(["plant actuator", "LQR designed ... actuator dynamics", "design states", "min eig P (Riccati)",
                      "max eig(A_d'P+PA_d)"], ric_rows))
    semi = [f"{r[0]} {r[1]}" for r in ric_rows if float(r[3]) < 1e-6]
    if semi:
        out.append("\nFor " + ", ".join(semi) + " the Riccati solution is only semidefinite (smallest eigenvalue at "
                   "rounding level): the ride cost does not weigh the actuator's internal states, so `x^T P x` does "
                   "not see every direction and only the `fullcar.lyap` certificate above proves stability there.\n")
    out.append(thesis_weights(ctx))
    fastest = min(complex(z).real for z in tv.CLOSED_LOOP_POLES["value"])
    out.append(f"\nThe thesis's closed-loop eigenvalues ({tv.CLOSED_LOOP_POLES['ref']}; its weights "
               f"{tv.LQR_WEIGHTS['value']}, {tv.LQR_WEIGHTS['ref']}): "
               + ", ".join(f"`{num(z, 6)}`" for z in tv.CLOSED_LOOP_POLES["value"]) +
               f". Values such as {num(fastest, 6)} 1/s (a time constant of {num(-1e6 / fastest, 2)} microseconds) "
               "cannot come from a suspension with the stated weights. We do not reproduce them.\n")
    ctx.gap(f"The closed-loop eigenvalues of ch. 4.1 (down to {num(fastest, 6)} 1/s) do not follow from the stated "
            "Q and R; ours are listed in section 3.")

    fig, axes = plt.subplots(1, len(actuators), figsize=ctx.figsize(5 * len(actuators), 4), squeeze=False)
    for ax, act in zip(axes[0], actuators):
        ol = next(f[2] for f in figdata if f[0] == act)
        ax.plot(ol.real, ol.imag, "kx", label="open loop (plant)")
        for a_, inc, _, cl in figdata:
            if a_ == act:
                ax.plot(cl.real, cl.imag, "o" if inc else "s", mfc="none",
                        label=f"LQR {'with' if inc else 'without'} actuator dynamics")
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlabel("Re [1/s]")
        ax.set_ylabel("Im [rad/s]")
        ax.set_title(f"poles, {act} plant")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    out.append("\n" + ctx.save(fig, "poles", "Open- and closed-loop poles (symmetric-log real axis)"))
    return "\n".join(out)
