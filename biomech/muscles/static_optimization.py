"""Static optimisation: muscle activations that produce a trial's joint moments, as OpenSim 4.6's
``StaticOptimization`` analysis (run by its AnalyzeTool) computes them.

At every sample time the activations a (m,) of the muscles and the controls u (k,) of the
reserve actuators minimise

    J = sum_i |a_i|^p + sum_j |u_j|^p                      (p: the activation exponent, 2)

subject to the moment balance in every independent coordinate

    r^T (a * F_0) + E (u * F_opt) = tau,      lower <= (a, u) <= upper,

where tau (n,) are the generalized forces of the trial's motion and external loads (inverse
dynamics, eq. 23, with the skeleton alone), r = -dl/dq (m, n) the moment arms, so that r^T F
is eq. 12-13's Q = -(dl/dq)^T F of the muscle tensions F, and E (n, k) puts reserve j on its
coordinate with its optimal force F_opt,j (N m or N per unit control; OpenSim's
CoordinateActuator). Every choice below is OpenSim's (``StaticOptimization.cpp``,
``StaticOptimizationTarget.cpp``):

- **Kinematics.** The coordinates are low-pass filtered (default 6 Hz) and splined as by the
  inverse dynamics (:mod:`biomech.id`: padded, third-order Butterworth forwards and backwards,
  natural quintic spline): q and q_dot at the samples. q_ddot is the derivative of a second
  natural quintic spline through the q_dot samples (OpenSim's AnalyzeTool stores q and
  u = q_dot, and the analysis splines that store again, ``GCVSplineSet(5, states)``), not the
  second derivative of the first spline.
- **Muscle strength** F_0 (``use_muscle_physiology``): ``calcInextensibleTendonActiveFiberForce``
  at full activation, the rigid-tendon active fibre force along the tendon at the sample's
  length and lengthening speed, l_M = sqrt((l_MT - l_slack)^2 + h^2), v_M = v_MT cos(phi):
  F_0 = f_max f_L(l_M / l_opt) f_V(v_M / (v_max l_opt)) cos(phi) (Thelen 2003 at a = 1; zero
  for a fibre at or below its minimum length). Two OpenSim particulars are kept:
  Millard 2012 takes cos(phi) at the pennation angle of the *normalised* length
  (sin(phi) = h / (l_M / l_opt), its ``calcActiveFiberForceAlongTendon``) and De Groote 2016
  has no cos(phi) (its active fibre force is along the fibre). The muscle force is
  F = a F_0: OpenSim overrides each muscle's tension by a F_0, so the passive fibre force takes
  no part (``passive=True`` adds f_max f_PE(l~) cos(phi) to F as a fixed tension, which
  OpenSim does not).
- **Bounds.** A muscle's activation lies in [min_control, max_control]: the file's values, else
  its minimum activation (0.01 for Thelen 2003 and Millard 2012, 0 for De Groote 2016) and 1;
  a reserve's control in [min_control, max_control], unbounded by default. Muscles with
  ``appliesForce`` false take no part.
- **Solution.** OpenSim solves each frame with IPOPT (convergence 1e-4 on the acceleration
  constraints). Here, for p = 2 the problem is a strictly convex QP, solved exactly by the
  primal-dual active-set method started from the previous frame's bounds in force (its result
  satisfies the KKT conditions, so it is the minimum); when that does not settle, by proxsuite's
  dense proxQP, polished on the active set it finds. For p != 2 (p >= 1, convex) scipy's SLSQP
  with the exact gradient, started from the p = 2 solution. OpenSim's interior point leaves
  muscles at their lower bound slightly above it (0.0100 + ~4e-5) and stops 1e-7 to 1e-4
  (relative) above the minimum of the objective, which moves activations along its flat
  directions by up to ~6e-3 (2e-2 with p = 3): that is the difference from OpenSim.
- **Paths.** Lengths and moment arms frame by frame through the compiled path evaluation
  (:func:`biomech.muscles.path.length_jacobian`'s kernel).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from math import cos, inf, isfinite, sin
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biomech import id as bid
from biomech.errors import InfeasibleError, InvalidInputError
from biomech.io.table import Table
from biomech.muscles import curves, path
from biomech.muscles.musculotendon import MAX_PENNATION, MINIMUM_ACTIVATION, Musculotendon

if TYPE_CHECKING:
    from biomech.coupling import CoupledModel
    from biomech.muscles.path import Muscle

#: OpenSim's default activation exponent p
DEFAULT_EXPONENT = 2.0
#: smallest exponent accepted: the objective is convex (one minimum) for p >= 1
MIN_EXPONENT = 1.0
#: proxsuite's stopping tolerance (absolute, on the moment balance in N m or N)
QP_EPS_ABS = 1e-10
#: a frame whose moment balance misses by more than this (N m or N, plus the same fraction of
#: the largest moment) is infeasible
FEASIBILITY = 1e-6
#: a bound counts as active after proxsuite when the variable lies this close to it
ACTIVE_BOUND = 1e-7
#: the primal-dual active-set method's most updates of the bounds in force (then proxsuite)
ACTIVE_SET_ITERATIONS = 50
#: SLSQP's stopping tolerance on the objective (p != 2)
SLSQP_FTOL = 1e-12
#: OpenSim's default upper control of a muscle
MAX_CONTROL = 1.0
#: infeasible frames listed in the error message
LISTED_FRAMES = 5


# -- actuators ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Reserve:
    """A reserve actuator (OpenSim's ``CoordinateActuator``): a generalized force
    u * ``optimal_force`` (N m, or N on a translational coordinate) on ``coordinate``, its
    control u in [``min_control``, ``max_control``]."""

    coordinate: str
    optimal_force: float
    min_control: float = -inf
    max_control: float = inf
    name: str = ""

    def __post_init__(self) -> None:
        f = float(self.optimal_force)
        if not (isfinite(f) and f > 0):
            raise InvalidInputError(
                f"reserve on {self.coordinate!r}: optimal_force must be positive (N m or N), "
                f"got {self.optimal_force!r}"
            )
        if not float(self.min_control) < float(self.max_control):
            raise InvalidInputError(
                f"reserve on {self.coordinate!r}: min_control {self.min_control} must be "
                f"below max_control {self.max_control}"
            )
        object.__setattr__(self, "optimal_force", f)
        if not self.name:
            object.__setattr__(self, "name", f"reserve_{self.coordinate}")


def _number(el: ET.Element, tag: str, default: float, where: str) -> float:
    child = el.find(tag)
    if child is None or child.text is None or not child.text.strip():
        return default
    text = child.text.strip()
    try:
        return float(text.replace("Inf", "inf"))
    except ValueError:
        raise InvalidInputError(f"{where}: <{tag}> must be a number, got {text!r}") from None


def _applies_force(el: ET.Element) -> bool:
    for tag, on in (("appliesForce", "true"), ("isDisabled", "false")):
        child = el.find(tag)
        if child is not None and child.text is not None:
            return child.text.strip().lower() == on
    return True


def reserves_from_elements(elements: Sequence[ET.Element], where: str) -> list[Reserve]:
    """The ``CoordinateActuator`` elements among ``elements`` (a ForceSet) as reserves, in order;
    ``where`` names the file in messages. Disabled ones (``appliesForce`` false) are skipped."""
    out = []
    for el in elements:
        if el.tag != "CoordinateActuator" or not _applies_force(el):
            continue
        name = el.get("name") or ""
        at = f"{where}: CoordinateActuator {name!r}"
        coordinate = (el.findtext("coordinate") or "").strip()
        if not coordinate:
            raise InvalidInputError(f"{at} names no <coordinate>")
        out.append(
            Reserve(
                coordinate,
                _number(el, "optimal_force", 1.0, at),
                _number(el, "min_control", -inf, at),
                _number(el, "max_control", inf, at),
                name,
            )
        )
    return out


def read_reserves(path: str | os.PathLike) -> list[Reserve]:
    """The reserve actuators of an OpenSim ForceSet file (the ``force_set_files`` of an
    AnalyzeTool setup): its ``CoordinateActuator`` elements."""
    from biomech.io.storage import read_text

    p = Path(path)
    try:
        root = ET.fromstring(read_text(p, "actuator file"))
    except ET.ParseError as exc:
        raise InvalidInputError(f"{p}: not an XML ForceSet file ({exc})") from None
    sets = [root] if root.tag == "ForceSet" else list(root.iter("ForceSet"))
    elements = [el for s in sets for el in s.iter() if el.tag == "CoordinateActuator"]
    reserves = reserves_from_elements(elements, str(p))
    if not reserves:
        raise InvalidInputError(f"{p}: has no CoordinateActuator (a ForceSet of reserves)")
    return reserves


@dataclass(frozen=True)
class _MuscleSettings:
    """What OpenSim's SO reads of a muscle besides its unit: bounds, rigid-tendon flag."""

    lower: float
    upper: float
    rigid: bool
    applies: bool


def _muscle_settings(model: CoupledModel, muscles: Sequence[Muscle]) -> list[_MuscleSettings]:
    doc = getattr(model, "osim", None)
    elements = [el for el in doc.forces if "Muscle" in el.tag] if doc is not None else []
    out = []
    for k, m in enumerate(muscles):
        el = elements[k] if len(elements) == len(muscles) else None
        lo = MINIMUM_ACTIVATION[m.kind]
        if el is None:
            out.append(_MuscleSettings(lo, MAX_CONTROL, False, True))
            continue
        where = f"muscle {m.name!r}"
        rigid = (el.findtext("ignore_tendon_compliance") or "false").strip().lower() == "true"
        out.append(
            _MuscleSettings(
                _number(el, "min_control", lo, where),
                _number(el, "max_control", MAX_CONTROL, where),
                rigid,
                _applies_force(el),
            )
        )
    return out


# -- muscle strength ----------------------------------------------------------------------------


def _rigid_fiber_lengths(unit: Musculotendon, l_MT: np.ndarray) -> np.ndarray:
    """OpenSim's rigid-tendon fibre lengths (m) at musculotendon lengths ``l_MT`` (m); NaN where
    the fibre would be shorter than the pennation model's minimum along the tendon (its active
    force is then zero)."""
    along = l_MT - unit.l_slack
    h = unit.height
    shortest = h / sin(MAX_PENNATION) if unit.pennation > 0 else 0.0
    return np.where(along < shortest * cos(MAX_PENNATION), np.nan, np.sqrt(along**2 + h * h))


def _curve(kind: str, name: str, x: list[np.ndarray], props: list[dict]) -> list[np.ndarray]:
    """curves.<name>(kind, x[i], **props[i]) for every i, one evaluation per distinct set of
    properties (the muscles of a model mostly share their curves)."""
    out: list[np.ndarray] = [np.empty(0)] * len(x)
    groups: dict[str, list[int]] = {}
    for i, pr in enumerate(props):
        groups.setdefault(repr(sorted(pr.items())), []).append(i)
    fn = getattr(curves, name)
    extra = {"activation": 1.0} if name == "force_velocity" else {}
    for idx in groups.values():
        values = fn(kind, np.concatenate([x[i] for i in idx]), **extra, **props[idx[0]])
        for i, part in zip(idx, np.split(values, np.cumsum([x[i].size for i in idx])[:-1])):
            out[i] = part
    return out


def max_active_forces(
    model: CoupledModel,
    lengths: NDArray[np.float64],
    speeds: NDArray[np.float64],
    rigid: Sequence[bool] | None = None,
) -> NDArray[np.float64]:
    """F_0 (T, m) N: each muscle's rigid-tendon active fibre force along the tendon at full
    activation, for musculotendon lengths ``lengths`` (T, m) m and lengthening speeds
    ``speeds`` (T, m) m/s (OpenSim's ``calcInextensibleTendonActiveFiberForce(s, 1)``, module
    docstring). ``rigid[i]``: muscle i has ``ignore_tendon_compliance`` set (Millard 2012 then
    uses its rigid-tendon curve properties)."""
    muscles = path._muscles(model)
    flags = [False] * len(muscles) if rigid is None else list(rigid)
    lengths = np.atleast_2d(np.asarray(lengths, dtype=float))
    speeds = np.atleast_2d(np.asarray(speeds, dtype=float))
    out = np.zeros(np.broadcast_shapes(lengths.shape, speeds.shape))
    by_kind: dict[str, list[tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]] = {}
    for i, m in enumerate(muscles):
        u = m.unit
        l_M = _rigid_fiber_lengths(u, lengths[:, i])
        on = np.isfinite(l_M)
        if m.kind != "degroote2016":  # a fibre at its minimum length: no active force
            on &= np.where(on, l_M, np.inf) > u.min_fiber_length
        l_M = np.where(on, l_M, u.l_opt)
        c = u.cos_pennation(l_M)
        ln, vn = l_M / u.l_opt, speeds[:, i] * c / (u.v_max * u.l_opt)
        if m.kind == "millard2012":
            c = u.cos_pennation(ln)  # OpenSim's calcActiveFiberForceAlongTendon: angle at l_M/l_opt
        elif m.kind == "degroote2016":
            c = np.ones_like(c)  # its active fibre force is along the fibre
        by_kind.setdefault(m.kind, []).append((i, on, ln, vn, c))
    for kind, items in by_kind.items():
        kw = [
            muscles[i].unit._rigid_props if flags[i] else muscles[i].unit._compliant_props
            for i, *_ in items
        ]
        fl = _curve(kind, "active_force_length", [it[2] for it in items],
                    [k["active_force_length"] for k in kw])  # fmt: skip
        fv = _curve(kind, "force_velocity", [it[3] for it in items],
                    [k["force_velocity"] for k in kw])  # fmt: skip
        for (i, on, _, _, c), f_l, f_v in zip(items, fl, fv):
            out[:, i] = np.where(on, muscles[i].unit.f_max * f_l * f_v * c, 0.0)
    return out


def passive_forces(
    model: CoupledModel, lengths: NDArray[np.float64], rigid: Sequence[bool] | None = None
) -> NDArray[np.float64]:
    """f_max f_PE(l_M / l_opt) cos(phi) (..., m) N: the passive fibre forces along the tendons
    with a rigid tendon at musculotendon lengths ``lengths`` (..., m) m (``passive=True``)."""
    muscles = path._muscles(model)
    flags = [False] * len(muscles) if rigid is None else list(rigid)
    lengths = np.asarray(lengths, dtype=float)
    out = np.zeros(lengths.shape)
    for i, m in enumerate(muscles):
        u = m.unit
        l_M = _rigid_fiber_lengths(u, lengths[..., i])
        on = np.isfinite(l_M)
        l_M = np.where(on, np.maximum(l_M, u.min_fiber_length), u.l_opt)
        kw = u._rigid_props if flags[i] else u._compliant_props
        fpe = curves.passive_force_length(m.kind, l_M / u.l_opt, **kw["passive_force_length"])
        out[..., i] = np.where(on, u.f_max * fpe * u.cos_pennation(l_M), 0.0)
    return out


# -- one frame ----------------------------------------------------------------------------------


def solve_frame(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    exponent: float = DEFAULT_EXPONENT,
    start: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], bool]:
    """(x, feasible): min sum |x_i|^p subject to A x = b and lower <= x <= upper (A (n, N),
    b (n,)); ``feasible`` is False when the balance misses by more than :data:`FEASIBILITY`.
    ``start``: a solution of a neighbouring problem (the previous frame), whose bounds in force
    are tried first."""
    x = _active_set(A, b, lower, upper, start)
    if x is None:
        x = _least_squares_qp(A, b, lower, upper)
    ok = _feasible(A, b, x, lower, upper)
    if ok and exponent != 2.0:
        x = _power(A, b, lower, upper, exponent, x)
        ok = _feasible(A, b, x, lower, upper)
    return x, ok


