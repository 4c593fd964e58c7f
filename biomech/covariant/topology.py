"""Index arrays describing a tree of n one-DOF joints (the sums "over each body's ancestors")."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Topology:
    """Ancestry of the bodies of a tree, precomputed once per chain.

    Attributes:
        parent: (n,) parent body index, -1 for bodies on the root.
        S: (n, n) float, S[i, b] = 1 if joint b is body i or one of its ancestors (b <= i in the
            paper's notation: T_b(i) and Omega_b(i) vanish for b > i, eq. 8a).
        comparable: (n, n) bool, a <= b or b <= a (both on one path from the root).
        deeper: (n, n) int, the deeper of a, b where comparable (0 elsewhere).
        jumps: parent-pointer arrays for log-depth composition of placements, sentinel index n
            stands for the root frame.
    """

    parent: np.ndarray
    S: np.ndarray
    comparable: np.ndarray
    deeper: np.ndarray
    jumps: tuple[np.ndarray, ...]

    @classmethod
    def from_parent(cls, parent: np.ndarray) -> Topology:
        parent = np.asarray(parent, dtype=int)
        n = len(parent)
        S = np.zeros((n, n))
        depth = np.zeros(n, dtype=int)
        for i in range(n):  # parents precede children in depth-first order
            k = parent[i]
            if k >= 0:
                S[i] = S[k]
                depth[i] = depth[k] + 1
            S[i, i] = 1.0
        prec = S.T > 0  # prec[a, b]: a <= b
        comparable = prec | prec.T
        deeper = np.where(prec, np.arange(n)[None, :], np.arange(n)[:, None]) * comparable
        P = np.append(np.where(parent < 0, n, parent), n)
        jumps = []
        reach = 1
        while reach <= int(depth.max(initial=0)):
            jumps.append(P)
            P = P[P]
            reach *= 2
        return cls(parent, S, comparable, deeper, tuple(jumps))
