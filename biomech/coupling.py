"""Coupled coordinates: a model whose full joint vector is a function of fewer coordinates.

    q_full = phi(q),   qd_full = J(q) qd,   qdd_full = J(q) qdd + Jd(q, qd) qd,   J = d phi / d q

Each full joint (a 1-DOF revolute or prismatic joint of the Pinocchio model) is a scalar
function of one independent coordinate: q_full[i] = f_i(q[k_i]) (URDF mimic joints: f linear;
OpenSim: the TransformAxis and CoordinateCouplerConstraint functions). J is then one entry per
row, J[i, k_i] = f_i'(q[k_i]), and (Jd qd)[i] = f_i''(q[k_i]) qd[k_i]^2.

The Lagrangian of the full model pulled back to q gives the equations of motion in the
independent coordinates (virtual work: tau . dq = tau_full . J dq):

    M(q) = J^T M_full(phi) J,                                   (mass matrix)
    tau(q, qd, qdd) = J^T tau_full(phi, J qd, J qdd + Jd qd),   (inverse dynamics)
    g(q) = J^T g_full(phi),   C(q, qd) = J^T (C_full J + M_full Jd),

with C Christoffel-consistent (M_dot = C + C^T) when C_full is. :class:`CoupledModel` is a
:class:`biomech.Model` whose ``q``, ``v``, ``a`` are the independent coordinates; the functions
of :mod:`biomech.dynamics` dispatch here for it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numba import njit

import biomech.dynamics as _dyn
from biomech import validate
from biomech.errors import InvalidInputError, UnknownFrameError, URDFError
from biomech.first_use import compiling
from biomech.models.model import Model
from biomech.opensim import functions as fn
from biomech.tree import Tree, rnea_into, subtract_wrenches_into, world_into

if TYPE_CHECKING:
    from biomech.opensim.reader import Document


class Coupling:
    """q_full = phi(q): ``names`` (the independent coordinates), ``full_names`` (the 1-DOF
    joints of the full model), ``index[i]`` (the independent coordinate of full joint i) and
    ``functions[i]`` (an object with ``eval(x) -> (f, f', f'')``, e.g. the functions of
    :mod:`biomech.opensim.functions`). ``lower``/``upper``/``default`` are the independent
    coordinates' ranges and defaults (rad or m)."""

    def __init__(self, names, full_names, index, functions, lower, upper, default):
        self.names = list(names)
        self.full_names = list(full_names)
        self.index = np.asarray(index, dtype=int)
        self.functions = list(functions)
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.default = np.asarray(default, dtype=float)
        n = len(self.names)
        if len(self.functions) != len(self.full_names) or self.index.shape != (
            len(self.full_names),
        ):
            raise InvalidInputError("a coupling needs one function and one index per full joint")
        if self.index.size and (self.index.min() < 0 or self.index.max() >= n):
            raise InvalidInputError(
                f"coupling indices must be in [0, {n}), got {self.index.tolist()}"
            )
        self.identity = np.array([bool(getattr(f, "is_identity", False)) for f in self.functions])
        self._coupled = np.flatnonzero(~self.identity).tolist()

    @property
    def n(self) -> int:
        return len(self.names)

    @property
    def n_full(self) -> int:
        return len(self.full_names)

    def values(self, q):
        """(f, f', f'') of every full joint at q: ``q`` (..., n) -> three (..., n_full)."""
        q = np.asarray(q, dtype=float)
        x = q[..., self.index]
        f, d1, d2 = x.copy(), np.ones_like(x), np.zeros_like(x)  # identity couplings
        if x.ndim == 1:  # one state: the functions' scalar path
            xs = x.tolist()
            for i in self._coupled:
                f[i], d1[i], d2[i] = self.functions[i].eval(xs[i])
            return f, d1, d2
        tab = self._table()
        cols = np.asarray(self._coupled, dtype=int)[tab.table]
        if cols.size:
            xs = x[..., cols]
            flat = tab.eval(xs.reshape(-1, cols.size).T)  # the table takes (functions, frames)
            f[..., cols], d1[..., cols], d2[..., cols] = (y.T.reshape(xs.shape) for y in flat)
        for j in tab.rest:
            i = self._coupled[j]
            f[..., i], d1[..., i], d2[..., i] = self.functions[i].eval(x[..., i])
        return f, d1, d2

    def _table(self) -> _Table:
        tab = self.__dict__.get("_tab")
        if tab is None:
            tab = self.__dict__["_tab"] = _Table([self.functions[i] for i in self._coupled])
        return tab

    def phi(self, q) -> np.ndarray:
        """q_full = phi(q)."""
        return self.values(q)[0]

    def jacobian_from(self, d1) -> np.ndarray:
        """J (n_full, n) from the first derivatives ``d1`` (n_full,)."""
        J = np.zeros((self.n_full, self.n))
        J[np.arange(self.n_full), self.index] = d1
        return J

    def jacobian(self, q) -> np.ndarray:
        """J = d phi / d q, (n_full, n)."""
        return self.jacobian_from(self.values(q)[1])

    def state(self, q, qd, qdd=None):
        """(q_full, J, qd_full, bias) with qd_full = J qd and bias = Jd qd; plus
        qdd_full = J qdd + Jd qd when ``qdd`` is given."""
        f, d1, d2 = self.values(q)
        qd = np.asarray(qd, dtype=float)
        x_d = qd[self.index]
        bias = d2 * x_d * x_d
        J = self.jacobian_from(d1)
        qd_full = d1 * x_d
        if qdd is None:
            return f, J, qd_full, bias
        return f, J, qd_full, bias, d1 * np.asarray(qdd, dtype=float)[self.index] + bias

    def to_dict(self, function_to_dict) -> dict:
        """Plain data for a sidecar file (``function_to_dict`` turns one function into data)."""
        return {
            "coordinates": [
                {"name": n, "lower": float(lo), "upper": float(hi), "default": float(d)}
                for n, lo, hi, d in zip(
                    self.names, self.lower, self.upper, self.default, strict=True
                )
            ],
            "joints": [
                {"joint": j, "coordinate": self.names[k], "function": function_to_dict(f)}
                for j, k, f in zip(self.full_names, self.index, self.functions, strict=True)
            ],
        }

    @classmethod
    def from_dict(cls, data: dict, function_from_dict) -> Coupling:
        """The inverse of :meth:`to_dict`."""
        coords = data["coordinates"]
        names = [c["name"] for c in coords]
        pos = {n: i for i, n in enumerate(names)}
        joints = data["joints"]
        for j in joints:
            if j["coordinate"] not in pos:
                raise InvalidInputError(
                    f"coupling of joint {j['joint']!r} names coordinate {j['coordinate']!r}, "
                    f"which is not one of the coordinates {names}"
                )
        return cls(
            names,
            [j["joint"] for j in joints],
            [pos[j["coordinate"]] for j in joints],
            [function_from_dict(j["function"]) for j in joints],
            [c["lower"] for c in coords],
            [c["upper"] for c in coords],
            [c["default"] for c in coords],
        )


class _Table:
    """Functions of one coordinate that are tables of cubics (:class:`~biomech.opensim.
    functions.Pieces`), evaluated together by a compiled kernel: ``table`` (the positions in
    ``functions`` of those that are, in the order :meth:`eval` takes them) and ``rest`` (the
    others). Table function j's search points are ``points[start[j]:start[j + 1]]``; with r
    of them at or below x, row ``start[j] + j + r`` of ``rows`` holds its segment there:
    origin, a0, a1, a2, a3, 2 a2, OpenSim's scalar path (1.0 or 0.0), scale. Where OpenSim
    takes its scalar path (within ``ROUNDOFF`` of an end knot, or on a knot) the kernel says
    so and the function's own ``eval`` gives the number; elsewhere the numbers are those of
    each function's ``eval``."""

    def __init__(self, functions: list) -> None:
        tables = []  # (position, pieces, search) of the functions that are tables
        for j, f in enumerate(functions):
            p = getattr(f, "pieces", lambda: None)()
            search = None if p is None else _search_knots(p.knots)
            if p is not None and search is not None:
                tables.append((j, p, search))
        self.table = [j for j, _, _ in tables]
        self.rest = [j for j in range(len(functions)) if j not in self.table]
        self.functions = [functions[j] for j in self.table]
        sizes = [s[0].size for _, _, s in tables]
        self.start = np.r_[0, np.cumsum(sizes, dtype=np.int64)].astype(np.int64)
        self.points = np.concatenate([s[0] for _, _, s in tables] + [np.zeros(0)])
        self.rows = np.zeros((self.points.size + len(tables), 8))
        for t, (_, p, (_, segment, scalar)) in enumerate(tables):
            rows = slice(self.start[t] + t, self.start[t + 1] + t + 1)
            a = p.a[:, segment]
            scale = np.full(segment.size, p.scale)
            self.rows[rows] = np.column_stack((p.origin[segment], *a, 2.0 * a[2], scalar, scale))

    def eval(self, x: np.ndarray):
        """(f, f', f'') of the table's functions at ``x`` (len(table), T)."""
        x = np.ascontiguousarray(x, dtype=float)
        f, d1, d2, fix = _table_eval(self.points, self.start, self.rows, x)
        for i in zip(*np.nonzero(fix), strict=True):
            f[i], d1[i], d2[i] = self.functions[i[0]].eval(float(x[i]))
        return f, d1, d2


@njit(cache=True, inline="always")
def _piece(points, start, rows, j, x):
    """(f, f', f'', OpenSim's scalar path) of table function j at x: the segment found by
    a binary search of its points (numpy's searchsorted, side right), then
    f = a0 + dx (a1 + dx (a2 + dx a3)), f' = a1 + dx (2 a2 + 3 dx a3), f'' = 2 a2 + 6 dx a3,
    each times the scale, in the order of :meth:`~biomech.opensim.functions.Function.eval`."""
    lo, hi = start[j], start[j + 1]
    while lo < hi:
        mid = (lo + hi) >> 1
        if points[mid] <= x:
            lo = mid + 1
        else:
            hi = mid
    r = lo + j
    a0, a1, a2, a3 = rows[r, 1], rows[r, 2], rows[r, 3], rows[r, 4]
    b2, scale = rows[r, 5], rows[r, 7]
    dx = x - rows[r, 0]
    f = ((a3 * dx + a2) * dx + a1) * dx + a0
    d1 = ((3.0 * dx) * a3 + b2) * dx + a1
    d2 = (6.0 * dx) * a3 + b2
    return f * scale, d1 * scale, d2 * scale, rows[r, 6] != 0.0 or dx == 0.0


@njit(cache=True)
def _table_eval(points, start, rows, x):
    """(f, f', f'', OpenSim's scalar path) (each (n, T)) of the n table functions at x (n, T)."""
    n, T = x.shape
    f, d1, d2 = np.empty((n, T)), np.empty((n, T)), np.empty((n, T))
    fix = np.zeros((n, T), dtype=np.bool_)
    for j in range(n):
        for t in range(T):
            f[j, t], d1[j, t], d2[j, t], fix[j, t] = _piece(points, start, rows, j, x[j, t])
    return f, d1, d2, fix


def _search_knots(knots: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(points, segment, scalar) for :class:`_Table`: with i the number of ``points`` at or
    below x, x is on segment ``segment[i]`` of the knots, and OpenSim's evaluation takes its
    scalar path (x within ``ROUNDOFF`` of an end knot) where ``scalar[i]``; interior knots
    hit exactly are left to the caller (dx = 0). None when the knots are too close for that
    (then the function's own ``eval`` is used)."""
    n = knots.size
    if n == 0:
        return np.zeros(0), np.zeros(1, int), np.zeros(1, bool)
    first, last = knots[0], knots[-1]
    points = np.r_[
        first,
        np.nextafter(first + fn.ROUNDOFF, np.inf),
        knots[1:-1],
        last - fn.ROUNDOFF,
        np.nextafter(last, np.inf),
    ]
    if n < 2 or np.any(np.diff(points) <= 0):
        return None
    segment = np.r_[0, 1, np.arange(1, n), n - 1, n]
    scalar = np.zeros(n + 3, bool)
    scalar[[1, n + 1]] = True
    return points, segment, scalar


class CoupledModel(Model):
    """A :class:`biomech.Model` whose coordinates are the independent ones of ``coupling``:
    ``q``, ``v``, ``a`` and ``tau`` have ``coupling.n`` entries (``coordinate_names``); the
    Pinocchio model ``pin`` is the full joint set. ``markers``: name -> (body frame, offset (3,)
    in it, m). ``gravity`` (3,), m/s^2, replaces Pinocchio's default when given."""

    def __init__(
        self,
        urdf_path,
        coupling: Coupling,
        name=None,
        markers=None,
        gravity=None,
        *,
        text: str | None = None,
    ):
        super().__init__(urdf_path, name, text=text)
        joints = list(self.pin.names[1:])
        if any(j.nq != 1 or j.nv != 1 for j in self.pin.joints[1:]):
            raise URDFError(
                f"{self.name}: a coupled model is made of 1-DOF joints (revolute or prismatic)"
            )
        if sorted(joints) != sorted(coupling.full_names):
            raise URDFError(
                f"{self.name}: the coupling names joints {sorted(coupling.full_names)} but the "
                f"URDF has {sorted(joints)}"
            )
        # the full joints in Pinocchio's order (idx_q of each)
        order = [self.pin.joints[self.pin.getJointId(j)].idx_q for j in coupling.full_names]
        perm = np.argsort(order)
        self.coupling = Coupling(
            coupling.names,
            [coupling.full_names[i] for i in perm],
            coupling.index[perm],
            [coupling.functions[i] for i in perm],
            coupling.lower,
            coupling.upper,
            coupling.default,
        )
        self.markers = dict(markers or {})
        for m, (frame, _) in self.markers.items():
            if not self.pin.existFrame(frame):
                raise URDFError(
                    f"{self.name}: marker {m!r} is on frame {frame!r}, not in the model"
                )
        if gravity is not None:
            self.pin.gravity = pin.Motion(np.asarray(gravity, float), np.zeros(3))
        #: OpenSim's motion type of each coordinate ("rotational", "translational", "coupled"),
        #: when the model comes from an .osim file or its sidecars
        self.motion_types: dict[str, str] = {}
        #: the parsed .osim document (:func:`biomech.opensim.read`), None for a URDF
        self.osim: Document | None = None
        #: the model's muscles (:func:`biomech.opensim.read`, read on first use; or the
        #: ``.muscles.toml`` beside the URDF), None when it has none
        self.muscles = None

    @property
    def nq(self) -> int:
        return self.coupling.n

    @property
    def nv(self) -> int:
        return self.coupling.n

    @property
    def coordinate_names(self) -> list[str]:
        return list(self.coupling.names)

    @property
    def lower(self) -> np.ndarray:
        return self.coupling.lower.copy()

    @property
    def upper(self) -> np.ndarray:
        return self.coupling.upper.copy()

    def joint_index(self, name: str) -> int:
        """Index of coordinate ``name`` into q."""
        if name not in self.coupling.names:
            raise UnknownFrameError(
                f"model {self.name!r} has no coordinate {name!r}; its coordinates are: "
                f"{', '.join(self.coupling.names)}"
            )
        return self.coupling.names.index(name)

    def neutral(self) -> np.ndarray:
        """The coordinates' defaults, moved into their ranges."""
        return np.clip(self.coupling.default, self.coupling.lower, self.coupling.upper)

    def random_q(self, rng: np.random.Generator) -> np.ndarray:
        """Coordinates drawn uniformly inside their ranges ([-1, 1] where a range is open)."""
        lo, hi = self.coupling.lower, self.coupling.upper
        return rng.uniform(np.where(np.isfinite(lo), lo, -1.0), np.where(np.isfinite(hi), hi, 1.0))

    def marker_positions(self, q) -> np.ndarray:
        """Positions (n_markers, 3) of ``markers`` in the world (ground) frame at q (m)."""
        qf = self.coupling.phi(configuration(self, q))
        pin.framesForwardKinematics(self.pin, self.data, qf)
        out = np.empty((len(self.markers), 3))
        for i, (frame, offset) in enumerate(self.markers.values()):
            out[i] = self.data.oMf[self.pin.getFrameId(frame)].act(np.asarray(offset, float))
        return out


# -- the dynamics of biomech.dynamics in the independent coordinates ---------------------------


def configuration(model: CoupledModel, q, check_limits: bool = False) -> np.ndarray:
    """A validated q of the independent coordinates (shape (n,), finite, optionally inside
    the coordinate ranges)."""
    q = validate.vector(q, model.nq, f"q of model {model.name!r}")
    if check_limits:
        c = model.coupling
        validate.within_limits(
            q, c.lower, c.upper, c.names, f"q of model {model.name!r}", "coordinate ranges"
        )
    return q


def _qv(model, q, v, check_limits):
    return configuration(model, q, check_limits), validate.vector(
        v, model.nv, "v (coordinate velocities)"
    )


def mass_matrix(model: CoupledModel, q, check_limits: bool = False) -> np.ndarray:
    """M(q) = J^T M_full(phi(q)) J, (n, n)."""
    q = configuration(model, q, check_limits)
    f, d1, _ = model.coupling.values(q)
    J = model.coupling.jacobian_from(d1)
    M = pin.crba(model.pin, model.data, f)
    M = np.triu(M) + np.triu(M, 1).T
    return J.T @ M @ J


def inverse_dynamics(model: CoupledModel, q, v, a, fext=None, check_limits: bool = False):
    """tau = J^T tau_full(phi(q), J v, J a + Jd v), (n,) (N m or N)."""
    q, v = _qv(model, q, v, check_limits)
    a = validate.vector(a, model.nv, "a (coordinate accelerations)")
    c = model.coupling
    f, d1, d2 = c.values(q)
    xd = v[c.index]
    vf, af = d1 * xd, d1 * a[c.index] + d2 * xd * xd
    if fext is None:
        tau_full = pin.rnea(model.pin, model.data, f, vf, af)
    else:
        tau_full = pin.rnea(model.pin, model.data, f, vf, af, _dyn._forces(model, fext))
    return np.bincount(c.index, weights=d1 * tau_full, minlength=c.n)  # J^T tau_full


def nonlinear_effects(model: CoupledModel, q, v, check_limits: bool = False) -> np.ndarray:
    """h(q, v) = C(q, v) v + g(q) = J^T tau_full(phi, J v, Jd v), (n,)."""
    q, v = _qv(model, q, v, check_limits)
    f, J, vf, bias = model.coupling.state(q, v)
    return J.T @ pin.rnea(model.pin, model.data, f, vf, bias)


def gravity(model: CoupledModel, q, check_limits: bool = False) -> np.ndarray:
    """g(q) = J^T g_full(phi(q)), (n,): the torques that hold the model still."""
    q = configuration(model, q, check_limits)
    f, d1, _ = model.coupling.values(q)
    return model.coupling.jacobian_from(d1).T @ pin.computeGeneralizedGravity(
        model.pin, model.data, f
    )


def coriolis(model: CoupledModel, q, v, check_limits: bool = False) -> np.ndarray:
    """C(q, v) = J^T (C_full J + M_full Jd), (n, n), with M_dot = C + C^T."""
    q, v = _qv(model, q, v, check_limits)
    f, d1, d2 = model.coupling.values(q)
    c = model.coupling
    J = c.jacobian_from(d1)
    Jd = c.jacobian_from(d2 * v[c.index])
    Cf = pin.computeCoriolisMatrix(model.pin, model.data, f, J @ v)
    M = pin.crba(model.pin, model.data, f)
    M = np.triu(M) + np.triu(M, 1).T
    return J.T @ (Cf @ J + M @ Jd)


def forward_dynamics(model: CoupledModel, q, v, tau, fext=None, check_limits: bool = False):
    """a = M(q)^-1 (tau - h(q, v) [+ J^T J_c^T f]), (n,)."""
    q, v = _qv(model, q, v, check_limits)
    tau = validate.vector(tau, model.nv, "tau (coordinate forces)")
    f, J, vf, bias = model.coupling.state(q, v)
    if fext is None:
        h = J.T @ pin.rnea(model.pin, model.data, f, vf, bias)
    else:
        h = J.T @ pin.rnea(model.pin, model.data, f, vf, bias, _dyn._forces(model, fext))
    M = pin.crba(model.pin, model.data, f)
    M = np.triu(M) + np.triu(M, 1).T
    return np.linalg.solve(J.T @ M @ J, tau - h)


def frame_placement(model: CoupledModel, q, frame: str, check_limits: bool = False) -> pin.SE3:
    """oMf of ``frame`` at q."""
    q = configuration(model, q, check_limits)
    fid = model.frame_id(frame)
    pin.framesForwardKinematics(model.pin, model.data, model.coupling.phi(q))
    return pin.SE3(model.data.oMf[fid])


def frame_jacobian(
    model: CoupledModel, q, frame: str, reference="local_world_aligned", check_limits=False
):
    """J_frame (6, n) = J_frame,full J: linear rows first, then angular."""
    q = configuration(model, q, check_limits)
    if reference not in _dyn.REFERENCE_FRAMES:
        raise InvalidInputError(
            f"reference must be one of {sorted(_dyn.REFERENCE_FRAMES)}, got {reference!r}"
        )
    fid = model.frame_id(frame)
    f, d1, _ = model.coupling.values(q)
    Jf = pin.computeFrameJacobian(model.pin, model.data, f, fid, _dyn.REFERENCE_FRAMES[reference])
    return Jf @ model.coupling.jacobian_from(d1)


def center_of_mass(model: CoupledModel, q, check_limits: bool = False) -> np.ndarray:
    """Position (3,) of the centre of mass in the world frame (m)."""
    q = configuration(model, q, check_limits)
    return pin.centerOfMass(model.pin, model.data, model.coupling.phi(q)).copy()


def kinetic_energy(model: CoupledModel, q, v) -> float:
    """T = 1/2 v^T M(q) v (J)."""
    q, v = _qv(model, q, v, False)
    return 0.5 * float(v @ mass_matrix(model, q) @ v)


#: how :func:`_coupled_state` takes each full joint: q_full = q; a table of cubics; another
#: function (evaluated by Python afterwards)
IDENTITY, TABLE, OTHER = 0, 1, 2


class _Batch:
    """The inverse dynamics of a :class:`CoupledModel` over many states, in two compiled
    passes: :func:`_coupled_state` (q_full = phi(q), qd_full = f' qd, qdd_full = f' qdd +
    f'' qd^2 of every frame, the couplings that are tables of cubics evaluated as one
    :class:`_Table`; ``kind`` and ``which`` say how each full joint is taken), then, after
    Python has evaluated what the kernel left to it (``others``: the couplings that are not
    tables; entries where OpenSim takes its scalar path), :func:`_coupled_rnea` (the full
    model's RNEA, :mod:`biomech.tree`, and tau = J^T tau_full, frame by frame). :meth:`state`
    is the first pass alone."""

    def __init__(self, model: CoupledModel) -> None:
        c = model.coupling
        self.tree = Tree(model.pin)
        self.index = c.index.astype(np.int64)
        self.n = c.n
        coupled = np.flatnonzero(~c.identity)
        self.table = _Table([c.functions[i] for i in coupled])
        self.kind = np.full(c.n_full, IDENTITY, dtype=np.int64)
        self.which = np.full(c.n_full, -1, dtype=np.int64)  # the joint's table function
        for j, k in enumerate(self.table.table):
            self.kind[coupled[k]], self.which[coupled[k]] = TABLE, j
        #: (full joint, function) of the couplings that are not tables
        self.others = [(int(coupled[k]), c.functions[coupled[k]]) for k in self.table.rest]
        self.kind[[i for i, _ in self.others]] = OTHER
        #: the table's functions by full joint
        self.functions = {int(coupled[k]): c.functions[coupled[k]] for k in self.table.table}

    def state(self, q: np.ndarray, v: np.ndarray, a: np.ndarray):
        """(q_full, qd_full, qdd_full, f') (each (T, n_full)) from q, v, a (T, n),
        C-contiguous float64."""
        tab = self.table
        with compiling("the inverse dynamics kernels", _coupled_state):
            qf, vf, af, d1, fix, finite = _coupled_state(
                tab.points, tab.start, tab.rows, self.kind, self.which, self.index, q, v, a
            )
        if not finite:
            raise InvalidInputError("q, v, a have non-finite entries (NaN or inf)")
        for i, function in self.others:
            k = self.index[i]
            self._set(qf, vf, af, d1, slice(None), i, function.eval(q[:, k]), v[:, k], a[:, k])
        for t, i in zip(*np.nonzero(fix), strict=True):
            k = self.index[i]
            values = self.functions[i].eval(float(q[t, k]))
            self._set(qf, vf, af, d1, t, i, values, v[t, k], a[t, k])
        return qf, vf, af, d1

    def inverse_dynamics(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray, body_joint=None, wrench=None
    ) -> np.ndarray:
        """tau (T, n) from q, v, a (T, n), C-contiguous float64, with the wrenches
        ``wrench`` (T, nb, 6) (force, moment about the world origin) on the bodies of the
        full model's joints ``body_joint`` (nb,) (:func:`_coupled_rnea`)."""
        qf, vf, af, d1 = self.state(q, v, a)
        return coupled_rnea(self.tree, qf, vf, af, d1, self.index, self.n, body_joint, wrench)

    @staticmethod
    def _set(qf, vf, af, d1, t, i, values, xd, xdd) -> None:
        """Full joint i at frames t from (f, f', f'') and the coordinate's xd, xdd, in the
        order of :func:`_coupled_state`."""
        f, g1, g2 = values
        qf[t, i], vf[t, i], af[t, i], d1[t, i] = f, g1 * xd, g1 * xdd + (g2 * xd) * xd, g1


@njit(cache=True)
def _coupled_state(points, start, rows, kind, which, index, q, v, a):
    """(q_full, qd_full, qdd_full, f' (each (T, n_full)), where OpenSim's scalar path is to be
    taken (T, n_full), whether q, v, a are finite) for the states q, v, a (T, n): full joint i
    follows coordinate index[i] through its coupling function f,
    q_full = f(x), qd_full = f'(x) xd, qdd_full = f'(x) xdd + (f''(x) xd) xd."""
    T, nf = q.shape[0], index.size
    qf, vf, af, d1 = np.empty((T, nf)), np.empty((T, nf)), np.empty((T, nf)), np.empty((T, nf))
    fix = np.zeros((T, nf), dtype=np.bool_)
    finite = True
    for t in range(T):
        for k in range(q.shape[1]):
            if not (np.isfinite(q[t, k]) and np.isfinite(v[t, k]) and np.isfinite(a[t, k])):
                finite = False
        for i in range(nf):
            k = index[i]
            x, xd, xdd = q[t, k], v[t, k], a[t, k]
            if kind[i] == IDENTITY:
                qf[t, i], vf[t, i], af[t, i], d1[t, i] = x, xd, xdd, 1.0
            elif kind[i] == TABLE:
                f, g1, g2, fix[t, i] = _piece(points, start, rows, which[i], x)
                qf[t, i], vf[t, i], af[t, i], d1[t, i] = f, g1 * xd, g1 * xdd + (g2 * xd) * xd, g1
    return qf, vf, af, d1, fix, finite


def coupled_rnea(
    tree: Tree,
    qf: np.ndarray,
    vf: np.ndarray,
    af: np.ndarray,
    d1: np.ndarray,
    index: np.ndarray,
    n: int,
    body_joint: np.ndarray | list[int] | None = None,
    wrench: np.ndarray | None = None,
) -> np.ndarray:
    """tau (T, n) (N m or N) = J^T (RNEA(q_full, qd_full, qdd_full) - sum_b J_b^T w_b) of
    the full model packed in ``tree``, with J = diag(f') then the sum into coordinate
    ``index[i]`` of each full joint i (:func:`_coupled_rnea`); the gravity and armature are
    read from the Pinocchio model at each call."""
    pm = tree.model
    gravity = np.r_[pm.gravity.linear, pm.gravity.angular]
    if body_joint is None:
        body_joint, wrench = np.zeros(0, dtype=np.int64), np.zeros((len(qf), 0, 6))
    with compiling("the inverse dynamics kernels", _coupled_rnea):
        return _coupled_rnea(
            tree.ints, tree.reals, gravity, np.asarray(pm.armature, dtype=float), qf, vf, af, d1,
            index, n, np.asarray(body_joint, dtype=np.int64), np.ascontiguousarray(wrench, float),
        )  # fmt: skip


@njit(cache=True)
def _coupled_rnea(ints, reals, gravity, armature, qf, vf, af, d1, index, n, body_joint, wrench):
    """tau (T, n): tau[index[i]] += f'_i tau_full[i], tau_full the full model's RNEA at each
    frame's q_full, qd_full, qdd_full less the generalized forces of the wrenches
    ``wrench[t]`` (nb, 6) on the bodies of joints ``body_joint`` (nb,)."""
    nj, T, nf = ints.shape[0], qf.shape[0], qf.shape[1]
    tau = np.zeros((T, n))
    tau_full = np.empty(nf)
    G, vel, acc, frc = np.empty((nj, 12)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    Gw, W = np.empty((nj + 1, 12)), np.empty((nj, 12))
    for t in range(T):
        rnea_into(ints, reals, gravity, armature, qf[t], vf[t], af[t], G, vel, acc, frc, tau_full)
        if body_joint.size:
            world_into(ints, reals, qf[t], Gw, W)
            subtract_wrenches_into(ints, reals, W, body_joint, wrench[t], tau_full)
        for i in range(nf):
            tau[t, index[i]] += d1[t, i] * tau_full[i]
    return tau


def batch(model: CoupledModel) -> _Batch:
    """The model's :class:`_Batch`, made on first use (its tree packs the model as it is
    then; the gravity and armature are read at each call)."""
    b = model.__dict__.get("_batch")
    if b is None:
        b = model.__dict__["_batch"] = _Batch(model)
    return b


def inverse_dynamics_batch(model: CoupledModel, q, v, a) -> np.ndarray:
    """tau for a whole trajectory: ``q``, ``v``, ``a`` of shape (T, n) -> (T, n) (N m or N).
    Two compiled passes over the frames (:class:`_Batch`): the couplings, then the full
    model's RNEA (:mod:`biomech.tree`) and tau = J^T tau_full."""
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    if q.ndim != 2 or q.shape[1] != model.nq or v.shape != q.shape or a.shape != q.shape:
        raise InvalidInputError(
            f"q, v, a must have the same shape (T, {model.nq}), got {q.shape}, {v.shape}, {a.shape}"
        )
    return batch(model).inverse_dynamics(q, v, a)


def from_mimic_urdf(urdf_path) -> CoupledModel:
    """A URDF whose ``<mimic joint= multiplier= offset=>`` joints follow others, as a
    :class:`CoupledModel`: q_mimic = multiplier q_joint + offset (a linear coupling; a mimic of a
    mimic composes), the other 1-DOF joints independent, in Pinocchio's order. The dynamics are
    those of ``pinocchio.buildModelFromUrdf(path, mimic=True)``."""
    import xml.etree.ElementTree as ET
    from pathlib import Path

    path = Path(urdf_path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise URDFError(f"cannot read URDF {path}: {exc}") from None
    mimic = {}
    for j in root.iter("joint"):
        m = j.find("mimic")
        if m is not None:
            mimic[j.get("name")] = (
                m.get("joint"),
                float(m.get("multiplier", 1.0)),
                float(m.get("offset", 0.0)),
            )
    full = pin.buildModelFromUrdf(str(path))
    names = [n for n in full.names[1:] if n not in mimic]

    def source(joint, seen=()):
        if joint not in mimic:
            return joint, fn.Linear(1.0, 0.0)
        if joint in seen:
            raise URDFError(f"URDF {path}: the mimic joints {sorted(seen)} form a cycle")
        master, k, c = mimic[joint]
        if master not in full.names:
            raise URDFError(f"URDF {path}: joint {joint!r} mimics {master!r}, which it lacks")
        base, inner = source(master, (*seen, joint))
        return base, fn.Linear(k * inner.slope, k * inner.intercept + c)

    srcs = [source(j) for j in full.names[1:]]
    lo = [full.lowerPositionLimit[full.joints[full.getJointId(n)].idx_q] for n in names]
    hi = [full.upperPositionLimit[full.joints[full.getJointId(n)].idx_q] for n in names]
    coupling = Coupling(
        names,
        list(full.names[1:]),
        [names.index(b) for b, _ in srcs],
        [f for _, f in srcs],
        lo,
        hi,
        np.clip(np.zeros(len(names)), lo, hi),
    )
    return CoupledModel(path, coupling)
