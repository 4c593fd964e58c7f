"""Metric tensor a_ab of eq. (10) (the mass matrix) and the kinetic energy."""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements
from biomech.covariant.spatial import composite_pseudo_inertias, twists
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def metric(data: ChainData, topo: Topology, pl: Placements) -> np.ndarray:
    """Covariant metric tensor of eq. (10), E_k = 1/2 qd^T [a] qd, shape (..., n, n).

    a_ab = sum_i ( m_i T_a(i) . T_b(i) + Omega_a(i) . J_i Omega_b(i) ),
    with T of eq. (8), Omega_a(i) = xibar_a e_a for a <= i (eq. 6) and J_i the central inertia
    J_Ci of body i in root axes. The sum over the bodies i below both a and b is formed as
    a_ab = <S_a, S_b Pc_b> for a <= b (twists S and composite pseudo-inertias Pc of
    :mod:`spatial`). Units: kg m^2 (revolute-revolute), kg m (mixed), kg (prismatic).
    """
    S = twists(topo, pl)
    Y = S @ composite_pseudo_inertias(topo, pl)  # S_b Pc_b (top rows)
    n = data.n
    lead = S.shape[:-3]
    # U[a, b] = <S_a, S_b Pc_b> for every a (and the root's zero twist, row n), one product
    U = pl.Sr.reshape(lead + (n + 1, 12)) @ Y.reshape(lead + (n, 12)).swapaxes(-1, -2)
    # a_ab = U[a, b] for a <= b, mirrored, zero across branches: one gather
    return U.reshape(lead + ((n + 1) * n,)).take(topo.metric_index, axis=-1).reshape(lead + (n, n))


def kinetic_energy(a: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """E_k = 1/2 sum_ab a_ab qd^a qd^b of eq. (10), J; shape (...)."""
    return 0.5 * np.einsum("...a,...ab,...b->...", qd, a, qd)
