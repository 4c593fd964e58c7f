"""The muscle paths of a model as flat arrays, and their evaluation compiled (numba).

:class:`Paths` holds every path of a model's muscles (built once per model by
:mod:`biomech.muscles.path`): the bodies are numbered (the Pinocchio frames the points and the
wrap objects are fixed to), the points and the path wraps of muscle k are the rows
``muscle_points[k]:muscle_points[k + 1]`` and ``muscle_wraps[k]:muscle_wraps[k + 1]``.
:func:`lengths_and_jacobians` evaluates all the paths at one configuration from the bodies'
placements and frame Jacobians, with OpenSim 4.6's ``GeometryPath`` semantics as the module
doc of :mod:`biomech.muscles.path` states them (the passes over the wrap objects until the
length changes by less than ``WRAP_CONVERGENCE``, the order swap after the first pass, the
tangent points read where OpenSim first reads them, the wrap on the segment it lengthens least
or the one it must take); :func:`path_nodes` returns the same current paths point by point.
The points' positions in their bodies are inputs (``local`` (P, 3), ``dlocal`` (P, 3, n)):
a moving point's are functions of the coordinates evaluated by its :class:`~biomech.opensim.
functions.Function` in Python before the call; a fixed point's are its location and zero.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, objmode

from biomech.muscles import path_ellipsoid, path_wrap
from biomech.muscles.path_wrap import INSIDE_RADIUS, MANDATORY_WRAP, NO_WRAP, WRAPPED

#: OpenSim's GeometryPath: wrapping stops when the path length changes by less than this (m)
WRAP_CONVERGENCE = 0.0005
#: OpenSim's GeometryPath: the most passes over the wrap objects of a path with two or more
WRAP_PASSES = 8
#: OpenSim's ConditionalPathPoint: a coordinate this close outside the range is inside (rad, m)
CONDITIONAL_TOLERANCE = 1e-5

#: the wrap surface kinds of :attr:`Paths.wrap_kind`
CYLINDER, SPHERE, ELLIPSOID = 0, 1, 2
#: the wrap kinds by name (as :class:`biomech.muscles.path.WrapObject` spells them)
KINDS = {"cylinder": CYLINDER, "sphere": SPHERE, "ellipsoid": ELLIPSOID}


class Paths(NamedTuple):
    """The paths of a model's m muscles: P points and W path wraps in all, nb bodies."""

    #: (m + 1,) the first point of each muscle (and P)
    muscle_points: np.ndarray
    #: (m + 1,) the first path wrap of each muscle (and W)
    muscle_wraps: np.ndarray
    #: (P,) the body (index) of each point
    point_body: np.ndarray
    #: (P,) whether the point moves in its body (a moving point: ``dlocal`` counts)
    point_moving: np.ndarray
    #: (P,) the entry of q whose value decides whether the point is on the path, -1: always on
    point_coordinate: np.ndarray
    #: (P, 2) the range of that value in which the point is on the path
    point_range: np.ndarray
    #: (W,) :data:`CYLINDER`, :data:`SPHERE` or :data:`ELLIPSOID`
    wrap_kind: np.ndarray
    #: (W,) the body (index) of the wrap object
    wrap_body: np.ndarray
    #: (W, 4, 4) the pose of the wrap object in its body
    wrap_pose: np.ndarray
    #: (W, 3) m: a cylinder's (radius, length, 0), a sphere's (radius, 0, 0), an ellipsoid's
    #: semi-axes
    wrap_size: np.ndarray
    #: (W,) the active side: axis 0, 1, 2
    wrap_axis: np.ndarray
    #: (W,) the active side: sign +1, -1 (0: all sides)
    wrap_sign: np.ndarray
    #: (W,) an ellipsoid's wrapping-plane method, the index in ``path_ellipsoid.METHODS``
    wrap_method: np.ndarray
    #: (W,) the first and the last point (0-based in the muscle's points) the wrap applies to
    wrap_start: np.ndarray
    wrap_end: np.ndarray
    #: (W,) whether the wrap object is active
    wrap_active: np.ndarray


@njit(cache=True)
def _surface(paths, w, p1, p2, single):  # type: ignore[no-untyped-def]
    """(code, r1, r2, length) of path wrap ``w`` on the segment p1-p2 (wrap frame); a
    cylinder's tangent points slide until the helix is tangent on a path of several wraps."""
    kind = paths.wrap_kind[w]
    size = paths.wrap_size[w]
    axis, sign = paths.wrap_axis[w], paths.wrap_sign[w]
    if kind == CYLINDER:
        return path_wrap.cylinder_kernel(p1, p2, size[0], size[1], axis, sign, not single)
    if kind == SPHERE:
        return path_wrap.sphere_kernel(p1, p2, size[0], axis, sign)
    return _ellipsoid(paths, w, p1, p2)


