"""Inverse dynamics of a recorded trial: coordinates and ground reactions in, generalized forces
out, as OpenSim's InverseDynamicsTool computes them.

The pipeline, step by step (each as OpenSim 4.6 does it):

1. **Low-pass filter** (default :data:`DEFAULT_CUTOFF_HZ` = 6 Hz; ``cutoff=None`` skips it):
   the coordinates are padded at both ends by N // 2 samples reflected and negated about the
   end values (``2 x_0 - x_k``: the value and slope are kept), resampled at the smallest time
   step when the steps are not uniform (a natural quintic spline through the padded samples,
   times ``t_0 + k dt`` accumulated while ``<= t_end``), then filtered by a **third-order
   Butterworth IIR** (bilinear transform with pre-warping, w_a = tan(pi f_c dt)) run forward and
   then backward over the samples (zero phase, an effective sixth order, -6 dB at f_c), each
   pass starting from the first three samples as they are.
2. **Differentiation**: a natural quintic interpolating spline through the (filtered) samples
   (the limit of Woltring's GCVSPL with zero error variance, OpenSim's ``GCVSpline(5, ...)``;
   third and fourth derivatives zero at the ends) gives q, q_dot and q_ddot at the sample times
   inside the trial's time range (with filtering: the resampled, padded grid's times; the
   first one can precede the trial's first time by the resampling's rounding).
3. **Ground reactions**: each :class:`ExternalLoad` (force, point of application, torque,
   sampled at its own rate) is interpolated in time by a natural cubic spline (OpenSim's
   ExternalForce: ``GCVSpline(3, ...)``; compiled: a tridiagonal solve of the second
   derivatives) and taken as the wrench about the ground origin (F, p x F + T) in ground axes
   (:func:`world_wrenches`, the one place where a wrench is formed).
4. **Inverse dynamics** of every sample, tau = M(q) q_ddot + C(q, q_dot) q_dot + g(q) -
   sum_i J_i^T f_i (eq. 23 with the external wrenches, J_i the spatial Jacobian of the joint
   moving body i, f_i its wrench about the ground origin), in the model's independent coordinates:
   a generalized force per coordinate, N m for a rotational coordinate, N for a translational
   one (OpenSim's labels ``<coordinate>_moment`` / ``_force``).

Muscles apply no force (OpenSim's ``forces_to_exclude Muscles``: the skeleton alone).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numba import njit
from scipy.interpolate import make_interp_spline

from biomech import coupling
from biomech.errors import InvalidInputError
from biomech.first_use import compiling
from biomech.io import forceplates as fp
from biomech.io.c3d import Recording
from biomech.io.errors import ColumnError, TrialError
from biomech.io.external_loads import ExternalLoads
from biomech.io.table import Table
from biomech.tree import Tree, frame_placements_batch

#: OpenSim's InverseDynamicsTool cut-off for the coordinates in its examples (Hz)
DEFAULT_CUTOFF_HZ = 6.0
#: degree of the differentiating spline (OpenSim's GCVSpline(5, ...): quintic)
SPLINE_DEGREE = 5
#: fewest samples a trial needs: OpenSim's GCVSpline refuses a quintic with fewer than twice its
#: order (2 x 6 = 12) points
MIN_FRAMES = 12
#: the steps count as uniform when mean step - smallest step <= this (s; OpenSim's SimTK::Eps)
UNIFORM_EPS = float(np.finfo(float).eps)


# -- 1. the low-pass filter -------------------------------------------------------------------


def pad(x: np.ndarray, n: int) -> np.ndarray:
    """``x`` (T, ...) with n samples prepended and appended, reflected and negated about the
    end values: x_{-k} = 2 x_0 - x_k, x_{T-1+k} = 2 x_{T-1} - x_{T-1-k} (k = 1..n)."""
    x = np.asarray(x, dtype=float)
    if n == 0:
        return x.copy()
    if n >= len(x):
        raise TrialError(f"cannot pad {len(x)} samples by {n}: the pad must be shorter")
    head = 2.0 * x[0] - x[n:0:-1]
    tail = 2.0 * x[-1] - x[-2 : -n - 2 : -1]
    return np.concatenate([head, x, tail])


def butterworth_coefficients(dt: float, cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    """(a (4,), b (4,)) of the third-order low-pass Butterworth filter at ``cutoff`` Hz for the
    step ``dt`` s: bilinear transform of 1 / ((s + 1)(s^2 + s + 1)) with w_a = tan(pi f_c dt),

        y_i = sum_k a_k x_{i-k} - sum_{k>0} b_k y_{i-k},  k = 0..3.
    """
    wa = np.tan(2.0 * np.pi * cutoff * dt / 2.0)
    wa2, wa3 = wa * wa, wa * wa * wa
    den = (wa + 1.0) * (wa2 + wa + 1.0)
    a = np.array([wa3, 3 * wa3, 3 * wa3, wa3]) / den
    b = np.array(
        [
            1.0,
            (3 * wa3 + 2 * wa2 - 2 * wa - 3) / den,
            (3 * wa3 - 2 * wa2 - 2 * wa + 3) / den,
            (wa - 1) * (wa2 - wa + 1) / den,
        ]
    )
    return a, b


def _one_pass(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """One pass of the recursion y_i = sum_k a_k x_{i-k} - sum_{k>0} b_k y_{i-k} for i >= 3,
    the first three samples passing as they are: scipy's ``lfilter`` (direct form II
    transposed) from i = 3 with its state set from those three samples (``lfiltic``'s
    formula, on every column at once)."""
    from scipy.signal import lfilter

    y = x.copy()
    if len(x) <= 3:
        return y
    # the delay-line state at i = 3 from the past inputs and outputs x_2, x_1, x_0 (= y)
    x2, x1, x0 = x[2], x[1], x[0]
    zi = np.stack(
        [
            (a[1] - b[1]) * x2 + (a[2] - b[2]) * x1 + (a[3] - b[3]) * x0,
            (a[2] - b[2]) * x2 + (a[3] - b[3]) * x1,
            (a[3] - b[3]) * x2,
        ]
    )
    y[3:], _ = lfilter(a, b, x[3:], axis=0, zi=zi)
    return y


def butterworth(x: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    """``x`` (T, ...) sampled every ``dt`` s, filtered forward then backward by the third-order
    Butterworth filter of :func:`butterworth_coefficients` (zero phase)."""
    fs = 1.0 / dt
    if not 0.0 < cutoff < 0.5 * fs:
        raise InvalidInputError(
            f"the cut-off frequency must be in (0, {0.5 * fs:.6g}) Hz (half the "
            f"{fs:.6g} Hz sampling rate), got {cutoff!r}"
        )
    a, b = butterworth_coefficients(dt, cutoff)
    forward = _one_pass(np.asarray(x, dtype=float), a, b)
    return _one_pass(forward[::-1], a, b)[::-1].copy()


def natural_quintic(time: np.ndarray, values: np.ndarray):
    """The natural quintic interpolating spline of ``values`` (T, ...) at ``time`` (T,)."""
    values = np.asarray(values, dtype=float)
    zero = np.zeros(values.shape[1:])
    natural = [(3, zero), (4, zero)]
    return make_interp_spline(time, values, k=SPLINE_DEGREE, bc_type=(natural, natural), axis=0)


def lowpass(time: np.ndarray, values: np.ndarray, cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    """Step 1 of the module docstring: (grid times (G,), filtered values (G, ...)) of the
    padded, if need be resampled, and filtered samples."""
    time = np.asarray(time, dtype=float)
    n = len(time)
    t, x = pad(time, n // 2), pad(values, n // 2)
    steps = np.diff(t)
    dt = float(steps.min())
    if (t[-1] - t[0]) / (len(t) - 1) - dt > UNIFORM_EPS:  # not uniform: resample at dt
        points: list[float] = []  # OpenSim's resampling: t0, t0 + dt, ... accumulated, <= t_end
        tk = float(t[0])
        while tk <= t[-1]:
            points.append(tk)
            tk += dt
        grid = np.array(points)
        x = natural_quintic(t, x)(grid)
        t = grid
    return t, butterworth(x, dt, cutoff)


# -- 2. q, q_dot, q_ddot ------------------------------------------------------------------------


@dataclass
class Kinematics:
    """``time`` (T,) s and ``q``, ``qd``, ``qdd`` (T, n) of the coordinates ``names`` (rad or m,
    per s, per s^2)."""

    time: np.ndarray
    names: list[str]
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def _last_at_or_before(grid: np.ndarray, t: float) -> int:
    """Index of the last grid time <= t (0 if none), as OpenSim's Storage::findIndex."""
    return max(int(np.searchsorted(grid, t, side="right")) - 1, 0)