def _active_set(
    A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, start: np.ndarray | None
) -> np.ndarray | None:
    """The p = 2 minimum by the primal-dual active-set method, or None (then proxsuite).

    For bounds L (at ``lo``) and U (at ``hi``) in force, the free variables solve
    min |x_F|^2 s.t. A_F x_F = b - A_B x_B: x_F = A_F^T lambda / 2 with
    (A_F A_F^T) lambda = 2 (b - A_B x_B), and the bounds' multipliers are mu = 2 x - A^T lambda
    (>= 0 on L, <= 0 on U). The sets are updated (a free variable past a bound joins it, a bound
    whose multiplier has the wrong sign is freed) until they repeat: x then satisfies the KKT
    conditions of the strictly convex problem, so it is its minimum. Returns None if the free
    columns lose rank or the sets do not settle in ``ACTIVE_SET_ITERATIONS``."""
    L = np.zeros(len(lo), dtype=bool) if start is None else start <= lo
    U = np.zeros(len(lo), dtype=bool) if start is None else start >= hi
    for _ in range(ACTIVE_SET_ITERATIONS):
        F = ~(L | U)
        x = np.where(L, lo, np.where(U, hi, 0.0))
        AF = A[:, F]
        rhs = b - A[:, ~F] @ x[~F]
        try:
            lam = 2.0 * np.linalg.solve(AF @ AF.T, rhs)
        except np.linalg.LinAlgError:
            return None
        x[F] = 0.5 * (AF.T @ lam)
        mu = 2.0 * x - A.T @ lam
        new_L = (F & (x < lo)) | (L & (mu > 0))
        new_U = (F & (x > hi)) | (U & (mu < 0))
        if np.array_equal(new_L, L) and np.array_equal(new_U, U):
            if not np.all(np.isfinite(x)) or np.max(np.abs(A @ x - b), initial=0.0) > (
                FEASIBILITY * (1.0 + float(np.max(np.abs(b), initial=0.0)))
            ):
                return None
            return x
        L, U = new_L, new_U
    return None


