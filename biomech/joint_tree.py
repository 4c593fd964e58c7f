"""The placements of every joint of a tree of 1-DOF joints for many configurations at once
(numpy over the configurations, one pass over the joints): the kinematics of the inverse
kinematics of a whole trial.

Joint i with parent p, placement X_i = (E_i, t_i) in its parent's frame and unit axis a_i (its
motion subspace, constant in the joint frame, read from Pinocchio) is at

    revolute:   R_i = R_p E_i Rot(a_i, q_i),   o_i = o_p + R_p t_i,
    prismatic:  R_i = R_p E_i,                 o_i = o_p + R_p (t_i + E_i a_i q_i),

Rot by Rodrigues' formula I + sin q K + (1 - cos q) K^2 with K = [a_i]_x (q the joint's own
coordinate, the full joint vector of a coupled model). Its axis in the ground is R_i a_i.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from biomech.io.errors import TrialError


class JointTree:
    """The joints of ``model`` (a :class:`biomech.Model` or a coupled one) in Pinocchio's
    order: ``parent[i]`` (-1 for the ground), ``revolute[i]``, ``axis[i]`` (3,) in the joint
    frame; ``ancestors(i)`` the joints that move joint i (itself included)."""

    def __init__(self, model, what: str = "this computation") -> None:
        pm = model.pin
        if any(j.nq != 1 or j.nv != 1 for j in pm.joints[1:]):
            raise TrialError(
                f"model {model.name!r} has joints of more than one coordinate (a free base?); "
                f"{what} takes models of 1-DOF joints"
            )
        n = pm.njoints - 1
        data = pm.createData()
        pin.computeJointJacobians(pm, data, pin.neutral(pm))
        self.n = n
        self.parent = [int(pm.parents[i]) - 1 for i in range(1, n + 1)]
        self.col = [pm.joints[i].idx_v for i in range(1, n + 1)]
        S = [
            pin.getJointJacobian(pm, data, i, pin.ReferenceFrame.LOCAL)[:, pm.joints[i].idx_v]
            for i in range(1, n + 1)
        ]
        self.revolute = np.array([np.linalg.norm(s[3:]) > 0.5 for s in S], dtype=bool)
        self.axis = np.array([s[3:] if r else s[:3] for s, r in zip(S, self.revolute)]).reshape(
            n, 3
        )
        self.E = np.array([pm.jointPlacements[i].rotation for i in range(1, n + 1)])
        self.t = np.array([pm.jointPlacements[i].translation for i in range(1, n + 1)])
        K = np.array([[[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]] for a in self.axis])
        self.EK, self.EK2 = self.E @ K, self.E @ K @ K
        self.Ea = np.einsum("jab,jb->ja", self.E, self.axis)
        self._pin = pm

    def ancestors(self, joint: int) -> np.ndarray:
        """(n,) bool: the joints that move joint ``joint`` (0-based; -1, the ground: none)."""
        out = np.zeros(self.n, dtype=bool)
        while joint >= 0:
            out[joint] = True
            joint = self.parent[joint]
        return out

    def frame(self, name: str) -> tuple[int, pin.SE3]:
        """(the 0-based joint of frame ``name`` (-1: the ground), its placement in it)."""
        f = self._pin.frames[self._pin.getFrameId(name)]
        return int(f.parentJoint) - 1, f.placement

    def placements(self, q_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R (T, n, 3, 3), o (T, n, 3)): every joint frame in the ground at ``q_full``
        (T, n) (Pinocchio's order of the joints)."""
        T = len(q_full)
        R = np.empty((T, self.n, 3, 3))
        o = np.empty((T, self.n, 3))
        eye = np.broadcast_to(np.eye(3), (T, 3, 3))
        zero = np.zeros((T, 3))
        for i in range(self.n):
            p = self.parent[i]
            Rp, op = (eye, zero) if p < 0 else (R[:, p], o[:, p])
            x = q_full[:, self.col[i]]
            if self.revolute[i]:
                s, c = np.sin(x)[:, None, None], (1.0 - np.cos(x))[:, None, None]
                R[:, i] = Rp @ (self.E[i] + s * self.EK[i] + c * self.EK2[i])
                o[:, i] = op + Rp @ self.t[i]
            else:
                R[:, i] = Rp @ self.E[i]
                o[:, i] = op + np.einsum("tab,tb->ta", Rp, self.t[i] + self.Ea[i] * x[:, None])
        return R, o

    def axes(self, R: np.ndarray) -> np.ndarray:
        """The joint axes in the ground, (T, n, 3), from the placements' ``R``."""
        return (R @ self.axis[:, :, None])[..., 0]