def differentiate(
    time, values, names, cutoff: float | None = DEFAULT_CUTOFF_HZ, time_range=None
) -> Kinematics:
    """Steps 1-2: q, q_dot, q_ddot of ``values`` (T, n) sampled at ``time`` (T,) s, low-pass
    filtered at ``cutoff`` Hz first unless it is None, over ``time_range`` (t0, t1) (default:
    the whole trial)."""
    time = np.asarray(time, dtype=float)
    values = np.asarray(values, dtype=float)
    if len(time) < MIN_FRAMES:
        raise TrialError(
            f"the trial has {len(time)} samples; the quintic spline needs at least {MIN_FRAMES}"
        )
    if not np.all(np.isfinite(values)):
        bad = sorted({names[j] for j in np.nonzero(~np.isfinite(values))[1]})
        raise TrialError(f"the coordinates have gaps (NaN) in {', '.join(bad)}; fill them first")
    t0, t1 = (time[0], time[-1]) if time_range is None else map(float, time_range)
    if not (time[0] <= t0 < t1 <= time[-1]):
        raise InvalidInputError(
            f"time range ({t0:g}, {t1:g}) s must lie inside the trial's "
            f"({time[0]:g}, {time[-1]:g}) s"
        )
    grid, samples = (time, values) if cutoff is None else lowpass(time, values, cutoff)
    i0 = _last_at_or_before(grid, max(grid[0], t0))
    i1 = _last_at_or_before(grid, min(grid[-1], t1))
    spline = natural_quintic(grid, samples)
    at = grid[i0 : i1 + 1]
    return Kinematics(at, list(names), spline(at), spline(at, 1), spline(at, 2))


