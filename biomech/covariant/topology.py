"""Constant arrays of a chain, computed once: the ancestry of the tree (the sums "over each body's
ancestors" of eq. 3-12) and the joint data of section 3.1 arranged for batched products."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from biomech.covariant.rodrigues import skew
from biomech.covariant.urdf import ChainData


@dataclass(frozen=True)
class Topology:
    """Ancestry and constant arrays of a tree of n one-DOF joints.

    Attributes:
        parent: (n,) parent body index, -1 for bodies on the root.
        S: (n, n) float, S[i, b] = 1 if joint b is body i or one of its ancestors (b <= i in the
            paper's notation: T_b(i) and Omega_b(i) vanish for b > i, eq. 8a).
        prec: (n, n) bool, prec[a, b] = a <= b.
        comparable: (n, n) bool, a <= b or b <= a (both on one path from the root).
        deeper_flat: (n * n,) int, h * n + b with h the deeper of g, b (row g, column b); it
            gathers X[h(g, b), b] from an (n * n, ...) array.
        jumps: parent-pointer arrays for log-depth composition of placements; index n is the
            root frame (identity).
        basis: (n + 1, 4, 16) the local homogeneous matrix of body i relative to its parent is
            sum_k coef_k basis[i, k] with coef = (1, sin q, cos q, q): the Rodrigues matrix of
            eq. (4), I + [e^d]^2 + [e^d] sin q - [e^d]^2 cos q, and the translation
            rho_ii + xi q e of eq. (3); row n is the root frame (coef (1, 0, 1, 0)).
        body_vectors: (n, 4, 3) homogeneous (xibar_i e_i, 0), (rho_i, 1), (xi_i e_i, 0) in body i's
            frame.
        pseudo_inertia: (n, 4, 4) [[sum m r r^T, m rho], [m rho^T, m]] of body i about O_i in its
            frame (from m_i, rho_i and J_Ci: sum m r r^T = 1/2 tr(J_C) 1 - J_C + m rho rho^T).
        half_prec: (n, n) 1 for a < b, 1/2 for a = b, 0 elsewhere.
    """

    parent: np.ndarray
    S: np.ndarray
    prec: np.ndarray
    comparable: np.ndarray
    deeper_flat: np.ndarray
    jumps: tuple[np.ndarray, ...]
    basis: np.ndarray
    body_vectors: np.ndarray
    pseudo_inertia: np.ndarray
    half_prec: np.ndarray

    @classmethod
    def from_data(cls, data: ChainData) -> Topology:
        parent = np.asarray(data.parent, dtype=int)
        n = len(parent)
        S = np.zeros((n, n))
        depth = np.zeros(n, dtype=int)
        for i in range(n):  # parents precede children in depth-first order
            k = parent[i]
            if k >= 0:
                S[i] = S[k]
                depth[i] = depth[k] + 1
            S[i, i] = 1.0
        prec = S.T > 0
        comparable = prec | prec.T
        deeper = np.where(prec, np.arange(n)[None, :], np.arange(n)[:, None]) * comparable
        deeper_flat = (deeper * n + np.arange(n)[None, :]).ravel()
        P = np.append(np.where(parent < 0, n, parent), n)
        jumps = []
        reach = 1
        while reach <= int(depth.max(initial=0)):
            jumps.append(P)
            P = P[P]
            reach *= 2

        xib = 1.0 - data.xi
        K = skew(xib[:, None] * data.e)
        B = np.zeros((4, n + 1, 4, 4))
        B[0, :, :3, :3] = np.eye(3)
        B[0, :n, :3, :3] += K @ K
        B[0, :, 3, 3] = 1.0
        B[0, :n, :3, 3] = data.rho_ii
        B[1, :n, :3, :3] = K
        B[2, :n, :3, :3] = -(K @ K)
        B[3, :n, :3, 3] = data.xi[:, None] * data.e
        V = np.zeros((n, 4, 3))
        V[:, :3, 0] = xib[:, None] * data.e
        V[:, :3, 1] = data.rho
        V[:, 3, 1] = 1.0
        V[:, :3, 2] = data.xi[:, None] * data.e
        m = data.m
        trJ = np.trace(data.J_C, axis1=1, axis2=2)
        Pi = np.zeros((n, 4, 4))
        Pi[:, :3, :3] = (
            0.5 * trJ[:, None, None] * np.eye(3)
            - data.J_C
            + m[:, None, None] * np.einsum("ik,il->ikl", data.rho, data.rho)
        )
        Pi[:, :3, 3] = Pi[:, 3, :3] = m[:, None] * data.rho
        Pi[:, 3, 3] = m
        half = np.where(np.eye(n, dtype=bool), 0.5, 1.0) * prec
        return cls(
            parent,
            S,
            prec,
            comparable,
            deeper_flat,
            tuple(jumps),
            np.ascontiguousarray(B.reshape(4, n + 1, 16).transpose(1, 0, 2)),
            V,
            Pi,
            half,
        )
