"""Forward simulation of muscle-driven motion: the chain of Fig. 5 from neural excitation to
movement, excitation -> activation -> musculotendon force -> joint torques -> skeleton -> motion.

The state of a model with n coordinates and m muscles (compliant tendons) is
y = (q, v, a, l_M): coordinates q (n), speeds v = dq/dt (n), activations a (m) and fibre
lengths l_M (m), the states of OpenSim's ``Thelen2003Muscle`` and
``Millard2012EquilibriumMuscle``. Its derivative, for excitations u(t) (linear between samples,
like OpenSim's ``PrescribedController`` of piecewise-linear functions) and optional prescribed
coordinate torques tau(t) (OpenSim's ``CoordinateActuator``, e.g. CMC's reserves), is

    dq/dt   = v,
    da/dt   = activation_rate(u, a)                      (first-order activation dynamics),
    dl_M/dt = v_M(l_MT(q), a, l_M)                       (the fibre velocity that balances the
                                                          tendon: F_M(a, l_M, v_M) cos(phi) = F_T),
    F_T     = f_max f_T((l_MT - l_M cos(phi)) / l_slack) (the tendon force, the muscle's tension),
    Q       = -(dl/dq)^T F_T + tau                       (generalized forces, eq. 12-13),
    dv/dt   = M(q)^-1 (Q - C(q, v) v - g(q))             (forward dynamics, eq. 14 / eq. 23),

with l_MT(q) the path lengths and dl/dq their analytic Jacobian
(:mod:`biomech.muscles.path`). The initial fibre lengths default to the compliant-tendon
equilibrium at zero fibre velocity (:meth:`Musculotendon.equilibrium`) and the initial
activations to the first excitations.

Integrators (``method``): ``"compiled"`` (the default where it applies: Thelen 2003 muscles, no
coupling or a linear one, q_full = A q + b, as Arm26's identity, and no moving path points) runs
the derivative and a Dormand-Prince 5(4) integrator compiled end to end, segment by segment
between the control samples (:mod:`biomech.muscles.forward_compiled`); ``"imex"``, on the same
models, the compiled additive Runge-Kutta scheme explicit in q, v, a and implicit in the stiff
fibre lengths (four path evaluations a step, steps the stiffness does not bound); the others,
and every model it does not apply to (Millard 2012 muscles, nonlinear couplings such as
Gait10dof18musc's knee, moving path points), use SciPy's ``solve_ivp``. Its default there,
LSODA, switches between non-stiff Adams and stiff BDF steps as the problem demands: a weakly
activated fibre on a stiff tendon makes dl_M/dt stiff (time constants of a few milliseconds
against the ~10 ms of activation and the slower motion), while a strongly activated one does
not. The implicit methods ("BDF", "Radau") use a Jacobian that reuses the path and mass-matrix
evaluation for the muscle states (each muscle's states change only its own rates and, through
its tension, dv/dt), and finite differences of the whole chain for q and v.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from biomech.errors import InvalidInputError
from biomech.muscles import activation as act
from biomech.muscles.musculotendon import MINIMUM_ACTIVATION
from biomech.muscles.path import Muscle, _evaluate

if TYPE_CHECKING:
    from biomech.models.model import Model

#: muscle kinds whose fibre length is the state (OpenSim's equilibrium muscles)
KINDS = ("thelen2003", "millard2012")
#: the compiled integrators (:mod:`biomech.muscles.forward_compiled`): Dormand-Prince 5(4), and
#: the additive Runge-Kutta scheme implicit in the fibre lengths
COMPILED, IMEX = "compiled", "imex"
#: integration methods: those of ``solve_ivp`` (LSODA: stiffness detected automatically) and
#: the compiled ones
METHODS = ("LSODA", "BDF", "Radau", "RK45", "DOP853", COMPILED, IMEX)
#: default integration method where the compiled one does not apply
METHOD = "LSODA"
#: default relative tolerance of the integrator; the absolute tolerances are RTOL times the
#: state's scale: 1 rad (or m) for q, ``SPEED_SCALE`` for v, 1 for a, l_opt for l_M. On Arm26
#: replaying CMC's excitations 1e-7 keeps within 6e-7 rad of the converged motion until a jump
#: of BIClong's path length, whose outcome depends on errors of ~1e-5 rad (1e-6: 1.5e-5 rad)
RTOL = 1e-7
#: default relative tolerance of the compiled integrator: its explicit steps across the kink of
#: the activation rate at u = a make activation errors of ~6e-6 at 1e-7 on that replay's first
#: 0.3 s (over the run 1e-8 keeps within 2.1e-5 rad, 1e-7 within 1.5e-4), and its steps are
#: cheap
RTOL_COMPILED = 1e-8
#: default relative tolerance of "imex": on that replay its steps are then one per control
#: interval (2.2 ms) or shorter, and it keeps within 1.7e-5 rad of the converged motion on the
#: first 0.7 s (3.7e-4 over the run, whose end depends on errors of ~1e-5 rad)
RTOL_IMEX = 1e-5
#: speed scale of the absolute tolerance (rad/s or m/s)
SPEED_SCALE = 10.0
#: finite-difference step of the Jacobian, relative (q, v) and of the muscle states
JACOBIAN_STEP = 1e-7


@dataclass(frozen=True)
class Simulation:
    """A forward simulation: at the output times ``t`` (k,) s, coordinates ``q`` (k, n) and
    speeds ``v`` (k, n) (rad, m, rad/s, m/s), and per muscle (in ``muscles`` order) the
    excitation ``u``, activation ``a``, fibre length ``fiber_length`` (m), path length
    ``length`` (m) and tendon force ``force`` (N), each (k, m). ``evaluations`` counts the
    evaluations of the state derivative and ``seconds`` the wall time of the integration."""

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    u: NDArray[np.float64]
    a: NDArray[np.float64]
    fiber_length: NDArray[np.float64]
    length: NDArray[np.float64]
    force: NDArray[np.float64]
    coordinates: list[str]
    muscles: list[str]
    method: str
    evaluations: int
    seconds: float


class _Excitations:
    """Samples (T, k) linear in time between the sample times."""

    def __init__(self, t: NDArray[np.float64], values: NDArray[np.float64]) -> None:
        self.t, self.values = t, values
        self.slopes = np.diff(values, axis=0) / np.diff(t)[:, None]

    def __call__(self, t: float) -> NDArray[np.float64]:
        i = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2))
        return self.values[i] + (t - self.t[i]) * self.slopes[i]


class _Muscles:
    """The muscle block of the chain: activation rates, fibre velocities and tendon forces of
    all muscles, each muscle through its :class:`Musculotendon`."""

    def __init__(self, muscles: Sequence[Muscle]) -> None:
        self.muscles = list(muscles)
        self.units = [m.unit for m in muscles]
        self.kinds = sorted({m.kind for m in muscles})
        # (kind, indices, constants as arrays) for the activation rates
        self.groups: list[tuple[str, NDArray[np.intp], dict[str, NDArray[np.float64]]]] = []
        for kind in self.kinds:
            members = [i for i, m in enumerate(muscles) if m.kind == kind]
            consts = [act._constants(kind, dict(muscles[i].activation)) for i in members]
            arrays = {k: np.array([c[k] for c in consts]) for k in consts[0]}
            self.groups.append((kind, np.array(members), arrays))
        self.minimum = np.empty(len(muscles))
        for _, idx, p in self.groups:
            self.minimum[idx] = p["minimum_activation"]
        self.l_opt = np.array([u.l_opt for u in self.units])

    def activation_rate(self, u: NDArray[np.float64], a: NDArray[np.float64]) -> NDArray:
        out = np.empty_like(a)
        for kind, idx, p in self.groups:
            out[idx] = act._rate(kind, p, u[idx], a[idx])
        return out

    def force_activation(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The activation inside the force, clamped to [minimum_activation, 1] as OpenSim."""
        return np.clip(a, self.minimum, 1.0)

    def fiber(
        self, l_MT: NDArray[np.float64], a: NDArray[np.float64], l_M: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(fibre velocities (m/s), tendon forces (N)) of every muscle."""
        aa = self.force_activation(a)
        vel = np.empty_like(a)
        force = np.empty_like(a)
        for i, unit in enumerate(self.units):
            lm = max(l_M[i], unit.min_fiber_length)
            vel[i] = unit.fiber_velocity(l_MT[i], aa[i], lm)
            force[i] = unit.tendon_force(l_MT[i] - lm * unit.cos_pennation(lm))
        return vel, force

    def fiber_one(self, i: int, l_MT: float, a: float, l_M: float) -> tuple[float, float]:
        unit = self.units[i]
        aa = min(max(a, self.minimum[i]), 1.0)
        lm = max(l_M, unit.min_fiber_length)
        v = float(unit.fiber_velocity(l_MT, aa, lm))
        return v, float(unit.tendon_force(l_MT - lm * unit.cos_pennation(lm)))


def _check_muscles(model: Model) -> list[Muscle]:
    muscles = list(getattr(model, "muscles", None) or [])
    if not muscles:
        raise InvalidInputError(
            f"model {getattr(model, 'name', model)!r} has no muscles (read an OpenSim model with "
            "muscles, biomech.opensim.read)"
        )
    for m in muscles:
        if m.kind not in KINDS:
            raise InvalidInputError(
                f"muscle {m.name!r} is a {m.kind} muscle; the forward simulation integrates "
                f"{' and '.join(KINDS)} muscles (fibre length as the state)"
            )
        if m.ignore_tendon_compliance or m.ignore_activation_dynamics:
            flag = (
                "ignore_tendon_compliance"
                if m.ignore_tendon_compliance
                else "ignore_activation_dynamics"
            )
            raise InvalidInputError(
                f"muscle {m.name!r} sets {flag}; the forward simulation integrates compliant "
                "tendons and activation dynamics"
            )
        lo = act._constants(m.kind, dict(m.activation))["minimum_activation"]
        if lo < MINIMUM_ACTIVATION[m.kind]:
            raise InvalidInputError(
                f"muscle {m.name!r} has minimum_activation {lo:g}; the forward simulation "
                f"needs at least {MINIMUM_ACTIVATION[m.kind]:g} for {m.kind}"
            )
    return muscles


def _samples(
    t: NDArray[np.float64], values: Mapping[str, ArrayLike], names: Sequence[str], what: str
) -> NDArray[np.float64]:
    out = np.empty((len(t), len(names)))
    for k, name in enumerate(names):
        col = np.asarray(values[name], dtype=float)
        if col.shape != t.shape:
            raise InvalidInputError(
                f"{what} of {name!r} has shape {col.shape}; it needs one value per time ({t.size})"
            )
        if not np.all(np.isfinite(col)):
            raise InvalidInputError(f"{what} of {name!r} is not finite (NaN or inf)")
        out[:, k] = col
    return out


def check_controls(
    model: Model, t: ArrayLike, excitations: Mapping[str, ArrayLike]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(t (T,), excitations (T, m) in ``model.muscles`` order) of the samples ``excitations``
    {muscle name: (T,) values in [0, 1]} at the times ``t`` (s, strictly increasing); every
    muscle of the model needs an excitation and every name must be a muscle of the model."""
    muscles = _check_muscles(model)
    names = [m.name for m in muscles]
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or tt.size < 2 or not np.all(np.isfinite(tt)):
        raise InvalidInputError(
            "the control times must be a 1-D array of at least two finite times (s)"
        )
    steps = np.diff(tt)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0])
        raise InvalidInputError(
            f"the control times must increase strictly, but t = {tt[i + 1]:.9g} s follows "
            f"t = {tt[i]:.9g} s"
        )
    unknown = [k for k in excitations if k not in names]
    if unknown:
        raise InvalidInputError(
            f"excitations for {', '.join(map(repr, unknown))}, which model {model.name!r} "
            f"lacks; its muscles are: {', '.join(names)}"
        )
    missing = [k for k in names if k not in excitations]
    if missing:
        raise InvalidInputError(
            f"no excitation for muscle{'s' if len(missing) > 1 else ''} "
            f"{', '.join(map(repr, missing))} of model {model.name!r}"
        )
    u = _samples(tt, excitations, names, "the excitation")
    bad = (u < 0) | (u > 1)
    if np.any(bad):
        i, k = (int(x[0]) for x in np.nonzero(bad))
        raise InvalidInputError(
            f"the excitation of {names[k]!r} is {u[i, k]:g} at t = {tt[i]:.9g} s; excitations "
            "must be in [0, 1]"
        )
    return tt, u


