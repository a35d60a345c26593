"""Section 1: the model -- modes of the passive thesis car, and the thesis's own Appendix A matrix."""

from __future__ import annotations

import numpy as np

from .. import StateSpace, mechanical_matrices, model, model_modes, modes_of, vehicle_params
from . import thesis_values as tv
from .common import Context, num, table

# Table 5.1 symbols -> our vehicle parameter names.
_PARAMS = [("ms", "sprung_mass_kg"), ("muf", "unsprung_mass_front_kg"), ("mur", "unsprung_mass_rear_kg"),
           ("Ip", "pitch_inertia_kgm2"), ("Ir", "roll_inertia_kgm2"), ("kf", "spring_front_n_per_m"),
           ("kr", "spring_rear_n_per_m"), ("bf", "damper_front_ns_per_m"), ("br", "damper_rear_ns_per_m"),
           ("kt", "tyre_stiffness_front_n_per_m"), ("a", "cg_to_front_axle_m"), ("b", "cg_to_rear_axle_m"),
           ("Tf", "half_track_front_m"), ("Tr", "half_track_rear_m")]


def appendix_a_analysis() -> dict:
    """Eigenvalues and structural defects of the thesis's Appendix A matrix (used by sections 1 and 7)."""
    a = tv.appendix_a_matrix()
    poles = StateSpace(a, np.zeros((14, 0)), np.zeros((0, 14)), np.zeros((0, 0))).poles()
    a21, a22 = a[7:, :7], a[7:, 7:]
    v = tv.TABLE_5_1["value"]
    # Inertias in the thesis's coordinate order (roll, pitch, heave, wheels 1-2 front, 3-4 rear).
    m = np.diag([v["Ir"], v["Ip"], v["ms"], v["muf"], v["muf"], v["mur"], v["mur"]])
    k_implied, c_implied = -m @ a21, -m @ a22
    asym = lambda x: float(np.linalg.norm(x - x.T) / np.linalg.norm(x))
    return {"a": a, "poles": poles, "unstable": [p for p in poles if p.real > 0], "k_asym": asym(k_implied),
            "c_asym": asym(c_implied), "c_min_eig": float(np.linalg.eigvalsh((c_implied + c_implied.T) / 2).min()),
            "a22_diag": np.diag(a22), "a21_diag": np.diag(a21)}


