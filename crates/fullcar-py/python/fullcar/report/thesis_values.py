"""Values the thesis claims, quoted as claims (Amertet 2019), each with its source.

Nothing here is a result of ours: the report prints these beside the numbers
it computes. Page numbers are from the thesis's table of contents (the extracted
text has none per page), so they locate a section, not a line. The extracted text labels only Tables 4.1,
4.7, 4.18 and 4.19; the bump-scenario tables 4.2-4.17 are numbered here by
their order (four tables per scenario: bounce, pitch, roll, force; each with
sub-tables (a) and (b)), which makes the labelled Table 4.7 the double-bump
pitch table, as printed.
"""

from __future__ import annotations

import numpy as np

THESIS = "S. Amertet, Design of optimal LQR control for full car active suspension system using reduced order, MSc thesis, AASTU, 2019"

# --- Appendix A: the thesis's 14-state model, A = [[0, I], [A21, A22]] ---------------------------
# Transcribed from Appendix A ("Before minimal realization"). State order (by the
# diagonal entries): roll, pitch, heave, four wheels, then their rates.
APPENDIX_A_REF = "Appendix A, 'Before minimal realization', blocks A21 and A22 (page not in the extracted text)"
APPENDIX_A21 = [
    [-76.72, 0, 0, -0.0025, -0.0025, -0.0025, -0.0025],
    [0, -84.5, -18.43, -0.00042, -0.00042, -0.00042, -0.00042],
    [0, -18.43, -98.44, -0.00088, -0.00088, -0.00088, -0.00088],
    [290.95, 662.56, 576.14, -576.16, 0, 0, 0],
    [-290.95, 662.56, 576.14, 0, -0.016, 0, 0],
    [179.85, -539.55, 327, 0, 0, -0.016, 0],
    [179.85, -539.55, 327, 0, 0, 0, -0.016],
]
APPENDIX_A22 = [
    [-9.45, 0, 0, -0.0025, -0.0025, -0.0025, -0.0025],
    [0, 14.53, 0.286, -0.00042, -0.00042, -0.00042, -0.00042],
    [0, 0.286, -12.1, -0.00088, -0.00088, -0.00088, -0.00088],
    [31.45, 71.63, 62.3, -0.0158, 0, 0, 0],
    [-31.45, 71.63, 62.3, 0, -0.0158, 0, 0],
    [26.98, -80.93, -49.05, 0, 0, -0.0158, 0],
    [-26.98, -80.93, -49.05, 0, 0, 0, -0.0158],
]
APPENDIX_A_COORDS = ["roll", "pitch", "heave", "wheel 1", "wheel 2", "wheel 3", "wheel 4"]


def appendix_a_matrix() -> np.ndarray:
    """The 14x14 state matrix of Appendix A, assembled from its blocks as the thesis defines them."""
    a21 = np.asarray(APPENDIX_A21, dtype=float)
    a22 = np.asarray(APPENDIX_A22, dtype=float)
    return np.block([[np.zeros((7, 7)), np.eye(7)], [a21, a22]])


# --- Model and reduction claims -----------------------------------------------------------------
REDUCED_ORDER = {"value": 10, "ref": "ch. 3.3.2-3.3.3 (pp. 35-36): 14 states reduced to 10 by 'minimal realization'"}
CONTROLLABILITY_RANK = {"value": 10, "ref": "ch. 3.4 (p. 37): controllability matrix has full rank 10"}
OPEN_LOOP_POLES = {
    "value": [complex(-0.0498, 24.0446), complex(-0.0498, -24.0446), complex(7.1944, 5.5706), complex(7.1944, -5.5706),
              0.1079, -0.3316, complex(-4.5918, 7.3487), complex(-4.5918, -7.3487), complex(-5.9700, 7.7766),
              complex(-5.9700, -7.7766)],
    "ref": "ch. 3.4.1 and Fig. 3.12 (p. 38): poles of the open-loop (reduced) model",
}
PASSIVE_UNSTABLE = {"value": "the passive suspension is unstable; its peak response is infinite",
                    "ref": "ch. 3.4.1 (p. 38) and ch. 4.2 (p. 49)"}
CLOSED_LOOP_POLES = {
    "value": [-400390, -22450, -22300, -5930, -580, -230, -90, complex(-10, 10), complex(-10, -10), -10],
    "ref": "ch. 4.1 (pp. 43-48): closed-loop eigenvalues",
}
LQR_WEIGHTS = {"value": "Q = 10000 I (10x10), R = 0.01 I", "ref": "Appendix B"}

# --- Bump-scenario tables (ch. 4.2): LQR without vs with actuator dynamics -------------------------
# Each entry: quantity -> (unit, (peak_without, peak_with, thesis %), (settle_without, settle_with, %),
# (rise_without, rise_with, %)); None where the thesis prints '-'.
QUANTITIES = ["bounce position", "bounce velocity", "pitch angle", "pitch rate", "roll angle", "roll rate",
              "front force", "rear force"]
