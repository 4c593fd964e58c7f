"""The classical baseline: pseudo-inverse resolution of the whole 5-DOF arm (no basic/redundant
split, no smoothing).

Resolved acceleration with the Moore-Penrose pseudo-inverse J^+ = J^T (J J^T)^-1 of the (2, 5) pen
Jacobian, and a damping of the self-motion in the null space (without it the null-space velocity
of the redundant arm drifts freely):

    qdd = J^+ (r''_cmd - A) - K_n (I - J^+ J) qd,     Q = M qdd + C + G,

with the same r''_cmd (prescribed pen acceleration + PD on the pen error) as the DP writer.
J^+ minimises |qdd|^2 in joint units (rad/s^2 and m/s^2 added as numbers), the textbook choice.
This qdd is the minimiser of 1/2 |qdd + K_n qd|^2 subject to J qdd = r''_cmd - A; with joint limits
the same barrier bounds as the DP writer (:func:`biomech.writing.dp.limit_bounds`) are added to
that QP, so that both methods are compared under the same finger limits.
"""

from __future__ import annotations

import numpy as np

from biomech.writing.dp import min_norm

#: default null-space damping of the baseline, 1/s
KN_NULL = 20.0


def baseline_control(M: np.ndarray, Q_0: np.ndarray, J: np.ndarray, A: np.ndarray, qd: np.ndarray,
                     rdd_cmd: np.ndarray, K_n: float = KN_NULL, lim_lo=None, lim_hi=None,
                     n_b: int = 2) -> tuple[np.ndarray, tuple]:
    """Q (n,) of the pseudo-inverse baseline at one state and the active limit rows: M, J, A, Q_0
    as in :class:`biomech.writing.simulate.ArmState`, qd (n,), rdd_cmd (2,) m/s^2, lim_lo, lim_hi
    (n - n_b,) barrier bounds on the redundant joints' accelerations or None."""
    c = K_n * qd
    if lim_lo is None:
        y, active = min_norm(J, rdd_cmd - A + J @ c)
    else:
        G = np.eye(len(qd))[n_b:]
        y, active = min_norm(J, rdd_cmd - A + J @ c, G, lim_lo + c[n_b:], lim_hi + c[n_b:])
    return M @ (y - c) + Q_0, active