def _feasible(A: np.ndarray, b: np.ndarray, x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    tol = FEASIBILITY * (1.0 + float(np.max(np.abs(b), initial=0.0)))
    inside = np.all(x >= lo - tol) and np.all(x <= hi + tol)
    return bool(inside and np.max(np.abs(A @ x - b), initial=0.0) <= tol)


def _least_squares_qp(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    import proxsuite

    n, N = A.shape
    qp = proxsuite.proxqp.dense.QP(N, n, 0, True)
    qp.settings.eps_abs = QP_EPS_ABS
    qp.settings.eps_rel = 0.0
    qp.settings.verbose = False
    big = 1e20
    qp.init(
        2.0 * np.eye(N),
        np.zeros(N),
        A,
        b,
        None,
        None,
        None,
        np.where(np.isfinite(lo), lo, -big),
        np.where(np.isfinite(hi), hi, big),
    )
    qp.solve()
    x = np.clip(np.asarray(qp.results.x, dtype=float), lo, hi)
    return _polish(A, b, lo, hi, x)


def _polish(
    A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, x: np.ndarray
) -> np.ndarray:
    """The exact minimum-norm solution on the active set of ``x``: the variables at a bound stay
    there, the free ones solve min |x_F|^2 s.t. A_F x_F = b - A_B x_B. Kept when it stays inside
    the bounds and balances at least as well (else proxsuite's ``x``)."""
    at_lo = x <= lo + ACTIVE_BOUND
    at_hi = x >= hi - ACTIVE_BOUND
    fixed = at_lo | at_hi
    y = np.where(at_lo, lo, np.where(at_hi, hi, x))
    free = ~fixed
    if not np.any(free):
        return y
    AF = A[:, free]
    rhs = b - A[:, fixed] @ y[fixed]
    sol, *_ = np.linalg.lstsq(AF, rhs, rcond=None)  # minimum-norm least squares
    y[free] = sol
    if np.all(y >= lo - ACTIVE_BOUND) and np.all(y <= hi + ACTIVE_BOUND):
        before = np.max(np.abs(A @ x - b), initial=0.0)
        if np.max(np.abs(A @ y - b), initial=0.0) <= max(before, QP_EPS_ABS):
            return np.clip(y, lo, hi)
    return x


def _power(
    A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, p: float, x0: np.ndarray
) -> np.ndarray:
    from scipy.optimize import minimize

    def f(x: np.ndarray) -> tuple[float, np.ndarray]:
        ax = np.abs(x)
        return float(np.sum(ax**p)), p * np.sign(x) * ax ** (p - 1.0)

    bounds = [(None if not isfinite(lo_) else lo_, None if not isfinite(hi_) else hi_)
              for lo_, hi_ in zip(lo, hi)]  # fmt: skip
    res = minimize(
        f,
        x0,
        jac=True,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A}],
        options={"ftol": SLSQP_FTOL, "maxiter": 500},
    )
    return np.clip(np.asarray(res.x, dtype=float), lo, hi)


