"""Wrapping of one straight path segment over a cylinder or a sphere, as OpenSim 4.6 computes it.

The functions here (:func:`cylinder`, :func:`sphere`) work in the wrap object's own frame (a
cylinder's axis is z, centred on the origin; a sphere is centred on the origin) and return
``(code, r1, r2, length)``: the wrap status, the tangent points where the path leaves the
straight lines from ``p1`` and ``p2`` (m, wrap frame) and the length of the path on the
surface between them (m). The status codes
are OpenSim's ``WrapObject::WrapAction``: ``NO_WRAP`` (the segment misses the surface, or is
on its inactive side), ``INSIDE_RADIUS`` (an end point is inside the surface), ``WRAPPED`` (the
segment may wrap: the path picks the segment whose wrap lengthens it least) and
``MANDATORY_WRAP`` (the straight segment crosses the surface).

Quadrants (``quadrant`` x, -y, ...) restrict the wrap to one side of the surface: ``axis`` 0, 1
or 2 and ``sign`` +1 or -1, sign 0 for all sides. OpenSim's cylinder finds the tangent points
of the planes through each end point tangent to the cylinder, slides them along the axis until
the spiral (helical) path on the surface is tangent to both straight lines within
``TANGENCY_THRESHOLD`` (only on a path with more than one wrap, as OpenSim), and measures the
helix; the sphere's path is the great-circle arc in the plane through both end points and the
centre. The ellipsoid, in the same form, is :func:`biomech.muscles.path_ellipsoid.ellipsoid`;
like these, a function of the end points only (OpenSim's starts from the previous wrap's
result but overwrites all of it before use).

The algorithms are compiled (numba, ``nopython``, cached on disk, no fast-math: OpenSim's
operations in OpenSim's order, so that the results agree with its to the last bits):
:func:`cylinder_kernel` and :func:`sphere_kernel` take and return float64 3-vectors and plain
numbers, for use inside other compiled code (their tangent points are zeros when the segment
does not wrap); :func:`cylinder` and :func:`sphere` call them from Python. Inside, a 3-vector
is a tuple of three floats.
"""

from __future__ import annotations

from math import acos, asin, atan2, cos, pi, sin, sqrt
from typing import TypeAlias

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from biomech.errors import InvalidInputError

NO_WRAP, INSIDE_RADIUS, WRAPPED, MANDATORY_WRAP = 0, 1, 2, 3

#: (code, r1, r2, length): the tangent points are None when the segment does not wrap
Wrap: TypeAlias = tuple[int, NDArray[np.float64] | None, NDArray[np.float64] | None, float]
#: (code, r1, r2, length) of the kernels: the tangent points are zeros when it does not wrap
KernelWrap: TypeAlias = tuple[int, NDArray[np.float64], NDArray[np.float64], float]
#: a 3-vector inside the kernels
_T3: TypeAlias = tuple[float, float, float]

#: OpenSim's cylinder: the tangency it asks of the helix at each end (rad), 0.1 degree
TANGENCY_THRESHOLD = 0.1 * pi / 180
#: OpenSim's cylinder: the most tangent-point adjustments of one wrap
MAX_ADJUSTMENTS = 100
#: OpenSim's cylinder: the length of one sampled segment of the helix (m); the first segment
#: is where the tangency is tested
HELIX_SEGMENT = 0.002
#: OpenSim's EQUAL_WITHIN_ERROR (lines closer to parallel are parallel)
ROUNDOFF = 2e-13
#: OpenSim's line-plane intersection tolerance
LINE_EPSILON = 1e-5


_DN = (0.0, 0.0, 1.0)  # the cylinder axis
_ZERO = (0.0, 0.0, 0.0)


@njit(cache=True)
def _add(a: _T3, b: _T3) -> _T3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def _sub(a: _T3, b: _T3) -> _T3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def _neg(a: _T3) -> _T3:
    return (-a[0], -a[1], -a[2])


@njit(cache=True)
def _mul(a: _T3, k: float) -> _T3:
    return (a[0] * k, a[1] * k, a[2] * k)