def coordinates(model) -> tuple[list[str], np.ndarray]:
    """(coordinate names, rotational flags (n,)) of ``model``: an OpenSim model's independent
    coordinates, or the 1-DOF joints of a biomech model (revolute: rotational)."""
    if hasattr(model, "coupling"):
        names = list(model.coordinate_names)
        kinds = getattr(model, "motion_types", {})
        return names, np.array([kinds.get(n, "rotational") == "rotational" for n in names])
    names, rot = [], []
    for j, name in zip(model.pin.joints[1:], model.pin.names[1:]):
        if j.nq != 1 or j.nv != 1:
            raise TrialError(
                f"joint {name!r} has {j.nq} coordinates; the inverse dynamics of a trial takes "
                "models of 1-DOF joints (an OpenSim model, or a biomech model without a free base)"
            )
        names.append(name)
        rot.append(not j.shortname().startswith("JointModelP"))
    return names, np.array(rot)


def trial_kinematics(
    model, table: Table, cutoff: float | None = DEFAULT_CUTOFF_HZ, time_range=None
) -> Kinematics:
    """The kinematics of ``model``'s coordinates from the motion ``table`` (an OpenSim
    ``.mot``: degrees converted to radians for the rotational coordinates when ``inDegrees``)."""
    names, rotational = coordinates(model)
    missing = [n for n in names if n not in table.labels]
    if missing:
        raise ColumnError(
            f"{table.source or 'the motion'} has no column for the coordinates "
            f"{', '.join(missing)} of model {model.name!r}"
        )
    values = table.columns(names)
    kin = differentiate(table.time, values, names, cutoff, time_range)
    if table.in_degrees:
        scale = np.where(rotational, np.pi / 180.0, 1.0)
        kin.q, kin.qd, kin.qdd = kin.q * scale, kin.qd * scale, kin.qdd * scale
    return kin


