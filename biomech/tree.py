"""A Pinocchio model's kinematic tree as arrays, and its recursive algorithms as compiled kernels.

:func:`pack` turns a ``pinocchio.Model`` into a :class:`Tree`: per joint i (0 is the universe)
``ints[i]`` = (parent, type, idx_q, idx_v, flags, k: the axis is +-e_k, else -1) and
``reals[i]`` = (axis (3), the placement in the parent's frame: rotation (9, row-major) and
translation (3), mass, lever (3), rotational inertia about the centre of mass (9, row-major)),
the gravity (linear part, then angular) and the armature. The kernels, compiled by numba, are
the textbook recursions (Featherstone 2008, ch. 5-6) as Pinocchio writes them, spatial vectors
linear part first:

- joint placement liMi = X_i M_J(q_i) (X_i the joint placement, M_J the joint's motion: a
  rotation about the unit axis a, R = c I + s [a]x + (1 - c) a a^T; a translation a q; or the
  free-flyer's (translation, unit quaternion (x, y, z, w)));
- RNEA: v_i = liMi^-1 v_parent + S_i qd_i, a_i = liMi^-1 a_parent + S_i qdd_i + v_i x S_i qd_i
  (a_0 = -g), f_i = I_i a_i + v_i x* I_i v_i, then, from the leaves in, tau_i = S_i^T f_i +
  armature_i qdd_i and f_parent += liMi f_i;
- nonlinear effects h(q, v) = RNEA(q, v, 0);
- CRBA in world axes: M[j, i] = S_j^T (I^c_i S_i) for j on the path from i to the root, I^c_i
  the composite inertia of i's subtree, plus the armature on the diagonal;
- frame placements oMf = oMi iMf and Jacobians LOCAL_WORLD_ALIGNED (about the frame's origin
  o_f, world axes): for a column of a joint j on the frame's path, ang = oR_j S_w and
  lin = oR_j S_v + ang x (o_f - o_j).

S is constant in the joint's own frame for every joint taken (revolute and prismatic, aligned
or not: (0, a) and (a, 0); free-flyer: the identity), so the joint bias c_J is zero; any other
joint type is refused by :func:`pack` (then use Pinocchio).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numba import njit

from biomech.errors import UnknownFrameError, UnsupportedFeatureError

#: joint type codes of ``ints[:, 1]``
REVOLUTE, PRISMATIC, FREE_FLYER = 0, 1, 2
#: Pinocchio joint short names -> (type code, axis or None when the model holds it)
JOINT_TYPES = {
    "JointModelRX": (REVOLUTE, (1.0, 0.0, 0.0)),
    "JointModelRY": (REVOLUTE, (0.0, 1.0, 0.0)),
    "JointModelRZ": (REVOLUTE, (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnaligned": (REVOLUTE, None),
    "JointModelPX": (PRISMATIC, (1.0, 0.0, 0.0)),
    "JointModelPY": (PRISMATIC, (0.0, 1.0, 0.0)),
    "JointModelPZ": (PRISMATIC, (0.0, 0.0, 1.0)),
    "JointModelPrismaticUnaligned": (PRISMATIC, None),
    "JointModelFreeFlyer": (FREE_FLYER, (0.0, 0.0, 0.0)),
}
#: ``ints[:, 4]`` flags: the joint placement is the identity; the body has no mass or inertia
IDENTITY_PLACEMENT, MASSLESS = 1, 2
#: columns of ``reals``
AXIS, ROTATION, TRANSLATION, MASS, LEVER, INERTIA = 0, 3, 12, 15, 16, 19
N_REALS = 28


class Tree:
    """A Pinocchio model's tree as arrays (see the module docstring): ``ints`` (njoints, 6),
    ``reals`` (njoints, 28), ``gravity`` (6,) (m/s^2), ``armature`` (nv,), ``nq``, ``nv``, as
    the model is when packed; ``model`` the Pinocchio model (its frames name the placements
    of :meth:`frames`)."""

    def __init__(self, model: pin.Model) -> None:
        nj = model.njoints
        ints = np.zeros((nj, 6), dtype=np.int64)
        reals = np.zeros((nj, N_REALS))
        ints[0, 0] = -1
        for i in range(1, nj):
            joint = model.joints[i]
            kind = JOINT_TYPES.get(joint.shortname())
            if kind is None:
                raise UnsupportedFeatureError(
                    f"model {model.name!r}: joint {model.names[i]!r} is a "
                    f"{joint.shortname()}; the compiled tree takes revolute, prismatic and "
                    "free-flyer joints"
                )
            code, axis = kind
            if axis is None:
                axis = joint.extract().axis
            X = model.jointPlacements[i]
            inertia = model.inertias[i]
            massless = inertia.mass == 0.0 and not np.any(inertia.inertia)
            flags = (IDENTITY_PLACEMENT if X.isIdentity(0.0) else 0) | (MASSLESS * massless)
            aligned = np.flatnonzero(axis)  # the axis is +-e_k, or k = -1
            k = int(aligned[0]) if aligned.size == 1 and abs(axis[aligned[0]]) == 1.0 else -1
            ints[i] = (model.parents[i], code, joint.idx_q, joint.idx_v, flags, k)
            reals[i, AXIS:ROTATION] = axis
            reals[i, ROTATION:TRANSLATION] = X.rotation.ravel()
            reals[i, TRANSLATION:MASS] = X.translation
            reals[i, MASS] = inertia.mass
            reals[i, LEVER:INERTIA] = inertia.lever
            reals[i, INERTIA:] = inertia.inertia.ravel()
        self.model = model
        self.ints, self.reals = ints, reals
        self.gravity = np.r_[model.gravity.linear, model.gravity.angular]
        self.armature = np.array(model.armature, dtype=float)
        self.nq, self.nv = model.nq, model.nv

    def frames(self, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """(parent joint (nf,), placement in it (nf, 12): rotation row-major, translation) of
        the frames ``names``, for :func:`placements_jacobians`."""
        joint = np.empty(len(names), dtype=np.int64)
        placement = np.empty((len(names), 12))
        for k, name in enumerate(names):
            if not self.model.existFrame(name):
                valid = ", ".join(f.name for f in self.model.frames)
                raise UnknownFrameError(
                    f"model {self.model.name!r} has no frame {name!r}; its frames are: {valid}"
                )
            frame = self.model.frames[self.model.getFrameId(name)]
            joint[k] = frame.parentJoint
            placement[k, :9] = frame.placement.rotation.ravel()
            placement[k, 9:] = frame.placement.translation
        return joint, placement


def pack(model: pin.Model) -> Tree:
    """``model`` as a :class:`Tree`; a joint type the kernels do not take (spherical, planar,
    unbounded revolute, mimic...) raises :class:`~biomech.errors.UnsupportedFeatureError`."""
    return Tree(model)


# -- kernels --------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _rot_t(k, c, s, u0, u1, u2):
    """R_k(theta)^T u for the rotation about axis k (0, 1, 2) with c = cos, s = sin theta."""
    if k == 0:
        return u0, c * u1 + s * u2, c * u2 - s * u1
    if k == 1:
        return c * u0 - s * u2, u1, c * u2 + s * u0
    return c * u0 + s * u1, c * u1 - s * u0, u2


@njit(cache=True, inline="always")
def _rot(k, c, s, u0, u1, u2):
    """R_k(theta) u."""
    if k == 0:
        return u0, c * u1 - s * u2, c * u2 + s * u1
    if k == 1:
        return c * u0 + s * u2, u1, c * u2 - s * u0
    return c * u0 - s * u1, c * u1 + s * u0, u2


@njit(cache=True, inline="always")
def _rodrigues(G, i, ax, ay, az, c, s):
    """G[i] = (R, 0) for the rotation about the unit axis a: R = c I + s [a]x + (1 - c) a a^T."""
    t = 1.0 - c
    G[i, 0], G[i, 1], G[i, 2] = c + t * ax * ax, t * ax * ay - s * az, t * ax * az + s * ay
    G[i, 3], G[i, 4], G[i, 5] = t * ax * ay + s * az, c + t * ay * ay, t * ay * az - s * ax
    G[i, 6], G[i, 7], G[i, 8] = t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az
    G[i, 9] = G[i, 10] = G[i, 11] = 0.0


@njit(cache=True, inline="always")
def _free_flyer(G, i, q, iq):
    """G[i] = (R, p) of the free-flyer's configuration q[iq:iq + 7]: translation, then the unit
    quaternion (x, y, z, w)."""
    x, y, z, w = q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    G[i, 0], G[i, 1], G[i, 2] = 1.0 - (tyy + tzz), txy - twz, txz + twy
    G[i, 3], G[i, 4], G[i, 5] = txy + twz, 1.0 - (txx + tzz), tyz - twx
    G[i, 6], G[i, 7], G[i, 8] = txz - twy, tyz + twx, 1.0 - (txx + tyy)
    G[i, 9], G[i, 10], G[i, 11] = q[iq], q[iq + 1], q[iq + 2]


@njit(cache=True, inline="always")
def _inv(Rm, i, o, p, m0, m1, m2, m3, m4, m5):
    """(R, p)^-1 m for the motion m and the transform of rotation Rm[i, o:o+9] (row-major),
    translation Rm[i, p:p+3]: w' = R^T w, v' = R^T (v + w x p)."""
    px, py, pz = Rm[i, p], Rm[i, p + 1], Rm[i, p + 2]
    vx = m0 + m4 * pz - m5 * py
    vy = m1 + m5 * px - m3 * pz
    vz = m2 + m3 * py - m4 * px
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = (
        Rm[i, o], Rm[i, o + 1], Rm[i, o + 2], Rm[i, o + 3], Rm[i, o + 4], Rm[i, o + 5],
        Rm[i, o + 6], Rm[i, o + 7], Rm[i, o + 8],
    )  # fmt: skip
    return (
        r0 * vx + r3 * vy + r6 * vz, r1 * vx + r4 * vy + r7 * vz, r2 * vx + r5 * vy + r8 * vz,
        r0 * m3 + r3 * m4 + r6 * m5, r1 * m3 + r4 * m4 + r7 * m5, r2 * m3 + r5 * m4 + r8 * m5,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _act(Rm, i, o, p, f0, f1, f2, f3, f4, f5):
    """(R, p) f for the force f: f' = R f, n' = R n + p x f'."""
    px, py, pz = Rm[i, p], Rm[i, p + 1], Rm[i, p + 2]
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = (
        Rm[i, o], Rm[i, o + 1], Rm[i, o + 2], Rm[i, o + 3], Rm[i, o + 4], Rm[i, o + 5],
        Rm[i, o + 6], Rm[i, o + 7], Rm[i, o + 8],
    )  # fmt: skip
    fx, fy, fz = (
        r0 * f0 + r1 * f1 + r2 * f2,
        r3 * f0 + r4 * f1 + r5 * f2,
        r6 * f0 + r7 * f1 + r8 * f2,
    )
    return (
        fx, fy, fz,
        r0 * f3 + r1 * f4 + r2 * f5 + py * fz - pz * fy,
        r3 * f3 + r4 * f4 + r5 * f5 + pz * fx - px * fz,
        r6 * f3 + r7 * f4 + r8 * f5 + px * fy - py * fx,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _inertia_times(reals, i, vx, vy, vz, wx, wy, wz):
    """I m for body i's inertia and the motion m = (v, w): f = mass (v - c x w),
    n = I_c w + c x f."""
    mass = reals[i, MASS]
    cx, cy, cz = reals[i, LEVER], reals[i, LEVER + 1], reals[i, LEVER + 2]
    fx = mass * (vx - (cy * wz - cz * wy))
    fy = mass * (vy - (cz * wx - cx * wz))
    fz = mass * (vz - (cx * wy - cy * wx))
    k = INERTIA
    nx = reals[i, k] * wx + reals[i, k + 1] * wy + reals[i, k + 2] * wz + cy * fz - cz * fy
    ny = reals[i, k + 3] * wx + reals[i, k + 4] * wy + reals[i, k + 5] * wz + cz * fx - cx * fz
    nz = reals[i, k + 6] * wx + reals[i, k + 7] * wy + reals[i, k + 8] * wz + cx * fy - cy * fx
    return fx, fy, fz, nx, ny, nz


@njit(cache=True, inline="always")
def _cross_add(w0, w1, w2, p0, p1, p2, u0, u1, u2):
    """u + w x p."""
    return u0 + w1 * p2 - w2 * p1, u1 + w2 * p0 - w0 * p2, u2 + w0 * p1 - w1 * p0


@njit(cache=True)
def rnea_into(ints, reals, gravity, armature, q, v, a, G, vel, acc, frc, tau):
    """tau (nv,) = RNEA(q, v, a) (N m or N) written into ``tau``, for kernels that loop over
    states (:func:`rnea_batch`); G (nj, 12), vel, acc, frc (nj, 6) are scratch (the joints'
    motions M_J, velocities, accelerations, forces). (The helpers that take arrays have no
    branches: numba keeps the reference counting of arrays passed into a branching helper,
    which costs more than the arithmetic.)"""
    nj = ints.shape[0]
    for k in range(6):
        vel[0, k] = 0.0
        acc[0, k] = -gravity[k]
    for i in range(1, nj):
        par, typ, iq, iv, flags, k = (
            ints[i, 0],
            ints[i, 1],
            ints[i, 2],
            ints[i, 3],
            ints[i, 4],
            ints[i, 5],
        )
        ax, ay, az = reals[i, 0], reals[i, 1], reals[i, 2]
        v0, v1, v2, v3, v4, v5 = (
            vel[par, 0],
            vel[par, 1],
            vel[par, 2],
            vel[par, 3],
            vel[par, 4],
            vel[par, 5],
        )
        a0, a1, a2, a3, a4, a5 = (
            acc[par, 0],
            acc[par, 1],
            acc[par, 2],
            acc[par, 3],
            acc[par, 4],
            acc[par, 5],
        )
        # liMi^-1 = M_J^-1 X_i^-1 on the parent's velocity and acceleration
        if not flags & IDENTITY_PLACEMENT:
            v0, v1, v2, v3, v4, v5 = _inv(reals, i, ROTATION, TRANSLATION, v0, v1, v2, v3, v4, v5)
            a0, a1, a2, a3, a4, a5 = _inv(reals, i, ROTATION, TRANSLATION, a0, a1, a2, a3, a4, a5)
        if typ == REVOLUTE and k >= 0:  # about +-e_k: R_k(+-theta)
            c, s = np.cos(q[iq]), np.sin(q[iq]) * reals[i, k]
            G[i, 0], G[i, 1] = c, s
            v0, v1, v2 = _rot_t(k, c, s, v0, v1, v2)
            v3, v4, v5 = _rot_t(k, c, s, v3, v4, v5)
            a0, a1, a2 = _rot_t(k, c, s, a0, a1, a2)
            a3, a4, a5 = _rot_t(k, c, s, a3, a4, a5)
        elif typ == PRISMATIC:  # (I, a q): v' = v + w x p
            d = q[iq]
            px, py, pz = ax * d, ay * d, az * d
            G[i, 9], G[i, 10], G[i, 11] = px, py, pz
            v0, v1, v2 = _cross_add(v3, v4, v5, px, py, pz, v0, v1, v2)
            a0, a1, a2 = _cross_add(a3, a4, a5, px, py, pz, a0, a1, a2)
        else:
            if typ == REVOLUTE:
                _rodrigues(G, i, ax, ay, az, np.cos(q[iq]), np.sin(q[iq]))
            else:
                _free_flyer(G, i, q, iq)
            v0, v1, v2, v3, v4, v5 = _inv(G, i, 0, 9, v0, v1, v2, v3, v4, v5)
            a0, a1, a2, a3, a4, a5 = _inv(G, i, 0, 9, a0, a1, a2, a3, a4, a5)
        # the joint's motion v_J = S qd and S qdd
        if typ == REVOLUTE:
            j0 = j1 = j2 = b0 = b1 = b2 = 0.0
            j3, j4, j5 = ax * v[iv], ay * v[iv], az * v[iv]
            b3, b4, b5 = ax * a[iv], ay * a[iv], az * a[iv]
        elif typ == PRISMATIC:
            j3 = j4 = j5 = b3 = b4 = b5 = 0.0
            j0, j1, j2 = ax * v[iv], ay * v[iv], az * v[iv]
            b0, b1, b2 = ax * a[iv], ay * a[iv], az * a[iv]
        else:
            j0, j1, j2, j3, j4, j5 = v[iv], v[iv + 1], v[iv + 2], v[iv + 3], v[iv + 4], v[iv + 5]
            b0, b1, b2, b3, b4, b5 = a[iv], a[iv + 1], a[iv + 2], a[iv + 3], a[iv + 4], a[iv + 5]
        vx, vy, vz, wx, wy, wz = v0 + j0, v1 + j1, v2 + j2, v3 + j3, v4 + j4, v5 + j5
        vel[i, 0], vel[i, 1], vel[i, 2], vel[i, 3], vel[i, 4], vel[i, 5] = vx, vy, vz, wx, wy, wz
        # a_i += S qdd + v_i x v_J: (w x v_J + v x w_J, w x w_J)
        a0 += b0 + wy * j2 - wz * j1 + vy * j5 - vz * j4
        a1 += b1 + wz * j0 - wx * j2 + vz * j3 - vx * j5
        a2 += b2 + wx * j1 - wy * j0 + vx * j4 - vy * j3
        a3 += b3 + wy * j5 - wz * j4
        a4 += b4 + wz * j3 - wx * j5
        a5 += b5 + wx * j4 - wy * j3
        acc[i, 0], acc[i, 1], acc[i, 2], acc[i, 3], acc[i, 4], acc[i, 5] = a0, a1, a2, a3, a4, a5
        if flags & MASSLESS:
            frc[i, 0] = frc[i, 1] = frc[i, 2] = frc[i, 3] = frc[i, 4] = frc[i, 5] = 0.0
            continue
        f0, f1, f2, f3, f4, f5 = _inertia_times(reals, i, a0, a1, a2, a3, a4, a5)
        # f += v x* (I v): (w x h, w x l + v x h) with I v = (h, l)
        hx, hy, hz, lx, ly, lz = _inertia_times(reals, i, vx, vy, vz, wx, wy, wz)
        frc[i, 0] = f0 + wy * hz - wz * hy
        frc[i, 1] = f1 + wz * hx - wx * hz
        frc[i, 2] = f2 + wx * hy - wy * hx
        frc[i, 3] = f3 + wy * lz - wz * ly + vy * hz - vz * hy
        frc[i, 4] = f4 + wz * lx - wx * lz + vz * hx - vx * hz
        frc[i, 5] = f5 + wx * ly - wy * lx + vx * hy - vy * hx
    for i in range(nj - 1, 0, -1):
        par, typ, iv, flags, k = ints[i, 0], ints[i, 1], ints[i, 3], ints[i, 4], ints[i, 5]
        f0, f1, f2, f3, f4, f5 = frc[i, 0], frc[i, 1], frc[i, 2], frc[i, 3], frc[i, 4], frc[i, 5]
        if typ == REVOLUTE:
            tau[iv] = reals[i, 0] * f3 + reals[i, 1] * f4 + reals[i, 2] * f5
        elif typ == PRISMATIC:
            tau[iv] = reals[i, 0] * f0 + reals[i, 1] * f1 + reals[i, 2] * f2
        else:
            tau[iv], tau[iv + 1], tau[iv + 2] = f0, f1, f2
            tau[iv + 3], tau[iv + 4], tau[iv + 5] = f3, f4, f5
        if par == 0:
            continue
        # f_parent += liMi f = X_i M_J f
        if typ == REVOLUTE and k >= 0:
            c, s = G[i, 0], G[i, 1]
            f0, f1, f2 = _rot(k, c, s, f0, f1, f2)
            f3, f4, f5 = _rot(k, c, s, f3, f4, f5)
        elif typ == PRISMATIC:  # n' = n + p x f
            f3, f4, f5 = _cross_add(-f0, -f1, -f2, G[i, 9], G[i, 10], G[i, 11], f3, f4, f5)
        else:
            f0, f1, f2, f3, f4, f5 = _act(G, i, 0, 9, f0, f1, f2, f3, f4, f5)
        if not flags & IDENTITY_PLACEMENT:
            f0, f1, f2, f3, f4, f5 = _act(reals, i, ROTATION, TRANSLATION, f0, f1, f2, f3, f4, f5)
        frc[par, 0] += f0
        frc[par, 1] += f1
        frc[par, 2] += f2
        frc[par, 3] += f3
        frc[par, 4] += f4
        frc[par, 5] += f5
    for k in range(tau.size):
        tau[k] += armature[k] * a[k]


@njit(cache=True)
def rnea(ints, reals, gravity, armature, q, v, a):
    """tau (nv,) = M(q) a + C(q, v) v + g(q) (N m or N) at one state (eq. of Pinocchio's
    ``rnea``): ``q`` (nq,), ``v``, ``a`` (nv,)."""
    nj = ints.shape[0]
    tau = np.empty(v.size)
    L, vel, acc, frc = np.empty((nj, 12)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    rnea_into(ints, reals, gravity, armature, q, v, a, L, vel, acc, frc, tau)
    return tau


@njit(cache=True)
def rnea_batch(ints, reals, gravity, armature, q, v, a):
    """tau (T, nv) of the states ``q`` (T, nq), ``v``, ``a`` (T, nv) (N m or N)."""
    nj, T = ints.shape[0], q.shape[0]
    tau = np.empty((T, v.shape[1]))
    L, vel, acc, frc = np.empty((nj, 12)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    for t in range(T):
        rnea_into(ints, reals, gravity, armature, q[t], v[t], a[t], L, vel, acc, frc, tau[t])
    return tau


@njit(cache=True)
def nle(ints, reals, gravity, q, v):
    """h(q, v) = C(q, v) v + g(q) (nv,) (N m or N): the RNEA at zero acceleration."""
    return rnea(ints, reals, gravity, np.zeros(v.size), q, v, np.zeros(v.size))


@njit(cache=True, inline="always")
def _compose(A, j, oa, pa, B, i, ob, pb, out, k):
    """out[k] = A[j] B[i] for transforms stored as rotation (row-major) at columns ``o*`` and
    translation at ``p*``: R = R_A R_B, p = p_A + R_A p_B (out has the layout of G)."""
    for r in range(3):
        x0, x1, x2 = A[j, oa + 3 * r], A[j, oa + 3 * r + 1], A[j, oa + 3 * r + 2]
        out[k, 3 * r] = x0 * B[i, ob] + x1 * B[i, ob + 3] + x2 * B[i, ob + 6]
        out[k, 3 * r + 1] = x0 * B[i, ob + 1] + x1 * B[i, ob + 4] + x2 * B[i, ob + 7]
        out[k, 3 * r + 2] = x0 * B[i, ob + 2] + x1 * B[i, ob + 5] + x2 * B[i, ob + 8]
        out[k, 9 + r] = A[j, pa + r] + x0 * B[i, pb] + x1 * B[i, pb + 1] + x2 * B[i, pb + 2]


@njit(cache=True)
def world_into(ints, reals, q, G, W):
    """oMi of every joint into W (nj, 12) (rotation row-major, translation; the universe at
    0) at ``q``; G (nj + 1, 12) is scratch."""
    nj = ints.shape[0]
    W[0] = 0.0
    W[0, 0] = W[0, 4] = W[0, 8] = 1.0
    for i in range(1, nj):
        par, typ, iq, flags = ints[i, 0], ints[i, 1], ints[i, 2], ints[i, 4]
        ax, ay, az = reals[i, 0], reals[i, 1], reals[i, 2]
        if typ == REVOLUTE:
            _rodrigues(G, i, ax, ay, az, np.cos(q[iq]), np.sin(q[iq]))
        elif typ == PRISMATIC:
            d = q[iq]
            G[i] = 0.0
            G[i, 0] = G[i, 4] = G[i, 8] = 1.0
            G[i, 9], G[i, 10], G[i, 11] = ax * d, ay * d, az * d
        else:
            _free_flyer(G, i, q, iq)
        if flags & IDENTITY_PLACEMENT:
            _compose(W, par, 0, 9, G, i, 0, 9, W, i)
        else:  # X_i M_J into the last row of G
            _compose(reals, i, ROTATION, TRANSLATION, G, i, 0, 9, G, nj)
            _compose(W, par, 0, 9, G, nj, 0, 9, W, i)


@njit(cache=True)
def _world(ints, reals, q):
    """oMi (nj, 12) of every joint (:func:`world_into`)."""
    nj = ints.shape[0]
    W = np.empty((nj, 12))
    world_into(ints, reals, q, np.empty((nj + 1, 12)), W)
    return W


@njit(cache=True)
def frame_placements_batch(ints, reals, q, frame_joint, frame_placement):
    """(R (T, nf, 3, 3), o (T, nf, 3) (m)): the frames on joints ``frame_joint`` (nf,) at
    ``frame_placement`` (nf, 12) in them (:meth:`Tree.frames`) in the world, at the
    configurations ``q`` (T, nq)."""
    nj, T, nf = ints.shape[0], q.shape[0], frame_joint.size
    G, W, F = np.empty((nj + 1, 12)), np.empty((nj, 12)), np.empty((nf, 12))
    R, o = np.empty((T, nf, 3, 3)), np.empty((T, nf, 3))
    for t in range(T):
        world_into(ints, reals, q[t], G, W)
        for f in range(nf):
            _compose(W, frame_joint[f], 0, 9, frame_placement, f, 0, 9, F, f)
            for r in range(3):
                R[t, f, r, 0], R[t, f, r, 1] = F[f, 3 * r], F[f, 3 * r + 1]
                R[t, f, r, 2], o[t, f, r] = F[f, 3 * r + 2], F[f, 9 + r]
    return R, o


@njit(cache=True)
def subtract_wrenches_into(ints, reals, W, body_joint, wrench, tau):
    """tau -= sum_b J_b^T w_b (N m or N): the generalized forces of the wrenches ``wrench``
    (nb, 6) (force, then moment about the world origin, world axes) on the bodies of joints
    ``body_joint`` (nb,), at the joint placements W (:func:`world_into`). For a joint j that
    moves body b, the column of J_b is S_j about the world origin, (v_j, w_j), and its share
    is v_j . F + w_j . M."""
    for b in range(body_joint.size):
        j = body_joint[b]
        F0, F1, F2 = wrench[b, 0], wrench[b, 1], wrench[b, 2]
        M0, M1, M2 = wrench[b, 3], wrench[b, 4], wrench[b, 5]
        while j > 0:
            typ, iv = ints[j, 1], ints[j, 3]
            ax, ay, az = reals[j, 0], reals[j, 1], reals[j, 2]
            if typ == REVOLUTE:
                s0, s1, s2, s3, s4, s5 = _motion_world(W, j, 0.0, 0.0, 0.0, ax, ay, az)
                tau[iv] -= s0 * F0 + s1 * F1 + s2 * F2 + s3 * M0 + s4 * M1 + s5 * M2
            elif typ == PRISMATIC:
                s0, s1, s2, s3, s4, s5 = _motion_world(W, j, ax, ay, az, 0.0, 0.0, 0.0)
                tau[iv] -= s0 * F0 + s1 * F1 + s2 * F2 + s3 * M0 + s4 * M1 + s5 * M2
            else:
                for k in range(6):
                    e = np.zeros(6)
                    e[k] = 1.0
                    s0, s1, s2, s3, s4, s5 = _motion_world(W, j, e[0], e[1], e[2], e[3], e[4], e[5])
                    tau[iv + k] -= s0 * F0 + s1 * F1 + s2 * F2 + s3 * M0 + s4 * M1 + s5 * M2
            j = ints[j, 0]


@njit(cache=True, inline="always")
def _motion_world(W, i, s0, s1, s2, s3, s4, s5):
    """A motion s of joint i's frame in world axes about the world origin: (R s_v + o x w, w)."""
    w0 = W[i, 0] * s3 + W[i, 1] * s4 + W[i, 2] * s5
    w1 = W[i, 3] * s3 + W[i, 4] * s4 + W[i, 5] * s5
    w2 = W[i, 6] * s3 + W[i, 7] * s4 + W[i, 8] * s5
    v0 = W[i, 0] * s0 + W[i, 1] * s1 + W[i, 2] * s2
    v1 = W[i, 3] * s0 + W[i, 4] * s1 + W[i, 5] * s2
    v2 = W[i, 6] * s0 + W[i, 7] * s1 + W[i, 8] * s2
    v0, v1, v2 = _cross_add(-w0, -w1, -w2, W[i, 9], W[i, 10], W[i, 11], v0, v1, v2)
    return v0, v1, v2, w0, w1, w2


@njit(cache=True)
def _columns(ints, reals, W):
    """S (nv, 6) in world axes about the world origin: the columns of every joint, each
    (linear, angular)."""
    nj = ints.shape[0]
    S = np.zeros((_nv(ints), 6))
    for i in range(1, nj):
        typ, iv = ints[i, 1], ints[i, 3]
        ax, ay, az = reals[i, 0], reals[i, 1], reals[i, 2]
        if typ == REVOLUTE:
            S[iv] = _motion_world(W, i, 0.0, 0.0, 0.0, ax, ay, az)
        elif typ == PRISMATIC:
            S[iv] = _motion_world(W, i, ax, ay, az, 0.0, 0.0, 0.0)
        else:
            for k in range(6):
                e = np.zeros(6)
                e[k] = 1.0
                S[iv + k] = _motion_world(W, i, e[0], e[1], e[2], e[3], e[4], e[5])
    return S


@njit(cache=True)
def _nv(ints):
    """The number of velocity coordinates of the tree."""
    nv = 0
    for i in range(1, ints.shape[0]):
        nv = max(nv, ints[i, 3] + (6 if ints[i, 1] == FREE_FLYER else 1))
    return nv


@njit(cache=True)
def placements_jacobians(ints, reals, q, frame_joint, frame_placement):
    """(R (nf, 3, 3), o (nf, 3), J (nf, 6, nv)) of the frames on joints ``frame_joint`` (nf,)
    at ``frame_placement`` (nf, 12) in them (:meth:`Tree.frames`): world rotation, origin (m)
    and the LOCAL_WORLD_ALIGNED Jacobian, linear rows first (m/rad, 1) as Pinocchio's
    ``getFrameJacobian``."""
    nf = frame_joint.size
    W = _world(ints, reals, q)
    S = _columns(ints, reals, W)
    F = np.empty((nf, 12))
    R, o, J = np.empty((nf, 3, 3)), np.empty((nf, 3)), np.zeros((nf, 6, S.shape[0]))
    for f in range(nf):
        j = frame_joint[f]
        _compose(W, j, 0, 9, frame_placement, f, 0, 9, F, f)
        for r in range(3):
            R[f, r, 0], R[f, r, 1], R[f, r, 2] = F[f, 3 * r], F[f, 3 * r + 1], F[f, 3 * r + 2]
            o[f, r] = F[f, 9 + r]
        ox, oy, oz = F[f, 9], F[f, 10], F[f, 11]
        while j > 0:
            n = 6 if ints[j, 1] == FREE_FLYER else 1
            for c in range(ints[j, 3], ints[j, 3] + n):
                # the velocity of the point o_f: v + w x o_f
                J[f, 0, c], J[f, 1, c], J[f, 2, c] = _cross_add(
                    S[c, 3], S[c, 4], S[c, 5], ox, oy, oz, S[c, 0], S[c, 1], S[c, 2]
                )
                J[f, 3, c], J[f, 4, c], J[f, 5, c] = S[c, 3], S[c, 4], S[c, 5]
            j = ints[j, 0]
    return R, o, J


@njit(cache=True)
def crba(ints, reals, armature, q):
    """The joint-space mass matrix M(q) (nv, nv), symmetric (kg, kg m, kg m^2)."""
    nj, nv = ints.shape[0], armature.size
    W = _world(ints, reals, q)
    S = _columns(ints, reals, W)
    # the bodies' spatial inertias in world axes about the world origin, then the composites
    # (subtrees): [[m I, -m [c]x], [m [c]x, R I_c R^T - m [c]x [c]x]], c the world centre of mass
    Ic = np.zeros((nj, 6, 6))
    for i in range(1, nj):
        if ints[i, 4] & MASSLESS:
            continue
        m = reals[i, MASS]
        lx, ly, lz = reals[i, LEVER], reals[i, LEVER + 1], reals[i, LEVER + 2]
        cx = W[i, 9] + W[i, 0] * lx + W[i, 1] * ly + W[i, 2] * lz
        cy = W[i, 10] + W[i, 3] * lx + W[i, 4] * ly + W[i, 5] * lz
        cz = W[i, 11] + W[i, 6] * lx + W[i, 7] * ly + W[i, 8] * lz
        C = ((0.0, -cz, cy), (cz, 0.0, -cx), (-cy, cx, 0.0))
        for r in range(3):
            Ic[i, r, r] = m
            for b in range(3):
                Ic[i, r, 3 + b] = -m * C[r][b]
                Ic[i, 3 + r, b] = m * C[r][b]
                acc = 0.0
                for k in range(3):
                    for n in range(3):
                        acc += W[i, 3 * r + k] * reals[i, INERTIA + 3 * k + n] * W[i, 3 * b + n]
                    acc -= m * C[r][k] * C[k][b]
                Ic[i, 3 + r, 3 + b] = acc
    for i in range(nj - 1, 1, -1):
        if ints[i, 0] > 0:
            Ic[ints[i, 0]] += Ic[i]
    # M[cj, ci] = S_cj . (I^c_i S_ci) for the columns cj of the joints from i to the root
    M = np.zeros((nv, nv))
    F = np.empty(6)
    for i in range(1, nj):
        n = 6 if ints[i, 1] == FREE_FLYER else 1
        for ci in range(ints[i, 3], ints[i, 3] + n):
            for r in range(6):
                acc = 0.0
                for b in range(6):
                    acc += Ic[i, r, b] * S[ci, b]
                F[r] = acc
            j = i
            while j > 0:
                nj_ = 6 if ints[j, 1] == FREE_FLYER else 1
                for cj in range(ints[j, 3], min(ints[j, 3] + nj_, ci + 1)):
                    acc = 0.0
                    for r in range(6):
                        acc += S[cj, r] * F[r]
                    M[cj, ci] = M[ci, cj] = acc
                j = ints[j, 0]
    for k in range(nv):
        M[k, k] += armature[k]
    return M