def shortfall(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The part of the moments b (n,) that no x within the bounds reaches: b - A x* with x* the
    bounded least-squares fit of A x = b (N m or N per coordinate)."""
    from scipy.optimize import lsq_linear

    res = lsq_linear(A, b, bounds=(lower, upper), method="bvls", tol=1e-12)
    return np.asarray(b - A @ res.x, dtype=float)


# -- the trial ----------------------------------------------------------------------------------


def trial_kinematics(
    model: CoupledModel,
    motion: Table,
    cutoff: float | None = bid.DEFAULT_CUTOFF_HZ,
    time_range: tuple[float, float] | None = None,
) -> bid.Kinematics:
    """q, q_dot, q_ddot of ``model``'s coordinates over ``motion`` as OpenSim's SO takes them:
    q and q_dot as :func:`biomech.id.trial_kinematics`, q_ddot the derivative of the natural
    quintic spline through the q_dot samples (module docstring). Units: rad or m, per s, per
    s^2; ``cutoff`` Hz (None: no filter); ``time_range`` (t0, t1) s."""
    kin = bid.trial_kinematics(model, motion, cutoff, time_range)  # checks columns, gaps, range
    names, rotational = bid.coordinates(model)
    values = motion.columns(names)
    grid, samples = (
        (motion.time, values) if cutoff is None else bid.lowpass(motion.time, values, cutoff)
    )
    speeds = bid.natural_quintic(grid, samples)(grid, 1)
    qdd = bid.natural_quintic(grid, speeds)(kin.time, 1)
    if motion.in_degrees:
        qdd = qdd * np.where(rotational, np.pi / 180.0, 1.0)
    kin.qdd = np.asarray(qdd, dtype=float)
    return kin


@dataclass
class StaticOptimization:
    """The result over ``time`` (T,) s: ``activations`` (T, m) of the ``muscles`` and
    ``controls`` (T, k) of the ``reserves``; their ``forces`` (T, m) N (tension a F_0, plus the
    passive force with ``passive=True``) and ``reserve_forces`` (T, k) N m or N;
    ``max_active_forces`` F_0 (T, m) N; ``moments`` tau (T, n) the generalized forces to
    balance and ``residuals`` (T, n) what the solution leaves of them, of the ``coordinates``;
    ``exponent`` p; ``order``: the actuators as OpenSim lists them (the model's ForceSet, then
    the added reserves)."""

    time: NDArray[np.float64]
    coordinates: list[str]
    muscles: list[str]
    reserves: list[str]
    activations: NDArray[np.float64]
    controls: NDArray[np.float64]
    forces: NDArray[np.float64]
    reserve_forces: NDArray[np.float64]
    max_active_forces: NDArray[np.float64]
    moments: NDArray[np.float64]
    residuals: NDArray[np.float64]
    exponent: float
    order: list[str] = field(default_factory=list)

    def _table(self, muscles: np.ndarray, reserves: np.ndarray) -> Table:
        labels = self.muscles + self.reserves
        order = self.order or labels
        data = np.hstack([muscles, reserves])[:, [labels.index(x) for x in order]]
        return Table(self.time, order, data, "Static Optimization", False)

    def activation_table(self) -> Table:
        """Activations and reserve controls, as OpenSim's ``_StaticOptimization_activation``."""
        return self._table(self.activations, self.controls)

    def force_table(self) -> Table:
        """Muscle forces (N) and reserve forces (N m or N), as OpenSim's
        ``_StaticOptimization_force`` (which also lists the external loads)."""
        return self._table(self.forces, self.reserve_forces)


def _check_exponent(exponent: float) -> float:
    try:
        p = float(exponent)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"the activation exponent must be a number, got {exponent!r}"
        ) from None
    if not (isfinite(p) and p >= MIN_EXPONENT):
        raise InvalidInputError(
            f"the activation exponent must be a finite number >= {MIN_EXPONENT:g} (OpenSim's "
            f"default is {DEFAULT_EXPONENT:g}; below 1 the sum of a^p is not convex), "
            f"got {exponent!r}"
        )
    return p