UNITS = {"bounce position": "m", "bounce velocity": "m/s", "pitch angle": "rad", "pitch rate": "rad/s",
         "roll angle": "rad", "roll rate": "rad/s", "front force": "N", "rear force": "N"}

BUMP_TABLES = {
    "single-bump-up": {
        "ref": "Tables 4.2-4.5 (numbered by order), ch. 4.2 (pp. 48-54)",
        "rows": {
            "bounce position": ((2.5e-5, 1.5e-5, 66.67), (5.8, 4.9, 18.36), (4.0, 4.0, 0.0)),
            "bounce velocity": ((1.5e-5, 0.5e-5, 66.67), (5.8, 4.9, 18.36), (5.05, 4.04, 25.0)),
            "pitch angle": ((1.96e-5, 1.5e-6, 92.35), (5.7, 5.0, 14.0), (5.0, 4.0, 25.0)),
            "pitch rate": ((0.9e-5, 0.5e-5, 80.0), (5.0, 5.0, 0.0), (4.5, 4.05, 11.11)),
            "roll angle": ((2.8e-6, 2e-6, 40.0), (6.0, 5.0, 20.0), (4.0, 4.0, 0.0)),
            "roll rate": ((2e-6, 1.5e-6, 33.33), (5.05, 5.0, 1.0), (4.8, 4.6, 4.35)),
            "front force": ((40.0, 15.0, 62.5), (5.3, 5.0, 6.0), (5.0, 4.0, 25.0)),
            "rear force": ((60.0, 40.0, 50.0), (5.8, 5.0, 16.0), (4.0, 4.0, 0.0)),
        },
    },
    "double-bump-up": {
        "ref": "Tables 4.6-4.9 (Table 4.7 labelled, p. 64), ch. 4.2.1 (pp. 54-56)",
        "rows": {
            "bounce position": ((5e-5, 2.8e-5, 78.6), (5.4, 4.5, 20.0), (1.5, 1.35, 11.11)),
            "bounce velocity": ((2e-5, 1.5e-5, 33.33), (4.5, 4.4, 2.27), (3.0, 1.6, 87.5)),
            "pitch angle": ((4e-5, 1.8e-5, 55.0), (5.5, 4.98, 10.44), (3.5, 1.4, 60.0)),
            "pitch rate": ((1.96e-5, 0.99e-5, 96.0), (4.5, 4.4, 2.27), (3.6, 3.5, 2.85)),
            "roll angle": ((2e-5, 1.98e-5, 1.01), (5.6, 4.2, 33.33), (3.5, 1.8, 94.44)),
            "roll rate": ((1e-5, 0.7e-5, 42.8), (4.3, 4.1, 4.9), None),
            "front force": ((45.0, 20.0, 55.55), (4.4, 4.1, 7.32), (3.5, 2.0, 75.0)),
            "rear force": ((100.0, 50.0, 50.0), (4.6, 4.5, 2.22), (2.1, 2.0, 5.0)),
        },
    },
    "single-bump-down": {
        "ref": "Tables 4.10-4.13 (numbered by order), ch. 4.2.2 (pp. 56-71)",
        "rows": {
            "bounce position": ((1.5e-5, 5e-6, 66.67), (6.0, 5.0, 20.0), (4.7, 4.5, 4.44)),
            "bounce velocity": ((0.48e-5, 0.5e-6, 89.58), (5.2, 5.0, 4.0), (4.5, 4.05, 11.11)),
            "pitch angle": ((10.5e-6, 4.9e-5, 78.57), (5.89, 2.8, 52.46), (4.5, 2.0, 55.55)),
            "pitch rate": ((0.5e-6, 0.04e-6, 25.0), (5.0, 2.5, 50.0), (4.5, 1.6, 64.44)),
            "roll angle": ((1.5e-5, 5e-6, 96.67), (6.0, 5.2, 15.3), (4.5, 4.44, 1.35)),
            "roll rate": ((0.5e-5, 2.5e-6, 95.0), (5.2, 5.0, 4.0), (4.5, 4.4, 2.27)),
            "front force": ((30.0, 19.0, 36.67), (2.5, 2.3, 8.7), (1.5, 1.3, 15.4)),
            "rear force": ((100.0, 40.0, 60.0), (3.5, 3.2, 9.4), (2.5, 2.5, 0.0)),
        },
    },
    "double-bump-down": {
        "ref": "Tables 4.14-4.17 (numbered by order), ch. 4.2.2 'double bump downward' (pp. 71-75)",
        "rows": {
            "bounce position": ((1e-4, 4.9e-5, 51.0), (5.0, 4.5, 11.11), (2.5, 2.5, 0.0)),
            "bounce velocity": ((0.5e-4, 2e-5, 96.0), (5.0, 4.5, 11.11), (1.5, 1.1, 36.36)),
            "pitch angle": ((1.5e-4, 4.9e-5, 67.33), (5.6, 4.5, 19.64), (2.5, 2.5, 0.0)),
            "pitch rate": ((0.2e-4, 3e-5, 85.0), (4.5, 4.5, 0.0), (2.5, 2.5, 0.0)),
            "roll angle": ((1.5e-4, 4.9e-5, 67.33), (5.0, 4.5, 11.11), None),
            "roll rate": ((0.5e-4, 2e-5, 60.0), (1.5, 1.4, 1.12), (4.5, 1.6, 7.14)),
            "front force": ((60.0, 20.0, 66.67), (4.5, 4.5, 0.0), (2.1, 2.0, 5.0)),
            "rear force": ((150.0, 55.0, 63.33), (5.0, 4.5, 11.11), (2.5, 2.45, 2.04)),
        },
    },
}
PERCENT_FORMULA = {
    "value": "Re = (AV - EV) / EV, AV with and EV without actuator dynamics (printed as eq. 4.1), "
             "worked example (2.5e-5 - 1.5e-5) / 1.5e-5 = 66.67 %",
    "ref": "eq. 4.1, ch. 4.2 (pp. 48-50)",
}

