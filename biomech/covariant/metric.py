"""Metric tensor a_ab of eq. (10) (the mass matrix) and the kinetic energy."""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements
from biomech.covariant.spatial import body_inertias, composite_inertias, motion_vectors
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def metric(data: ChainData, topo: Topology, pl: Placements) -> np.ndarray:
    """Covariant metric tensor of eq. (10), E_k = 1/2 qd^T [a] qd, shape (..., n, n).

    a_ab = sum_i ( m_i T_a(i) . T_b(i) + Omega_a(i) . J_i Omega_b(i) ),
    with T of eq. (8), Omega_a(i) = xibar_a e_a for a <= i (eq. 6) and J_i the central inertia
    J_Ci of body i in root axes. The sum runs over the bodies i below both a and b; with the
    motion vectors S of :mod:`spatial` it is regrouped as a_ab = S_a . Ic_k S_b, k the deeper of
    a and b (zero if they are on different branches). Units: kg m^2 (revolute-revolute),
    kg m (mixed), kg (prismatic-prismatic).
    """
    S = motion_vectors(data, pl)
    Ic = composite_inertias(topo, body_inertias(data, pl))
    n = data.n
    F = Ic @ np.swapaxes(S, -1, -2)[..., None, :, :]  # F[h, :, b] = Ic_h S_b
    Fhb = np.swapaxes(F, -1, -2).reshape(F.shape[:-3] + (n * n, 6))
    G = np.take(Fhb, topo.deeper_flat, axis=-2).reshape(F.shape[:-3] + (n, n, 6))
    a = np.einsum("...abk,...ak->...ab", G, S) * topo.comparable
    return 0.5 * (a + np.swapaxes(a, -1, -2))


def kinetic_energy(a: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """E_k = 1/2 sum_ab a_ab qd^a qd^b of eq. (10), J; shape (...)."""
    return 0.5 * np.einsum("...a,...ab,...b->...", qd, a, qd)
