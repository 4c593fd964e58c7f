"""Wrapping of one straight path segment over an ellipsoid, as OpenSim 4.6's ``WrapEllipsoid``.

:func:`ellipsoid` works in the ellipsoid's own frame (centred on the origin, semi-axes
``dimensions`` along x, y, z) and returns ``(code, r1, r2, length)`` like the cylinder and the
sphere of :mod:`biomech.muscles.path_wrap`. OpenSim's algorithm, step by step (all lengths
scaled by ``factor = 3 / (a + b + c)`` so that the numbers are near 1):

1. An end point inside the ellipsoid (x^T A^-2 x - 1 < -``INSIDE``) is ``INSIDE_RADIUS``; ends
   seen from the centre in nearly the same direction (1 - cos < ``COLLINEAR``), or a straight
   segment that does not cross the surface twice between its ends, are ``NO_WRAP``. A segment
   that crosses the surface always wraps (``MANDATORY_WRAP``).
2. The wrapping plane through p1, p2 and a point c1 on the surface, found by the path wrap's
   ``method``: ``midpoint`` (c1 nearest the middle of the chord through the ellipsoid),
   ``axial`` (Frans' technique: the chord's point on the coordinate plane normal to the axis
   most parallel to the segment, and its nearest surface point in that plane's ellipse) or
   ``hybrid`` (OpenSim's default: Frans' point when the segment is within acos 0.9 of an axis,
   the "fan" — the mean direction from ``FAN_SAMPLES`` chord points to their nearest surface
   points — when it is farther than acos ``MU_BLEND_MIN``, blended in between and near the
   chord's ends). A quadrant mirrors c1 to the active side.
3. The tangent points r1, r2: from c1, the point of the plane on the surface whose tangent
   plane contains p1 (p2), by OpenSim's Levenberg-Marquardt iteration on the four residuals
   (plane, surface, tangent plane through the point, tangent plane through p1), stopped when
   their sum of squares is below ``TANGENT_TOLERANCE`` (the tangent points are tangent to that
   accuracy, not exactly).
4. The path on the surface: the plane curve from r1 to r2 sampled in ``SURFACE_SEGMENT`` steps
   of angle about a point of the plane on the axis most normal to it (at most
   ``MAX_SEGMENTS``), the length the sum of the chords; with a quadrant, a path that leaves a
   tangent point backwards is taken round the far side.

The nearest point on the surface is Eberly's Newton iteration (Graphics Gems IV) as OpenSim
codes it (``findClosestPoint``, ``closestPointToEllipse``). OpenSim starts each evaluation from
the previous one's result (``PathWrap::getPreviousWrap``) but overwrites every part of it
before use, except where the nearest-point iteration fails to converge in
``CLOSEST_ITERATIONS`` steps; there the stale point would be kept, and this module raises
:class:`EllipsoidError` instead (it has not occurred on the models and segments tested), so the
result is a function of the end points only. A surface path whose centre point a0 lies outside
the ellipsoid (some segments with a quadrant), where OpenSim's length is NaN, is an
:class:`EllipsoidError` too.

The algorithm is compiled (numba): :func:`ellipsoid_kernel` takes and returns float64 arrays,
so that a compiled caller can run it, and returns the codes ``NOT_CONVERGED`` and
``LEAVES_SURFACE`` where :func:`ellipsoid`, its wrapper, raises the error
(:func:`ellipsoid_error`), and ``NO_PLANE`` and ``SINGULAR`` for the symmetric configurations
that OpenSim cannot compute either (c1 on the segment's line: no wrapping plane; a singular
tangent-point system). The fan's chord points take their Newton steps side by side, in
loops the compiler vectorises, each point its own steps (to the last bit one nearest-point
solve at a time); the tangent-point iteration's 4 x 4 systems are solved in place by Gaussian
elimination with partial pivoting (:func:`_solve`, no allocation; OpenSim multiplies by the
inverse, the same step to rounding).
"""

from __future__ import annotations

from math import acos, cos, inf, pi, sin, sqrt

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from biomech.errors import BiomechError
from biomech.muscles.path_wrap import (
    INSIDE_RADIUS,
    MANDATORY_WRAP,
    NO_WRAP,
    ROUNDOFF,
    Wrap,
    _add,
    _array,
    _cross,
    _div,
    _dot,
    _sub,
)