# -- 3. ground reactions --------------------------------------------------------------------------


@dataclass
class ExternalLoad:
    """A force ``force`` (T, 3) N applied to ``body`` at ``point`` (T, 3) m with a torque
    ``torque`` (T, 3) N m, sampled at ``time`` (T,) s; the force and torque are expressed in
    the frame ``force_frame``, the point in ``point_frame`` (a body name, or ``ground``)."""

    name: str
    body: str
    time: np.ndarray
    force: np.ndarray
    point: np.ndarray
    torque: np.ndarray
    force_frame: str = "ground"
    point_frame: str = "ground"
    _splines: list = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        self.time = np.asarray(self.time, dtype=float)
        for name in ("force", "point", "torque"):
            arr = np.asarray(getattr(self, name), dtype=float).reshape(len(self.time), 3)
            if not np.all(np.isfinite(arr)):
                raise TrialError(
                    f"external load {self.name!r}: its {name} has NaN or infinite samples"
                )
            setattr(self, name, arr)

    def at(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(force, point, torque), each (len(t), 3), at the times ``t``: a natural cubic spline
        through the samples (linear for 2-3 samples, constant for one, as OpenSim). Times more
        than one sample step outside the samples are refused (:class:`TrialError`)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        step = float(np.min(np.diff(self.time))) if len(self.time) > 1 else 0.0
        if t.size and (t.min() < self.time[0] - step or t.max() > self.time[-1] + step):
            raise TrialError(
                f"external load {self.name!r} is sampled over [{self.time[0]:g}, "
                f"{self.time[-1]:g}] s but the trial needs it over [{t.min():g}, {t.max():g}] s"
            )
        if not self._splines:
            data = np.concatenate([self.force, self.point, self.torque], axis=1)
            n = len(self.time)
            if n >= 4:
                x = np.ascontiguousarray(self.time)
                m = _natural_second_derivatives(x, np.ascontiguousarray(data))
                self._splines.append(lambda s: _natural_cubic(x, data, m, s))
            elif n >= 2:
                self._splines.append(
                    lambda s: np.column_stack([np.interp(s, self.time, c) for c in data.T])
                )
            else:
                self._splines.append(lambda s: np.repeat(data, len(s), axis=0))
        out = np.asarray(self._splines[0](t))
        return out[:, :3], out[:, 3:6], out[:, 6:]


@njit(cache=True)
def _natural_second_derivatives(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The second derivatives M (T, c) at the knots ``x`` (T,) of the natural cubic splines
    through the columns of ``y`` (T, c): M_0 = M_{T-1} = 0 and, for 0 < i < T - 1,

        h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1}
            = 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1}),   h_i = x_{i+1} - x_i,

    solved by forward elimination and back substitution (the system is tridiagonal and
    diagonally dominant)."""
    n, c = y.shape
    m = np.zeros((n, c))
    diag = np.empty(n)
    rhs = np.empty((n, c))
    for i in range(1, n - 1):
        h0, h1 = x[i] - x[i - 1], x[i + 1] - x[i]
        diag[i] = 2.0 * (h0 + h1)
        for j in range(c):
            rhs[i, j] = 6.0 * ((y[i + 1, j] - y[i, j]) / h1 - (y[i, j] - y[i - 1, j]) / h0)
        if i > 1:
            w = h0 / diag[i - 1]
            diag[i] -= w * h0
            for j in range(c):
                rhs[i, j] -= w * rhs[i - 1, j]
    for i in range(n - 2, 0, -1):
        h1 = x[i + 1] - x[i]
        for j in range(c):
            m[i, j] = (rhs[i, j] - h1 * m[i + 1, j]) / diag[i]  # (M_{T-1} = 0)
    return m


@njit(cache=True)
def _natural_cubic(x: np.ndarray, y: np.ndarray, m: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The natural cubic splines (knots ``x``, values ``y`` (T, c), second derivatives ``m``)
    at the times ``t``: on [x_k, x_{k+1}] (the end pieces continued outside the knots), with
    h = x_{k+1} - x_k, A = x_{k+1} - t, B = t - x_k,

        S(t) = (M_k A^3 + M_{k+1} B^3) / (6 h) + (y_k / h - M_k h / 6) A
               + (y_{k+1} / h - M_{k+1} h / 6) B."""
    n, c = y.shape
    out = np.empty((t.size, c))
    for i in range(t.size):
        k = min(max(np.searchsorted(x, t[i], side="right") - 1, 0), n - 2)
        h = x[k + 1] - x[k]
        a, b = x[k + 1] - t[i], t[i] - x[k]
        for j in range(c):
            out[i, j] = (
                (m[k, j] * a**3 + m[k + 1, j] * b**3) / (6.0 * h)
                + (y[k, j] / h - m[k, j] * h / 6.0) * a
                + (y[k + 1, j] / h - m[k + 1, j] * h / 6.0) * b
            )
    return out


