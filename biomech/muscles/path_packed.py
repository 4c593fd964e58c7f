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
a moving point's are functions of the coordinates, evaluated by its
:class:`~biomech.opensim.functions.Function` in Python before the call; a fixed point's are its
location (``dlocal`` is read for the moving points only, so a model without any may pass a
(0, 3, n) array). A compiled caller takes the packing of :mod:`biomech.muscles.path`
(``_packing(model)``: ``paths``, ``frames`` the Pinocchio frame ids of the bodies in order,
``locations``) and the working arrays (:func:`path_work`) once, and per evaluation the frames'
rotations, origins and Jacobians in the independent coordinates
(:func:`lengths_and_jacobians_into`). numba caches the compiled kernels with the wrap kernels
built in and checks only this file's date: after a change to :mod:`~biomech.muscles.path_wrap` or
:mod:`~biomech.muscles.path_ellipsoid` alone, delete this module's ``__pycache__/*.nbi`` and
``*.nbc`` files (or touch this file) to compile them again.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from biomech.muscles import path_ellipsoid, path_wrap
from biomech.muscles.path_wrap import INSIDE_RADIUS, MANDATORY_WRAP, NO_WRAP, WRAPPED

_T3 = tuple[float, float, float]  # a 3-vector inside the kernels
_T33 = tuple[_T3, _T3, _T3]  # a 3 x 3 matrix, row by row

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
def _surface(
    kind: int, size: _T3, axis: int, sign: int, method: int, p1: _T3, p2: _T3, single: bool
) -> tuple[int, _T3, _T3, float]:
    """(code, r1, r2, length) of a path wrap of ``kind``, ``size`` (:attr:`Paths.wrap_size`),
    quadrant and method on the segment p1-p2 (wrap frame); a cylinder's tangent points slide
    until the helix is tangent on a path of several wraps; an ellipsoid's failure is a
    negative code (``path_ellipsoid.NOT_CONVERGED``, ...). (On tuples: numba counts the
    references to array arguments at every call.)"""
    if kind == CYLINDER:
        return path_wrap._cylinder(p1, p2, size[0], size[1], axis, sign, not single)
    if kind == SPHERE:
        return path_wrap._sphere(p1, p2, size[0], axis, sign)
    return path_ellipsoid._ellipsoid(p1, p2, size, axis, sign, method)


# The nodes of a current path, row k of two arrays (numba passes a few arrays to a function
# far faster than a tuple of many): float columns ``_P`` (3, the latest world position),
# ``_R`` (3, the world position read, once ``_KNOWN``: :func:`_read`), ``_L`` (3, the position
# in the body), ``_WL`` (the length on the wrap surface before the node, the second tangent
# point's); int columns ``_BODY``, ``_SOURCE`` (the path point: index in the muscle's points,
# -1: a tangent point), ``_WRAP`` (index in the muscle's wraps, -1: none), ``_SECOND`` (the
# wrap's second tangent point), ``_KNOWN``. ``seen`` (wraps, 2, 4): where each tangent point
# was first read, [3] = 1 once it was.
_P, _R, _L, _WL, _NF = 0, 3, 6, 9, 10
_BODY, _SOURCE, _WRAP, _SECOND, _KNOWN, _NI = 0, 1, 2, 3, 4, 5
# The wraps met so far in a path's evaluation (a wrap is a function of its segment's ends, and
# the passes meet the same segments again): float columns ``_ENDS`` (6, world), ``_R1``,
# ``_R2`` (3 each, the tangent points), ``_LEN``; int columns: the muscle's wrap, the code.
_ENDS, _R1, _R2, _LEN, _NM = 0, 6, 9, 12, 13