@njit(cache=True)
def _ellipsoid(paths, w, p1, p2):  # type: ignore[no-untyped-def]
    """(code, r1, r2, length) of ellipsoid path wrap ``w`` on the segment p1-p2."""
    size = paths.wrap_size[w]
    axis, sign = paths.wrap_axis[w], paths.wrap_sign[w]
    with objmode(code="int64", r1="float64[:]", r2="float64[:]", length="float64"):
        method = path_ellipsoid.METHODS[paths.wrap_method[w]]
        out = path_ellipsoid.ellipsoid(p1, p2, size, axis, sign, method)
        code, length = int(out[0]), float(out[3])
        r1 = np.zeros(3) if out[1] is None else np.asarray(out[1], dtype=np.float64)
        r2 = np.zeros(3) if out[2] is None else np.asarray(out[2], dtype=np.float64)
    return code, r1, r2, length


@njit(cache=True)
def _to_world(R, o, x):  # type: ignore[no-untyped-def]
    """o + R x."""
    out = np.empty(3)
    for i in range(3):
        out[i] = o[i] + (R[i, 0] * x[0] + R[i, 1] * x[1] + R[i, 2] * x[2])
    return out


@njit(cache=True)
def _distance(a, b):  # type: ignore[no-untyped-def]
    """|b - a|."""
    x, y, z = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    return np.sqrt(x * x + y * y + z * z)


class _Nodes(NamedTuple):
    """A path's current points (``count`` of them): latest world position, the world position
    read (``_read``), body, position in the body, the path point (index in the muscle's points,
    -1: a tangent point), the wrap (index in the muscle's wraps, -1: none), whether it is the
    wrap's second tangent point, and the length on the wrap surface before it (the second's)."""

    p: np.ndarray
    body: np.ndarray
    local: np.ndarray
    source: np.ndarray
    wrap: np.ndarray
    second: np.ndarray
    wrap_length: np.ndarray
    seen: np.ndarray
    seen_p: np.ndarray


@njit(cache=True)
def _read(nodes, k):  # type: ignore[no-untyped-def]
    """The world position of node k as OpenSim 4.6 reads it: a tangent point keeps the position
    it had the first time the evaluation read it (a cached ``Point::getLocationInGround``,
    valid for the whole evaluation), while the wrapping of the next segment and the point where
    the force acts use its latest location in its body; a path point: its own."""
    w = nodes.wrap[k]
    if w < 0:
        return nodes.p[k]
    s = nodes.second[k]
    if not nodes.seen[w, s]:
        nodes.seen[w, s] = True
        nodes.seen_p[w, s] = nodes.p[k]
    return nodes.seen_p[w, s]


@njit(cache=True)
def _seen_length(nodes, count):  # type: ignore[no-untyped-def]
    """The path length as OpenSim's ``calcLengthAfterPathComputation`` reads it: the straight
    segments between the positions read and the paths on the wrap surfaces."""
    total = 0.0
    for k in range(count - 1):
        a = _read(nodes, k)
        b = _read(nodes, k + 1)
        if nodes.wrap[k] >= 0 and nodes.wrap[k] == nodes.wrap[k + 1]:
            total += nodes.wrap_length[k + 1]
        else:
            total += _distance(a, b)
    return total


@njit(cache=True)
def _set(nodes, k, p, body, local, source, wrap, second, wrap_length):  # type: ignore[no-untyped-def]
    """Node k's fields."""
    nodes.p[k] = p
    nodes.body[k] = body
    nodes.local[k] = local
    nodes.source[k] = source
    nodes.wrap[k] = wrap
    nodes.second[k] = second
    nodes.wrap_length[k] = wrap_length


@njit(cache=True)
def _drop(nodes, count, w):  # type: ignore[no-untyped-def]
    """Remove wrap w's tangent points; the new count."""
    j = 0
    for k in range(count):
        if nodes.wrap[k] != w:
            if j != k:
                nodes.p[j] = nodes.p[k]
                nodes.body[j] = nodes.body[k]
                nodes.local[j] = nodes.local[k]
                nodes.source[j] = nodes.source[k]
                nodes.wrap[j] = nodes.wrap[k]
                nodes.second[j] = nodes.second[k]
                nodes.wrap_length[j] = nodes.wrap_length[k]
            j += 1
    return j