#: the path wrap methods OpenSim accepts (its default is hybrid); the kernel takes the index
METHODS = ("hybrid", "midpoint", "axial")
HYBRID, MIDPOINT, AXIAL = 0, 1, 2  # their indices
#: :func:`ellipsoid_kernel`'s code when a nearest-point iteration did not converge (r1: the
#: point, in the scaled units of the module doc)
NOT_CONVERGED = -1
#: :func:`ellipsoid_kernel`'s code when the surface path leaves the surface (r1, r2: the
#: tangent points, m)
LEAVES_SURFACE = -2
#: :func:`ellipsoid_kernel`'s codes of a symmetric configuration that OpenSim cannot compute
#: either (r1, r2: the segment's ends, m): the surface point c1 on the segment's line, so no
#: wrapping plane (OpenSim's length is NaN, or its ``lapackInverse`` throws "Matrix is
#: singular"); a singular system of the tangent-point iteration (``lapackInverse`` throws)
NO_PLANE, SINGULAR = -3, -4
#: OpenSim: an end point this far inside the surface (in x^T A^-2 x - 1) is inside
INSIDE = 1e-4
#: OpenSim: ends whose directions from the centre differ by less than this in 1 - cos do not wrap
COLLINEAR = 1e-4
#: OpenSim: below this |cos| of the segment to its most parallel axis the plane is the fan's
MU_BLEND_MIN = 0.7073
#: OpenSim: above this |cos| the plane is Frans' (in between: blended)
MU_BLEND_MAX = 0.9
#: OpenSim: the chord points sampled for the fan
FAN_SAMPLES = 300
#: OpenSim: Frans' point this close (fraction of the chord) to a chord end fades into the fan
SV_BOUNDARY_BLEND = 0.3
#: OpenSim: the tangent-point iteration stops below this sum of squared residuals (scaled)
TANGENT_TOLERANCE = 1e-8
#: OpenSim: the most outer / inner steps of the tangent-point iteration
TANGENT_ITERATIONS, TANGENT_STEPS = 50, 1000
#: OpenSim: at an end this close to the surface (x^T A^-2 x - 1) the end is the tangent point
ON_SURFACE = 1e-4
#: OpenSim: the length of one sampled step of the path on the surface (m)
SURFACE_SEGMENT = 0.001
#: OpenSim: the most sampled steps of the path on the surface
MAX_SEGMENTS = 499
#: OpenSim: the nearest-point Newton iteration: most steps, and |f| below which it stops
CLOSEST_ITERATIONS, CLOSEST_TOLERANCE = 64, 1e-9
#: SimTK's machine epsilon: shorter vectors normalise to zero (OpenSim's NormalizeOrZero)
EPS = float(np.finfo(float).eps)

_T3 = tuple[float, float, float]  # a 3-vector inside the kernels


class EllipsoidError(BiomechError):
    """OpenSim's nearest-point iteration did not converge (OpenSim would reuse a stale point),
    or the path on the surface leaves it (OpenSim's length is NaN)."""


@njit(cache=True)
def _with(v: _T3, i: int, x: float) -> _T3:
    """v with its component i replaced by x."""
    return (x if i == 0 else v[0], x if i == 1 else v[1], x if i == 2 else v[2])


@njit(cache=True)
def _normalize(v: _T3) -> _T3:
    """OpenSim's ``NormalizeOrZero``: v times 1 / |v|, or zero below machine epsilon."""
    x, y, z = v[0], v[1], v[2]
    mag = sqrt(x * x + y * y + z * z)
    if mag >= EPS:
        k = 1.0 / mag
        return (x * k, y * k, z * k)
    return (0.0, 0.0, 0.0)


@njit(cache=True)
def _clip(x: float) -> float:
    """min(1, max(-1, x)) as Python's min and max take it (the first argument unless the
    second compares beyond it)."""
    lo = x if x > -1.0 else -1.0
    return lo if lo < 1.0 else 1.0


@njit(cache=True)
def _near_zero(x: float) -> bool:
    return abs(0.0 - x) <= ROUNDOFF


@njit(cache=True)
def _closest_on_ellipse(a: float, b: float, u: float, v: float) -> tuple[float, float]:
    """The point of the ellipse (x/a)^2 + (y/b)^2 = 1 nearest (u, v) (OpenSim's
    ``closestPointToEllipse``, points on an axis handled apart)."""
    a2, b2 = a * a, b * b
    a2u2, b2v2 = a2 * (u * u), b2 * (v * v)
    near_x, near_y = _near_zero(u), _near_zero(v)
    if near_x and near_y:
        if a < b:
            return (-a if u < 0.0 else a), v
        return u, (-b if v < 0.0 else b)
    if near_x:
        if a >= b or abs(v) >= b - a2 / b:
            return u, (b if v >= 0 else -b)
        y = b2 * v / (b2 - a2)
        ydb = y / b
        return a * sqrt(abs(1 - ydb * ydb)), y
    if near_y:
        if b >= a or abs(u) >= a - b2 / a:
            return (a if u >= 0 else -a), v
        x = a2 * u / (a2 - b2)
        xda = x / a
        return x, b * sqrt(abs(1 - xda * xda))
    t = 0.0 if (u / a) * (u / a) + (v / b) * (v / b) < 1.0 else max(a, b) * sqrt(u * u + v * v)
    P = Q = 0.0
    for _ in range(CLOSEST_ITERATIONS):
        P, Q = t + a2, t + b2
        P2, Q2 = P * P, Q * Q
        f = P2 * Q2 - a2u2 * Q2 - b2v2 * P2
        if abs(f) < CLOSEST_TOLERANCE:
            break
        fp = 2.0 * (P * Q * (P + Q) - a2u2 * Q - b2v2 * P)
        t -= f / fp
    return a2 * u / P, b2 * v / Q


