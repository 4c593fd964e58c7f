"""Kinematics of the chain: positions (eq. 3), angular velocities (eq. 6), the vectors T (eq. 7-8),
point Jacobians and the adjoint vector A(q, qd) of eq. (2).

All vectors are written in the root frame; every function takes a leading batch shape ``...``
(one state: ``q`` of shape (n,); N states: (N, n)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from biomech.covariant.rodrigues import cross
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


@dataclass
class Placements:
    """Placements of all bodies at one configuration (root frame).

    Attributes:
        X: (..., n, 4, 4) homogeneous matrix of body i's local frame, [[R_i, O_i], [0, 1]].
        R: (..., n, 3, 3) orientation prod_{j<=i} [A_{j-1,j}] of eq. (3)-(4) (view of X).
        O: (..., n, 3) joint point O_i, origin of body i's local frame, m (view of X).
        e: (..., n, 3) joint axes e_i in the root frame.
        c: (..., n, 3) mass centres C_i, m (eq. 3 with the point of interest at C_i).
        e_rev, e_pri: (..., n, 3) xibar_i e_i and xi_i e_i.
        c1: (..., n, 4) homogeneous (C_i, 1).
        S, P, Pc: twists, pseudo-inertias and their subtree sums at this configuration, filled on
            first use by :mod:`spatial` (shared by the metric, Gamma and eq. 9 of one state).
    """

    X: np.ndarray
    R: np.ndarray
    O: np.ndarray
    e: np.ndarray
    c: np.ndarray
    e_rev: np.ndarray
    e_pri: np.ndarray
    c1: np.ndarray
    S: np.ndarray | None = None
    P: np.ndarray | None = None
    Pc: np.ndarray | None = None


def placements(topo: Topology, q: np.ndarray) -> Placements:
    """Eq. (3): r = sum_i (prod_{j<=i} [A_{j-1,j}]) (rho_ii + xi_i q^i e_i), for every body.

    Each body's matrix relative to its parent, [[A(q^i), rho_ii + xi_i q^i e_i], [0, 1]] with A the
    Rodrigues matrix of eq. (4), is one product of (1, sin q, cos q, q) with constant arrays;
    the products along each root-to-body path are formed by log-depth pointer jumping, so that a
    tree costs ceil(log2(depth)) batched matrix products instead of a loop over bodies.

    Args:
        q: (..., n) joint coordinates, rad or m.
    """
    n = q.shape[-1]
    coef = np.empty(q.shape[:-1] + (n + 1, 4))
    coef[..., 0] = 1.0
    coef[..., :n, 1] = np.sin(q)
    coef[..., :n, 2] = np.cos(q)
    coef[..., :n, 3] = q
    coef[..., n, 1:] = (0.0, 1.0, 0.0)
    X = (coef[..., None, :] @ topo.basis).reshape(coef.shape[:-1] + (4, 4))
    for P in topo.jumps:
        X = X.take(P, axis=-3) @ X
    X = X[..., :n, :, :]
    ec = (X @ topo.body_vectors).swapaxes(-1, -2)  # (..., n, 3 columns, 4)
    e_rev, c1, e_pri = ec[..., 0, :3], ec[..., 1, :], ec[..., 2, :3]
    return Placements(
        X, X[..., :3, :3], X[..., :3, 3], e_rev + e_pri, c1[..., :3], e_rev, e_pri, c1
    )


def angular_velocities(data: ChainData, topo: Topology, pl: Placements, qd: np.ndarray):
    """Eq. (6): omega_i = sum_{a<=i} xibar_a e_a qd^a, shape (..., n, 3), rad/s."""
    return topo.S @ (((1.0 - data.xi) * qd)[..., None] * pl.e)


def point_T(data: ChainData, topo: Topology, pl: Placements, body: int, P: np.ndarray):
    """Eq. (8a) for a point P of body ``body``: T_b = xibar_b e_b x (P - O_b) + xi_b e_b, b <= i.

    Args:
        P: (..., 3) the point in the root frame, m.
    Returns:
        (T, Omega): (..., 3, n) translational part (m/rad or 1) and rotational part
        Omega_b = xibar_b e_b (eq. 6), both zero for joints that are not ancestors of the body.
    """
    mask = topo.S[body] if body >= 0 else np.zeros(data.n)
    xib = (1.0 - data.xi) * mask
    T = xib[:, None] * cross(pl.e, P[..., None, :] - pl.O) + (data.xi * mask)[:, None] * pl.e
    W = xib[:, None] * pl.e
    return T.swapaxes(-1, -2), W.swapaxes(-1, -2)


def mass_centre_T(data: ChainData, topo: Topology, pl: Placements):
    """Eq. (8a) for all mass centres: T[..., i, b, :] = T_b(i), shape (..., n, n, 3).

    R_b(i) of eq. (8b) is the vector from the joint point O_b to the mass centre C_i.
    """
    xib = 1.0 - data.xi
    Rbi = pl.c[..., :, None, :] - pl.O[..., None, :, :]
    T = xib[:, None] * cross(pl.e[..., None, :, :], Rbi) + data.xi[:, None] * pl.e[..., None, :, :]
    return topo.S[:, :, None] * T


def adjoint_vector(
    data: ChainData, topo: Topology, pl: Placements, body: int, P: np.ndarray, qd: np.ndarray
):
    """Adjoint vector A(q, qd) = [dJ/dt] {qd} of eq. (2) for a point P fixed on ``body``.

    With u_b = omega_b x e_b (the rate of the axis e_b, fixed in body b),
        d/dt T_b = xibar_b (u_b x (P - O_b) + e_b x (v_P - v_Ob)) + xi_b u_b,
        d/dt Omega_b = xibar_b u_b,
    and A = sum_b (dT_b/dt, dOmega_b/dt) qd^b: the acceleration of P and of the body's angular
    velocity when qdd = 0.

    Args:
        P: (..., 3) the point in the root frame, m.
        qd: (..., n) joint velocities.
    Returns:
        (A_lin, A_ang): (..., 3) m/s^2 and (..., 3) rad/s^2.
    """
    if body < 0:
        z = np.zeros(np.broadcast_shapes(P.shape, qd.shape[:-1] + (3,)))
        return z, z.copy()
    xib = 1.0 - data.xi
    omega = angular_velocities(data, topo, pl, qd)
    u = cross(omega, pl.e)
    # velocities of the joint points O_b: v_Ob = sum_{a<=b} T_a(O_b) qd^a
    w = (xib * qd)[..., None] * pl.e
    v_O = cross(omega, pl.O) - topo.S @ cross(w, pl.O) + topo.S @ ((data.xi * qd)[..., None] * pl.e)
    T, _ = point_T(data, topo, pl, body, P)
    v_P = np.einsum("...kb,...b->...k", T, qd)
    wq = topo.S[body] * qd
    rev = cross(u, P[..., None, :] - pl.O) + cross(pl.e, v_P[..., None, :] - v_O)
    A_lin = np.einsum("...b,...bk->...k", wq * xib, rev) + np.einsum(
        "...b,...bk->...k", wq * data.xi, u
    )
    A_ang = np.einsum("...b,...bk->...k", wq * xib, u)
    return A_lin, A_ang