class Work(NamedTuple):
    """The working arrays of the paths' evaluation (:func:`path_work`), sized for the largest path
    of the model: the nodes (float, int), ``seen``, which points are ``active``, the wrap
    surfaces' frames (R, o), the wraps met (float, int), the wraps' ``order`` and last
    ``result`` codes, ``ends`` (2, 3): a segment's ends in a wrap frame; all the muscles'
    nodes (float, int; muscle k's from row ``node_first[k]``); and the results of
    :func:`lengths_and_jacobians_into`: ``lengths`` (m,), ``dl`` (m, n) and each body's
    ``pull`` (nb, 6) (``pulled``: whether it has one)."""

    nf: np.ndarray
    ni: np.ndarray
    seen: np.ndarray
    active: np.ndarray
    frames_R: np.ndarray
    frames_o: np.ndarray
    memo_f: np.ndarray
    memo_i: np.ndarray
    order: np.ndarray
    result: np.ndarray
    ends: np.ndarray
    nodes_f: np.ndarray
    nodes_i: np.ndarray
    node_first: np.ndarray
    lengths: np.ndarray
    dl: np.ndarray
    pull: np.ndarray
    pulled: np.ndarray


@njit(cache=True)
def _passes(nw: int) -> int:
    """The most passes over a path's ``nw`` wraps."""
    return 1 if nw < 2 else WRAP_PASSES


@njit(cache=True)
def path_work(paths: Paths, nb: int, n: int) -> Work:
    """The working arrays of :func:`lengths_and_jacobians_into` for ``paths`` on nb bodies
    with n coordinates (0: lengths only)."""
    cap = nw_max = npts_max = memo = 1
    for m in range(paths.muscle_points.shape[0] - 1):
        npts = paths.muscle_points[m + 1] - paths.muscle_points[m]
        nw = paths.muscle_wraps[m + 1] - paths.muscle_wraps[m]
        cap, nw_max = max(cap, npts + 2 * nw), max(nw_max, nw)
        npts_max = max(npts_max, npts)
        memo = max(memo, _passes(nw) * nw * (npts + 2 * nw))
    m = paths.muscle_points.shape[0] - 1
    total = paths.muscle_points[m] + 2 * paths.muscle_wraps[m]
    return Work(
        np.empty((cap, _NF)),
        np.empty((cap, _NI), np.int64),
        np.zeros((nw_max, 2, 4)),
        np.zeros(npts_max, np.bool_),
        np.zeros((nw_max, 3, 3)),
        np.zeros((nw_max, 3)),
        np.empty((memo, _NM)),
        np.empty((memo, 2), np.int64),
        np.zeros(nw_max, np.int64),
        np.zeros(nw_max, np.int64),
        np.zeros((2, 3)),
        np.empty((total, _NF)),
        np.empty((total, _NI), np.int64),
        np.zeros(m + 1, np.int64),
        np.zeros(m),
        np.zeros((m, n)),
        np.zeros((nb, 6)),
        np.zeros(nb, np.bool_),
    )


@njit(cache=True)
def _place(R: NDArray[np.float64], o: NDArray[np.float64], b: int, x: _T3) -> _T3:
    """o[b] + R[b] x (R[b] 3 x 3)."""
    x0, x1, x2 = x
    return (
        o[b, 0] + (R[b, 0, 0] * x0 + R[b, 0, 1] * x1 + R[b, 0, 2] * x2),
        o[b, 1] + (R[b, 1, 0] * x0 + R[b, 1, 1] * x1 + R[b, 1, 2] * x2),
        o[b, 2] + (R[b, 2, 0] * x0 + R[b, 2, 1] * x1 + R[b, 2, 2] * x2),
    )


@njit(cache=True)
def _put(x: NDArray[np.float64], k: int, c: int, v: _T3) -> None:
    """x[k, c:c+3] = v."""
    x[k, c], x[k, c + 1], x[k, c + 2] = v


@njit(cache=True)
def _length(a: _T3, b: _T3) -> float:
    """|a - b|."""
    x, y, z = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return np.sqrt(x * x + y * y + z * z)


@njit(cache=True)
def _row(x: NDArray[np.float64], k: int, c: int) -> _T3:
    """x[k, c:c+3]."""
    return (x[k, c], x[k, c + 1], x[k, c + 2])


@njit(cache=True)
def _matrix(x: NDArray[np.float64], k: int) -> _T33:
    """x[k] (3 x 3)."""
    return (
        (x[k, 0, 0], x[k, 0, 1], x[k, 0, 2]),
        (x[k, 1, 0], x[k, 1, 1], x[k, 1, 2]),
        (x[k, 2, 0], x[k, 2, 1], x[k, 2, 2]),
    )


