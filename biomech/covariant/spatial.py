"""4x4 (homogeneous) form of the paper's per-joint vectors and body inertias, used to sum
eq. (9)-(12) over subtrees with a few batched matrix products.

Twist of joint b. A unit rate of joint b moves every point r of the bodies below it with the
velocity T_b(r) = xibar_b e_b x (r - O_b) + xi_b e_b (eq. 8) and the angular velocity
Omega_b = xibar_b e_b (eq. 6). In homogeneous coordinates this is r_dot = S_b r with

    S_b = [[xibar_b [e_b^d], xibar_b O_b x e_b + xi_b e_b], [0, 0]]    (4 x 4),

[e^d] the matrix of eq. (5). The product of two unit motions is their commutator,
[S_g, S_a] = S_g S_a - S_a S_g, the rate of change of S_a when joint g (above a) moves.

Pseudo-inertia of body i: P_i = int [r; 1][r; 1]^T dm (4 x 4) collects m_i, C_i and J_Ci; it
moves with the body as P_i = X_i P_i^loc X_i^T. The kinetic energy of eq. (10) is
E_k = 1/2 sum_i tr(V_i P_i V_i^T) with V_i = sum_{b<=i} S_b qd^b, so that

    a_ab = sum_{i >= a, b} tr(S_a P_i S_b^T) = <S_a, S_b Pc_k>,   Pc_k = sum_{i >= k} P_i,

with k the deeper of a and b (a_ab = 0 for a and b on different branches) and <A, B> =
sum_kl A_kl B_kl.
"""

from __future__ import annotations

import numpy as np

from biomech.covariant.kinematics import Placements
from biomech.covariant.topology import Topology
from biomech.covariant.urdf import ChainData

#: Levi-Civita symbol: [e^d]_kl = -EPS[k, l, j] e_j (eq. 5)
EPS = np.zeros((3, 3, 3))
EPS[0, 1, 2] = EPS[1, 2, 0] = EPS[2, 0, 1] = 1.0
EPS[0, 2, 1] = EPS[2, 1, 0] = EPS[1, 0, 2] = -1.0


def twists(data: ChainData, pl: Placements) -> np.ndarray:
    """Joint twists S_b in the root frame (see module docstring), shape (..., n, 4, 4)."""
    xib = (1.0 - data.xi)[:, None, None]
    W = xib * np.einsum("klj,...nj->...nkl", -EPS, pl.e)  # xibar [e^d]
    S = np.zeros(pl.X.shape)
    S[..., :3, :3] = W
    S[..., :3, 3] = data.xi[:, None] * pl.e - (W @ pl.O[..., None])[..., 0]
    return S


def composite_pseudo_inertias(topo: Topology, pl: Placements) -> np.ndarray:
    """Pc_k = sum_{i >= k} X_i P_i^loc X_i^T: body k and all its descendants, (..., n, 4, 4)."""
    P = pl.X @ topo.pseudo_inertia @ np.swapaxes(pl.X, -1, -2)
    shape = P.shape
    return (topo.S.T @ P.reshape(shape[:-2] + (16,))).reshape(shape)


def gravity_twist(g: np.ndarray) -> np.ndarray:
    """G = [[0, g], [0, 0]]: G [r; 1] = [g; 0], the acceleration of gravity as a 4x4 matrix."""
    G = np.zeros((4, 4))
    G[:3, 3] = g
    return G
