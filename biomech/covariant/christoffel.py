"""Christoffel symbols of the first kind (eq. 11) and of the second kind (eq. 15), analytically.

Derivatives of the metric. With the twists S_b and composite pseudo-inertias Pc_k of
:mod:`spatial`, a_ab = <S_a, S_b Pc_k> (k the deeper of a and b on one root path; zero on
different branches). The paper's vectors change with q^g only through the joints above them:
for g <= a, d S_a / d q^g = [S_g, S_a] (the commutator), and d P_i / d q^g = S_g P_i + P_i S_g^T
for g <= i (T and Omega are carried along by the rotation or translation of joint g). For a <= b
these give, exactly,

    d a_ab / d q^g = 0                                                       if g <= a,
                   = -<[S_g, S_a], S_b Pc_h> - [b < g] <S_a Pc_g, [S_g, S_b]>   if a < g,

with h the deeper of g and b, and zero when g is on another branch than b. Eq. (11) then
assembles Gamma_{ab,c} = 1/2 (d a_bc/d q^a + d a_ca/d q^b - d a_ab/d q^c). Cost O(n^3) per state.
"""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements
from biomech.covariant.spatial import composite_pseudo_inertias, twists
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def derivative_masks(topo: Topology) -> tuple[np.ndarray, np.ndarray]:
    """Masks (g, a, b) selecting the two terms of d a_ab / d q^g above (a <= b half, 1/2 on a = b)."""
    n = topo.S.shape[0]
    strict = topo.prec & ~np.eye(n, dtype=bool)
    w = topo.half_prec
    m1 = w[None, :, :] * strict.T[:, :, None] * topo.comparable[:, None, :]
    m2 = w[None, :, :] * strict.T[:, None, :]
    return m1, m2


def metric_derivatives(
    data: ChainData, topo: Topology, masks: tuple[np.ndarray, np.ndarray], pl: Placements
) -> np.ndarray:
    """d a_ab / d q^g of the metric of eq. (10), analytically; dM[..., g, a, b], (..., n, n, n)."""
    n = data.n
    S = twists(data, pl)
    Pc = composite_pseudo_inertias(topo, pl)
    SS = S[..., :, None, :, :] @ S[..., None, :, :, :]  # S_g S_a
    Z = (SS - np.swapaxes(SS, -3, -4)).reshape(S.shape[:-3] + (n, n, 16))  # [S_g, S_a]
    W = S[..., None, :, :, :] @ Pc[..., :, None, :, :]  # W[h, b] = S_b Pc_h
    Wf = W.reshape(S.shape[:-3] + (n, n, 16))
    G1 = np.take(Wf.reshape(S.shape[:-3] + (n * n, 16)), topo.deeper_flat, axis=-2)
    G1 = G1.reshape(S.shape[:-3] + (n, n, 16))  # S_b Pc_{h(g,b)}
    m1, m2 = masks
    D = m1 * (Z @ np.swapaxes(G1, -1, -2)) + m2 * (Wf @ np.swapaxes(Z, -1, -2))
    return -(D + np.swapaxes(D, -1, -2))


def christoffel_first(dM: np.ndarray) -> np.ndarray:
    """Eq. (11): G[..., a, b, c] = Gamma_{ab,c} = 1/2 (d_a a_bc + d_b a_ca - d_c a_ab).

    Args:
        dM: (..., n, n, n) with dM[g, a, b] = d a_ab / d q^g (:func:`metric_derivatives`).
    Returns:
        (..., n, n, n), symmetric in a, b; units of a per rad (or per m).
    """
    return 0.5 * (dM + np.einsum("...bca->...abc", dM) - np.einsum("...cab->...abc", dM))


def christoffel_second(a: np.ndarray, G1: np.ndarray) -> np.ndarray:
    """Eq. (15): Gamma^c_{ab} = a^{cd} Gamma_{ab,d} with [a^{cd}] = [a_cd]^{-1}; G2[..., a, b, c].

    Args:
        a: (..., n, n) metric of eq. (10).
        G1: (..., n, n, n) Christoffel symbols of the first kind.
    """
    n = a.shape[-1]
    rhs = np.swapaxes(G1.reshape(G1.shape[:-3] + (n * n, n)), -1, -2)  # (..., d, ab)
    return np.swapaxes(np.linalg.solve(a, rhs), -1, -2).reshape(G1.shape)