def loads_from_external(loads: ExternalLoads) -> list[ExternalLoad]:
    """The forces of an OpenSim ExternalLoads file with their data (no point: the body
    origin; no torque: zero)."""
    table = loads.table()
    out = []
    for f in loads.forces:
        force, point, torque = f.data(table)
        zeros = np.zeros_like(force)
        point_frame = f.point_expressed_in_body if point is not None else f.applied_to_body
        out.append(
            ExternalLoad(
                f.name,
                f.applied_to_body,
                table.time,
                force,
                zeros if point is None else point,
                zeros if torque is None else torque,
                f.force_expressed_in_body,
                point_frame,
            )
        )
    return out


def loads_from_plates(
    recording: Recording, bodies: dict[int, str], lab_to_ground=None
) -> list[ExternalLoad]:
    """The reactions of the C3D force plates ``bodies`` {plate number (1-based): body} on those
    bodies: the force and the moment about the lab origin (the point is the origin, so no centre
    of pressure is needed), rotated into the model's ground by ``lab_to_ground`` (3, 3; default
    the identity)."""
    R = np.eye(3) if lab_to_ground is None else np.asarray(lab_to_ground, dtype=float)
    if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-9):
        raise InvalidInputError("lab_to_ground must be a 3x3 rotation matrix")
    out = []
    for number, body in bodies.items():
        if not 1 <= number <= len(recording.plates):
            raise TrialError(
                f"force plate {number} is not in the recording; it has plates "
                f"1-{len(recording.plates)}"
            )
        plate: fp.ForcePlate = recording.plates[number - 1]
        plate.require_contact()
        F, M = plate.force @ R.T, plate.moment @ R.T
        out.append(ExternalLoad(f"plate{number}", body, plate.time, F, np.zeros_like(F), M))
    return out


def body_names(model) -> list[str]:
    """The bodies a load can be applied to: an OpenSim model's bodies, or the links of a
    biomech model."""
    if getattr(model, "osim", None) is not None:
        return list(model.osim.bodies)
    return [f.name for f in model.pin.frames if f.type == pin.FrameType.BODY]


def check_bodies(model, loads: list[ExternalLoad]) -> None:
    """Raise :class:`TrialError` for a load on (or expressed in) a body the model lacks."""
    valid = body_names(model)
    for load in loads:
        for what, name in (
            ("is applied to body", load.body),
            ("is expressed in", load.force_frame),
            ("has its point in", load.point_frame),
        ):
            if name != "ground" and (name not in valid or not model.pin.existFrame(name)):
                raise TrialError(
                    f"external load {load.name!r} {what} {name!r}, which model {model.name!r} "
                    f"does not have; its bodies are: {', '.join(valid)}"
                )


