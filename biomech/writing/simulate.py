"""Closed-loop simulation of the writing arm: a controller computes Q at t_k from the state and
holds it for one step (zero-order hold, as a digital controller); the arm moves under the true
forward dynamics, Pinocchio's ABA, integrated by classical RK4 over the step with Q constant.

Integrator and step (our choice): RK4, h = ``DT`` = 2 ms. Because Q is constant on each step, the
recorded sequence Q_k fed again to ABA from q(0) reproduces the motion with any accurate integrator
(the test does it with scipy's DOP853); the pen error with respect to the prescribed letter comes
only from the controller (its PD drift correction) and the hold, not from the bookkeeping.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

#: control and integration step, s
DT = 0.002

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@lru_cache(maxsize=4)
def _lower(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.tril_indices(n, -1)


@dataclass
class ArmState:
    """Dynamics and pen kinematics at (q, qd): M (n, n), Q_0 = C + G (n,), J (2, n) pen
    Jacobian in the plane, A = Jd qd (2,), r (2,) pen position, rd (2,) pen velocity. SI units."""

    M: np.ndarray
    Q_0: np.ndarray
    J: np.ndarray
    A: np.ndarray
    r: np.ndarray
    rd: np.ndarray


def arm_state(pm: pin.Model, data: pin.Data, fid: int, q: np.ndarray, qd: np.ndarray) -> ArmState:
    """:class:`ArmState` from Pinocchio: ``computeAllTerms`` (CRBA, nonlinear effects, joint
    Jacobians, and the joint accelerations at qdd = 0, from which the frame's classical
    acceleration is A), the frame Jacobian and placement."""
    pin.computeAllTerms(pm, data, q, qd)
    M = data.M.copy()
    il = _lower(pm.nv)
    M[il] = M.T[il]  # CRBA fills the upper triangle
    r = pin.updateFramePlacement(pm, data, fid).translation[:2].copy()
    J = pin.getFrameJacobian(pm, data, fid, _LWA)[:2]
    A = pin.getFrameClassicalAcceleration(pm, data, fid, _LWA).linear[:2].copy()
    return ArmState(M, data.nle.copy(), J, A, r, J @ qd)


def rk4_step(pm: pin.Model, data: pin.Data, q: np.ndarray, qd: np.ndarray, Q: np.ndarray,
             h: float) -> tuple[np.ndarray, np.ndarray]:
    """One RK4 step of qdd = ABA(q, qd, Q) with Q held constant (q is a vector space: revolute
    and prismatic joints only)."""
    a1 = pin.aba(pm, data, q, qd, Q)
    v2 = qd + 0.5 * h * a1
    a2 = pin.aba(pm, data, q + 0.5 * h * qd, v2, Q)
    v3 = qd + 0.5 * h * a2
    a3 = pin.aba(pm, data, q + 0.5 * h * v2, v3, Q)
    v4 = qd + h * a3
    a4 = pin.aba(pm, data, q + h * v3, v4, Q)
    return q + h / 6 * (qd + 2 * v2 + 2 * v3 + v4), qd + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def pen_positions(model, q: np.ndarray, frame: str = "pen") -> np.ndarray:
    """Pen position in the plane (N, 2) m for configurations q (N, n), by Pinocchio's FK."""
    pm, data, fid = model.pin, model.data, model.frame_id(frame)
    out = np.empty((len(q), 2))
    for k, qk in enumerate(q):
        pin.forwardKinematics(pm, data, qk)
        out[k] = pin.updateFramePlacement(pm, data, fid).translation[:2]
    return out
