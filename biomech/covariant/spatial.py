"""Plücker (6-D) form of the paper's per-joint vectors, used to sum eq. (10)-(11) over subtrees.

A joint's motion vector in the root frame, taken at the root origin, is
S_b = (Omega_b, T_b(origin)) = (xibar_b e_b, xibar_b O_b x e_b + xi_b e_b): the pair
(Omega_b, T_b) of eq. (6)-(8) for the point of body b that passes through the root origin. A body's
inertia about the root origin collects m_i, C_i and J_Ci; the subtree (composite) sum
Ic_k = sum_{i >= k} I_i turns the sums over descendants of eq. (10)-(12) into one product.
"""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements
from biomech.covariant.rodrigues import skew
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def motion_vectors(data: ChainData, pl: Placements) -> np.ndarray:
    """S_b = (xibar_b e_b, xibar_b O_b x e_b + xi_b e_b), shape (..., n, 6)."""
    xib = (1.0 - data.xi)[:, None]
    return np.concatenate(
        [xib * pl.e, xib * np.cross(pl.O, pl.e) + data.xi[:, None] * pl.e], axis=-1
    )


def motion_cross_matrix(S: np.ndarray) -> np.ndarray:
    """Matrix of S x (.) for motion vectors S = (w, v): [[w^, 0], [v^, w^]], shape (..., 6, 6)."""
    W, V = skew(S[..., :3]), skew(S[..., 3:])
    Z = np.zeros_like(W)
    return np.concatenate(
        [np.concatenate([W, Z], axis=-1), np.concatenate([V, W], axis=-1)], axis=-2
    )


def motion_cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for motion vectors a = (w1, v1), b = (w2, v2): (w1 x w2, w1 x v2 + v1 x w2)."""
    w1, v1, w2, v2 = a[..., :3], a[..., 3:], b[..., :3], b[..., 3:]
    return np.concatenate([np.cross(w1, w2), np.cross(w1, v2) + np.cross(v1, w2)], axis=-1)


def force_cross(a: np.ndarray, f: np.ndarray) -> np.ndarray:
    """a x* f for a motion a = (w, v) and a force f = (n, f): (w x n + v x f, w x f)."""
    w, v, n_, f_ = a[..., :3], a[..., 3:], f[..., :3], f[..., 3:]
    return np.concatenate([np.cross(w, n_) + np.cross(v, f_), np.cross(w, f_)], axis=-1)


def body_inertias(data: ChainData, pl: Placements) -> np.ndarray:
    """Inertia of each body about the root origin in the root frame, shape (..., n, 6, 6).

    [[J_i + m_i (|c|^2 1 - c c^T), m_i c^], [-m_i c^, m_i 1]] with J_i = R_i J_Ci R_i^T (the central
    inertia of eq. 10 turned into the root frame) and c = C_i; it maps (omega, v at the origin) to
    (moment of momentum about the origin, momentum).
    """
    m = data.m
    J = np.einsum("...ikl,ilm,...ijm->...ikj", pl.R, data.J_C, pl.R)
    c = pl.c
    cc = np.einsum("...ik,...il->...ikl", c, c)
    c2 = np.einsum("...ik,...ik->...i", c, c)[..., None, None] * np.eye(3)
    mC = m[:, None, None] * skew(c)
    top = np.concatenate([J + m[:, None, None] * (c2 - cc), mC], axis=-1)
    bottom = np.concatenate([-mC, np.broadcast_to(m[:, None, None] * np.eye(3), mC.shape)], axis=-1)
    return np.concatenate([top, bottom], axis=-2)


def composite_inertias(topo: Topology, I: np.ndarray) -> np.ndarray:
    """Ic_k = sum_{i >= k} I_i (body k and all its descendants), shape (..., n, 6, 6)."""
    shape = I.shape
    return (topo.S.T @ I.reshape(shape[:-2] + (36,))).reshape(shape)