@njit(cache=True)
def _div(a: _T3, k: float) -> _T3:
    return (a[0] / k, a[1] / k, a[2] / k)


@njit(cache=True)
def _dot(a: _T3, b: _T3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _cross(a: _T3, b: _T3) -> _T3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _norm(v: _T3) -> float:
    return sqrt(_dot(v, v))


@njit(cache=True)
def _sign(x: float) -> int:
    return 1 if x >= 0.0 else -1


@njit(cache=True)
def _unit(v: _T3) -> _T3:
    n = _norm(v)
    return _div(v, n) if n > 0 else _ZERO


@njit(cache=True)
def _acos(x: float) -> float:
    return acos(min(1.0, max(-1.0, x)))


@njit(cache=True)
def _closest_on_line(pt: _T3, line_pt: _T3, line: _T3) -> _T3:
    """The point of the line through ``line_pt`` along ``line`` nearest ``pt``."""
    d = _unit(line)
    return _add(line_pt, _mul(d, _dot(_sub(pt, line_pt), d)))


@njit(cache=True)
def _foot(p: _T3) -> _T3:
    """The point of the cylinder axis nearest p: the projection on the line (0, 0, -1) +
    s (0, 0, 1), whose arithmetic leaves exactly this (the axis direction is (0, 0, 1) to the
    last bit)."""
    return (0.0, 0.0, -1.0 + (p[2] + 1.0))


@njit(cache=True)
def _intersect_lines(p1: _T3, p2: _T3, p3: _T3, p4: _T3) -> tuple[bool, _T3, float, _T3, float]:
    """Nearest points of the lines p1-p2 and p3-p4: (not parallel, on the first, its parameter
    in [0, 1] units of p1-p2, on the second, its parameter); parallel lines (closer than
    ``ROUNDOFF``): (False, ...)."""
    x1, y1, z1 = p1
    x3, y3, z3 = p3
    ax, ay, az = p2[0] - x1, p2[1] - y1, p2[2] - z1
    bx, by, bz = p4[0] - x3, p4[1] - y3, p4[2] - z3
    m1, m2 = sqrt(ax * ax + ay * ay + az * az), sqrt(bx * bx + by * by + bz * bz)
    ax, ay, az, bx, by, bz = ax / m1, ay / m1, az / m1, bx / m2, by / m2, bz / m2
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    denom = cx * cx + cy * cy + cz * cz
    if abs(denom) <= ROUNDOFF:
        return False, _ZERO, 0.0, _ZERO, 0.0
    dx, dy, dz = x3 - x1, y3 - y1, z3 - z1
    t = (dx * (ay * cz - az * cy) + dy * (az * cx - ax * cz) + dz * (ax * cy - ay * cx)) / denom
    s = (dx * (by * cz - bz * cy) + dy * (bz * cx - bx * cz) + dz * (bx * cy - by * cx)) / denom
    return (
        True,
        (x1 + ax * s, y1 + ay * s, z1 + az * s),
        s / m1,
        (x3 + bx * t, y3 + by * t, z3 + bz * t),
        t / m2,
    )


@njit(cache=True)
def _segment_plane(a: _T3, b: _T3, normal: _T3, d: float) -> tuple[bool, _T3]:
    """(crosses, where): where the segment a-b crosses the plane normal . x + d = 0."""
    vec = _sub(b, a)
    dot = _dot(vec, normal)
    if abs(dot) < LINE_EPSILON:
        return False, _ZERO
    t = (-d - _dot(normal, a)) / dot
    if t < -LINE_EPSILON or t > 1.0 + LINE_EPSILON:
        return False, _ZERO
    return True, _add(a, _mul(vec, t))


@njit(cache=True)
def _tangent_candidates(p: _T3, radius: float) -> tuple[_T3, _T3, _T3, float]:
    """The two tangent points on the cylinder of the planes through p that touch it, and the
    axis point nearest p with its distance."""
    pa = _foot(p)
    vv = _sub(p, pa)
    dist_p = _norm(vv)
    vv = _div(vv, dist_p)
    h = radius * (radius / dist_p)
    foot = _add(pa, _mul(vv, h))
    w = sqrt(radius * radius - h * h)
    uu = _cross(_DN, vv)
    return _add(foot, _mul(uu, w)), _sub(foot, _mul(uu, w)), pa, dist_p


@njit(cache=True)
def _array(v: _T3) -> NDArray[np.float64]:
    out = np.empty(3)
    out[0], out[1], out[2] = v
    return out


@njit(cache=True)
def _cylinder(
    p1: _T3, p2: _T3, radius: float, length: float, axis: int, sign: int, adjust: bool
) -> tuple[int, _T3, _T3, float]:
    """:func:`cylinder_kernel` on tuples."""
    r2_ = radius * radius
    pa = _foot(p1)
    if _dot(_sub(p1, pa), _sub(p1, pa)) < r2_:
        return INSIDE_RADIUS, _ZERO, _ZERO, 0.0
    pa = _foot(p2)
    if _dot(_sub(p2, pa), _sub(p2, pa)) < r2_:
        return INSIDE_RADIUS, _ZERO, _ZERO, 0.0
    if p1 == p2:  # a segment of no length has no direction to wrap along
        return NO_WRAP, _ZERO, _ZERO, 0.0
    near_ok, near0, near1, near2, _ = _intersect_lines(
        p1, p2, (0.0, 0.0, -0.5 * length), (0.0, 0.0, 0.5 * length)
    )
    crosses = near_ok and _dot(_sub(near0, near2), _sub(near0, near2)) < r2_ and 0.0 < near1 < 1.0
    constrained = sign != 0
    code = WRAPPED
    if not constrained:
        if not crosses:
            return NO_WRAP, _ZERO, _ZERO, 0.0
        code = MANDATORY_WRAP
    r1a, r1b, p11, d1 = _tangent_candidates(p1, radius)
    r2a, r2b, p22, d2 = _tangent_candidates(p2, radius)
    far_side = long_wrap = False
    if constrained:
        if _sign(p1[axis]) == sign or _sign(p2[axis]) == sign:
            if crosses:
                code = MANDATORY_WRAP
            elif near_ok and _sign(p1[axis]) != _sign(p2[axis]) and _sign(near0[axis]) != sign:
                code = WRAPPED
            else:
                return NO_WRAP, _ZERO, _ZERO, 0.0
        a1, b1, a2, b2 = _sub(r1a, p11), _sub(r1b, p11), _sub(r2a, p22), _sub(r2b, p22)
        alpha = _acos(_dot(a1, b2) / (_norm(a1) * _norm(b2)))
        beta = _acos(_dot(b1, a2) / (_norm(b1) * _norm(a2)))
        on0, on1 = _sign(r1a[axis]) == sign, _sign(r1b[axis]) == sign
        on2, on3 = _sign(r2a[axis]) == sign, _sign(r2b[axis]) == sign
        if on0 and on1 or not on0 and not on1:
            if on2:
                r1, r2, far_side = r1b, r2a, not alpha > beta
            elif on0 or on3:
                r1, r2, far_side = r1a, r2b, alpha > beta
            elif alpha > beta:  # no candidate on the active side
                r1, r2, far_side = r1a, r2b, True
            else:
                r1, r2, far_side = r1b, r2a, True
        elif on0:
            r1, r2, far_side = r1a, r2b, alpha > beta
        else:
            r1, r2, far_side = r1b, r2a, not alpha > beta
        sum_musc = _add(_sub(r1, p1), _sub(r2, p2))
        sum_r = _add(_sub(r1, p11), _sub(r2, p22))
        long_wrap = _dot(sum_r, sum_musc) < 0.0
    else:
        a1, b1 = _unit(_sub(r1a, p11)), _unit(_sub(r1b, p11))
        a2, b2 = _unit(_sub(r2a, p22)), _unit(_sub(r2b, p22))
        j0, j1, j2, j3 = _dot(a1, a2), _dot(a1, b2), _dot(b1, a2), _dot(b1, b2)
        if j0 > j1 and j0 > j2 and j0 > j3:
            r1, r2 = r1a, r2a
        elif j1 > j2 and j1 > j3:
            r1, r2 = r1a, r2b
        elif j2 > j3:
            r1, r2 = r1b, r2a
        else:
            r1, r2 = r1b, r2b
    # the apex: where the path crosses the plane through both ends and the axis point
    mpt = _add(p1, _mul(_sub(p2, p1), d1 / (d1 + d2)))
    axispt = _foot(mpt)
    normal = _unit(_cross(_unit(_sub(p1, axispt)), _unit(_sub(p2, axispt))))
    apex1 = _add(axispt, _mul(_unit(_cross(_DN, normal)), radius))
    apex2 = _add(axispt, _mul(_unit(_cross(normal, _DN)), radius))
    nearer_1 = _dot(_sub(mpt, apex1), _sub(mpt, apex1)) < _dot(_sub(mpt, apex2), _sub(mpt, apex2))
    apex = (apex2 if nearer_1 else apex1) if far_side else (apex1 if nearer_1 else apex2)
    # slide r1, r2 along the axis to the plane through p1, p2 and the apex
    normal = _unit(_cross(_unit(_sub(p1, apex)), _unit(_sub(p2, apex))))
    d = -_dot(p1, normal)
    step = _mul(_DN, 10.0)
    r1p_ok, r1p = _segment_plane(_sub(r1, step), _add(r1, step), normal, d)
    r2p_ok, r2p = _segment_plane(_sub(r2, step), _add(r2, step), normal, d)
    if r1p_ok:
        c = _closest_on_line(r1p, p11, p22)
        if _dot(_sub(c, p22), _sub(c, p22)) < _dot(_sub(p11, p22), _sub(p11, p22)):
            r1 = r1p
    if r2p_ok:
        c = _closest_on_line(r2p, p22, p11)
        if _dot(_sub(c, p11), _sub(c, p11)) < _dot(_sub(p22, p11), _sub(p22, p11)):
            r2 = r2p
    half = 0.5 * length
    if abs(r1[2]) > half and abs(r2[2]) > half:
        return NO_WRAP, _ZERO, _ZERO, 0.0
    r1, r2, wrap_length = _helix(p1, p2, r1, r2, radius, long_wrap, adjust)
    return code, r1, r2, wrap_length


@njit(cache=True)
def cylinder_kernel(
    p1: NDArray[np.float64],
    p2: NDArray[np.float64],
    radius: float,
    length: float,
    axis: int,
    sign: int,
    adjust: bool,
) -> KernelWrap:
    """Compiled :func:`cylinder`: float64 3-vectors ``p1``, ``p2`` (m, cylinder frame) in,
    (code, r1, r2, length) out, r1 = r2 = zeros(3) unless the code is ``WRAPPED`` or
    ``MANDATORY_WRAP``."""
    code, r1, r2, wrap_length = _cylinder(
        (p1[0], p1[1], p1[2]), (p2[0], p2[1], p2[2]), radius, length, axis, sign, adjust
    )
    return code, _array(r1), _array(r2), wrap_length


def cylinder(
    p1: ArrayLike, p2: ArrayLike, radius: float, length: float, axis: int, sign: int, adjust: bool
) -> Wrap:
    """Wrap the segment p1-p2 over a cylinder (``radius``, ``length`` along z, m) as OpenSim's
    ``WrapCylinder::wrapLine``; ``adjust``: slide the tangent points until the helix is tangent
    (OpenSim does when the path has more than one wrap). Returns (code, r1, r2, length)."""
    axis, sign = _quadrant(axis, sign)
    code, r1, r2, wrap_length = cylinder_kernel(
        _vec3("p1", p1), _vec3("p2", p2), float(radius), float(length), axis, sign, bool(adjust)
    )
    return _wrap(code, r1, r2, wrap_length)


def _vec3(name: str, p: ArrayLike) -> NDArray[np.float64]:
    """``p`` as the contiguous float64 3-vector the kernels take."""
    try:
        v = np.ascontiguousarray(p, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} must be 3 numbers (a point in m), got a {type(p).__name__}"
        ) from None
    if v.shape != (3,):
        raise InvalidInputError(f"{name} must be 3 numbers (a point in m), got shape {v.shape}")
    return v