@njit(cache=True)
def _nearest(a: _T3, dims: _T3, p: _T3, axis: int) -> tuple[bool, _T3]:
    """(converged, the point of the ellipsoid of semi-axes ``a`` nearest p, or p itself when
    not converged) (OpenSim's ``findClosestPoint``): on the coordinate plane ``axis`` (-1: the
    one p lies on, the narrowest of them by the unscaled ``dims``) the nearest point of that
    ellipse, else Newton's iteration on the Lagrange multiplier t, at most
    ``CLOSEST_ITERATIONS`` steps."""
    u, v, w = p[0], p[1], p[2]
    if axis < 0:
        least = inf
        for i in range(3):
            if _near_zero(p[i]):
                radii = 0.0
                for j in range(3):
                    if j != i:
                        radii += dims[j]
                if least > radii:
                    axis, least = i, radii
    if axis == 0:
        y, z = _closest_on_ellipse(a[1], a[2], v, w)
        return True, (u, y, z)
    if axis == 1:
        z, x = _closest_on_ellipse(a[2], a[0], w, u)
        return True, (x, v, z)
    if axis == 2:
        x, y = _closest_on_ellipse(a[0], a[1], u, v)
        return True, (x, y, w)
    a_, b_, c_ = a[0], a[1], a[2]
    a2, b2, c2 = a_ * a_, b_ * b_, c_ * c_
    a2u2, b2v2, c2w2 = a2 * (u * u), b2 * (v * v), c2 * (w * w)
    if (u / a_) * (u / a_) + (v / b_) * (v / b_) + (w / c_) * (w / c_) < 1.0:
        t = 0.0
    else:
        t = max(a_, max(b_, c_)) * sqrt(u * u + v * v + w * w)
    for _ in range(CLOSEST_ITERATIONS):
        P, Q, R = t + a2, t + b2, t + c2
        P2, Q2, R2 = P * P, Q * Q, R * R
        f = P2 * Q2 * R2 - a2u2 * Q2 * R2 - b2v2 * P2 * R2 - c2w2 * P2 * Q2
        if abs(f) < CLOSEST_TOLERANCE:
            return True, (a2 * u / P, b2 * v / Q, c2 * w / R)
        PQ, PR, QR, PQR = P * Q, P * R, Q * R, P * Q * R
        fp = 2.0 * (
            PQR * (QR + PR + PQ) - a2u2 * QR * (Q + R) - b2v2 * PR * (P + R) - c2w2 * PQ * (P + Q)
        )
        t -= f / fp
    return False, p