@njit(cache=True)
def _insert_tangents(nodes, count, at, body, local1, p1, local2, p2, w, length):  # type: ignore[no-untyped-def]
    """Insert wrap w's two tangent points before node ``at``; the new count."""
    for k in range(count - 1, at - 1, -1):
        nodes.p[k + 2] = nodes.p[k]
        nodes.body[k + 2] = nodes.body[k]
        nodes.local[k + 2] = nodes.local[k]
        nodes.source[k + 2] = nodes.source[k]
        nodes.wrap[k + 2] = nodes.wrap[k]
        nodes.second[k + 2] = nodes.second[k]
        nodes.wrap_length[k + 2] = nodes.wrap_length[k]
    _set(nodes, at, p1, body, local1, -1, w, 0, 0.0)
    _set(nodes, at + 1, p2, body, local2, -1, w, 1, length)
    return count + 2


@njit(cache=True)
def _wrap_frame(paths, w, R, o):  # type: ignore[no-untyped-def]
    """(Rw, ow): the world orientation and origin of path wrap w's surface frame."""
    b = paths.wrap_body[w]
    pose = paths.wrap_pose[w]
    Rw = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            Rw[i, j] = R[b, i, 0] * pose[0, j] + R[b, i, 1] * pose[1, j] + R[b, i, 2] * pose[2, j]
    return Rw, _to_world(R[b], o[b], pose[:3, 3])


@njit(cache=True)
def _in_frame(Rw, ow, p):  # type: ignore[no-untyped-def]
    """Rw^T (p - ow)."""
    d = p - ow
    out = np.empty(3)
    for j in range(3):
        out[j] = Rw[0, j] * d[0] + Rw[1, j] * d[1] + Rw[2, j] * d[2]
    return out


@njit(cache=True)
def _same(ends, a, b):  # type: ignore[no-untyped-def]
    """Whether ends (2, 3) are a and b exactly."""
    for i in range(3):
        if ends[0, i] != a[i] or ends[1, i] != b[i]:
            return False
    return True