class _Chain:
    """The state derivative f(t, y) of the module doc and its Jacobian."""

    def __init__(
        self,
        model: Model,
        controls: _Excitations,
        torques: _Excitations | None,
        tidx: NDArray[np.intp],
    ) -> None:
        self.model = model
        self.muscles = _Muscles(_check_muscles(model))
        self.n, self.m = model.nv, len(self.muscles.muscles)
        self.controls, self.torques, self.tidx = controls, torques, tidx
        self.evaluations = 0
        self.progress: Callable[[float], object] | None = None

    def split(self, y: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        n, m = self.n, self.m
        return y[:n], y[n : 2 * n], y[2 * n : 2 * n + m], y[2 * n + m :]

    def tau(self, t: float) -> NDArray[np.float64]:
        tau = np.zeros(self.n)
        if self.torques is not None:
            np.add.at(tau, self.tidx, self.torques(t))
        return tau

    def dynamics(
        self, q: NDArray[np.float64], v: NDArray[np.float64], Q: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(dv/dt, M^-1) for generalized forces Q: eq. 14, through the coupling of a model
        read from an OpenSim file (M = J^T M_full J, h = J^T h_full(phi, J v, Jd v))."""
        model = self.model
        coupling = getattr(model, "coupling", None)
        if coupling is None:
            h = pin.nonLinearEffects(model.pin, model.data, q, v)
            M = pin.crba(model.pin, model.data, q)
        else:
            f, J, vf, bias = coupling.state(q, v)
            h = J.T @ pin.rnea(model.pin, model.data, f, vf, bias)
            M = pin.crba(model.pin, model.data, f)
        M = np.triu(M) + np.triu(M, 1).T
        if coupling is not None:
            M = J.T @ M @ J
        Minv = np.linalg.inv(M)
        return Minv @ (Q - h), Minv

    def parts(self, t: float, y: NDArray[np.float64]) -> tuple[Any, ...]:
        q, v, a, lM = self.split(y)
        a = np.clip(a, 0.0, 1.0)
        u = self.controls(t)
        lengths, dl = _evaluate(self.model, q, True)
        vel, F = self.muscles.fiber(lengths, a, lM)
        Q = self.tau(t) - dl.T @ F
        vd, Minv = self.dynamics(q, v, Q)
        return q, v, a, lM, u, lengths, dl, vel, F, vd, Minv

    def __call__(self, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        self.evaluations += 1
        if self.progress is not None:
            self.progress(t)
        if not np.all(np.isfinite(y)):  # an explicit method's trial step blew up: rejected
            return np.full_like(y, np.nan)
        with np.errstate(all="ignore"):
            q, v, a, lM, u, lengths, dl, vel, F, vd, Minv = self.parts(t, y)
        out = np.concatenate([v, vd, self.muscles.activation_rate(u, a), vel])
        return out if np.all(np.isfinite(out)) else np.full_like(y, np.nan)

    def jacobian(self, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        """df/dy: the q and v columns by forward differences of the whole chain; the muscle
        columns from each muscle's own forward differences of (da/dt, v_M, F_T), mapped to
        dv/dt through -M^-1 (dl/dq)^T."""
        n, m = self.n, self.m
        f0 = self(t, y)
        q, v, a, lM, u, lengths, dl, vel, F, vd, Minv = self.parts(t, y)
        J = np.zeros((y.size, y.size))
        for j in range(2 * n):
            h = JACOBIAN_STEP * max(1.0, abs(y[j]))
            yy = y.copy()
            yy[j] += h
            J[:, j] = (self(t, yy) - f0) / h
        rate0 = self.muscles.activation_rate(u, a)
        pull = -Minv @ dl.T  # dv/dt per newton of each muscle (n, m)
        ia, il = 2 * n, 2 * n + m
        for i in range(m):
            ha = JACOBIAN_STEP
            aa = a.copy()
            aa[i] = a[i] + ha if a[i] + ha <= 1.0 else a[i] - ha
            step = aa[i] - a[i]
            J[ia + i, ia + i] = (self.muscles.activation_rate(u, aa)[i] - rate0[i]) / step
            va, Fa = self.muscles.fiber_one(i, lengths[i], aa[i], lM[i])
            J[il + i, ia + i] = (va - vel[i]) / step
            J[n : 2 * n, ia + i] = pull[:, i] * (Fa - F[i]) / step
            hl = JACOBIAN_STEP * self.muscles.l_opt[i]
            vl, Fl = self.muscles.fiber_one(i, lengths[i], a[i], lM[i] + hl)
            J[il + i, il + i] = (vl - vel[i]) / hl
            J[n : 2 * n, il + i] = pull[:, i] * (Fl - F[i]) / hl
        return J


def compiled_applies(model: Model) -> str | None:
    """None when the compiled integrator applies to ``model`` (Thelen 2003 muscles, a linear
    coupling or none, no moving path points), else what it does not apply to (for a
    message; :func:`biomech.muscles.forward_compiled.why_not`)."""
    from biomech.muscles.forward_compiled import why_not

    _check_muscles(model)
    return why_not(model)


def _simulate_compiled(
    model: Model,
    chain: _Chain,
    tt: NDArray[np.float64],
    u: NDArray[np.float64],
    y0: NDArray[np.float64],
    out_t: NDArray[np.float64],
    t1: float,
    rtol: float,
    atol: NDArray[np.float64],
    progress: Callable[[float], object] | None,
    coordinates: list[str],
    method: str,
) -> Simulation:
    from biomech.muscles import forward_compiled

    n, m = chain.n, chain.m
    torques = None if chain.torques is None else chain.torques.values
    start = time.perf_counter()
    status, reached, Y, lengths, forces, evaluations = forward_compiled.run(
        model, chain.muscles.muscles, tt, u, torques, chain.tidx, y0, out_t, t1, rtol, atol,
        progress, imex=method == IMEX,
    )  # fmt: skip
    seconds = time.perf_counter() - start
    if status != forward_compiled.OK:
        raise InvalidInputError(
            f"the integration failed at t = {reached:.6g} s: the step size fell below the "
            "smallest step at that time"
        )
    return Simulation(
        t=out_t.copy(),
        q=Y[:, :n],
        v=Y[:, n : 2 * n],
        u=np.array([chain.controls(x) for x in out_t]),
        a=np.clip(Y[:, 2 * n : 2 * n + m], 0.0, 1.0),
        fiber_length=Y[:, 2 * n + m :],
        length=lengths,
        force=forces,
        coordinates=coordinates,
        muscles=[x.name for x in chain.muscles.muscles],
        method=method,
        evaluations=evaluations,
        seconds=seconds,
    )


def initial_fiber_lengths(model: Model, q: ArrayLike, a: ArrayLike) -> NDArray[np.float64]:
    """The compliant-tendon equilibrium fibre lengths (m,) m at the coordinates q and the
    activations a (zero fibre velocity, :meth:`Musculotendon.equilibrium`)."""
    muscles = _check_muscles(model)
    lengths, _ = _evaluate(model, q, False)
    a = np.broadcast_to(np.asarray(a, dtype=float), (len(muscles),))
    return np.array([float(m.unit.equilibrium(lengths[i], a[i])[0]) for i, m in enumerate(muscles)])


def simulate(
    model: Model,
    t: ArrayLike,
    excitations: Mapping[str, ArrayLike],
    *,
    t_end: float | None = None,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    a0: ArrayLike | None = None,
    fiber_lengths: ArrayLike | None = None,
    torques: Mapping[str, ArrayLike] | None = None,
    times: ArrayLike | None = None,
    method: str | None = None,
    rtol: float | None = None,
    progress: Callable[[float], object] | None = None,
) -> Simulation:
    """Integrate the muscle-driven motion of ``model`` (read from an OpenSim file, with
    Thelen 2003 or Millard 2012 muscles) from t[0] to ``t_end`` (default t[-1]).

    Args:
        model: a model with muscles (read from an OpenSim file, or one of biomech's with a
            muscle sidecar), without a free-flyer base.
        t: the control sample times (T,) s, strictly increasing.
        excitations: {muscle name: (T,) excitations in [0, 1]}, one per muscle of the model,
            linear between the samples.
        t_end: the final time (s), in (t[0], t[-1]].
        q0: initial coordinates (default: the coordinates' defaults).
        v0: initial speeds (default: at rest).
        a0: initial activations (m,) in [0, 1] (default: the first excitations).
        fiber_lengths: initial fibre lengths (m,) m (default: the compliant-tendon
            equilibrium at q0 and a0, :func:`initial_fiber_lengths`).
        torques: {coordinate name: (T,) generalized forces, N m or N} added to the muscles'
            (OpenSim's CoordinateActuator: control x optimal force), linear between samples.
        times: output times (s) inside [t[0], t_end] (default: the control times up to t_end
            and t_end).
        method: one of ``METHODS``; default ``"compiled"`` where it applies
            (:func:`compiled_applies`), else ``METHOD`` (LSODA).
        rtol: relative tolerance of the integrator (absolute: module constants); default
            ``RTOL_COMPILED`` for "compiled", ``RTOL_IMEX`` for "imex", ``RTOL`` for the
            others.
        progress: called with the simulated time at every evaluation of the derivative (the
            compiled integrator: every ``forward_compiled.CHUNK`` control intervals).
    """
    tt, u = check_controls(model, t, excitations)
    muscles = _check_muscles(model)
    names = [m.name for m in muscles]
    if method is not None and method not in METHODS:
        raise InvalidInputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    why = compiled_applies(model)
    if method is None:
        method = COMPILED if why is None else METHOD
    elif method in (COMPILED, IMEX) and why is not None:
        raise InvalidInputError(f"the compiled integrator does not apply to {why}")
    if rtol is None:
        rtol = {COMPILED: RTOL_COMPILED, IMEX: RTOL_IMEX}.get(method, RTOL)
    if not (np.isfinite(rtol) and 1e-13 <= rtol <= 1e-2):
        raise InvalidInputError(f"rtol must be in [1e-13, 1e-2], got {rtol}")
    t0 = float(tt[0])
    t1 = float(tt[-1]) if t_end is None else float(t_end)
    if not (np.isfinite(t1) and t0 < t1 <= tt[-1]):
        raise InvalidInputError(
            f"t_end must be after the first control time {t0:g} s and not after the last "
            f"{tt[-1]:g} s, got {t_end}"
        )
    from biomech.dynamics import configuration

    if model.nq != model.nv:
        raise InvalidInputError(
            f"model {model.name!r} has a free-flyer base (nq {model.nq} != nv {model.nv}); "
            "the forward simulation integrates q with dq/dt = v: load it with a fixed base"
        )
    q = configuration(model, model.neutral() if q0 is None else q0)
    n, m = model.nv, len(muscles)
    v = np.zeros(n) if v0 is None else np.asarray(v0, dtype=float)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise InvalidInputError(f"v0 must be {n} finite speeds, got shape {v.shape}")
    a = u[0].copy() if a0 is None else act._unit_interval(a0, "a0")
    if a.shape != (m,):
        raise InvalidInputError(f"a0 must be {m} activations, got shape {a.shape}")
    if fiber_lengths is None:
        lM = initial_fiber_lengths(model, q, a)
    else:
        lM = np.asarray(fiber_lengths, dtype=float)
        if lM.shape != (m,) or not np.all(np.isfinite(lM) & (lM > 0)):
            raise InvalidInputError(
                f"fiber_lengths must be {m} positive lengths (m), got {fiber_lengths!r:.80}"
            )
    # a model read from an OpenSim file names its coordinates, a URDF model its 1-DOF joints
    coordinates = list(getattr(model, "coordinate_names", None) or model.joint_names)
    tidx = np.zeros(0, dtype=int)
    tq = None
    if torques:
        cnames = list(torques)
        for c in cnames:
            if c not in coordinates:
                raise InvalidInputError(
                    f"torques for {c!r}, which is not a coordinate of model {model.name!r}; "
                    f"its coordinates are: {', '.join(coordinates)}"
                )
        tidx = np.array([coordinates.index(c) for c in cnames])
        tq = _Excitations(tt, _samples(tt, torques, cnames, "the torque"))
    if times is None:
        out_t = np.append(tt[(tt >= t0) & (tt < t1)], t1)
    else:
        out_t = np.asarray(times, dtype=float)
        if (
            out_t.ndim != 1
            or out_t.size < 1
            or not np.all(np.isfinite(out_t))
            or np.any(np.diff(out_t) <= 0)
            or out_t[0] < t0
            or out_t[-1] > t1
        ):
            raise InvalidInputError(
                f"times must be increasing output times inside [{t0:g}, {t1:g}] s"
            )
    chain = _Chain(model, _Excitations(tt, u), tq, tidx)
    chain.progress = progress
    scale = np.concatenate([np.ones(n), np.full(n, SPEED_SCALE), np.ones(m), chain.muscles.l_opt])
    y0 = np.concatenate([q, v, a, lM])
    if method in (COMPILED, IMEX):
        return _simulate_compiled(
            model, chain, tt, u, y0, out_t, t1, rtol, rtol * scale, progress, coordinates, method
        )
    kw = {"jac": chain.jacobian} if method in ("BDF", "Radau", "LSODA") else {}
    start = time.perf_counter()
    with np.errstate(all="ignore"):  # a rejected trial step may overflow in the error norm
        sol = solve_ivp(
            chain, (t0, t1), y0, method=method, t_eval=out_t, rtol=rtol, atol=rtol * scale, **kw
        )
    seconds = time.perf_counter() - start
    if not sol.success:
        raise InvalidInputError(f"the integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    Y = sol.y.T
    qs, vs = Y[:, :n], Y[:, n : 2 * n]
    As, lMs = np.clip(Y[:, 2 * n : 2 * n + m], 0.0, 1.0), Y[:, 2 * n + m :]
    us = np.array([chain.controls(x) for x in sol.t])
    lengths = np.empty_like(lMs)
    forces = np.empty_like(lMs)
    for k in range(len(sol.t)):
        lengths[k], _ = _evaluate(model, qs[k], False)
        forces[k] = chain.muscles.fiber(lengths[k], As[k], lMs[k])[1]
    return Simulation(
        t=sol.t,
        q=qs,
        v=vs,
        u=us,
        a=As,
        fiber_length=lMs,
        length=lengths,
        force=forces,
        coordinates=coordinates,
        muscles=names,
        method=method,
        evaluations=chain.evaluations,
        seconds=seconds,
    )