@njit(cache=True, error_model="numpy")
def _fan_sum(r1: _T3, r1r2: _T3, a: _T3, dims: _T3) -> tuple[bool, _T3]:
    """(converged, the sum of the unit vectors from the chord points r1 + (i / ``FAN_SAMPLES``)
    r1r2, i = 1 .. ``FAN_SAMPLES`` - 2, to their nearest surface points, summed in order; or
    the first chord point whose nearest point did not converge). The same arithmetic as one
    :func:`_nearest` per point, its Newton steps run for all points at once (a point keeps its
    t from the step where its own |f| fell below the tolerance): loops the compiler vectorises
    (numpy's error model: the steps of points that have converged, discarded, may divide by
    zero)."""
    n = FAN_SAMPLES - 2
    us, vs, ws = np.empty(n), np.empty(n), np.empty(n)
    a2u2, b2v2, c2w2 = np.empty(n), np.empty(n), np.empty(n)
    t = np.empty(n)
    going = np.empty(n, dtype=np.bool_)
    a_, b_, c_ = a[0], a[1], a[2]
    a2, b2, c2 = a_ * a_, b_ * b_, c_ * c_
    top = max(a_, max(b_, c_))
    for k in range(n):
        tt = (k + 1) / FAN_SAMPLES
        u, v, w = r1[0] + tt * r1r2[0], r1[1] + tt * r1r2[1], r1[2] + tt * r1r2[2]
        us[k], vs[k], ws[k] = u, v, w
        a2u2[k], b2v2[k], c2w2[k] = a2 * (u * u), b2 * (v * v), c2 * (w * w)
        # the points on a coordinate plane are solved on its ellipse below
        going[k] = not (_near_zero(u) or _near_zero(v) or _near_zero(w))
        if (u / a_) * (u / a_) + (v / b_) * (v / b_) + (w / c_) * (w / c_) < 1.0:
            t[k] = 0.0
        else:
            t[k] = top * sqrt(u * u + v * v + w * w)
    for _ in range(CLOSEST_ITERATIONS):
        left = 0
        for k in range(n):
            tk = t[k]
            P, Q, R = tk + a2, tk + b2, tk + c2
            P2, Q2, R2 = P * P, Q * Q, R * R
            f = P2 * Q2 * R2 - a2u2[k] * Q2 * R2 - b2v2[k] * P2 * R2 - c2w2[k] * P2 * Q2
            PQ, PR, QR, PQR = P * Q, P * R, Q * R, P * Q * R
            fp = 2.0 * (
                PQR * (QR + PR + PQ)
                - a2u2[k] * QR * (Q + R)
                - b2v2[k] * PR * (P + R)
                - c2w2[k] * PQ * (P + Q)
            )
            step = going[k] and not (abs(f) < CLOSEST_TOLERANCE)
            t[k] = tk - f / fp if step else tk
            going[k] = step
            left += step
        if left == 0:
            break
    sx = sy = sz = 0.0
    for k in range(n):
        sv = (us[k], vs[k], ws[k])
        if going[k]:
            return False, sv
        if _near_zero(sv[0]) or _near_zero(sv[1]) or _near_zero(sv[2]):
            c = _nearest(a, dims, sv, -1)[1]  # (on an ellipse: no iteration to fail)
        else:
            P, Q, R = t[k] + a2, t[k] + b2, t[k] + c2
            c = (a2 * sv[0] / P, b2 * sv[1] / Q, c2 * sv[2] / R)
        blade = _normalize(_sub(c, sv))
        sx, sy, sz = sx + blade[0], sy + blade[1], sz + blade[2]
    return True, (sx, sy, sz)


