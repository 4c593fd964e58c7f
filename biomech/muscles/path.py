"""Musculotendon paths on a skeleton: lengths l(q), moment arms r = -dl/dq, generalized forces.

A path runs through points fixed to bodies (origin, via points, insertion), points active only
while a coordinate is inside a range (``ConditionalPoint``), points whose location in their body
is a function of coordinates (``MovingPoint``), and it wraps over cylinders and spheres
(:mod:`biomech.muscles.path_wrap`) and ellipsoids (:mod:`biomech.muscles.path_ellipsoid`) of
the bodies, as OpenSim 4.6's ``GeometryPath`` computes it: the active points in order, then
every wrap object in turn on the segment (inside its point range) that it lengthens least,
repeated until the length changes by less than ``WRAP_CONVERGENCE``. The length is the sum of
the straight segments and of the paths on the wrap surfaces, with each tangent point where
OpenSim reads it: at its world position when an evaluation first reads it (OpenSim caches it),
although a later pass may move it in its body, where the next wrap and the tension's point of
action take it (``_Seen``; on Arm26's TRIlong, over three wraps, millimetres).

The moment arms come from the frame Jacobians of the bodies (Pinocchio) and the path's point
derivatives, not from differences: with e_s the unit vector of straight segment s from point
a_s to point b_s, and the tangent points on a wrap surface held fixed in its body (the path on
the surface carries the tension between them, so they add nothing: the envelope of the
shortest path),

    dl/dq = sum_s e_s . (dp_b/dq - dp_a/dq),   dp/dq = (J_v - [R x] J_w) J_phi (+ R dx/dq),

where J_v, J_w are the linear and angular rows of the body's frame Jacobian in the full joint
set, R x the point's offset from the body origin in world axes, J_phi = d phi / d q the
coupling (:mod:`biomech.coupling`) and dx/dq a moving point's own motion in its body; e_s runs
between the positions read, dp/dq is taken where the point is, and a segment between two points
of one body pulls on nothing (as OpenSim's ``produceForces``: only their own motion counts). The
moment arms are r = -dl/dq (OpenSim's ``computeMomentArm``), the lengthening speed is
dl/dt = (dl/dq) qd, and muscle forces F (tension, N) give the generalized forces of eq. 12-13

    Q = -(dl/dq)^T F = r^T F.

The evaluation is compiled: a model's paths are packed once into flat arrays (cached on the
model) and :func:`biomech.muscles.path_packed.lengths_and_jacobians` computes l and dl/dq of all
muscles from the bodies' placements and Jacobians, which this module takes from Pinocchio (with
J_phi), and the points' positions in their bodies, a moving point's evaluated here from its
coordinate functions; :func:`path_points`, :func:`wrapped` and :func:`path_loads` read the same
paths node by node (:func:`biomech.muscles.path_packed.path_nodes`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from math import sqrt
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from biomech.errors import BiomechError, InvalidInputError
from biomech.first_use import compiling
from biomech.muscles import path_ellipsoid, path_packed
from biomech.muscles.musculotendon import Musculotendon
from biomech.muscles.path_packed import CONDITIONAL_TOLERANCE as CONDITIONAL_TOLERANCE

if TYPE_CHECKING:
    from biomech.covariant.coupled import CoupledChain
    from biomech.models.model import Model
    from biomech.opensim.functions import Function


class PathError(BiomechError):
    """A path that cannot be evaluated (a wrap surface biomech does not compute)."""


@dataclass(frozen=True)
class CoordinateRef:
    """A coordinate a path point depends on: ``name`` (OpenSim's), the independent coordinate
    ``index`` into q, and ``function`` of it (None: the coordinate itself; a coupled coordinate
    is a function of an independent one)."""

    name: str
    index: int
    function: Function | None = None
    #: the velocity column of the coordinate when it differs from ``index`` (a model with a
    #: free-flyer base has nq = nv + 1); None: ``index``
    v_index: int | None = None

    @property
    def column(self) -> int:
        """The column of the coordinate in dl/dq (its velocity index)."""
        return self.index if self.v_index is None else self.v_index

    def value(self, q: np.ndarray) -> tuple[float, float]:
        """(value, d value / d q[index])."""
        x = float(q[self.index])
        if self.function is None:
            return x, 1.0
        f, d1, _ = self.function.eval(x)
        return float(f), float(d1)


@dataclass(frozen=True)
class PathPoint:
    """A point fixed to ``body`` at ``location`` (m, body frame)."""

    name: str
    body: str
    location: np.ndarray

    def local(self, q: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray | None]:
        """(location in the body (3,), its derivative by q (3, n) or None when fixed)."""
        return self.location, None


@dataclass(frozen=True)
class ConditionalPoint(PathPoint):
    """A point on the path only while ``coordinate`` is in ``range`` (OpenSim's
    ConditionalPathPoint, within ``CONDITIONAL_TOLERANCE``)."""

    coordinate: CoordinateRef
    range: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class MovingPoint(PathPoint):
    """A point whose body coordinates x, y, z are functions of coordinates (OpenSim's
    MovingPathPoint): ``functions[i]`` = (CoordinateRef, function of that coordinate)."""

    functions: tuple[tuple[CoordinateRef, Function], ...] = ()

    def local(self, q: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
        loc, d = np.empty(3), np.zeros((3, n))
        for i, (ref, f) in enumerate(self.functions):
            x, dx = ref.value(q)
            v, d1, _ = f.eval(x)
            loc[i] = v
            d[i, ref.column] += float(d1) * dx
        return loc, d


@dataclass(frozen=True)
class WrapObject:
    """A wrap surface fixed to ``body``: ``kind`` cylinder (``radius``, ``length`` along its z),
    sphere (``radius``) or ellipsoid (semi-axes ``dimensions`` along x, y, z), ``pose`` (4, 4)
    in the body, the active side ``axis``/``sign``
    (sign 0: all sides), ``active``; ``where`` names it in the model file."""

    name: str
    kind: str
    body: str
    pose: np.ndarray
    axis: int
    sign: int
    active: bool
    radius: float = 0.0
    length: float = 0.0
    dimensions: np.ndarray | None = None
    where: str = ""


@dataclass(frozen=True)
class PathWrap:
    """The path's use of a wrap object over its points ``start``..``end`` (1-based as in
    OpenSim; -1: the first / last point), with OpenSim's ``method`` (an ellipsoid's wrapping
    plane, :data:`~biomech.muscles.path_ellipsoid.METHODS`)."""

    name: str
    wrap: WrapObject
    start: int
    end: int
    where: str = ""
    method: str = "hybrid"


@dataclass(frozen=True)
class Path:
    """The points of a path in order and the wraps applied to it."""

    points: tuple
    wraps: tuple = ()

    @property
    def bodies(self) -> list[str]:
        """The bodies the path touches (points and wrap objects), in order of first use."""
        names = [p.body for p in self.points] + [w.wrap.body for w in self.wraps]
        return list(dict.fromkeys(names))


@dataclass(frozen=True)
class Muscle:
    """A musculotendon unit on a skeleton: its ``unit`` (:class:`Musculotendon`: kind, f_max,
    l_opt, l_slack, pennation, curves) and its ``path``; ``activation`` holds the activation
    dynamics properties the file sets (OpenSim's names, as
    :func:`biomech.muscles.activation.activation_rate` takes them), and the two OpenSim flags
    ``ignore_tendon_compliance`` and ``ignore_activation_dynamics``."""

    name: str
    unit: Musculotendon
    path: Path
    where: str = field(default="", compare=False)
    activation: Mapping[str, float] = field(default_factory=dict, compare=False)
    ignore_tendon_compliance: bool = False
    ignore_activation_dynamics: bool = False

    @property
    def kind(self) -> str:
        return self.unit.kind

    @property
    def f_max(self) -> float:
        """Maximum isometric force (N)."""
        return self.unit.f_max

    @property
    def l_opt(self) -> float:
        """Optimal fibre length (m)."""
        return self.unit.l_opt

    @property
    def l_slack(self) -> float:
        """Tendon slack length (m)."""
        return self.unit.l_slack

    @property
    def pennation(self) -> float:
        """Pennation angle at the optimal fibre length (rad)."""
        return self.unit.pennation


# -- evaluation ---------------------------------------------------------------------------


class _Kinematics:
    """Body poses and frame Jacobians (in the independent coordinates) at one q, on demand; a
    model without a coupling (a biomech URDF model) has q_full = q and J_phi = 1."""

    def __init__(self, model: Model, q: np.ndarray, jacobians: bool) -> None:
        self.model = model
        c = getattr(model, "coupling", None)
        if c is None:
            f, self.Jc = q, None
        else:
            f, d1, _ = c.values(q)
            self.Jc = c.jacobian_from(d1)
        if jacobians:
            pin.computeJointJacobians(model.pin, model.data, f)
        else:
            pin.forwardKinematics(model.pin, model.data, f)
        self.jacobians = jacobians
        self._cache: dict[str, tuple] = {}

    def frames(self, fids: Sequence[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R (k, 3, 3), o (k, 3), J (k, 6, n) local-world-aligned, linear rows first; (0, 6, 0)
        without Jacobians) of the Pinocchio frames ``fids``."""
        m = self.model
        k = len(fids)
        R, o = np.empty((k, 3, 3)), np.empty((k, 3))
        J = np.empty((k if self.jacobians else 0, 6, m.pin.nv if self.jacobians else 0))
        for b, fid in enumerate(fids):
            X = pin.updateFramePlacement(m.pin, m.data, fid)
            R[b], o[b] = X.rotation, X.translation
            if self.jacobians:
                Jf = pin.getFrameJacobian(m.pin, m.data, fid, pin.LOCAL_WORLD_ALIGNED)
                J[b] = Jf.reshape(6, -1)  # eigenpy gives a (6,) array when nv = 1
        if self.Jc is not None and self.jacobians:
            J = J @ self.Jc
        return R, o, J

    def body(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(R, o, J or None) of body ``name`` (:meth:`frames`)."""
        hit = self._cache.get(name)
        if hit is None:
            R, o, J = self.frames([self.model.pin.getFrameId(name)])
            hit = self._cache[name] = (R[0], o[0], J[0] if self.jacobians else None)
        return hit


@dataclass(frozen=True)
class _Packing:
    """A model's muscle paths packed for :mod:`biomech.muscles.path_packed`: the arrays, the
    bodies (names, Pinocchio frame ids), the points' locations (P, 3), the moving points
    (index, point), the coupled coordinates the conditional points test (their values follow
    q in the kernel's q), the path wraps in order, and the muscles packed."""

    paths: path_packed.Paths
    bodies: list[str]
    frames: list[int]
    locations: np.ndarray
    moving: list[tuple[int, MovingPoint]]
    conditions: list[CoordinateRef]
    wraps: list[PathWrap]
    muscles: tuple[Muscle, ...]


def _packing(model: Model) -> _Packing:
    """The packing of ``model``'s muscles (cached on the model while its muscles are the same)."""
    muscles = tuple(_muscles(model))
    pk = model.__dict__.get("_path_packing")
    if pk is not None and len(pk.muscles) == len(muscles):
        if all(a is b for a, b in zip(pk.muscles, muscles, strict=True)):
            return pk
    pk = model.__dict__["_path_packing"] = _pack(model, muscles)
    return pk


def _pack(model: Model, muscles: tuple[Muscle, ...]) -> _Packing:
    bodies = list(dict.fromkeys(b for m in muscles for b in m.path.bodies))
    body = {name: i for i, name in enumerate(bodies)}
    nq = model.pin.nq
    points = [p for m in muscles for p in m.path.points]
    wraps = [pw for m in muscles for pw in m.path.wraps]
    conditions: list[CoordinateRef] = []
    coordinate, ranges = np.full(len(points), -1, np.int64), np.zeros((len(points), 2))
    for j, p in enumerate(points):
        if isinstance(p, ConditionalPoint):
            ref = p.coordinate
            if ref.function is None:
                coordinate[j] = ref.index
            else:
                coordinate[j] = nq + len(conditions)
                conditions.append(ref)
            ranges[j] = p.range
    kind, size = np.empty(len(wraps), np.int64), np.zeros((len(wraps), 3))
    start, end = np.empty(len(wraps), np.int64), np.empty(len(wraps), np.int64)
    for i, pw in enumerate(wraps):
        w = pw.wrap
        if w.kind not in path_packed.KINDS or (w.kind == "ellipsoid" and w.dimensions is None):
            raise PathError(
                f"{pw.where}: wraps over Wrap{w.kind.capitalize()} {w.name!r}, which biomech "
                "does not compute (it computes WrapCylinder, WrapSphere and WrapEllipsoid)"
            )
        kind[i] = path_packed.KINDS[w.kind]
        size[i] = (
            w.dimensions
            if w.dimensions is not None and kind[i] == path_packed.ELLIPSOID
            else (w.radius, w.length, 0.0)
        )
    at = 0
    for m in muscles:
        n = len(m.path.points)
        for pw in m.path.wraps:
            lo = pw.start - 1 if pw.start >= 1 else 0
            hi = pw.end - 1 if pw.end >= 1 else n - 1
            if not 0 <= lo <= hi < n:
                raise PathError(
                    f"{pw.where or m.name}: the wrap's points {pw.start}..{pw.end} must be "
                    f"point numbers 1 to {n} in order (-1: the first / last point)"
                )
            start[at], end[at] = lo, hi
            at += 1
    paths = path_packed.Paths(
        muscle_points=np.cumsum([0] + [len(m.path.points) for m in muscles], dtype=np.int64),
        muscle_wraps=np.cumsum([0] + [len(m.path.wraps) for m in muscles], dtype=np.int64),
        point_body=np.array([body[p.body] for p in points], np.int64),
        point_moving=np.array([isinstance(p, MovingPoint) for p in points], np.bool_),
        point_coordinate=coordinate,
        point_range=ranges,
        wrap_kind=kind,
        wrap_body=np.array([body[pw.wrap.body] for pw in wraps], np.int64),
        wrap_pose=np.array([pw.wrap.pose for pw in wraps], np.float64).reshape(-1, 4, 4),
        wrap_size=size,
        wrap_axis=np.array([pw.wrap.axis for pw in wraps], np.int64),
        wrap_sign=np.array([pw.wrap.sign for pw in wraps], np.int64),
        wrap_method=np.array([path_ellipsoid.METHODS.index(pw.method) for pw in wraps], np.int64),
        wrap_start=start,
        wrap_end=end,
        wrap_active=np.array([pw.wrap.active for pw in wraps], np.bool_),
    )
    return _Packing(
        paths,
        bodies,
        [model.pin.getFrameId(name) for name in bodies],
        np.array([p.location for p in points], np.float64).reshape(-1, 3),
        [(j, p) for j, p in enumerate(points) if isinstance(p, MovingPoint)],
        conditions,
        wraps,
        muscles,
    )


def _inputs(model: Model, q: ArrayLike, jacobians: bool) -> tuple[_Packing, tuple[np.ndarray, ...]]:
    """The packing and the kernels' inputs at q: R, o, J (empty without ``jacobians``), the
    values the conditional points test, the points' positions in their bodies and their
    derivatives (the moving points' evaluated here)."""
    pk = _packing(model)
    q = _q(model, q)
    n = model.nv if jacobians else 0
    R, o, J = _Kinematics(model, q, jacobians).frames(pk.frames)
    x = q
    if pk.conditions:
        x = np.concatenate((q, [ref.value(q)[0] for ref in pk.conditions]))
    local = pk.locations
    dlocal = np.zeros((len(local) if pk.moving else 0, 3, n))
    if pk.moving:
        local = local.copy()
        for j, p in pk.moving:
            local[j], d = p.local(q, model.nv)
            if jacobians:
                dlocal[j] = d
    return pk, (R, o, J, x, local, dlocal)


def _failed(pk: _Packing, w: int, ends: np.ndarray) -> BiomechError:
    """The error of path wrap w, an ellipsoid whose kernel failed on the segment ``ends`` (2, 3)
    (its frame): :func:`~biomech.muscles.path_ellipsoid.ellipsoid_error` of that failure."""
    p = pk.paths
    code, r1, r2, _ = path_ellipsoid.ellipsoid_kernel(
        ends[0], ends[1], p.wrap_size[w], p.wrap_axis[w], p.wrap_sign[w], p.wrap_method[w]
    )
    return path_ellipsoid.ellipsoid_error(code, p.wrap_size[w], r1, r2)


def _evaluate(model: Model, q: ArrayLike, jacobians: bool) -> tuple[np.ndarray, np.ndarray]:
    """(l (m,), dl/dq (m, n)): dl/dq as in the module doc, summed body by body
    (:func:`biomech.muscles.path_packed.lengths_and_jacobians`)."""
    pk, args = _inputs(model, q, jacobians)
    with compiling("the muscle path kernels", path_packed.lengths_and_jacobians):
        lengths, dl, failed, ends = path_packed.lengths_and_jacobians(pk.paths, *args)
    if failed >= 0:
        raise _failed(pk, failed, ends)
    return lengths, dl


@dataclass(frozen=True)
class _Current:
    """A muscle's current path at one q: its active points and wrap tangent points in order,
    at the world positions OpenSim reads (``p`` (k, 3) m) and at their latest (``latest``),
    their bodies, positions in the bodies (k, 3) m, path points (index in the path's points,
    -1: a tangent point), wraps (index in the path's wraps, -1: none) and the lengths on the
    wrap surfaces before them (m)."""

    p: np.ndarray
    latest: np.ndarray
    body: list[str]
    local: np.ndarray
    source: np.ndarray
    wrap: np.ndarray
    wrap_length: np.ndarray


def _current_paths(model: Model, q: ArrayLike) -> list[_Current]:
    """The current path of every muscle at q (:func:`biomech.muscles.path_packed.path_nodes`)."""
    pk, (R, o, _, x, local, _) = _inputs(model, q, False)
    with compiling("the muscle path kernels", path_packed.path_nodes):
        first, p, latest, body, where, source, wrap, wlen, failed, ends = path_packed.path_nodes(
            pk.paths, R, o, x, local
        )
    if failed >= 0:
        raise _failed(pk, failed, ends)
    out = []
    for a, b in zip(first, first[1:], strict=False):
        names = [pk.bodies[i] for i in body[a:b]]
        out.append(
            _Current(p[a:b], latest[a:b], names, where[a:b], source[a:b], wrap[a:b], wlen[a:b])
        )
    return out


def _norm(v: np.ndarray) -> float:
    return sqrt(float(v @ v))


def _muscles(model: Model) -> Sequence[Muscle]:
    muscles = getattr(model, "muscles", None)
    if not muscles:
        raise InvalidInputError(
            f"model {model.name!r} has no muscles (biomech.load('arm7'), 'body' and 'leg2' "
            "carry them, a URDF with a .muscles.toml beside it, or an OpenSim model with "
            "muscles, biomech.opensim.read)"
        )
    return muscles


def _q(model: Model, q: ArrayLike) -> np.ndarray:
    # biomech.dynamics dispatches a coupled model to biomech.coupling; importing that here
    # first, in a process that has not read an OpenSim file, is a circular import
    from biomech.dynamics import configuration

    return configuration(model, q)


def path_points(model: Model, q: ArrayLike) -> list[NDArray[np.float64]]:
    """The current path of every muscle at q: its active points and wrap tangent points in
    order, world positions (k, 3) in m (the path on a wrap surface runs between two tangent
    points)."""
    return [c.p for c in _current_paths(model, q)]


def wrapped(model: Model, q: ArrayLike) -> NDArray[np.bool_]:
    """(m,) bool: which muscles wrap over a surface at q."""
    return np.array([bool(np.any(c.wrap >= 0)) for c in _current_paths(model, q)])


def path_lengths(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """Musculotendon lengths l(q) (m,) of ``model.muscles`` at the coordinates q (m)."""
    return _evaluate(model, q, False)[0]


def length_jacobian(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """dl/dq (m, nv) in the independent coordinates (m/rad or m/m), analytic (module doc)."""
    return _evaluate(model, q, True)[1]


def moment_arms(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """Moment arms r = -dl/dq (m, nv) (m for rotational coordinates, dimensionless for
    translational ones), OpenSim's sign: a muscle that shortens as q grows has r > 0."""
    return -length_jacobian(model, q)


def lengthening_speeds(model: Model, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
    """dl/dt = (dl/dq) v (m,) in m/s, v the coordinate velocities."""
    from biomech.dynamics import vector

    return length_jacobian(model, q) @ vector(v, model.nv, "v (coordinate velocities)")


#: the routes of :func:`generalized_forces`
ENGINES = ("moment_arms", "pinocchio", "covariant")


def generalized_forces(
    model: Model, q: ArrayLike, forces: ArrayLike, engine: str = "moment_arms"
) -> NDArray[np.float64]:
    """Q = -(dl/dq)^T F (nv,) of the muscle tensions ``forces`` (m,) N (eq. 12-13), N m or N
    per coordinate. ``engine``: ``"moment_arms"`` (r^T F), or the forces the paths apply to
    the bodies (:func:`path_loads`) mapped to the coordinates by Pinocchio's inverse dynamics
    with external forces (``"pinocchio"``) or by the covariant engine's eq. 12
    (``"covariant"``), through the coupling J_phi^T, plus the moving points' own term."""
    if engine not in ENGINES:
        raise InvalidInputError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    F = np.asarray(forces, dtype=float)
    m = len(_muscles(model))
    if F.shape != (m,) or not np.all(np.isfinite(F)):
        raise InvalidInputError(
            f"forces must be {m} finite muscle tensions (N), got shape {F.shape}"
        )
    if engine == "moment_arms":
        return moment_arms(model, q).T @ F
    q = _q(model, q)
    loads, own = path_loads(model, q, F)
    c = getattr(model, "coupling", None)
    if engine == "pinocchio":
        qf = q if c is None else c.phi(q)
        pm, data = model.pin, model.data
        pin.forwardKinematics(pm, data, qf)
        fext = [pin.Force.Zero() for _ in range(pm.njoints)]
        for body, local, force in loads:
            fid = pm.getFrameId(body)
            X = pin.updateFramePlacement(pm, data, fid)
            p = X.act(local)
            jid = pm.frames[fid].parentJoint
            fext[jid] += data.oMi[jid].actInv(pin.Force(force, np.cross(p, force)))
        zero = np.zeros(pm.nv)
        tau = pin.rnea(pm, data, qf, zero, zero) - pin.rnea(pm, data, qf, zero, zero, fext)
        return (tau if c is None else c.jacobian(q).T @ tau) + own
    cc = _covariant_chain(model)
    qf = cc.coupling.phi(q)
    Q = np.zeros(cc.coupling.n_full)
    for body, local, force in loads:
        Q += cc.chain.point_force(qf, body, force, point=local)
    return cc.coupling.jacobian(q).T @ Q + own


def _covariant_chain(model: Model) -> CoupledChain:
    """The covariant engine's chain of ``model`` (cached on it): a coupled model's own
    coupling, or the identity coupling of a fixed-base URDF model's joints."""
    from biomech.covariant.coupled import CoupledChain

    cc = model.__dict__.get("_covariant_chain")
    if cc is not None:
        return cc
    if getattr(model, "coupling", None) is not None:
        cc = CoupledChain.from_model(model)  # type: ignore[arg-type]  # it has a coupling
    else:
        if getattr(model, "floating", False):
            raise InvalidInputError(
                f"model {model.name!r} has a floating base; the covariant engine route of "
                "generalized_forces takes fixed-base models (use engine='pinocchio')"
            )
        from biomech.coupling import Coupling
        from biomech.covariant.chain import Chain
        from biomech.opensim.functions import Linear

        names = model.joint_names
        n = len(names)
        identity = Coupling(
            names, names, range(n), [Linear(1.0, 0.0)] * n, model.lower, model.upper, np.zeros(n)
        )
        cc = CoupledChain(Chain.from_urdf_string(model.urdf_text), identity)
    model.__dict__["_covariant_chain"] = cc
    return cc


def path_loads(
    model: Model, q: ArrayLike, forces: ArrayLike
) -> tuple[list[tuple[str, np.ndarray, np.ndarray]], NDArray[np.float64]]:
    """What the tensions ``forces`` (m,) N do at q: the forces on the bodies, (body, point in
    the body (3,) m, force in world axes (3,) N) at both ends of every straight segment (each
    end pulled towards the other), and the generalized force (nv,) of the moving points' own
    motion in their bodies (-F e . R dx/dq), which no body force carries."""
    muscles = _muscles(model)
    F = np.asarray(forces, dtype=float)
    q = _q(model, q)
    kin = _Kinematics(model, q, False)
    loads: list[tuple[str, np.ndarray, np.ndarray]] = []
    own = np.zeros(model.nv)
    for muscle, f, c in zip(muscles, F, _current_paths(model, q), strict=True):
        for k in range(len(c.p) - 1):
            if c.wrap[k] >= 0 and c.wrap[k] == c.wrap[k + 1]:
                continue
            norm = _norm(c.p[k + 1] - c.p[k])
            if norm == 0:  # coincident points pull nowhere (no length change either)
                continue
            e = (c.p[k + 1] - c.p[k]) / norm
            if c.body[k] != c.body[k + 1]:
                loads.append((c.body[k], c.local[k], f * e))
                loads.append((c.body[k + 1], c.local[k + 1], -f * e))
            for nd, s in ((k, 1.0), (k + 1, -1.0)):
                point = muscle.path.points[c.source[nd]] if c.source[nd] >= 0 else None
                if isinstance(point, MovingPoint):
                    dlocal = point.local(q, model.nv)[1]
                    own += s * f * (e @ (kin.body(c.body[nd])[0] @ dlocal))
    return loads, own