def _quadrant(axis: int, sign: int) -> tuple[int, int]:
    """(axis, sign) checked: 0, 1 or 2 and -1, 0 or +1."""
    if axis not in (0, 1, 2) or sign not in (-1, 0, 1):
        raise InvalidInputError(
            f"the quadrant must be axis 0, 1 or 2 and sign -1, 0 (all sides) or +1, got axis "
            f"{axis!r}, sign {sign!r}"
        )
    return int(axis), int(sign)


def _wrap(code: int, r1: NDArray[np.float64], r2: NDArray[np.float64], length: float) -> Wrap:
    if code == WRAPPED or code == MANDATORY_WRAP:
        return code, r1, r2, length
    return code, None, None, length


@njit(cache=True)
def _helix(
    p1: _T3, p2: _T3, r1: _T3, r2: _T3, radius: float, long_wrap: bool, adjust: bool
) -> tuple[_T3, _T3, float]:
    """(r1, r2, length) of the helix on the cylinder from r1 to r2, the long way round when
    ``long_wrap``; with ``adjust``, r1 and r2 first slide until the helix is tangent to the
    lines from p1 and p2, at most ``MAX_ADJUSTMENTS`` times (OpenSim's ``_make_spiral_path``).
    Written out in floats: the vector algebra of :func:`_closest_on_line` and
    :func:`_intersect_lines` with the axis z and the turn about it, operation for operation."""
    sense = -1.0 if long_wrap else 1.0
    x1, y1, z1 = r1
    x2, y2, z2 = r2
    iteration = 0
    while True:
        # the points' feet on the axis (0, 0, -1) + s (0, 0, 1), and the angle between them
        a1, a2 = -1.0 + (z1 + 1.0), -1.0 + (z2 + 1.0)
        axial = a2 - a1  # signed, along the axis
        uz, vz = z1 - a1, z2 - a2
        cz = x1 * y2 - y1 * x2
        if cz == 0.0:  # (the signed zero of the dot product with the axis)
            cz = (y1 * vz - uz * y2) * 0.0 + (uz * x2 - x1 * vz) * 0.0 + cz
        theta = atan2(cz, x1 * x2 + y1 * y2 + uz * vz)  # signed, about the axis
        if long_wrap:
            theta = 2.0 * pi - theta
        x = radius * theta
        length = sqrt(x * x + axial * axial)
        segments = max(1, int(length / HELIX_SEGMENT))
        if not adjust or segments < 2 or iteration == MAX_ADJUSTMENTS:
            break
        t = 1.0 / segments
        # the helix at s in [0, 1]: r1 turned about the axis and moved along it; as OpenSim,
        # the end of the helix near r2 is taken from the r1 just slid
        c, s = cos(sense * t * theta), sin(sense * t * theta)
        k = t * axial
        w1 = (c * x1 - s * y1 + k * 0.0, s * x1 + c * y1 + k * 0.0, z1 + k)
        moved1, z1 = _adjust_tangent(p1, x1, y1, z1, w1)
        c, s = cos(sense * (1.0 - t) * theta), sin(sense * (1.0 - t) * theta)
        k = (1.0 - t) * axial
        w2 = (c * x1 - s * y1 + k * 0.0, s * x1 + c * y1 + k * 0.0, z1 + k)
        moved2, z2 = _adjust_tangent(p2, x2, y2, z2, w2)
        if not (moved1 or moved2):
            break
        iteration += 1
    return (x1, y1, z1), (x2, y2, z2), length