@njit(cache=True, inline="always")
def _solve(m: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
    """b = m^-1 b in place, m (n x n) destroyed: Gaussian elimination with partial pivoting
    (LAPACK's ``gesv``: the first row of the largest |entry| in the column is the pivot; an
    exactly zero pivot is a singular matrix: False, b undefined). No test that m is
    finite: where the damping of the tangent-point iteration overflows, m's diagonal is
    infinite, the step comes out zero and the iteration goes on, as with numpy's and
    OpenSim's solvers."""
    n = m.shape[0]
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(m[i, k]) > abs(m[p, k]):
                p = i
        if m[p, k] == 0.0:
            return False
        if p != k:
            for j in range(k, n):
                m[k, j], m[p, j] = m[p, j], m[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, n):
            f = m[i, k] / m[k, k]
            for j in range(k + 1, n):
                m[i, j] -= f * m[k, j]
            b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        x = b[k]
        for j in range(k + 1, n):
            x -= m[k, j] * b[j]
        b[k] = x / m[k, k]
    return True


@njit(cache=True)
def _residuals(
    x: float, y: float, z: float, d1: float, a: _T3, p: _T3, vs: _T3, vs4: float
) -> tuple[float, float, float, float, float]:
    """The tangent point's residuals (in the plane vs . x + vs4 = 0, on the surface, the
    tangent plane n . x + d1 = 0 through r and through p, n = 2 A^-2 r) and their sum of
    squares."""
    ax, ay, az = a[0], a[1], a[2]
    nx, ny, nz = 2.0 * x / (ax * ax), 2.0 * y / (ay * ay), 2.0 * z / (az * az)
    u, v, w = x / ax, y / ay, z / az
    e0 = vs[0] * x + vs[1] * y + vs[2] * z + vs4
    e1 = -1.0 + u * u + v * v + w * w
    e2 = nx * x + ny * y + nz * z + d1
    e3 = nx * p[0] + ny * p[1] + nz * p[2] + d1
    return e0, e1, e2, e3, e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3


@njit(cache=True)
def _tangent_point(pe: float, r0: _T3, p: _T3, a: _T3, vs: _T3, vs4: float) -> tuple[bool, _T3]:
    """(solvable, the tangent point from p in the plane vs . x + vs4 = 0) from the start r0
    (OpenSim's ``calcTangentPoint``: a Levenberg-Marquardt iteration in (r, d1) with its step
    damping near the line from p to the centre; not solvable: one of its systems is
    singular); ``pe`` = p^T A^-2 p - 1."""
    if abs(pe) < ON_SURFACE:
        return True, p
    aa = (a[0] * a[0], a[1] * a[1], a[2] * a[2])
    x, y, z = r0[0], r0[1], r0[2]
    d1 = -(2.0 * x / aa[0] * x + 2.0 * y / aa[1] * y + 2.0 * z / aa[2] * z)
    e0, e1, e2, e3, ssq = _residuals(x, y, z, d1, a, p, vs, vs4)
    ssqo = ssq
    alpha = 0.01
    p1m = _normalize(p)
    nit = 0
    J = np.zeros((4, 4))  # OpenSim's dedth: d residual j / d unknown i, the unknowns r and d1
    J[3, 2] = J[3, 3] = 1.0
    for i in range(3):
        J[i, 0] = vs[i]
        J[i, 3] = 2.0 * p[i] / aa[i]
    JJ, lu = np.empty((4, 4)), np.empty((4, 4))
    v = np.empty(4)
    diag = np.empty(4)
    vt = np.empty(4)
    while ssq > TANGENT_TOLERANCE and nit < TANGENT_ITERATIONS:
        nit += 1
        r = (x, y, z)
        for i in range(3):
            J[i, 1] = 2.0 * r[i] / aa[i]
            J[i, 2] = 2.0 * (2.0 * r[i]) / aa[i]
        pcos = _dot(_normalize((p[0] - x, p[1] - y, p[2] - z)), p1m)
        dd = 1.0 - pcos**100.0 if pcos > 0.1 else 1.0  # (pow as Python's float ** int)
        for i in range(4):
            v[i] = 0.0 - J[i, 0] * e0 - J[i, 1] * e1 - J[i, 2] * e2 - J[i, 3] * e3
            for j in range(4):
                JJ[i, j] = (
                    J[i, 0] * J[j, 0] + J[i, 1] * J[j, 1] + J[i, 2] * J[j, 2] + J[i, 3] * J[j, 3]
                )
            diag[i] = JJ[i, i]
        vt[:] = 0.0
        steps = 0
        while ssq >= ssqo and steps < TANGENT_STEPS:
            for i in range(4):  # vt = dd (JJ + alpha diag JJ)^-1 v / 16
                for j in range(4):
                    lu[i, j] = JJ[i, j]
                lu[i, i] = diag[i] * (1.0 + alpha)
                vt[i] = v[i]
            if not _solve(lu, vt):
                return False, (x, y, z)
            for i in range(4):
                vt[i] = dd * vt[i] / 16.0
            x, y, z, d1 = x + vt[0], y + vt[1], z + vt[2], d1 + vt[3]
            ssqo = ssq
            e0, e1, e2, e3, ssq = _residuals(x, y, z, d1, a, p, vs, vs4)
            alpha *= 4.0
            steps += 1
        alpha /= 8.0
        fakt = 0.5
        steps = 0
        while ssq <= ssqo and steps < TANGENT_STEPS:
            fakt *= 2.0
            x, y, z, d1 = x + vt[0] * fakt, y + vt[1] * fakt, z + vt[2] * fakt, d1 + vt[3] * fakt
            ssqo = ssq
            e0, e1, e2, e3, ssq = _residuals(x, y, z, d1, a, p, vs, vs4)
            steps += 1
        x, y, z, d1 = x - vt[0] * fakt, y - vt[1] * fakt, z - vt[2] * fakt, d1 - vt[3] * fakt
        e0, e1, e2, e3, ssq = _residuals(x, y, z, d1, a, p, vs, vs4)
        ssqo = ssq
    return True, (x, y, z)


@njit(cache=True)
def _surface_path(
    r1: _T3, r2: _T3, a: _T3, vs: _T3, vs4: float, far_side: bool, factor: float
) -> tuple[bool, int, _T3, _T3, float]:
    """(on the surface, the number of points, the second and the last but one point, length)
    of the path on the surface from r1 to r2 in the plane vs . x + vs4 = 0 (OpenSim's
    ``CalcDistanceOnEllipsoid``): equal steps of angle about the plane's point a0 on the axis
    most normal to it, each ray cut with the surface; the long way round with ``far_side``.
    Scaled units; ``factor`` converts the step ``SURFACE_SEGMENT``. A ray that misses the
    surface (a0 outside it, where OpenSim's length is NaN): (False, ...)."""
    dr = _sub(r1, r2)
    chord = sqrt(_dot(dr, dr)) / factor
    if chord < SURFACE_SEGMENT:
        return True, 2, r2, r1, chord * factor
    segments = min(int(chord / SURFACE_SEGMENT), MAX_SEGMENTS)
    imax = 0
    for i in (1, 2):
        if abs(vs[i]) > abs(vs[imax]):
            imax = i
    mu = -vs4 / vs[imax]  # the centre is the origin
    a0 = _with((0.0, 0.0, 0.0), imax, mu)
    ar1, ar2 = _normalize(_sub(r1, a0)), _normalize(_sub(r2, a0))
    phi0 = acos(_clip(_dot(ar1, ar2)))
    dphi = -(2 * pi - phi0) / segments if far_side else phi0 / segments
    vsz = _normalize(_cross(ar1, ar2))
    vsy = _cross(vsz, ar1)
    f2 = (a0[0] / a[0], a0[1] / a[1], a0[2] / a[2])
    cc = _dot(f2, f2) - 1.0
    second, last = r2, r1
    length = 0.0
    for i in range(segments - 1):
        phi = (i + 1) * dphi
        c, s = cos(phi), sin(phi)
        ray = (ar1[0] * c + vsy[0] * s, ar1[1] * c + vsy[1] * s, ar1[2] * c + vsy[2] * s)
        f1 = (ray[0] / a[0], ray[1] / a[1], ray[2] / a[2])
        aa, bb = _dot(f1, f1), 2.0 * _dot(f1, f2)
        disc = bb * bb - 4.0 * aa * cc
        if disc < 0.0:
            return False, 0, r2, r1, 0.0
        mu3 = (-bb + sqrt(disc)) / (2.0 * aa)
        point = (a0[0] + mu3 * ray[0], a0[1] + mu3 * ray[1], a0[2] + mu3 * ray[2])
        if i == 0:
            second = point
        d = _sub(point, last)
        length += sqrt(_dot(d, d))
        last = point
    d = _sub(r2, last)
    length += sqrt(_dot(d, d))
    return True, segments + 1, second, last, length


@njit(cache=True)
def _wrapping_plane_point(
    r1: _T3, r2: _T3, p1p2: _T3, a: _T3, dims: _T3, method: int
) -> tuple[bool, _T3, float, float]:
    """(converged, c1, t, fan weight): the surface point that, with p1 and p2, spans the
    wrapping plane (step 2 of the module doc), Frans' chord parameter t and the fan's weight
    in c1 (-inf: not set); not converged: c1 is the point whose nearest point did not
    converge."""
    r1r2 = _sub(r2, r1)
    n = _normalize(p1p2)
    mu = (abs(n[0]), abs(n[1]), abs(n[2]))
    best = 0
    for i in (1, 2):
        if mu[i] > mu[best]:
            best = i
    # Frans' technique: the chord's point on the coordinate plane normal to axis `best`
    t = -r1[best] / r1r2[best]
    sv_frans = (r1[0] + t * r1r2[0], r1[1] + t * r1r2[1], r1[2] + t * r1r2[2])
    fan_weight = -inf
    if method == MIDPOINT:
        half = _sub(r2, r1)
        ok, c1 = _nearest(a, dims, _add(r1, (half[0] * 0.5, half[1] * 0.5, half[2] * 0.5)), -1)
        return ok, c1, t, fan_weight
    m = mu[best]
    if method == HYBRID and m > MU_BLEND_MIN:
        s = 1.0
        if t < 0.0 or t > 1.0:
            s = 0.0
        elif t < SV_BOUNDARY_BLEND:
            s = t / SV_BOUNDARY_BLEND
        elif t > 1.0 - SV_BOUNDARY_BLEND:
            s = (1.0 - t) / SV_BOUNDARY_BLEND
        if s < 1.0:
            m = MU_BLEND_MIN + s * (m - MU_BLEND_MIN)
    c1 = (0.0, 0.0, 0.0)
    if method == AXIAL or m > MU_BLEND_MIN:
        ok, c1 = _nearest(a, dims, sv_frans, best)
        if not ok:
            return False, c1, t, fan_weight
    if method == HYBRID and m < MU_BLEND_MAX:
        # the fan: the mean direction from chord points to their nearest surface points
        ok, fan = _fan_sum(r1, r1r2, a, dims)
        if not ok:
            return False, fan, t, fan_weight
        mid = (r1[0] + 0.5 * r1r2[0], r1[1] + 0.5 * r1r2[1], r1[2] + 0.5 * r1r2[2])
        towards = _add(mid, _normalize(fan))
        if m <= MU_BLEND_MIN:
            ok, c = _nearest(a, dims, towards, -1)
            return ok, c, t, 1.0
        tt = (m - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN)
        ok, fan = _nearest(a, dims, towards, -1)
        if not ok:
            return False, fan, t, fan_weight
        blend = (
            tt * c1[0] + (1.0 - tt) * fan[0],
            tt * c1[1] + (1.0 - tt) * fan[1],
            tt * c1[2] + (1.0 - tt) * fan[2],
        )
        ok, c = _nearest(a, dims, blend, -1)
        return ok, c, t, 1.0 - tt
    return True, c1, t, fan_weight


@njit(cache=True)
def _ellipsoid(
    p1: _T3, p2: _T3, d: _T3, axis: int, sign: int, method: int
) -> tuple[int, _T3, _T3, float]:
    """:func:`ellipsoid_kernel` on tuples (numba counts the references to array arguments at
    every call: a compiled caller in a loop passes tuples)."""
    zeros = (0.0, 0.0, 0.0)
    factor = 3.0 / (d[0] + d[1] + d[2])
    q1 = (p1[0] * factor, p1[1] * factor, p1[2] * factor)  # p1, p2 scaled
    q2 = (p2[0] * factor, p2[1] * factor, p2[2] * factor)
    a = (d[0] * factor, d[1] * factor, d[2] * factor)
    q1e = q2e = -1.0
    for i in range(3):
        q1e += (q1[i] / a[i]) * (q1[i] / a[i])
        q2e += (q2[i] / a[i]) * (q2[i] / a[i])
    if q1e < -INSIDE or q2e < -INSIDE:
        return INSIDE_RADIUS, zeros, zeros, 0.0
    q1q2 = _sub(q1, q2)
    if abs(_dot(_normalize(q1), _normalize(q2)) - 1.0) < COLLINEAR:
        return NO_WRAP, zeros, zeros, 0.0
    f1 = (q1q2[0] / a[0], q1q2[1] / a[1], q1q2[2] / a[2])
    f2 = (q2[0] / a[0], q2[1] / a[1], q2[2] / a[2])
    aa, bb, cc = _dot(f1, f1), 2.0 * _dot(f1, f2), _dot(f2, f2) - 1.0
    disc = bb * bb - 4.0 * aa * cc
    if disc <= 0.0:  # (OpenSim goes on at 0, a line touching the surface, into 0 / 0)
        return NO_WRAP, zeros, zeros, 0.0
    l1, l2 = (-bb + sqrt(disc)) / (2.0 * aa), (-bb - sqrt(disc)) / (2.0 * aa)
    if not (0.0 < l1 < 1.0) or not (0.0 < l2 < 1.0):
        return NO_WRAP, zeros, zeros, 0.0
    # the chord's ends on the surface
    r1 = (q2[0] + l1 * q1q2[0], q2[1] + l1 * q1q2[1], q2[2] + l1 * q1q2[2])
    r2 = (q2[0] + l2 * q1q2[0], q2[1] + l2 * q1q2[1], q2[2] + l2 * q1q2[2])
    ok, c1, t, fan_weight = _wrapping_plane_point(r1, r2, q1q2, a, d, method)
    if not ok:
        return NOT_CONVERGED, c1, zeros, 0.0
    if method != AXIAL or 0.0 < t < 1.0:
        r1 = r2 = c1  # the tangent points start from c1 (else from the chord's ends)
    if sign != 0 and (1 if c1[axis] >= 0.0 else -1) != sign:
        # mirror c1 to the active side, pulled back to the plane by the fan's weight
        c1 = _with(c1, axis, -c1[axis])
        r1 = r2 = c1
        # (OpenSim's test for an unset fan weight, -inf == -inf within 2e-13, is never true)
        if fan_weight > 0.0:
            moved = c1[axis] + min(fan_weight, 1.0) * (0.0 - c1[axis])
            ok, c1 = _nearest(a, d, _with(c1, axis, moved), -1)
            if not ok:
                return NOT_CONVERGED, c1, zeros, 0.0
    vs = _normalize(_cross(q1q2, _sub(q1, c1)))
    if vs[0] == 0.0 and vs[1] == 0.0 and vs[2] == 0.0:
        return NO_PLANE, p1, p2, 0.0
    vs4 = -_dot(vs, c1)
    ok1, r1 = _tangent_point(q1e, r1, q1, a, vs, vs4)
    ok2, r2 = _tangent_point(q2e, r2, q2, a, vs, vs4)
    if not (ok1 and ok2):
        return SINGULAR, p1, p2, 0.0
    far_side = False
    while True:
        ok, n, second, last, length = _surface_path(r1, r2, a, vs, vs4, far_side, factor)
        if not ok:
            return LEAVES_SURFACE, _div(r1, factor), _div(r2, factor), 0.0
        if sign == 0 or n <= 2 or far_side:
            break
        # a path that leaves a tangent point backwards goes round the far side
        if _dot(_normalize(_sub(q1, r1)), _normalize(_sub(second, r1))) > 0.0 or (
            _dot(_normalize(_sub(q2, r2)), _normalize(_sub(last, r2))) > 0.0
        ):
            far_side = True
            continue
        break
    return MANDATORY_WRAP, _div(r1, factor), _div(r2, factor), length / factor


@njit(cache=True)
def ellipsoid_kernel(
    p1: NDArray[np.float64],
    p2: NDArray[np.float64],
    dims: NDArray[np.float64],
    axis: int,
    sign: int,
    method: int,
) -> tuple[int, NDArray[np.float64], NDArray[np.float64], float]:
    """:func:`ellipsoid` compiled: the segment p1-p2 (m, ellipsoid frame, float64 arrays of 3)
    over the ellipsoid of semi-axes ``dims`` (m), quadrant ``axis``/``sign`` (sign 0: all
    sides), ``method`` the index of the path wrap's method in :data:`METHODS`. Returns (code,
    r1, r2, length): r1, r2 zeros and length 0 when the code is not ``MANDATORY_WRAP``;
    ``NOT_CONVERGED``: r1 the point whose nearest point did not converge (scaled units);
    ``LEAVES_SURFACE``: r1, r2 the tangent points (m); ``NO_PLANE``, ``SINGULAR``: r1, r2 the
    segment's ends (m) (:func:`ellipsoid_error` words them)."""
    code, r1, r2, length = _ellipsoid(
        (p1[0], p1[1], p1[2]),
        (p2[0], p2[1], p2[2]),
        (dims[0], dims[1], dims[2]),
        axis,
        sign,
        method,
    )
    return code, _array(r1), _array(r2), length


def _floats(v: ArrayLike) -> _T3:
    x, y, z = np.asarray(v, dtype=float).tolist()
    return x, y, z


def _not_converged(dims: ArrayLike, p: ArrayLike) -> EllipsoidError:
    return EllipsoidError(
        f"the nearest point of the ellipsoid {_floats(dims)} to {_floats(p)} did not converge "
        f"in {CLOSEST_ITERATIONS} Newton steps (OpenSim would reuse a stale point there)"
    )


def ellipsoid_error(
    code: int, dimensions: ArrayLike, r1: NDArray[np.float64], r2: NDArray[np.float64]
) -> EllipsoidError:
    """The error of a failed :func:`ellipsoid_kernel` (``code`` ``NOT_CONVERGED``,
    ``LEAVES_SURFACE``, ``NO_PLANE`` or ``SINGULAR``, its r1 and r2) on the ellipsoid of
    semi-axes ``dimensions`` (m)."""
    if code == NOT_CONVERGED:
        return _not_converged(dimensions, r1)
    if code in (NO_PLANE, SINGULAR):
        why = (
            "its surface point lies on the segment's line, so there is no wrapping plane"
            if code == NO_PLANE
            else "the tangent-point iteration meets a singular system"
        )
        return EllipsoidError(
            f"the segment from {_floats(r1)} to {_floats(r2)} (m, the ellipsoid's frame) over "
            f"the ellipsoid {_floats(dimensions)} cannot be wrapped: {why} (OpenSim 4.6 fails "
            "there too); moving a path point slightly avoids this configuration"
        )
    dims = _floats(dimensions)
    factor = 3.0 / (dims[0] + dims[1] + dims[2])
    return EllipsoidError(
        f"the path over the ellipsoid {tuple(x * factor / factor for x in dims)} between its "
        f"tangent points {_floats(r1)} and {_floats(r2)} leaves the surface (OpenSim's length "
        "is NaN)"
    )


def _closest(a: ArrayLike, dims: ArrayLike, p: ArrayLike, axis: int = -1) -> NDArray[np.float64]:
    """The point of the ellipsoid of semi-axes ``a`` nearest p (:func:`_nearest`; its error
    when it does not converge)."""
    ok, x = _nearest(_floats(a), _floats(dims), _floats(p), axis)
    if not ok:
        raise _not_converged(dims, p)
    return np.array(x)


def _fan(r1: ArrayLike, r1r2: ArrayLike, a: ArrayLike, dims: ArrayLike) -> NDArray[np.float64]:
    """The fan's sum of unit vectors (:func:`_fan_sum`; its error when a nearest point does
    not converge)."""
    ok, x = _fan_sum(_floats(r1), _floats(r1r2), _floats(a), _floats(dims))
    if not ok:
        raise _not_converged(dims, x)
    return np.array(x)


def ellipsoid(
    p1: ArrayLike, p2: ArrayLike, dimensions: ArrayLike, axis: int, sign: int, method: str
) -> Wrap:
    """Wrap the segment p1-p2 (m, ellipsoid frame) over the ellipsoid of semi-axes
    ``dimensions`` (m) centred on the origin, as OpenSim 4.6's ``WrapEllipsoid::wrapLine``
    (module doc; :func:`ellipsoid_kernel` computes it); ``axis``/``sign`` the quadrant (sign 0:
    all sides), ``method`` the path wrap's (:data:`METHODS`). Returns (code, r1, r2, length),
    r1 and r2 None when the segment does not wrap."""
    if method not in METHODS:
        raise EllipsoidError(f"the path wrap method must be one of {METHODS}, got {method!r}")
    dims = np.asarray(dimensions, dtype=float)
    code, r1, r2, length = ellipsoid_kernel(
        np.asarray(p1, dtype=float),
        np.asarray(p2, dtype=float),
        dims,
        axis,
        sign,
        METHODS.index(method),
    )
    if code < 0:
        raise ellipsoid_error(code, dims, r1, r2)
    if code != MANDATORY_WRAP:
        return code, None, None, 0.0
    return code, r1, r2, length