@njit(cache=True)
def _gap(Rw: _T33, ow: _T3, r: _T3, p: _T3) -> float:
    """|ow + Rw r - p|."""
    x = (ow[0] + (Rw[0][0] * r[0] + Rw[0][1] * r[1] + Rw[0][2] * r[2])) - p[0]
    y = (ow[1] + (Rw[1][0] * r[0] + Rw[1][1] * r[1] + Rw[1][2] * r[2])) - p[1]
    z = (ow[2] + (Rw[2][0] * r[0] + Rw[2][1] * r[1] + Rw[2][2] * r[2])) - p[2]
    return np.sqrt(x * x + y * y + z * z)


@njit(cache=True)
def _read(
    nf: NDArray[np.float64], ni: NDArray[np.int64], seen: NDArray[np.float64], k: int, end: int
) -> None:
    """Nodes k to end - 1's world positions as OpenSim 4.6 reads them, into their ``_R``
    columns: a tangent point keeps the position it had the first time the evaluation read it
    (a cached ``Point::getLocationInGround``, valid for the whole evaluation), while the
    wrapping of the next segment and the point where the force acts use its latest location in
    its body; a path point: its own. (One call for several nodes: numba counts the references
    to the arrays at every call.)"""
    for j in range(k, end):
        if ni[j, _KNOWN]:
            continue
        w, s = ni[j, _WRAP], ni[j, _SECOND]
        if seen[w, s, 3] == 0.0:
            seen[w, s, 3] = 1.0
            for i in range(3):
                seen[w, s, i] = nf[j, _P + i]
        for i in range(3):
            nf[j, _R + i] = seen[w, s, i]
        ni[j, _KNOWN] = 1


@njit(cache=True)
def _seen_length(
    nf: NDArray[np.float64], ni: NDArray[np.int64], seen: NDArray[np.float64], count: int
) -> float:
    """The path length as OpenSim's ``calcLengthAfterPathComputation`` reads it: the straight
    segments between the positions read and the paths on the wrap surfaces."""
    _read(nf, ni, seen, 0, count)
    return _read_length(nf, ni, 0, count)


@njit(cache=True)
def _read_length(nf: NDArray[np.float64], ni: NDArray[np.int64], a: int, z: int) -> float:
    """:func:`_seen_length` of the nodes a to z - 1, all read."""
    total = 0.0
    for k in range(a, z - 1):
        if ni[k, _WRAP] >= 0 and ni[k, _WRAP] == ni[k + 1, _WRAP]:
            total += nf[k + 1, _WL]
        else:
            total += _length(_row(nf, k + 1, _R), _row(nf, k, _R))
    return total


@njit(cache=True, inline="always")
def _move(nf: NDArray[np.float64], ni: NDArray[np.int64], j: int, k: int) -> None:
    """Node j = node k."""
    for c in range(_NF):
        nf[j, c] = nf[k, c]
    for c in range(_NI):
        ni[j, c] = ni[k, c]


@njit(cache=True)
def _drop(nf: NDArray[np.float64], ni: NDArray[np.int64], count: int, w: int) -> int:
    """Remove wrap w's tangent points; the new count."""
    j = 0
    for k in range(count):
        if ni[k, _WRAP] != w:
            if j != k:
                _move(nf, ni, j, k)
            j += 1
    return j


@njit(cache=True)
def _insert_tangents(
    nf: NDArray[np.float64],
    ni: NDArray[np.int64],
    count: int,
    at: int,
    b: int,
    poses: NDArray[np.float64],
    w: int,
    wi: int,
    r1: _T3,
    r2: _T3,
    length: float,
    R: NDArray[np.float64],
    o: NDArray[np.float64],
) -> int:
    """Insert the tangent points r1, r2 (wrap frame) of path wrap w (the muscle's wrap wi,
    fixed to body b at ``poses[w]``) before node ``at``; the new count."""
    for k in range(count - 1, at - 1, -1):
        _move(nf, ni, k + 2, k)
    for j in range(2):
        k = at + j
        r = r1 if j == 0 else r2
        for i in range(3):
            nf[k, _L + i] = (
                poses[w, i, 0] * r[0] + poses[w, i, 1] * r[1] + poses[w, i, 2] * r[2]
            ) + poses[w, i, 3]
        _put(nf, k, _P, _place(R, o, b, _row(nf, k, _L)))
        nf[k, _WL] = 0.0 if j == 0 else length
        ni[k, _BODY], ni[k, _SOURCE], ni[k, _WRAP] = b, -1, wi
        ni[k, _SECOND], ni[k, _KNOWN] = j, 0
    return count + 2