def _reserve_matrix(
    coordinates: list[str], reserves: Sequence[Reserve], model_name: str
) -> np.ndarray:
    E = np.zeros((len(coordinates), len(reserves)))
    for j, r in enumerate(reserves):
        if r.coordinate not in coordinates:
            raise InvalidInputError(
                f"reserve {r.name!r} acts on {r.coordinate!r}, which model {model_name!r} does "
                f"not have as an independent coordinate; its coordinates are: "
                f"{', '.join(coordinates)}"
            )
        E[coordinates.index(r.coordinate), j] = r.optimal_force
    names = [r.name for r in reserves]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise InvalidInputError(f"reserve names repeated: {', '.join(dupes)}")
    return E


def static_optimization(
    model: CoupledModel,
    motion: Table,
    loads: Sequence[bid.ExternalLoad] = (),
    reserves: Sequence[Reserve] = (),
    exponent: float = DEFAULT_EXPONENT,
    cutoff: float | None = bid.DEFAULT_CUTOFF_HZ,
    time_range: tuple[float, float] | None = None,
    passive: bool = False,
) -> StaticOptimization:
    """Static optimisation of ``model`` (an OpenSim model with muscles) over the coordinates
    ``motion`` (an OpenSim .mot) with the external ``loads`` (e.g. ground reactions,
    :func:`biomech.id.loads_from_external`) and the ``reserves`` (besides the model's own
    CoordinateActuators), minimising sum a^p (``exponent`` p >= 1) as OpenSim 4.6's
    StaticOptimization (module docstring). ``cutoff``: low-pass of the coordinates (Hz, None:
    none); ``time_range`` (t0, t1) s; ``passive``: add the passive fibre forces (OpenSim does
    not).

    Muscles whose ``appliesForce`` is false are left out (of the result too, as OpenSim).
    Raises InfeasibleError, naming the frames and coordinates, when the muscles and reserves
    cannot balance the moments within their bounds."""
    p = _check_exponent(exponent)
    muscles = list(path._muscles(model))
    settings = _muscle_settings(model, muscles)
    use = [i for i, s in enumerate(settings) if s.applies]
    doc = getattr(model, "osim", None)
    own = reserves_from_elements(doc.forces, str(doc.path)) if doc is not None else []
    acts = own + list(reserves)
    coordinates, rotational = bid.coordinates(model)
    E = _reserve_matrix(coordinates, acts, model.name)
    kin = trial_kinematics(model, motion, cutoff, time_range)
    tau = bid.inverse_dynamics(model, kin, loads)
    rigid = [s.rigid for s in settings]
    lower = np.array([settings[i].lower for i in use] + [r.min_control for r in acts])
    upper = np.array([settings[i].upper for i in use] + [r.max_control for r in acts])
    frames = [path._evaluate(model, q, True) for q in kin.q]
    lengths, dl = np.array([f[0] for f in frames]), np.array([f[1] for f in frames])
    speeds = np.einsum("tmn,tn->tm", dl, kin.qd)
    F0s = max_active_forces(model, lengths, speeds, rigid)[:, use]
    fp = passive_forces(model, lengths, rigid)[:, use] if passive else np.zeros_like(F0s)
    arms = -dl[:, use]  # moment arms (T, m, n) of the muscles that apply force
    T, m, k = len(kin.time), len(use), len(acts)
    act, ctrl = np.zeros((T, m)), np.zeros((T, k))
    forces, res = np.zeros((T, m)), np.zeros_like(tau)
    bad: list[tuple[int, np.ndarray]] = []
    x: NDArray[np.float64] | None = None
    for t in range(T):
        A = np.hstack([arms[t].T * F0s[t], E])
        b = tau[t] - arms[t].T @ fp[t]
        x, ok = solve_frame(A, b, lower, upper, p, x)
        if not ok:
            bad.append((t, shortfall(A, b, lower, upper)))
            x = None
            continue
        act[t], ctrl[t] = x[:m], x[m:]
        forces[t] = x[:m] * F0s[t] + fp[t]
        res[t] = b - A @ x
    if bad:
        raise _infeasible(bad, kin.time, coordinates, rotational, bool(acts))
    return StaticOptimization(
        kin.time,
        coordinates,
        [muscles[i].name for i in use],
        [r.name for r in acts],
        act,
        ctrl,
        forces,
        ctrl * np.array([r.optimal_force for r in acts]),
        F0s,
        tau,
        res,
        p,
        _opensim_order(doc, [muscles[i].name for i in use], own, reserves),
    )