def world_wrenches(load: ExternalLoad, F, p, T, placement) -> np.ndarray:
    """The one place where a load's wrench is formed: (F, p x F + T) about the ground origin in
    ground axes, (T, 6), for samples ``F``, ``p``, ``T`` (T, 3) in the load's frames;
    ``placement(frame)`` gives a body frame's (rotation (T, 3, 3), origin (T, 3)) in the
    ground."""
    F, p, T = (np.asarray(x, dtype=float) for x in (F, p, T))
    if load.force_frame != "ground":
        Rf, _ = placement(load.force_frame)
        F, T = (Rf @ F[..., None])[..., 0], (Rf @ T[..., None])[..., 0]
    if load.point_frame != "ground":
        Rp, op = placement(load.point_frame)
        p = (Rp @ p[..., None])[..., 0] + op
    return np.concatenate([F, np.cross(p, F) + T], axis=-1)


# -- 4. inverse dynamics ----------------------------------------------------------------------


def inverse_dynamics(model, kin: Kinematics, loads=()) -> np.ndarray:
    """Generalized forces (T, n) (N m or N) of ``kin`` with the external ``loads`` applied to
    their bodies (step 4 of the module docstring), for all frames at once:

        tau_full = RNEA(q, v, a) - sum_loads J_b(q)^T w_b,   tau = J_c^T tau_full,

    in two compiled passes over the frames (:class:`biomech.coupling._Batch`: the couplings,
    then the full model's RNEA of :mod:`biomech.tree`, the loads' share and J_c^T). J_b^T w_b
    is, for the joints j that move the load's body b, v_j . F + w_j . M with (v_j, w_j) joint
    j's motion vector about the ground origin and w_b = (F, M) the load's wrench about the
    ground origin (:func:`world_wrenches`); J_c the coupling's (the identity for a model
    without one)."""
    loads = list(loads)
    check_bodies(model, loads)
    for name, x in (("q", kin.q), ("q_dot", kin.qd), ("q_ddot", kin.qdd)):
        if not np.all(np.isfinite(x)):
            raise TrialError(f"the trial's {name} has non-finite values (NaN or inf)")
    if any(j.nq != 1 or j.nv != 1 for j in model.pin.joints[1:]):
        raise TrialError(
            f"model {model.name!r} has joints of more than one coordinate (a free base?); "
            "the inverse dynamics of a trial takes models of 1-DOF joints"
        )
    q, qd, qdd = (np.ascontiguousarray(x, dtype=float) for x in (kin.q, kin.qd, kin.qdd))
    if hasattr(model, "coupling"):
        b = coupling.batch(model)
        tree, index = b.tree, b.index
        qf, vf, af, d1 = b.state(q, qd, qdd)
    else:
        tree = model.__dict__.get("_tree")
        if tree is None:
            tree = model.__dict__["_tree"] = Tree(model.pin)
        index = np.arange(model.nv, dtype=np.int64)
        qf, vf, af, d1 = q, qd, qdd, np.ones_like(q)
    body_joint, wrench = None, None
    if loads:
        frames = sorted(
            {f for load in loads for f in (load.force_frame, load.point_frame)} - {"ground"}
        )
        if frames:
            with compiling("the inverse dynamics kernels", frame_placements_batch):
                R, o = frame_placements_batch(tree.ints, tree.reals, qf, *tree.frames(frames))

        def placement(frame: str):
            k = frames.index(frame)
            return R[:, k], o[:, k]

        body_joint = [0 if ld.body == "ground" else tree.frames([ld.body])[0][0] for ld in loads]
        wrench = np.empty((len(qf), len(loads), 6))
        for k, load in enumerate(loads):
            F, p, T = load.at(kin.time)
            wrench[:, k] = world_wrenches(load, F, p, T, placement)
    return coupling.coupled_rnea(tree, qf, vf, af, d1, index, model.nv, body_joint, wrench)


