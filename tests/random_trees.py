"""Random URDF trees for property tests of the covariant engine (random axes, offsets, rpy,
rotated/offset inertial frames, revolute/continuous/prismatic/fixed mix, branching)."""

from __future__ import annotations

import numpy as np

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


def _f(x) -> str:
    return " ".join(repr(float(v)) for v in np.atleast_1d(x))


def random_inertia(rng: np.random.Generator) -> tuple[float, np.ndarray]:
    """A physically valid (mass, central inertia) with principal moments obeying the triangle
    inequality, rotated by a random rotation."""
    m = rng.uniform(0.2, 3.0)
    a, b = rng.uniform(0.01, 0.2, size=2)
    p = np.array([a, b, rng.uniform(abs(a - b) + 1e-3, a + b)])
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return m, Q @ np.diag(p) @ Q.T


def random_tree_urdf(
    rng: np.random.Generator, n_joints: int, types=JOINT_TYPES, massless_fraction: float = 0.1
) -> str:
    """URDF text of a random tree with ``n_joints`` joints (each child link attached to a random
    earlier link, so that trees branch); some inner links are massless, leaves never are."""
    parents = [int(rng.integers(0, k)) for k in range(1, n_joints + 1)]
    lines = ['<robot name="random_tree">', '  <link name="link0"/>']
    for k in range(1, n_joints + 1):
        parent = parents[k - 1]
        moving = [t for t in types if t != "fixed"] if k == 1 else types  # at least one coordinate
        jtype = moving[int(rng.integers(0, len(moving)))]
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        xyz, rpy = rng.uniform(-0.4, 0.4, size=3), rng.uniform(-np.pi, np.pi, size=3)
        lines.append(f'  <joint name="j{k:02d}" type="{jtype}">')
        lines.append(f'    <parent link="link{parent}"/><child link="link{k}"/>')
        lines.append(f'    <origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/>')
        if jtype != "fixed":
            lines.append(f'    <axis xyz="{_f(axis)}"/>')
        if jtype in ("revolute", "prismatic"):
            lines.append('    <limit lower="-2.0" upper="2.0" effort="10" velocity="10"/>')
        lines.append("  </joint>")
        if rng.uniform() < massless_fraction and k in parents:  # leaves carry mass
            lines.append(f'  <link name="link{k}"/>')
            continue
        m, J = random_inertia(rng)
        c, r = rng.uniform(-0.2, 0.2, size=3), rng.uniform(-np.pi, np.pi, size=3)
        lines.append(f'  <link name="link{k}"><inertial><mass value="{float(m)!r}"/>')
        lines.append(f'    <origin xyz="{_f(c)}" rpy="{_f(r)}"/>')
        lines.append(
            f'    <inertia ixx="{float(J[0, 0])!r}" ixy="{float(J[0, 1])!r}" '
            f'ixz="{float(J[0, 2])!r}" iyy="{float(J[1, 1])!r}" iyz="{float(J[1, 2])!r}" '
            f'izz="{float(J[2, 2])!r}"/>'
        )
        lines.append("  </inertial></link>")
    lines.append("</robot>")
    return "\n".join(lines)
