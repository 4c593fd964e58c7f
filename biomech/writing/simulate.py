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
def _masks(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Upper-triangle masks (with and without the diagonal) as float matrices."""
    return np.triu(np.ones((n, n))), np.triu(np.ones((n, n)), 1)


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
    """:class:`ArmState` from Pinocchio: forward kinematics at qdd = 0 (frame placement and
    classical acceleration A), CRBA (upper triangle, mirrored), nonlinear effects, frame
    Jacobian."""
    pin.forwardKinematics(pm, data, q, qd, np.zeros(pm.nv))
    r = pin.updateFramePlacement(pm, data, fid).translation[:2].copy()
    A = pin.getFrameClassicalAcceleration(pm, data, fid, _LWA).linear[:2].copy()
    U = pin.crba(pm, data, q)
    up, strict = _masks(pm.nv)
    M = U * up + (U * strict).T
    Q_0 = pin.nonLinearEffects(pm, data, q, qd).copy()
    J = pin.computeFrameJacobian(pm, data, q, fid, _LWA)[:2]
    return ArmState(M, Q_0, J, A, r, J @ qd)


def rk4_step(pm: pin.Model, data: pin.Data, q: np.ndarray, qd: np.ndarray, Q: np.ndarray,
             h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One classical RK4 step of qdd = ABA(q, qd, Q) with Q held constant (q is a vector space:
    revolute and prismatic joints only), written in its Nystrom form for a second-order system,
    q+ = q + h qd + h^2/6 (a1 + a2 + a3), qd+ = qd + h/6 (a1 + 2 a2 + 2 a3 + a4). Returns q+, qd+
    and a1 = ABA(q, qd, Q), the acceleration at the start of the step."""
    hh = 0.5 * h
    hq = q + h * qd
    a1 = pin.aba(pm, data, q, qd, Q)
    a2 = pin.aba(pm, data, q + hh * qd, qd + hh * a1, Q)
    v3 = qd + hh * a2
    a3 = pin.aba(pm, data, q + hh * qd + (hh * hh) * a1, v3, Q)
    a4 = pin.aba(pm, data, hq + (h * hh) * a2, qd + h * a3, Q)
    s = a1 + a2 + a3
    return hq + (h * h / 6) * s, qd + (h / 6) * (s + a2 + a3 + a4), a1


def pen_positions(model, q: np.ndarray, frame: str = "pen") -> np.ndarray:
    """Pen position in the plane (N, 2) m for configurations q (N, n), by Pinocchio's FK."""
    pm, data, fid = model.pin, model.data, model.frame_id(frame)
    out = np.empty((len(q), 2))
    for k, qk in enumerate(q):
        pin.forwardKinematics(pm, data, qk)
        out[k] = pin.updateFramePlacement(pm, data, fid).translation[:2]
    return out