def generalized_force_labels(model) -> list[str]:
    """OpenSim's labels: ``<coordinate>_moment`` (rotational) or ``<coordinate>_force``."""
    names, rotational = coordinates(model)
    return [n + ("_moment" if r else "_force") for n, r in zip(names, rotational)]


def run(
    model,
    motion: Table,
    loads=(),
    cutoff: float | None = DEFAULT_CUTOFF_HZ,
    time_range=None,
) -> Table:
    """The whole pipeline: the generalized forces of ``model`` over the ``motion`` with the
    external ``loads``, as a :class:`~biomech.io.Table` ready for
    :func:`biomech.io.write_storage`."""
    kin = trial_kinematics(model, motion, cutoff, time_range)
    tau = inverse_dynamics(model, kin, loads)
    return Table(
        kin.time,
        generalized_force_labels(model),
        tau,
        "Inverse Dynamics Generalized Forces",
        False,
    )


def heel_strikes(load: ExternalLoad, threshold: float = fp.COP_THRESHOLD) -> np.ndarray:
    """Times (s) at which the load's force magnitude rises through ``threshold`` N (the
    contacts' starts: heel strikes for a ground reaction under a foot)."""
    on = np.linalg.norm(load.force, axis=1) >= threshold
    return load.time[1:][on[1:] & ~on[:-1]]


def figure(result: Table, path: str | os.PathLike, events: dict[str, np.ndarray] | None = None):
    """A PNG of the joint moments (N m) and, in a second panel, the forces (N) over the trial;
    ``events`` {label: times (s)} are marked as vertical lines (e.g. heel strikes)."""
    from biomech.viz import figures

    moments = [i for i, lab in enumerate(result.labels) if lab.endswith("_moment")]
    forces = [i for i, lab in enumerate(result.labels) if not lab.endswith("_moment")]
    panels = [(idx, unit) for idx, unit in ((moments, "N m"), (forces, "N")) if idx]
    with figures.drawing(
        figures.WIDTH_IN, 1.0 + 2.6 * len(panels), len(panels), 1, sharex=True
    ) as (fig, axes):
        for ax, (idx, unit) in zip(axes[:, 0], panels):
            for i in idx:
                ax.plot(result.time, result.data[:, i], label=result.labels[i])
            ax.set_ylabel(f"generalized force [{unit}]")
            styles = ["--", ":", "-."]
            for k, (label, times) in enumerate((events or {}).items()):
                for j, t in enumerate(np.atleast_1d(times)):
                    ax.axvline(
                        t, color="0.3", ls=styles[k % 3], lw=0.8, label=label if j == 0 else None
                    )
            ax.legend(loc="upper left", ncol=3, fontsize=6)
        axes[-1, 0].set_xlabel("t [s]")
        fig.suptitle("Inverse dynamics")
    return figures.save(fig, Path(path))


# -- the command line -----------------------------------------------------------------------

#: C3D lab axes (z up) to a model's ground whose gravity is along -y (OpenSim): x -> x,
#: y -> -z, z -> y
C3D_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def load_model(name: str):
    """An ``.osim`` file (read by :func:`biomech.opensim.read`) or a biomech model name/URDF."""
    if name.endswith(".osim"):
        try:
            from biomech import opensim
        except ImportError:  # pragma: no cover - the reader ships with biomech
            raise InvalidInputError(
                f"cannot read {name}: this biomech has no .osim reader"
            ) from None
        return opensim.read(name)
    from biomech import load

    return load(name)


