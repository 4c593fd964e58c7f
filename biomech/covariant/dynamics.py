"""Generalized forces (eq. 12-13), covariant inverse dynamics (eq. 9), contravariant forward
dynamics (eq. 14).

Sign convention (as Pinocchio): ``gravity(q)`` is g(q) = -Q^a_gravity, the joint load that holds
the chain still, so that inverse dynamics is Q = a qdd + Gamma qd qd + g(q) with Q the actuator
forces Q^u of eq. (13) (plus any other non-gravity Q^a of eq. 12 moved to the right).
"""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements, point_T
from biomech.covariant.spatial import (
    body_inertias,
    force_cross,
    motion_cross,
    motion_vectors,
)
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def gravity(data: ChainData, topo: Topology, pl: Placements, g: np.ndarray) -> np.ndarray:
    """g(q) = -Q^a for the weights F_i = m_i g of eq. (12): g_b = -sum_{i>=b} m_i g . T_b(i).

    With T_b(i) = xibar_b e_b x (C_i - O_b) + xi_b e_b (eq. 8) the sum over the subtree of b
    needs only its mass M_b = sum m_i and first moment sum m_i C_i. Shape (..., n), N m or N.
    """
    Mb = topo.S.T @ data.m
    mc = topo.S.T @ (data.m[:, None] * pl.c)  # (..., n, 3)
    lever = mc - Mb[:, None] * pl.O
    Qa = (1.0 - data.xi) * np.einsum("...bk,...bk->...b", pl.e, np.cross(lever, g)) + data.xi * Mb * (
        pl.e @ g
    )
    return -Qa


def point_force(
    data: ChainData, topo: Topology, pl: Placements, body: int, P: np.ndarray, F: np.ndarray,
    M: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. (12) for one load: Q^a_b = F . T_b(P) + M . Omega_b, shape (..., n).

    Args:
        body: index of the body that carries the point.
        P: (..., 3) point of application in the root frame, m.
        F: (..., 3) force, N; M: (..., 3) couple, N m (root frame).
    """
    T, W = point_T(data, topo, pl, body, P)
    Q = np.einsum("...kb,...k->...b", T, F)
    if M is not None:
        Q = Q + np.einsum("...kb,...k->...b", W, M)
    return Q


def actuator_forces(data: ChainData, pl: Placements, M: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Eq. (13): Q^u_b = (xibar_b M_b + xi_b P_b) . e_b for actuator torques M_b / forces P_b.

    Args:
        M: (..., n, 3) actuator torque vectors of the revolute joints, N m (root frame).
        P: (..., n, 3) actuator force vectors of the prismatic joints, N.
    Returns:
        (..., n) generalized actuator forces.
    """
    return np.einsum("...bk,...bk->...b", (1.0 - data.xi)[:, None] * M + data.xi[:, None] * P, pl.e)


def inverse_dynamics(
    data: ChainData, topo: Topology, pl: Placements, qd: np.ndarray, qdd: np.ndarray, g: np.ndarray
) -> np.ndarray:
    """Eq. (9) solved for the generalized force: Q = a qdd + Gamma_{ab,c} qd^a qd^b + g(q).

    The left side of eq. (9) is d'Alembert's sum over bodies of the inertia forces projected on
    T_c(i) and Omega_c(i) (eq. 12); it is evaluated here without forming a or Gamma, with the
    motion vectors S_b of :mod:`spatial` (body velocities V_i = sum_{b<=i} S_b qd^b, accelerations
    sum_{b<=i} (S_b qdd^b + (V_b x S_b) qd^b), inertia forces I_i A_i + V_i x* I_i V_i, projected
    on S_c summed over the subtree of c). O(n^2) per state; tests check it against
    ``a @ qdd + einsum(Gamma, qd, qd)`` and Pinocchio's rnea.

    Returns:
        (..., n) Q, N m (revolute) or N (prismatic).
    """
    S = motion_vectors(data, pl)
    I = body_inertias(data, pl)
    V = topo.S @ (S * qd[..., None])
    Sd = motion_cross(V, S)
    A = topo.S @ (S * qdd[..., None] + Sd * qd[..., None]) - np.concatenate([np.zeros(3), g])
    IV = np.einsum("...ikl,...il->...ik", I, V)
    f = np.einsum("...ikl,...il->...ik", I, A) + force_cross(V, IV)
    return np.einsum("...bk,...bk->...b", S, topo.S.T @ f)


def forward_dynamics(a: np.ndarray, Q: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """Eq. (14): qdd^c = a^{cd} (Q_d - Gamma_{ab,d} qd^a qd^b - g_d), [a^{cd}] = [a_cd]^{-1} (eq. 15).

    Args:
        a: (..., n, n) metric; Q: (..., n) applied generalized forces;
        bias: (..., n) Gamma qd qd + g(q) (= inverse dynamics at qdd = 0).
    Returns:
        (..., n) qdd, rad/s^2 or m/s^2.
    """
    return np.linalg.solve(a, (Q - bias)[..., None])[..., 0]
