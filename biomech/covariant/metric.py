"""Metric tensor a_ab of eq. (10) (the mass matrix) and the kinetic energy."""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements, mass_centre_T
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData


def metric(data: ChainData, topo: Topology, pl: Placements) -> np.ndarray:
    """Covariant metric tensor of eq. (10), E_k = 1/2 qd^T [a] qd, shape (..., n, n).

    a_ab = sum_i ( m_i T_a(i) . T_b(i) + Omega_a(i) . J_i Omega_b(i) ),
    with T of eq. (8), Omega_a(i) = xibar_a e_a for a <= i (eq. 6) and J_i the central inertia
    J_Ci of body i in root axes. Units: kg m^2 (revolute-revolute), kg m (mixed), kg (prismatic).
    """
    T = mass_centre_T(data, topo, pl)  # (..., i, b, 3)
    W = topo.S[:, :, None] * ((1.0 - data.xi)[:, None] * pl.e[..., None, :, :])
    J = np.einsum("...ikl,ilm,...ijm->...ikj", pl.R, data.J_C, pl.R)
    JW = np.einsum("...ikl,...ibl->...ibk", J, W)
    X = np.concatenate([T, W], axis=-1)  # (..., i, b, 6)
    Y = np.concatenate([data.m[:, None, None] * T, JW], axis=-1)
    n = data.n
    Xf = np.swapaxes(X, -3, -2).reshape(X.shape[:-3] + (n, -1))
    Yf = np.swapaxes(Y, -3, -2).reshape(Y.shape[:-3] + (n, -1))
    a = Xf @ np.swapaxes(Yf, -1, -2)
    return 0.5 * (a + np.swapaxes(a, -1, -2))


def kinetic_energy(a: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """E_k = 1/2 sum_ab a_ab qd^a qd^b of eq. (10), J; shape (...)."""
    return 0.5 * np.einsum("...a,...ab,...b->...", qd, a, qd)