def section(ctx: Context) -> str:
    out = ["## 1. The model\n"]
    vp = vehicle_params("thesis")
    out.append("The thesis car (Table 5.1, read with the units corrected as in the reading guide) is the `thesis` "
               "preset. Every parameter below is read back from the engine:\n")
    rows = [(sym, num(tv.TABLE_5_1["value"][sym], 6), name, num(vp[name], 6),
             "yes" if abs(vp[name] - tv.TABLE_5_1["value"][sym]) <= 1e-9 * abs(vp[name]) else "**no**")
            for sym, name in _PARAMS]
    out.append(table(["Table 5.1", "thesis value", "our parameter", "our value", "same"], rows))
    out.append(f"\nTyre damping is neglected as in the thesis "
               f"(`tyre_damping_front_ns_per_m` = {num(vp['tyre_damping_front_ns_per_m'])}).\n")

    sys = model("thesis")
    p = sys.poles()
    modes = model_modes("thesis")
    out.append(f"\n### Natural frequencies and damping of the passive car\n\nThe passive 7-DOF model derived from "
               f"Newton's laws (`fullcar.model()`: {sys.nstates} states, {sys.ninputs} inputs, {sys.noutputs} named "
               f"outputs) has these modes (`fullcar.model_modes()`, each labelled by the coordinate with the largest "
               f"share of its kinetic energy):\n")
    out.append(table(["mode (dominant coordinate)", "pole [1/s]", "natural frequency [Hz]", "damping ratio"],
                     [(m.dominant_state, num(m.pole, 4), num(m.natural_frequency_hz, 4), num(m.damping_ratio, 3))
                      for m in modes]))
    out.append(f"\nLargest real part of any pole: {num(p.real.max(), 4)} 1/s, so the passive car is "
               f"{'asymptotically stable' if p.real.max() < 0 else '**not stable**'}.\n")

    mm = mechanical_matrices("thesis")
    mmat, cmat, kmat = mm["m"], mm["c"], mm["k"]
    sym_k = float(np.linalg.norm(kmat - kmat.T) / np.linalg.norm(kmat))
    sym_c = float(np.linalg.norm(cmat - cmat.T) / np.linalg.norm(cmat))
    out.append(
        "\n### Why a passive car cannot be unstable\n\nThe model is `M q'' + C q' + K q = forces` with "
        f"coordinates `{', '.join(mm['coordinates'])}`. For our matrices (`fullcar.mechanical_matrices()`): "
        f"`M` is diagonal with smallest entry {num(np.diag(mmat).min())}; `K` is symmetric (relative asymmetry "
        f"{num(sym_k)}) with smallest eigenvalue {num(np.linalg.eigvalsh(kmat).min(), 4)} N/m > 0; `C` is "
        f"symmetric (asymmetry {num(sym_c)}) with eigenvalues from {num(np.linalg.eigvalsh(cmat).min(), 3)} "
        f"(zero to rounding) to {num(np.linalg.eigvalsh(cmat).max(), 4)} N s/m: positive semidefinite of rank "
        f"{np.linalg.matrix_rank(cmat)} (four dampers; no tyre damping). Then the energy `E = q'^T M q' / 2 + q^T K q / 2` of the free car obeys "
        "`dE/dt = -q'^T C q' <= 0`: `E` is a Lyapunov function, no motion can grow, and every eigenvalue has "
        "`Re <= 0` (strictly < 0 here because the dampers reach every mode). Springs and dampers can only store "
        "and dissipate energy; an unstable passive car would need a spring or damper that supplies it.\n")

    ap = appendix_a_analysis()
    unstable = ap["unstable"]
    out.append(
        f"\n### The thesis's Appendix A matrix, evaluated by the same code\n\nTranscribed in "
        f"`fullcar/report/thesis_values.py` ({tv.APPENDIX_A_REF}) and passed to `fullcar.StateSpace(...).poles()`. "
        f"Its 14 eigenvalues:\n\n"
        + ", ".join(f"`{num(z, 4)}`" for z in sorted(ap["poles"], key=lambda z: (z.real, z.imag))) + "\n\n"
        f"**{len(unstable)} eigenvalues have a positive real part** (largest {num(max(z.real for z in unstable), 4)} "
        f"1/s): the matrix describes an unstable passive car, which the thesis reports as such "
        f"(\"{tv.PASSIVE_UNSTABLE['value']}\", {tv.PASSIVE_UNSTABLE['ref']}). Its reduced model's pole list "
        f"({tv.OPEN_LOOP_POLES['ref']}) contains the same pair: "
        + ", ".join(f"`{num(z, 5)}`" for z in tv.OPEN_LOOP_POLES["value"] if complex(z).real > 1) + ".\n")
    mds = modes_of(ap["a"], [f"{c}" for c in tv.APPENDIX_A_COORDS] + [f"{c} rate" for c in tv.APPENDIX_A_COORDS])
    out.append("\nIts modes (labelled by the largest eigenvector entry):\n\n")
    out.append(table(["mode (largest entry)", "pole [1/s]", "natural frequency [Hz]", "damping ratio"],
                     [(m.dominant_state, num(m.pole, 4), num(m.natural_frequency_hz, 4), num(m.damping_ratio, 3))
                      for m in mds]))
    ours_a21 = -np.diag(kmat) / np.diag(mmat)
    ours_a22 = -np.diag(cmat) / np.diag(mmat)
    order = [2, 1, 0, 3, 4, 5, 6]  # ours: heave, pitch, roll, wheels -> thesis: roll, pitch, heave, wheels
    out.append(
        "\nWhy it is wrong, in numbers: with the thesis's own inertias, `K = -M A21` and `C = -M A22` would be the "
        f"stiffness and damping matrices. They are far from symmetric (relative asymmetry {num(ap['k_asym'])} for "
        f"`K`, {num(ap['c_asym'])} for `C`; ours: {num(sym_k)}, {num(sym_c)}), and the symmetric part of `C` has "
        f"a negative eigenvalue ({num(ap['c_min_eig'], 4)} N s/m): a damper that pumps energy in. The pitch "
        f"damping entry is `A22[pitch, pitch]` = {num(ap['a22_diag'][1], 4)} 1/s, positive. Diagonal entries "
        "beside ours:\n\n")
    out.append(table(["coordinate", "thesis A21 (-k/m)", "our -K_ii/M_ii", "thesis A22 (-c/m)", "our -C_ii/M_ii"],
                     [(tv.APPENDIX_A_COORDS[i], num(ap["a21_diag"][i], 4), num(ours_a21[order[i]], 4),
                       num(ap["a22_diag"][i], 4), num(ours_a22[order[i]], 4)) for i in range(7)]))
    body_dev = max(abs(ap["a21_diag"][i] / ours_a21[order[i]] - 1) for i in range(3))
    out.append(f"\nThe body diagonal terms of the thesis's stiffness block agree with ours within "
               f"{num(100 * body_dev, 2)} % (roll, pitch, heave), but its wheel rows carry no tyre stiffness: "
               f"{num(ap['a21_diag'][3], 5)} is -kf/muf = {num(-vp['spring_front_n_per_m'] / vp['unsprung_mass_front_kg'], 5)} "
               f"on one wheel and {num(ap['a21_diag'][4], 3)} on the others, where the tyre alone gives -kt/muf = "
               f"{num(-vp['tyre_stiffness_front_n_per_m'] / vp['unsprung_mass_front_kg'], 4)} 1/s^2; and its damping "
               "block has the wrong sign for pitch.\n")
    ctx.gap(f"The thesis's 14-state model (Appendix A) has {len(unstable)} eigenvalues with positive real part "
            f"(up to {num(max(z.real for z in unstable), 4)} 1/s); the model derived from Newton's laws with the same "
            f"parameters is stable (largest real part {num(p.real.max(), 4)} 1/s). Every thesis result built on "
            "that matrix (the 'unstable passive car', its reduced model, its gains) cannot be reproduced.")
    return "\n".join(out)