@njit(cache=True)
def _path(paths, m, R, o, q, local):  # type: ignore[no-untyped-def]
    """The current path of muscle m (OpenSim's ``GeometryPath::computePath`` and
    ``applyWrapObjects``): (nodes, count, failed path wrap or -1, its segment's ends (2, 3))."""
    p0, npts = paths.muscle_points[m], paths.muscle_points[m + 1] - paths.muscle_points[m]
    w0, nw = paths.muscle_wraps[m], paths.muscle_wraps[m + 1] - paths.muscle_wraps[m]
    cap = npts + 2 * nw
    nodes = _Nodes(
        np.empty((cap, 3)),
        np.empty(cap, np.int64),
        np.empty((cap, 3)),
        np.empty(cap, np.int64),
        np.empty(cap, np.int64),
        np.empty(cap, np.int64),
        np.empty(cap),
        np.zeros((max(nw, 1), 2), np.bool_),
        np.empty((max(nw, 1), 2, 3)),
    )
    ends = np.zeros((2, 3))
    active = np.empty(npts, np.bool_)
    count = 0
    for i in range(npts):
        j = p0 + i
        c = paths.point_coordinate[j]
        if c < 0:
            active[i] = True
        else:
            x = q[c]
            lo, hi = paths.point_range[j, 0], paths.point_range[j, 1]
            active[i] = lo - CONDITIONAL_TOLERANCE <= x <= hi + CONDITIONAL_TOLERANCE
        if active[i]:
            b = paths.point_body[j]
            _set(nodes, count, _to_world(R[b], o[b], local[j]), b, local[j], i, -1, 0, 0.0)
            count += 1
    if nw == 0:
        return nodes, count, -1, ends
    single = nw == 1
    frames_R = np.empty((nw, 3, 3))
    frames_o = np.empty((nw, 3))
    for i in range(nw):
        frames_R[i], frames_o[i] = _wrap_frame(paths, w0 + i, R, o)
    # the wraps met so far: (path wrap, ends) -> (code, r1, r2, length); a wrap is a function
    # of its segment's ends, and the passes meet the same segments again
    passes = 1 if nw < 2 else WRAP_PASSES
    size = passes * nw * cap
    memo_w = np.empty(size, np.int64)
    memo_ends = np.empty((size, 2, 3))
    memo_code = np.empty(size, np.int64)
    memo_r = np.empty((size, 2, 3))
    memo_len = np.empty(size)
    memos = 0
    order = np.arange(nw)
    result = np.zeros(nw, np.int64)
    last = np.inf
    for kk in range(passes):
        for i in range(nw):
            wi = order[i]
            w = w0 + wi
            result[i] = NO_WRAP
            count = _drop(nodes, count, wi)
            if not paths.wrap_active[w]:
                continue
            first = final = -1
            for j in range(paths.wrap_start[w], paths.wrap_end[w] + 1):
                if active[j]:
                    if first < 0:
                        first = j
                    final = j
            if first < 0:
                return nodes, count, -1, ends
            start = end = 0
            for k in range(count):
                if nodes.source[k] == first:
                    start = k
                    break
            for k in range(count):
                if nodes.source[k] == final:
                    end = k
                    break
            Rw, ow = frames_R[wi], frames_o[wi]
            best, least = -1, np.inf
            best_r1, best_r2, best_len = np.zeros(3), np.zeros(3), 0.0
            for k in range(start, end):
                if nodes.wrap[k] >= 0 and nodes.wrap[k] == nodes.wrap[k + 1]:
                    continue
                pa, pb = nodes.p[k], nodes.p[k + 1]
                hit = -1
                for h in range(memos):
                    if memo_w[h] == wi and _same(memo_ends[h], pa, pb):
                        hit = h
                        break
                if hit >= 0:
                    code, r1, r2, wlen = (
                        memo_code[hit],
                        memo_r[hit, 0],
                        memo_r[hit, 1],
                        memo_len[hit],
                    )
                else:
                    code, r1, r2, wlen = _surface(
                        paths, w, _in_frame(Rw, ow, pa), _in_frame(Rw, ow, pb), single
                    )
                    if code < 0:
                        ends[0], ends[1] = _in_frame(Rw, ow, pa), _in_frame(Rw, ow, pb)
                        return nodes, count, w, ends
                    if memos < size:
                        memo_w[memos], memo_code[memos], memo_len[memos] = wi, code, wlen
                        memo_ends[memos, 0], memo_ends[memos, 1] = pa, pb
                        memo_r[memos, 0], memo_r[memos, 1] = r1, r2
                        memos += 1
                result[i] = code
                if code == MANDATORY_WRAP:
                    best, best_r1, best_r2, best_len = k + 1, r1, r2, wlen
                    break
                if code == WRAPPED:
                    ra, rb = _read(nodes, k), _read(nodes, k + 1)
                    change = (
                        _distance(ra, _to_world(Rw, ow, r1))
                        + wlen
                        + _distance(rb, _to_world(Rw, ow, r2))
                        - _distance(ra, rb)
                    )
                    if change < least:
                        best, least = k + 1, change
                        best_r1, best_r2, best_len = r1, r2, wlen
            if best >= 0:
                b = paths.wrap_body[w]
                pose = paths.wrap_pose[w]
                local1 = _to_world(pose[:3, :3], pose[:3, 3], best_r1)
                local2 = _to_world(pose[:3, :3], pose[:3, 3], best_r2)
                p1 = _to_world(R[b], o[b], local1)
                p2 = _to_world(R[b], o[b], local2)
                count = _insert_tangents(
                    nodes, count, best, b, local1, p1, local2, p2, wi, best_len
                )
        length = _seen_length(nodes, count)
        if abs(length - last) < WRAP_CONVERGENCE:
            break
        last = length
        if kk == 0 and nw > 1:
            if result[0] == NO_WRAP and result[1] == INSIDE_RADIUS:
                order[0], order[1] = 1, 0
                count = _drop(nodes, count, 0)
    return nodes, count, -1, ends