def lab_to_ground(model) -> np.ndarray:
    """The rotation from a C3D lab (z up) to ``model``'s ground: the identity when its gravity
    points along -z, :data:`C3D_TO_Y_UP` when along -y."""
    g = np.asarray(model.pin.gravity.linear, dtype=float)
    up = -g / np.linalg.norm(g)
    if np.allclose(up, [0, 0, 1]):
        return np.eye(3)
    if np.allclose(up, [0, 1, 0]):
        return C3D_TO_Y_UP
    raise InvalidInputError(
        f"model {model.name!r} has gravity {g.tolist()}; force plates are mapped to models whose "
        "gravity points along -y or -z"
    )


def _plate_body(text: str) -> tuple[int, str]:
    number, sep, body = text.partition("=")
    if not sep or not number.strip().isdigit() or not body.strip():
        raise InvalidInputError(f"--plate takes N=BODY (e.g. 1=calcn_r), got {text!r}")
    return int(number), body.strip()


def _cutoff(text: str) -> float | None:
    if text.lower() in ("none", "off", "-1"):
        return None
    try:
        return float(text)
    except ValueError:
        raise InvalidInputError(
            f"--cutoff takes a frequency in Hz or 'none', got {text!r}"
        ) from None


def register(subparsers) -> None:
    import argparse

    p = subparsers.add_parser(
        "id",
        help="inverse dynamics of a recorded trial (joint moments, as OpenSim's ID tool)",
        description=(
            "Generalized forces of MODEL (an .osim file or a biomech model) over the motion "
            "FILE.mot with ground reactions from an OpenSim ExternalLoads file or a C3D file's "
            "force plates. Writes DIR/inverse_dynamics.sto (OpenSim Storage), "
            "DIR/inverse_dynamics.csv and DIR/inverse_dynamics.png (the joint moments, contact "
            "starts marked)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("model", metavar="MODEL", help="an .osim file, a biomech model name or a URDF")
    p.add_argument("--coordinates", required=True, metavar="FILE.mot", help="the motion")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--external-loads", metavar="GRF.xml", help="OpenSim ExternalLoads file")
    src.add_argument("--c3d", metavar="FILE.c3d", help="C3D file with force plates")
    p.add_argument(
        "--plate",
        action="append",
        default=[],
        metavar="N=BODY",
        help="with --c3d: force plate N (1-based) acts on BODY (repeatable)",
    )
    p.add_argument(
        "--cutoff",
        default=str(DEFAULT_CUTOFF_HZ),
        help="low-pass cut-off of the coordinates, Hz, or 'none' (default %(default)s)",
    )
    p.add_argument(
        "--out", required=True, metavar="DIR", help="output folder (created or replaced whole)"
    )
    p.set_defaults(func=_command)


def _command(args) -> int:
    from biomech.atomic import atomic_dir, check_dir
    from biomech.io import read_c3d, read_external_loads, read_storage, write_csv, write_storage

    check_dir(args.out)  # refuse a bad destination before computing
    cutoff = _cutoff(args.cutoff)
    if args.plate and not args.c3d:
        raise InvalidInputError("--plate needs --c3d")
    model = load_model(args.model)
    motion = read_storage(args.coordinates)
    loads: list[ExternalLoad] = []
    if args.external_loads:
        loads = loads_from_external(read_external_loads(args.external_loads))
    elif args.c3d:
        if not args.plate:
            raise InvalidInputError("--c3d needs --plate N=BODY for each plate to apply")
        plates = dict(_plate_body(t) for t in args.plate)
        loads = loads_from_plates(read_c3d(args.c3d), plates, lab_to_ground(model))
    result = run(model, motion, loads, cutoff)
    if not np.all(np.isfinite(result.data)):  # pragma: no cover - inputs are checked finite
        raise TrialError("the inverse dynamics gave non-finite generalized forces")
    with atomic_dir(args.out) as tmp:
        write_storage(tmp / "inverse_dynamics.sto", result)
        write_csv(tmp / "inverse_dynamics.csv", result)
        events = {f"contact start ({ld.name})": heel_strikes(ld) for ld in loads}
        figure(result, tmp / "inverse_dynamics.png", events)
    print(Path(args.out))
    return 0