@njit(cache=True)
def _wrap_frame(
    frames_R: NDArray[np.float64],
    frames_o: NDArray[np.float64],
    i: int,
    b: int,
    poses: NDArray[np.float64],
    w: int,
    R: NDArray[np.float64],
    o: NDArray[np.float64],
) -> None:
    """The world orientation and origin of path wrap w's surface frame (fixed to body b at
    ``poses[w]``) into frame i."""
    for r in range(3):
        for c in range(3):
            frames_R[i, r, c] = (R[b, r, 0] * poses[w, 0, c] + R[b, r, 1] * poses[w, 1, c]) + R[
                b, r, 2
            ] * poses[w, 2, c]
        frames_o[i, r] = o[b, r] + (
            (R[b, r, 0] * poses[w, 0, 3] + R[b, r, 1] * poses[w, 1, 3])
            + R[b, r, 2] * poses[w, 2, 3]
        )


@njit(cache=True)
def _in_frame(Rw: _T33, ow: _T3, p: _T3) -> _T3:
    """Rw^T (p - ow)."""
    d0, d1, d2 = p[0] - ow[0], p[1] - ow[1], p[2] - ow[2]
    return (
        Rw[0][0] * d0 + Rw[1][0] * d1 + Rw[2][0] * d2,
        Rw[0][1] * d0 + Rw[1][1] * d1 + Rw[2][1] * d2,
        Rw[0][2] * d0 + Rw[1][2] * d1 + Rw[2][2] * d2,
    )


@njit(cache=True)
def _met(
    memo_f: NDArray[np.float64],
    memo_i: NDArray[np.int64],
    memos: int,
    wi: int,
    e0: _T3,
    e1: _T3,
) -> int:
    """The row of the wraps met of the muscle's wrap wi on the segment from e0 to e1 (world,
    the nodes' latest positions, exactly), or -1."""
    for h in range(memos):
        if memo_i[h, 0] != wi:
            continue
        same = True
        for i in range(3):
            if memo_f[h, i] != e0[i] or memo_f[h, 3 + i] != e1[i]:
                same = False
                break
        if same:
            return h
    return -1