@njit(cache=True)
def _adjust_tangent(p: _T3, rx: float, ry: float, rz: float, w: _T3) -> tuple[bool, float]:
    """(moved, z of r): the tangent point r slid along the axis when the line p-r and the helix
    towards w differ in slope by more than ``TANGENCY_THRESHOLD``: to 1.5 times the way to
    the point of the axis line through r nearest the line p-w."""
    px, py, pz = p
    wx, wy, wz = w
    ux, uy, uz = rx - px, ry - py, rz - pz
    n = sqrt(ux * ux + uy * uy + uz * uz)
    alpha = acos(min(1.0, max(-1.0, uz / n if n > 0 else 0.0)))
    ux, uy, uz = wx - rx, wy - ry, wz - rz
    n = sqrt(ux * ux + uy * uy + uz * uz)
    omega = acos(min(1.0, max(-1.0, uz / n if n > 0 else 0.0)))
    if abs(alpha - omega) <= TANGENCY_THRESHOLD:
        return False, rz
    paz, waz = rz + (pz - rz), rz + (wz - rz)  # the axis line's points level with p and w
    v1x, v1y, v1z = wx - px, wy - py, wz - pz
    m1 = sqrt(v1x * v1x + v1y * v1y + v1z * v1z)
    v2z = waz - paz
    m2 = sqrt(0.0 * 0.0 + 0.0 * 0.0 + v2z * v2z)
    v1x, v1y, v1z, v2x, v2z = v1x / m1, v1y / m1, v1z / m1, 0.0 / m2, v2z / m2
    cx, cy, cz = v1y * v2z - v1z * v2x, v1z * v2x - v1x * v2z, v1x * v2x - v1y * v2x
    denom = cx * cx + cy * cy + cz * cz
    if abs(denom) <= ROUNDOFF:
        return False, rz
    dx, dy, dz = (rx + (pz - rz) * 0.0) - px, (ry + (pz - rz) * 0.0) - py, paz - pz
    t = dx * (v1y * cz - v1z * cy) + dy * (v1z * cx - v1x * cz) + dz * (v1x * cy - v1y * cx)
    t /= denom
    return True, rz + 1.5 * ((paz + t * v2z) - rz)