def _opensim_order(
    doc: object, muscles: list[str], own: list[Reserve], added: Sequence[Reserve]
) -> list[str]:
    """The actuators in OpenSim's order: its ForceSet's (muscles and CoordinateActuators as they
    come), then the added reserves."""
    names = set(muscles) | {r.name for r in own}
    elements = getattr(doc, "forces", [])
    listed = [el.get("name") or "" for el in elements]
    first = [n for n in dict.fromkeys(listed) if n in names]
    if len(first) != len(names):  # unnamed or repeated names: muscles first, then reserves
        first = muscles + [r.name for r in own]
    return first + [r.name for r in added]


def _infeasible(
    bad: list[tuple[int, np.ndarray]],
    time: np.ndarray,
    coordinates: list[str],
    rotational: np.ndarray,
    reserves: bool,
) -> InfeasibleError:
    worst: dict[int, tuple[float, float]] = {}
    for t, miss in bad:
        tol = FEASIBILITY * (1.0 + float(np.max(np.abs(miss))))
        for j in map(int, np.flatnonzero(np.abs(miss) > tol)):
            if j not in worst or abs(miss[j]) > abs(worst[j][0]):
                worst[j] = (float(miss[j]), float(time[t]))
    times = ", ".join(f"{time[t]:.4g}" for t, _ in bad[:LISTED_FRAMES])
    more = f" and {len(bad) - LISTED_FRAMES} more" if len(bad) > LISTED_FRAMES else ""
    short = "; ".join(
        f"{coordinates[j]} {v:+.4g} {'N m' if rotational[j] else 'N'} at t = {at:.4g} s"
        for j, (v, at) in sorted(worst.items())
    )
    hint = (
        "stronger reserves (a larger optimal force or wider control bounds)"
        if reserves
        else "reserve actuators on those coordinates (reserves=..., --reserve COORD=F)"
    )
    return InfeasibleError(
        f"static optimisation is infeasible at {len(bad)} of {len(time)} frames (t = {times}"
        f"{more} s): the muscles within their bounds leave generalized forces unbalanced "
        f"(largest: {short or 'at the bounds'}); add {hint}"
    )