@njit(cache=True, inline="always")
def _paths(
    work: Work,
    paths: Paths,
    R: NDArray[np.float64],
    o: NDArray[np.float64],
    q: NDArray[np.float64],
    local: NDArray[np.float64],
) -> tuple[int, int]:
    """The current path of every muscle (OpenSim's ``GeometryPath::computePath`` and
    ``applyWrapObjects``), muscle k's nodes, read, into ``work.nodes_f``, ``work.nodes_i``
    from row ``work.node_first[k]``: (muscles done, the path wrap whose surface failed or -1;
    then ``work.ends`` holds its segment's ends in its frame). One function for all the
    muscles: numba counts the references to every array of ``work`` and ``paths`` at each call
    of a function it cannot simplify, a third of the time of a path without wraps."""
    nf, ni, seen, active = work.nf, work.ni, work.seen, work.active
    memo_f, memo_i, ends = work.memo_f, work.memo_i, work.ends
    order, result = work.order, work.result
    frames_R, frames_o = work.frames_R, work.frames_o
    nodes_f, nodes_i, node_first = work.nodes_f, work.nodes_i, work.node_first
    point_coordinate, point_range, point_body = (
        paths.point_coordinate,
        paths.point_range,
        paths.point_body,
    )
    wrap_kind, wrap_body, poses, wrap_size = (
        paths.wrap_kind,
        paths.wrap_body,
        paths.wrap_pose,
        paths.wrap_size,
    )
    wrap_axis, wrap_sign, wrap_method = paths.wrap_axis, paths.wrap_sign, paths.wrap_method
    wrap_start, wrap_end, wrap_active = paths.wrap_start, paths.wrap_end, paths.wrap_active
    muscles = paths.muscle_points.shape[0] - 1
    node_first[0] = 0
    for m in range(muscles):
        p0, npts = paths.muscle_points[m], paths.muscle_points[m + 1] - paths.muscle_points[m]
        w0, nw = paths.muscle_wraps[m], paths.muscle_wraps[m + 1] - paths.muscle_wraps[m]
        count = 0
        for i in range(npts):
            j = p0 + i
            c = point_coordinate[j]
            if c < 0:
                active[i] = True
            else:
                x = q[c]
                lo, hi = point_range[j, 0], point_range[j, 1]
                active[i] = lo - CONDITIONAL_TOLERANCE <= x <= hi + CONDITIONAL_TOLERANCE
            if active[i]:
                b = point_body[j]
                at = _row(local, j, 0)
                p = _place(R, o, b, at)
                _put(nf, count, _P, p)
                _put(nf, count, _R, p)
                _put(nf, count, _L, at)
                nf[count, _WL] = 0.0
                ni[count, _BODY], ni[count, _SOURCE], ni[count, _WRAP] = b, i, -1
                ni[count, _SECOND], ni[count, _KNOWN] = 0, 1
                count += 1
        if nw > 0:  # the passes over the wraps
            single = nw == 1
            for i in range(nw):
                _wrap_frame(frames_R, frames_o, i, wrap_body[w0 + i], poses, w0 + i, R, o)
                seen[i, 0, 3] = seen[i, 1, 3] = 0.0
                order[i] = i
                result[i] = NO_WRAP
            memos = 0
            last = np.inf
            stop = False
            for kk in range(_passes(nw)):
                for i in range(nw):
                    wi = order[i]
                    w = w0 + wi
                    result[i] = NO_WRAP
                    count = _drop(nf, ni, count, wi)
                    if not wrap_active[w]:
                        continue
                    first = final = -1
                    for j in range(wrap_start[w], wrap_end[w] + 1):
                        if active[j]:
                            if first < 0:
                                first = j
                            final = j
                    if first < 0:  # (OpenSim ends the passes here)
                        stop = True
                        break
                    start = end = 0
                    for k in range(count):
                        if ni[k, _SOURCE] == first:
                            start = k
                            break
                    for k in range(count):
                        if ni[k, _SOURCE] == final:
                            end = k
                            break
                    Rw = _matrix(frames_R, wi)
                    ow = _row(frames_o, wi, 0)
                    kind, size = wrap_kind[w], _row(wrap_size, w, 0)
                    axis, sign, method = wrap_axis[w], wrap_sign[w], wrap_method[w]
                    best, least = -1, np.inf
                    best_r1 = best_r2 = (0.0, 0.0, 0.0)
                    best_len = 0.0
                    for k in range(start, end):
                        if ni[k, _WRAP] >= 0 and ni[k, _WRAP] == ni[k + 1, _WRAP]:
                            continue
                        e0, e1 = _row(nf, k, _P), _row(nf, k + 1, _P)
                        hit = _met(memo_f, memo_i, memos, wi, e0, e1)
                        if hit >= 0:
                            code, wlen = memo_i[hit, 1], memo_f[hit, _LEN]
                            r1, r2 = _row(memo_f, hit, _R1), _row(memo_f, hit, _R2)
                        else:
                            p1, p2 = _in_frame(Rw, ow, e0), _in_frame(Rw, ow, e1)
                            code, r1, r2, wlen = _surface(
                                kind, size, axis, sign, method, p1, p2, single
                            )
                            if code < 0:
                                for d in range(3):
                                    ends[0, d], ends[1, d] = p1[d], p2[d]
                                return m, w
                            if memos < memo_i.shape[0]:
                                memo_i[memos, 0], memo_i[memos, 1] = wi, code
                                for d in range(3):
                                    memo_f[memos, d] = e0[d]
                                    memo_f[memos, 3 + d] = e1[d]
                                    memo_f[memos, _R1 + d] = r1[d]
                                    memo_f[memos, _R2 + d] = r2[d]
                                memo_f[memos, _LEN] = wlen
                                memos += 1
                        result[i] = code
                        if code == MANDATORY_WRAP:
                            best, best_r1, best_r2, best_len = k + 1, r1, r2, wlen
                            break
                        if code == WRAPPED:
                            _read(nf, ni, seen, k, k + 2)
                            change = (
                                _gap(Rw, ow, r1, _row(nf, k, _R))
                                + wlen
                                + _gap(Rw, ow, r2, _row(nf, k + 1, _R))
                                - _length(_row(nf, k + 1, _R), _row(nf, k, _R))
                            )
                            if change < least:
                                best, least = k + 1, change
                                best_r1, best_r2, best_len = r1, r2, wlen
                    if best >= 0:
                        b = wrap_body[w]
                        count = _insert_tangents(
                            nf, ni, count, best, b, poses, w, wi, best_r1, best_r2, best_len, R, o
                        )
                if stop:
                    break
                length = _seen_length(nf, ni, seen, count)
                if abs(length - last) < WRAP_CONVERGENCE:
                    break
                last = length
                if kk == 0 and nw > 1:
                    if result[0] == NO_WRAP and result[1] == INSIDE_RADIUS:
                        order[0], order[1] = 1, 0
                        count = _drop(nf, ni, count, 0)
        _read(nf, ni, seen, 0, count)
        base = node_first[m]
        for k in range(count):
            for c in range(_NF):
                nodes_f[base + k, c] = nf[k, c]
            for c in range(_NI):
                nodes_i[base + k, c] = ni[k, c]
        node_first[m + 1] = base + count
    return muscles, -1