@njit(cache=True)
def _sphere_candidates(p: _T3, d: float, n: _T3, radius: float) -> tuple[_T3, _T3]:
    """The two tangent points on the sphere of the lines from p (at ``d`` from the centre) in
    the plane of normal n through the centre."""
    y = _unit(_neg(p))
    z = _cross(n, y)
    ang = asin(radius / d)
    reach = d * cos(ang)
    return (
        _add(p, _mul(_sub(_mul(y, cos(ang)), _mul(z, sin(ang))), reach)),
        _add(p, _mul(_add(_mul(y, cos(ang)), _mul(z, sin(ang))), reach)),
    )


@njit(cache=True)
def _sphere(p1: _T3, p2: _T3, radius: float, axis: int, sign: int) -> tuple[int, _T3, _T3, float]:
    """:func:`sphere_kernel` on tuples."""
    d1, d2 = _norm(p1), _norm(p2)
    if d1 < radius or d2 < radius:
        return INSIDE_RADIUS, _ZERO, _ZERO, 0.0
    if p1 == p2:  # a segment of no length has no direction to wrap along
        return NO_WRAP, _ZERO, _ZERO, 0.0
    ri = _sub(p1, p2)  # the line p2 + l ri, l in (0, 1) between the points
    a, b, c = _dot(ri, ri), 2.0 * _dot(p2, ri), _dot(p2, p2) - radius * radius
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return NO_WRAP, _ZERO, _ZERO, 0.0
    l1, l2 = (-b + sqrt(disc)) / (2.0 * a), (-b - sqrt(disc)) / (2.0 * a)
    if not (0.0 < l1 < 1.0) or not (0.0 < l2 < 1.0):
        return NO_WRAP, _ZERO, _ZERO, 0.0
    p1p2 = _unit(ri)
    n = _cross(p1p2, _unit(p2))
    if _norm(n) < 0.00001:  # through the centre: OpenSim reuses its previous wrap here
        return NO_WRAP, _ZERO, _ZERO, 0.0
    n = _unit(n)
    r1a, r1b = _sphere_candidates(p1, d1, n, radius)
    r2a, r2b = _sphere_candidates(p2, d2, n, radius)
    u1a, u1b, u2a, u2b = _unit(r1a), _unit(r1b), _unit(r2a), _unit(r2b)
    j0, j1, j2, j3 = _dot(u1a, u2a), _dot(u1a, u2b), _dot(u1b, u2a), _dot(u1b, u2b)
    if j0 > j1 and j0 > j2 and j0 > j3:
        r1, r2, o1, o2 = r1a, r2a, r1b, r2b
    elif j1 > j2 and j1 > j3:
        r1, r2, o1, o2 = r1a, r2b, r1b, r2a
    elif j2 > j3:
        r1, r2, o1, o2 = r1b, r2a, r1a, r2b
    else:
        r1, r2, o1, o2 = r1b, r2b, r1a, r2a
    code, far_side = WRAPPED, False
    if sign != 0:
        if _sign(p1[axis]) == sign or _sign(p2[axis]) == sign:
            tt = -_dot(_neg(p1), p1p2)  # p1p2 runs from p2 to p1
            mm = _sub(p1, _mul(p1p2, tt))
            if _dot(mm, mm) < radius * radius and 0.0 < tt < 1.0:
                code = MANDATORY_WRAP
            elif _sign(p1[axis]) != _sign(p2[axis]) and _sign(mm[axis]) != sign:
                code = WRAPPED
            else:
                return NO_WRAP, _ZERO, _ZERO, 0.0
        if _sign(p1[axis]) != sign or _sign(p2[axis]) != sign:
            s = float(sign)
            wrapaxis = (s if axis == 0 else 0.0, s if axis == 1 else 0.0, s if axis == 2 else 0.0)
            towards = _unit(_sub(_neg(p1), p2))
            if _dot(u1a, towards) > _dot(u1b, towards):
                r1, o1 = r1a, r1b
            else:
                r1, o1 = r1b, r1a
            if _dot(u2a, towards) > _dot(u2b, towards):
                r2, o2 = r2a, r2b
            else:
                r2, o2 = r2b, r2a
            if _dot(_unit(_add(_sub(r1, p1), _sub(r2, p2))), wrapaxis) < 0.0:
                r1, r2 = o1, o2
            far_side = _dot(_add(r1, r2), _add(_sub(r1, p1), _sub(r2, p2))) < 0.0
    angle = _acos(_dot(_unit(r1), _unit(r2)))
    if far_side:
        angle = -(2 * pi - angle)
    return code, r1, r2, radius * angle