# --- Comparison scenario (ch. 4.3): Tables 4.18 and 4.19 -------------------------------------------
# Rows: (corner, parameter, unit, baseline RMS, LQR RMS, thesis % improvement).
# The thesis numbers its corners 1 front right, 2 front left, 3 rear right, 4 rear left
# and gives corner 1 the larger road input z1.
_RMS_ROWS = ["corner 1 displacement", "corner 1 suspension travel", "corner 1 acceleration",
             "corner 2 displacement", "corner 2 suspension travel", "corner 2 acceleration",
             "corner 3 displacement", "corner 3 suspension travel", "corner 3 acceleration",
             "corner 4 displacement", "corner 4 suspension travel", "corner 4 acceleration",
             "body displacement", "body acceleration", "pitch angle", "roll angle"]
RMS_UNITS = {"displacement": "cm", "suspension travel": "cm", "acceleration": "m/s^2", "pitch angle": "deg",
             "roll angle": "deg"}
TABLE_4_18 = {
    "ref": "Table 4.18, Comparison of PID vs LQR (p. 80)",
    "baseline": "pid",
    "rows": dict(zip(_RMS_ROWS, [
        (2.4974, 0.04, 98.4), (0.2626, 0.036, 86.3), (0.6583, 0.017, 97.4),
        (1.9673, 0.07, 96.44), (0.3512, 0.028, 92.0), (0.5336, 0.026, 95.0),
        (1.6943, 0.042, 97.5), (0.2965, 0.005, 98.0), (0.4349, 0.0063, 98.5),
        (1.6971, 0.045, 97.0), (0.3080, 0.017, 94.45), (0.4363, 0.004, 99.0),
        (1.4792, 0.04, 97.3), (0.3917, 0.0012, 99.6), (0.5722, 0.04, 93.0), (0.3037, 0.053, 82.5),
    ])),
}
TABLE_4_19 = {
    "ref": "Table 4.19, Comparison of Fuzzy vs LQR (p. 81)",
    "baseline": "fuzzy",
    "rows": dict(zip(_RMS_ROWS, [
        (2.4452, 0.04, 98.4), (0.1745, 0.036, 79.4), (0.7252, 0.017, 97.65),
        (1.9349, 0.07, 96.4), (0.2478, 0.028, 88.7), (0.5063, 0.026, 95.0),
        (1.666, 0.042, 97.0), (0.2407, 0.005, 98.0), (0.4786, 0.0063, 98.7),
        (1.674, 0.045, 99.3), (0.2874, 0.017, 94.0), (0.48654, 0.004, 99.2),
        (1.442, 0.04, 97.2), (0.4288, 0.0012, 99.7), (0.5667, 0.04, 93.0), (0.2927, 0.053, 81.9),
    ])),
}
COMPARISON_ROAD = {
    "value": "z1 = 0.15 (1 - cos 2 pi t), z2 = 0.10 (1 - cos 2 pi t) for 1 <= t <= 2 s; "
             "z3 = z4 = 0.10 (1 - cos 2 pi t) for 6 <= t <= 7 s",
    "ref": "ch. 4.3 (pp. 75-79)",
}
RMS_ROWS = _RMS_ROWS

# --- Vehicle (Table 5.1, units corrected as in the reading guide) ---------------------------------
TABLE_5_1 = {
    "ref": "Table 5.1, vehicle suspension parameters (p. 96)",
    "value": {"ms": 1136.0, "muf": 63.0, "mur": 60.0, "Ip": 2400.0, "Ir": 400.0, "kf": 36297.0, "kr": 19620.0,
              "Tf": 0.505, "Tr": 0.55, "kt": 182470.0, "bf": 3924.0, "br": 2943.0, "a": 1.15, "b": 1.65},
}