@njit(cache=True)
def lengths_and_jacobians(
    paths: Paths,
    R: NDArray[np.float64],
    o: NDArray[np.float64],
    J: NDArray[np.float64],
    q: NDArray[np.float64],
    local: NDArray[np.float64],
    dlocal: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], int, NDArray[np.float64]]:
    """(l (m,) m, dl/dq (m, n), failed, ends) of all the paths: the bodies' rotations R (nb, 3,
    3), origins o (nb, 3) m and frame Jacobians J (nb, 6, n) (local-world-aligned, linear rows
    first, in the independent coordinates; an empty (0, 6, 0) array: no dl/dq, (m, 0)), q the
    values the conditional points test (``Paths.point_coordinate``), the points' positions in
    their bodies ``local`` (P, 3) m and their derivatives ``dlocal`` (P, 3, n) (read for the
    moving points only). dl/dq is summed body by body: each end of a straight segment between
    two bodies pulls its body with f = -+e (6-vector (f, R x × f) on the frame Jacobian), and
    every end adds its own motion e . R dx/dq. ``failed``: -1, or the path wrap whose surface
    could not be computed (an ellipsoid's ``NOT_CONVERGED``), ``ends`` (2, 3) its segment's
    ends in its frame."""
    work = path_work(paths, R.shape[0], J.shape[2])
    return lengths_and_jacobians_into(work, paths, R, o, J, q, local, dlocal)