# -- the figure ---------------------------------------------------------------------------------


def figure(result: StaticOptimization, out: str | os.PathLike) -> Path:
    """A PNG of the activations of every muscle over time (a left muscle ``*_l`` dashed in the
    colour of its right ``*_r``) and, in a second panel, the reserve forces, when there are
    reserves."""
    from biomech.viz import figures

    panels = 2 if result.reserves else 1
    with figures.drawing(figures.WIDTH_IN, 1.0 + 2.8 * panels, panels, 1, sharex=True) as (
        fig,
        axes,
    ):
        ax = axes[0, 0]
        colours: dict[str, str] = {}
        for i, name in enumerate(result.muscles):
            side = name[-2:] if name[-2:] in ("_r", "_l") else ""
            base = name[: len(name) - len(side)]  # a left muscle dashed in its right's colour
            line = ax.plot(result.time, result.activations[:, i], label=name,
                           ls="--" if side == "_l" else "-", color=colours.get(base))  # fmt: skip
            colours.setdefault(base, line[0].get_color())
        ax.set_ylabel("activation")
        ax.set_ylim(0.0, max(1.0, float(np.max(result.activations, initial=0.0))))
        ax.legend(loc="upper left", ncol=3, fontsize=6)
        if result.reserves:
            ax2 = axes[1, 0]
            for j, name in enumerate(result.reserves):
                ax2.plot(result.time, result.reserve_forces[:, j], label=name)
            ax2.set_ylabel("reserve force [N m or N]")
            ax2.legend(loc="upper left", ncol=2, fontsize=6)
        axes[-1, 0].set_xlabel("t [s]")
        fig.suptitle(f"Static optimisation (sum of a^{result.exponent:g})")
    return figures.save(fig, Path(out))


__all__ = [
    "DEFAULT_EXPONENT",
    "Reserve",
    "StaticOptimization",
    "figure",
    "max_active_forces",
    "passive_forces",
    "read_reserves",
    "reserves_from_elements",
    "shortfall",
    "solve_frame",
    "static_optimization",
    "trial_kinematics",
]