@njit(cache=True)
def sphere_kernel(
    p1: NDArray[np.float64], p2: NDArray[np.float64], radius: float, axis: int, sign: int
) -> KernelWrap:
    """Compiled :func:`sphere`: float64 3-vectors ``p1``, ``p2`` (m, sphere frame) in,
    (code, r1, r2, length) out, r1 = r2 = zeros(3) unless the code is ``WRAPPED`` or
    ``MANDATORY_WRAP``."""
    code, r1, r2, wrap_length = _sphere(
        (p1[0], p1[1], p1[2]), (p2[0], p2[1], p2[2]), radius, axis, sign
    )
    return code, _array(r1), _array(r2), wrap_length


def sphere(p1: ArrayLike, p2: ArrayLike, radius: float, axis: int, sign: int) -> Wrap:
    """Wrap the segment p1-p2 over a sphere of ``radius`` (m) centred on the origin, as OpenSim's
    ``WrapSphere::wrapLine``: only a segment that crosses the sphere wraps; the tangent points
    are those of the plane through p1, p2 and the centre nearest each other (on the active side
    for a quadrant) and the path is the great-circle arc between them (OpenSim counts a wrap to
    the far side as -(2 pi - angle) radius). Returns (code, r1, r2, length)."""
    axis, sign = _quadrant(axis, sign)
    code, r1, r2, wrap_length = sphere_kernel(
        _vec3("p1", p1), _vec3("p2", p2), float(radius), axis, sign
    )
    return _wrap(code, r1, r2, wrap_length)