@njit(cache=True, inline="always")
def lengths_and_jacobians_into(
    work: Work,
    paths: Paths,
    R: NDArray[np.float64],
    o: NDArray[np.float64],
    J: NDArray[np.float64],
    q: NDArray[np.float64],
    local: NDArray[np.float64],
    dlocal: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], int, NDArray[np.float64]]:
    """:func:`lengths_and_jacobians` in the working arrays ``work`` (:func:`path_work`, made
    once for the paths, nb and n): returns its arrays ``work.lengths``, ``work.dl`` and
    ``work.ends``, which the next call overwrites."""
    m = paths.muscle_points.shape[0] - 1
    nb = R.shape[0]
    jacobians = J.shape[0] > 0
    n = J.shape[2]
    if work.dl.shape != (m, n) or work.pull.shape[0] != nb:
        raise ValueError("the path work arrays were made for other paths, bodies or coordinates")
    lengths, dl, pull, pulled = work.lengths, work.dl, work.pull, work.pulled
    dl[:] = 0.0
    _, failed = _paths(work, paths, R, o, q, local)
    if failed >= 0:
        return lengths, dl, failed, work.ends
    nf, ni, node_first = work.nodes_f, work.nodes_i, work.node_first
    point_moving = paths.point_moving
    for k in range(m):
        a, z = node_first[k], node_first[k + 1]
        lengths[k] = _read_length(nf, ni, a, z)
        if not jacobians:
            continue
        pull[:] = 0.0
        pulled[:] = False
        p0 = paths.muscle_points[k]
        for s in range(a, z - 1):
            if ni[s, _WRAP] >= 0 and ni[s, _WRAP] == ni[s + 1, _WRAP]:
                continue
            norm = _length(_row(nf, s + 1, _R), _row(nf, s, _R))
            if norm == 0:
                continue
            ex = (nf[s + 1, _R] - nf[s, _R]) / norm
            ey = (nf[s + 1, _R + 1] - nf[s, _R + 1]) / norm
            ez = (nf[s + 1, _R + 2] - nf[s, _R + 2]) / norm
            same = ni[s, _BODY] == ni[s + 1, _BODY]  # (between points of one body: no pull)
            for end in range(2):
                nd, sign = s + end, 2.0 * end - 1.0
                b = ni[nd, _BODY]
                if not same:
                    x0, x1, x2 = nf[nd, _L], nf[nd, _L + 1], nf[nd, _L + 2]
                    x = R[b, 0, 0] * x0 + R[b, 0, 1] * x1 + R[b, 0, 2] * x2
                    y = R[b, 1, 0] * x0 + R[b, 1, 1] * x1 + R[b, 1, 2] * x2
                    z = R[b, 2, 0] * x0 + R[b, 2, 1] * x1 + R[b, 2, 2] * x2
                    fx, fy, fz = sign * ex, sign * ey, sign * ez
                    pull[b, 0] += fx
                    pull[b, 1] += fy
                    pull[b, 2] += fz
                    pull[b, 3] += y * fz - z * fy
                    pull[b, 4] += z * fx - x * fz
                    pull[b, 5] += x * fy - y * fx
                    pulled[b] = True
                src = ni[nd, _SOURCE]
                if src >= 0 and point_moving[p0 + src]:
                    j = p0 + src
                    for c in range(n):
                        d0, d1, d2 = dlocal[j, 0, c], dlocal[j, 1, c], dlocal[j, 2, c]
                        acc = ex * (R[b, 0, 0] * d0 + R[b, 0, 1] * d1 + R[b, 0, 2] * d2)
                        acc += ey * (R[b, 1, 0] * d0 + R[b, 1, 1] * d1 + R[b, 1, 2] * d2)
                        acc += ez * (R[b, 2, 0] * d0 + R[b, 2, 1] * d1 + R[b, 2, 2] * d2)
                        dl[k, c] += sign * acc
        for b in range(nb):
            if pulled[b]:
                for c in range(n):
                    acc = 0.0
                    for r in range(6):
                        acc += pull[b, r] * J[b, r, c]
                    dl[k, c] += acc
    return lengths, dl, -1, work.ends


@njit(cache=True)
def path_nodes(
    paths: Paths,
    R: NDArray[np.float64],
    o: NDArray[np.float64],
    q: NDArray[np.float64],
    local: NDArray[np.float64],
) -> tuple[
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.float64],
    int,
    NDArray[np.float64],
]:
    """The current paths of all the muscles, node after node (the inputs as
    :func:`lengths_and_jacobians`'): (first node of each muscle (m + 1,), world position read
    (N, 3) m, latest world position (N, 3) m, body (N,), position in the body (N, 3) m, path
    point (index in the muscle's points; -1: a tangent point) (N,), wrap (index in the
    muscle's wraps; -1: none) (N,), length on the wrap surface before the node (N,) m, failed,
    ends) (``failed``, ``ends`` as :func:`lengths_and_jacobians`')."""
    m = paths.muscle_points.shape[0] - 1
    work = path_work(paths, R.shape[0], 0)
    done, failed = _paths(work, paths, R, o, q, local)
    first = np.zeros(m + 1, np.int64)
    first[: done + 1] = work.node_first[: done + 1]
    at = first[done]
    nodes_f, nodes_i = work.nodes_f, work.nodes_i
    nodes_f, nodes_i = nodes_f[:at], nodes_i[:at]
    return (
        first,
        nodes_f[:, _R : _R + 3].copy(),
        nodes_f[:, _P : _P + 3].copy(),
        nodes_i[:, _BODY].copy(),
        nodes_f[:, _L : _L + 3].copy(),
        nodes_i[:, _SOURCE].copy(),
        nodes_i[:, _WRAP].copy(),
        nodes_f[:, _WL].copy(),
        failed,
        work.ends,
    )
