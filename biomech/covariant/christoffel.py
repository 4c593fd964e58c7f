"""Christoffel symbols of the first kind (eq. 11) and of the second kind (eq. 15), analytically.

Derivatives of the metric. Write eq. (10) with the motion vectors S_b of :mod:`spatial`:
a_ab = S_a . Ic_k S_b, where k is the deeper of a, b on one root path (a_ab = 0 if a and b are on
different branches) and Ic_k the inertia of body k with all its descendants. The vectors of the
paper change with q^g only through the joints above them: for g <= a (g an ancestor of a),
d S_a / d q^g = S_g x S_a, and d I_i / d q^g = S_g x* I_i - I_i S_g x for g <= i (T and Omega are
carried along by the rotation or translation of joint g). For a <= b these give, exactly,

    d a_ab / d q^g = 0                                                   if g <= a,
                   = -(S_g x S_a) . Ic_h S_b - [b < g] (Ic_g S_a) . (S_g x S_b)   if a < g,

with h the deeper of g and b, and zero when g is on another branch than b. Eq. (11) then
assembles Gamma_{ab,c} = 1/2 (d a_bc/d q^a + d a_ca/d q^b - d a_ab/d q^c). Cost O(n^3) per state.
"""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements
from biomech.covariant.spatial import (
    body_inertias,
    composite_inertias,
    motion_cross_matrix,
    motion_vectors,
)
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def derivative_masks(topo: Topology) -> tuple[np.ndarray, np.ndarray]:
    """Masks (g, a, b) selecting the two terms of d a_ab / d q^g above (a <= b half, halved on a = b)."""
    n = topo.S.shape[0]
    prec = topo.S.T > 0  # prec[a, b]: a <= b
    strict = prec & ~np.eye(n, dtype=bool)
    w = np.where(np.eye(n, dtype=bool), 0.5, 1.0) * prec  # w[a, b]
    m1 = w[None, :, :] * strict.T[:, :, None] * topo.comparable[:, None, :]
    m2 = w[None, :, :] * strict.T[:, None, :]
    return m1, m2


def metric_derivatives(
    data: ChainData, topo: Topology, masks: tuple[np.ndarray, np.ndarray], pl: Placements
) -> np.ndarray:
    """d a_ab / d q^g of the metric of eq. (10), analytically; dM[..., g, a, b], shape (..., n, n, n)."""
    S = motion_vectors(data, pl)
    Ic = composite_inertias(topo, body_inertias(data, pl))
    Z = np.einsum("...gkl,...al->...gak", motion_cross_matrix(S), S)  # S_g x S_a
    F = np.einsum("...hkl,...bl->...hbk", Ic, S)  # Ic_h S_b
    n = data.n
    G1 = F[..., topo.deeper, np.arange(n)[None, :], :]  # Ic_{deeper(g,b)} S_b
    m1, m2 = masks
    D = -(m1 * np.einsum("...gak,...gbk->...gab", Z, G1) + m2 * np.einsum("...gak,...gbk->...gab", F, Z))
    return D + np.swapaxes(D, -1, -2)


def christoffel_first(dM: np.ndarray) -> np.ndarray:
    """Eq. (11): G[..., a, b, c] = Gamma_{ab,c} = 1/2 (d_a a_bc + d_b a_ca - d_c a_ab).

    Args:
        dM: (..., n, n, n) with dM[g, a, b] = d a_ab / d q^g (:func:`metric_derivatives`).
    Returns:
        (..., n, n, n), symmetric in a, b; units of a per rad (or per m).
    """
    return 0.5 * (
        dM + np.einsum("...bca->...abc", dM) - np.einsum("...cab->...abc", dM)
    )


def christoffel_second(a: np.ndarray, G1: np.ndarray) -> np.ndarray:
    """Eq. (15): Gamma^c_{ab} = a^{cd} Gamma_{ab,d} with [a^{cd}] = [a_cd]^{-1}; G2[..., a, b, c].

    Args:
        a: (..., n, n) metric of eq. (10).
        G1: (..., n, n, n) Christoffel symbols of the first kind.
    """
    n = a.shape[-1]
    rhs = np.swapaxes(G1.reshape(G1.shape[:-3] + (n * n, n)), -1, -2)  # (..., d, ab)
    return np.swapaxes(np.linalg.solve(a, rhs), -1, -2).reshape(G1.shape)