@njit(cache=True)
def lengths_and_jacobians(paths, R, o, J, q, local, dlocal):  # type: ignore[no-untyped-def]
    """(l (m,) m, dl/dq (m, n), failed, ends) of all the paths: the bodies' rotations R (nb, 3,
    3), origins o (nb, 3) m and frame Jacobians J (nb, 6, n) (local-world-aligned, linear rows
    first, in the independent coordinates; an empty (0, 6, 0) array: no dl/dq, (m, 0)), q the
    values the conditional points test (``Paths.point_coordinate``), the points' positions in
    their bodies ``local`` (P, 3) m and their derivatives ``dlocal`` (P, 3, n). dl/dq is summed
    body by body: each end of a straight segment between two bodies pulls its body with
    f = -+e (6-vector (f, R x × f) on the frame Jacobian), and every end adds its own motion
    e . R dx/dq. ``failed``: -1, or the path wrap whose surface could not be computed (an
    ellipsoid's ``NOT_CONVERGED``), ``ends`` (2, 3) its segment's ends in its frame."""
    m = paths.muscle_points.shape[0] - 1
    nb = R.shape[0]
    jacobians = J.shape[0] > 0
    n = J.shape[2]
    lengths = np.empty(m)
    dl = np.zeros((m, n))
    pull = np.zeros((nb, 6))
    pulled = np.zeros(nb, np.bool_)
    for k in range(m):
        nodes, count, failed, ends = _path(paths, k, R, o, q, local)
        if failed >= 0:
            return lengths, dl, failed, ends
        lengths[k] = _seen_length(nodes, count)
        if not jacobians:
            continue
        pull[:] = 0.0
        pulled[:] = False
        p0 = paths.muscle_points[k]
        for s in range(count - 1):
            if nodes.wrap[s] >= 0 and nodes.wrap[s] == nodes.wrap[s + 1]:
                continue
            pa, pb = _read(nodes, s), _read(nodes, s + 1)
            norm = _distance(pa, pb)
            if norm == 0:
                continue
            e = (pb - pa) / norm
            same = nodes.body[s] == nodes.body[s + 1]  # (between points of one body: no pull)
            for end in range(2):
                nd, sign = s + end, 2.0 * end - 1.0
                b = nodes.body[nd]
                Rb = R[b]
                if not same:
                    xl = nodes.local[nd]
                    x = Rb[:, 0] * xl[0] + Rb[:, 1] * xl[1] + Rb[:, 2] * xl[2]
                    fx, fy, fz = sign * e[0], sign * e[1], sign * e[2]
                    pull[b, 0] += fx
                    pull[b, 1] += fy
                    pull[b, 2] += fz
                    pull[b, 3] += x[1] * fz - x[2] * fy
                    pull[b, 4] += x[2] * fx - x[0] * fz
                    pull[b, 5] += x[0] * fy - x[1] * fx
                    pulled[b] = True
                src = nodes.source[nd]
                if src >= 0 and paths.point_moving[p0 + src]:
                    d = dlocal[p0 + src]
                    for c in range(n):
                        acc = 0.0
                        for i in range(3):
                            acc += e[i] * (
                                Rb[i, 0] * d[0, c] + Rb[i, 1] * d[1, c] + Rb[i, 2] * d[2, c]
                            )
                        dl[k, c] += sign * acc
        for b in range(nb):
            if pulled[b]:
                for c in range(n):
                    acc = 0.0
                    for r in range(6):
                        acc += pull[b, r] * J[b, r, c]
                    dl[k, c] += acc
    return lengths, dl, -1, np.zeros((2, 3))


@njit(cache=True)
def path_nodes(paths, R, o, q, local):  # type: ignore[no-untyped-def]
    """The current paths of all the muscles, node after node (the inputs as
    :func:`lengths_and_jacobians`'): (first node of each muscle (m + 1,), world position read
    (N, 3) m, latest world position (N, 3) m, body (N,), position in the body (N, 3) m, path
    point (index in the muscle's points; -1: a tangent point) (N,), wrap (index in the
    muscle's wraps; -1: none) (N,), length on the wrap surface before the node (N,) m, failed,
    ends) (``failed``, ``ends`` as :func:`lengths_and_jacobians`')."""
    m = paths.muscle_points.shape[0] - 1
    cap = 0
    for k in range(m):
        cap += paths.muscle_points[k + 1] - paths.muscle_points[k]
        cap += 2 * (paths.muscle_wraps[k + 1] - paths.muscle_wraps[k])
    first = np.zeros(m + 1, np.int64)
    seen = np.empty((cap, 3))
    latest = np.empty((cap, 3))
    body = np.empty(cap, np.int64)
    where = np.empty((cap, 3))
    source = np.empty(cap, np.int64)
    wrap = np.empty(cap, np.int64)
    wrap_length = np.empty(cap)
    at = 0
    for k in range(m):
        nodes, count, failed, ends = _path(paths, k, R, o, q, local)
        if failed >= 0:
            return first, seen, latest, body, where, source, wrap, wrap_length, failed, ends
        for j in range(count):
            seen[at + j] = _read(nodes, j)
            latest[at + j] = nodes.p[j]
            body[at + j] = nodes.body[j]
            where[at + j] = nodes.local[j]
            source[at + j] = nodes.source[j]
            wrap[at + j] = nodes.wrap[j]
            wrap_length[at + j] = nodes.wrap_length[j]
        at += count
        first[k + 1] = at
    return first, seen, latest, body, where, source, wrap, wrap_length, -1, np.zeros((2, 3))
