"""The forward simulation of :mod:`biomech.muscles.forward` compiled end to end (numba): the
state derivative and the integrator, with no Python between two steps.

The derivative is exactly that of ``forward._Chain``: for y = (q, v, a, l_M),

    dq/dt = v,   da/dt = activation_rate(u(t), a),   dl_M/dt = v_M(l_MT(q), a, l_M),
    Q = tau(t) - (dl/dq)^T F_T,   M(q) dv/dt = Q - h(q, v)      (eq. 12-14),

with u(t) and tau(t) linear between their samples, the Thelen 2003 kernels of
:mod:`biomech.muscles.musculotendon` and :mod:`biomech.muscles.activation`, M dv/dt = Q - h
solved by Cholesky factorisation. A model whose coupling is linear, q_full = A q + b (Arm26's
is the identity), maps M = A^T M_full A, h = A^T h_full(A q + b, A v) and the frames'
Jacobians J A.

The integrator is Dormand-Prince 5(4) (the scheme, error norm and step control of SciPy's
``RK45``: the RMS norm of the embedded error over atol + rtol max(|y_n|, |y_n+1|), safety 0.9,
step factors in [0.2, 10], the exponent -1/5, Hairer's initial step), explicit like OpenSim's
Runge-Kutta-Merson. It integrates segment by segment between the control sample times: the
excitations and torques are piecewise linear with a kink every ~2 ms, and a step across a kink
has a low-order local error (the time derivative of the excitation jumps) that the error
control answers with rejected and shortened steps, so every step ends at the next sample at the
latest (on Arm26 at rtol 1e-7: 6704 evaluations and 1.4e-6 rad from the converged motion,
against 6950 and 6.9e-5 rad across the kinks). The derivative is continuous across a kink, so
the last stage of one segment is the first of the next (first-same-as-last) and a step size
clipped to a sample does not shrink the next one. An output time inside a step takes the
step's fourth-order continuous extension (SciPy's RK45 dense output) and one evaluation there
for the path lengths and tendon forces, instead of a breakpoint that would cost a step (six
evaluations).

:func:`integrate_imex` ("imex") steps the same segments with Kennedy and Carpenter's additive
Runge-Kutta scheme ARK3(2)4L[2]SA, explicit in (q, v, a) and implicit in the fibre lengths l_M:
their rates are stiff (on Arm26 replaying CMC the chain's Jacobian has eigenvalues to
-2.3e4 /s, the fibres' own diagonal entries, where a weakly activated fibre relaxes on its
tendon), which bounds an explicit step by stability, not accuracy. Given q and a each fibre's
rate depends on its own length alone, so an implicit stage is one scalar Newton solve per
muscle after the stage's one path evaluation (:func:`_stage`): four evaluations a step.

numba caches :func:`integrate` and :func:`integrate_imex` with the kernels they call built in
(the paths, the wraps, the tree, the muscles) and checks only this module's file: after changing
one of those modules alone, delete this module's ``__pycache__/forward_compiled*.nbi`` and
``.nbc`` files to recompile it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from biomech import tree
from biomech.errors import UnsupportedFeatureError
from biomech.first_use import compiling
from biomech.muscles.activation import _constants, thelen_rate
from biomech.muscles.musculotendon import thelen_fiber
from biomech.muscles.path import Muscle, _packing
from biomech.muscles.path_packed import lengths_and_jacobians_into, path_work

if TYPE_CHECKING:
    from biomech.models.model import Model

#: Dormand-Prince 5(4) tableau (SciPy's RK45)
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
#: its continuous extension (SciPy's RK45 ``P``): y(t + x h) = y + h sum_s K_s sum_c P[s, c]
#: x^(c+1), fourth order
_P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)
#: Kennedy and Carpenter's ARK3(2)4L[2]SA (2003): the explicit tableau (``_AE``), the implicit
#: ESDIRK one (``_AI``, diagonal ``_GAMMA``, L-stable and stiffly accurate: its last row is
#: the weights ``_BI``), the embedded second-order weights ``_BH`` and the stage times ``_CI``
_GAMMA = 1767732205903 / 4055673282236
_AE = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [1767732205903 / 2027836641118, 0.0, 0.0, 0.0],
        [5535828885825 / 10492691773637, 788022342437 / 10882634858940, 0.0, 0.0],
        [
            6485989280629 / 16251701735622,
            -4246266847089 / 9704473918619,
            10755448449292 / 10357097424841,
            0.0,
        ],
    ]
)
_AI = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [_GAMMA, _GAMMA, 0.0, 0.0],
        [2746238789719 / 10658868560708, -640167445237 / 6845629431997, _GAMMA, 0.0],
        [
            1471266399579 / 7840856788654,
            -4482444167858 / 7529755066697,
            11266239266428 / 11593286722821,
            _GAMMA,
        ],
    ]
)
_BI = _AI[3].copy()
_BH = np.array(
    [
        2756255671327 / 12835298489170,
        -10771552573575 / 22201958757719,
        9247589265047 / 10645013368117,
        2193209047091 / 5459859503100,
    ]
)
_CI = np.array([0.0, 1767732205903 / 2027836641118, 3 / 5, 1.0])
#: the implicit stages' Newton iteration: the most steps, the relative difference step of
#: dv_M/dl_M, and its stopping step as a fraction of the fibre length's error tolerance
NEWTON_ITERATIONS, NEWTON_STEP, NEWTON_FRACTION = 20, 1e-7, 1e-3
#: step control: safety factor and the bounds of the step-size factor (SciPy's RK45)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
#: integration status codes
OK, STEP_TOO_SMALL, PATH_FAILED = 0, 1, 2
#: breakpoints integrated per call of the compiled integrator (progress reported between)
CHUNK = 64
#: the columns of the muscle constants: ``Musculotendon.thelen_constants`` and the activation
#: time constants (s) and minimum activation
N_CONSTANTS = 16


def pack_muscles(muscles: Sequence[Muscle]) -> NDArray[np.float64]:
    """(m, N_CONSTANTS): per Thelen 2003 muscle the arguments of ``thelen_fiber`` after
    (l_MT, a, l_M) and tau_act, tau_deact (s), minimum_activation."""
    rows = []
    for m in muscles:
        p = _constants(m.kind, dict(m.activation))
        rows.append(
            (
                *m.unit.thelen_constants,
                p["activation_time_constant"],
                p["deactivation_time_constant"],
                p["minimum_activation"],
            )
        )
    return np.array(rows, dtype=float).reshape(len(rows), N_CONSTANTS)


def linear_coupling(model: Model) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """(A (n_full, n), b (n_full,)) with q_full = A q + b when the model's coupling is linear
    (or the model has none: A = I), else None."""
    c = getattr(model, "coupling", None)
    if c is None:
        return np.eye(model.nv), np.zeros(model.nv)
    A, b = np.zeros((c.n_full, c.n)), np.zeros(c.n_full)
    for i, (k, f) in enumerate(zip(c.index, c.functions, strict=True)):
        line = (1.0, 0.0) if f.is_identity else f.line()
        if line is None:
            return None
        A[i, k], b[i] = line
    return A, b


# --- the tree: placements and Jacobians of the path bodies, mass matrix and bias forces ----


@njit(cache=True)
def _tree(
    q: NDArray[np.float64], v: NDArray[np.float64], geo: tuple[Any, ...]
) -> tuple[NDArray[np.float64], ...]:
    """(R (nb, 3, 3), o (nb, 3), J (nb, 6, n), M (n, n), h (n,)) of the path bodies at
    (q, v) through the linear coupling q_full = A q + b: J = J_full A, M = A^T M_full A,
    h = A^T h_full(A q + b, A v) (:mod:`biomech.tree`'s kernels on the full model)."""
    ints, reals, gravity, armature, frame_joint, frame_placement, A, b = geo[6:]
    nf, n = A.shape
    qf, vf = b.copy(), np.zeros(nf)
    for i in range(nf):
        for k in range(n):
            qf[i] += A[i, k] * q[k]
            vf[i] += A[i, k] * v[k]
    R, o, Jf = tree.placements_jacobians(ints, reals, qf, frame_joint, frame_placement)
    Mf = tree.crba(ints, reals, armature, qf)
    hf = tree.nle(ints, reals, gravity, qf, vf)
    nb = R.shape[0]
    J = np.zeros((nb, 6, n))
    M, h = np.zeros((n, n)), np.zeros(n)
    for i in range(nf):
        for k in range(n):
            if A[i, k] == 0.0:
                continue
            for f in range(nb):
                for r in range(6):
                    J[f, r, k] += Jf[f, r, i] * A[i, k]
            h[k] += A[i, k] * hf[i]
            for j in range(nf):
                for c in range(n):
                    M[k, c] += A[i, k] * Mf[i, j] * A[j, c]
    return R, o, J, M, h


# --- the derivative -------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _solve_spd(M: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
    """x with M x = r, M symmetric positive definite (n, n), by Cholesky factorisation."""
    n = r.size
    L = np.zeros((n, n))
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    x = r.copy()
    for i in range(n):
        for k in range(i):
            x[i] -= L[i, k] * x[k]
        x[i] /= L[i, i]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            x[i] -= L[k, i] * x[k]
        x[i] /= L[i, i]
    return x


@njit(cache=True, error_model="numpy")
def _fiber(p: NDArray[np.float64], l_MT: float, a: float, l_M: float) -> tuple[float, float]:
    """:func:`thelen_fiber` with the constants of one row of :func:`pack_muscles`."""
    return thelen_fiber(
        l_MT, a, l_M, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11],
        p[12],
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def _implicit_fiber(
    p: NDArray[np.float64],
    l_MT: float,
    a: float,
    start: float,
    base: float,
    hg: float,
    tol: float,
) -> tuple[bool, float]:
    """(converged, Z): the fibre length Z with Z = base + hg v_M(l_MT, a, Z) (an implicit stage
    of :func:`integrate_imex`), by Newton's iteration from ``start`` with the derivative of v_M
    in l_M by a forward difference (relative step ``NEWTON_STEP``), until a step is at most
    ``tol`` (m), at most ``NEWTON_ITERATIONS`` steps."""
    z = start
    for _ in range(NEWTON_ITERATIONS):
        vel = _fiber(p, l_MT, a, z)[0]
        dz = NEWTON_STEP * max(abs(z), p[1])
        slope = (_fiber(p, l_MT, a, z + dz)[0] - vel) / dz
        step = (z - base - hg * vel) / (1.0 - hg * slope)
        z -= step
        if not math.isfinite(z):
            return False, z
        if abs(step) <= tol:
            return True, z
    return False, z


@njit(cache=True, error_model="numpy")
def _stage(
    t: float,
    y: NDArray[np.float64],
    base: NDArray[np.float64],
    hg: float,
    tol: NDArray[np.float64],
    seg: int,
    chain: tuple[Any, ...],
    out: NDArray[np.float64],
    lengths_out: NDArray[np.float64],
    force_out: NDArray[np.float64],
) -> bool:
    """dy/dt at time t (s) into ``out`` (:func:`derivative`), the fibre lengths of y first
    made implicit when hg > 0: each Z_i = base_i + hg v_M,i(l_MT,i(q), a_i, Z_i) by
    :func:`_implicit_fiber` (Newton steps down to ``tol``, m), written into y, the rates at
    them. False where a state, a Newton iteration, a path wrap or the derivative fails (a wrap
    to geo's failure record)."""
    ct, U, US, TQ, TS, tidx, P, geo = chain
    m = P.shape[0]
    n = (y.size - 2 * m) // 2
    for i in range(y.size):
        if not math.isfinite(y[i]):
            return False
    q, v = y[:n], y[n : 2 * n]
    paths, local, dlocal, failure, failure_ends, work = geo[:6]
    R, o, J, M, h = _tree(q, v, geo)
    lengths, dl, failed, ends = lengths_and_jacobians_into(work, paths, R, o, J, q, local, dlocal)
    if failed >= 0:
        failure[0] = failed
        failure_ends[:] = ends
        return False
    dt = t - ct[seg]
    Q = np.zeros(n)
    for k in range(tidx.size):
        Q[tidx[k]] += TQ[seg, k] + dt * TS[seg, k]
    for i in range(m):
        a = min(max(y[2 * n + i], 0.0), 1.0)
        p = P[i]
        u = U[seg, i] + dt * US[seg, i]
        out[2 * n + i] = thelen_rate(u, a, p[13], p[14], p[15])
        aa = min(max(a, p[15]), 1.0)
        k = 2 * n + m + i
        if hg > 0.0:
            ok, y[k] = _implicit_fiber(p, lengths[i], aa, y[k], base[i], hg, tol[i])
            if not ok:
                return False
        vel, F = _fiber(p, lengths[i], aa, y[k])
        out[k] = vel
        lengths_out[i], force_out[i] = lengths[i], F
        for j in range(n):
            Q[j] -= dl[i, j] * F
    for j in range(n):
        out[j] = v[j]
        Q[j] -= h[j]
    out[n : 2 * n] = _solve_spd(M, Q)
    for i in range(y.size):
        if not math.isfinite(out[i]):
            return False
    return True


@njit(cache=True, error_model="numpy")
def derivative(
    t: float,
    y: NDArray[np.float64],
    seg: int,
    chain: tuple[Any, ...],
    out: NDArray[np.float64],
    lengths_out: NDArray[np.float64],
    force_out: NDArray[np.float64],
) -> None:
    """dy/dt at time t (s) into ``out``, with the controls on their sample interval ``seg``:
    u = U[seg] + (t - ct[seg]) US[seg] (``chain`` = (ct, U, US, TQ, TS, tidx, P, geo) of
    :func:`chain_arrays`: US the slopes; TQ, TS the torques on the coordinates ``tidx``; P
    the muscle constants, :func:`pack_muscles`; a path wrap that cannot be computed goes to
    geo's failure record, its index and its segment's ends). The path lengths and tendon
    forces go to ``lengths_out`` and ``force_out``. A non-finite state or
    derivative gives NaN (an explicit trial step that blew up: rejected by the error
    control)."""
    none = np.empty(0)
    if not _stage(t, y, none, 0.0, none, seg, chain, out, lengths_out, force_out):
        out[:] = np.nan


# --- the integrator -------------------------------------------------------------------------


@njit(cache=True)
def _rms(x: NDArray[np.float64], scale: NDArray[np.float64]) -> float:
    s = 0.0
    for i in range(x.size):
        r = x[i] / scale[i]
        s += r * r
    return math.sqrt(s / x.size)


@njit(cache=True, error_model="numpy")
def initial_step(
    t0: float,
    y0: NDArray[np.float64],
    f0: NDArray[np.float64],
    span: float,
    rtol: float,
    atol: NDArray[np.float64],
    seg: int,
    chain: tuple[Any, ...],
    lengths: NDArray[np.float64],
    force: NDArray[np.float64],
) -> float:
    """Hairer's initial step for order 4 over an interval ``span`` (SciPy's
    ``select_initial_step``): one evaluation of the derivative."""
    scale = atol + np.abs(y0) * rtol
    d0, d1 = _rms(y0, scale), _rms(f0, scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, span)
    f1 = np.empty_like(y0)
    derivative(t0 + h0, y0 + h0 * f0, seg, chain, f1, lengths, force)
    d2 = _rms(f1 - f0, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100.0 * h0, h1, span)


@njit(cache=True, error_model="numpy")
def _start(
    breaks: NDArray[np.float64],
    segs: NDArray[np.int64],
    out_t: NDArray[np.float64],
    j: int,
    y: NDArray[np.float64],
    f: NDArray[np.float64],
    rtol: float,
    atol: NDArray[np.float64],
    chain: tuple[Any, ...],
    Y: NDArray[np.float64],
    L: NDArray[np.float64],
    F: NDArray[np.float64],
    lengths: NDArray[np.float64],
    force: NDArray[np.float64],
) -> tuple[int, float]:
    """The start of an integration (two evaluations): f at y, an output at breaks[0], the
    initial step; returns (the next output, the initial step). A path wrap that fails stops
    it with geo's failure record set."""
    derivative(breaks[0], y, segs[0], chain, f, lengths, force)
    if chain[7][3][0] >= 0:
        return j, 0.0
    if j < out_t.size and out_t[j] == breaks[0]:
        Y[j], L[j], F[j] = y, lengths, force
        j += 1
    span = breaks[breaks.size - 1] - breaks[0]
    return j, initial_step(breaks[0], y, f, span, rtol, atol, segs[0], chain, lengths, force)


@njit(cache=True)
def _next_step(
    norm: float, order: float, h: float, h_abs: float, clipped: bool, rejected: bool
) -> tuple[bool, float]:
    """(accepted, the next step size) after a step h with error ``norm`` (SciPy's control: the
    factor SAFETY norm^(-1/order) in [MIN_FACTOR, MAX_FACTOR], at most 1 after a rejection; a
    step cut short by the breakpoint (``clipped``) keeps the size proposed before it, h_abs)."""
    if norm < 1.0:
        factor = MAX_FACTOR if norm == 0 else min(MAX_FACTOR, SAFETY * norm ** (-1 / order))
        if rejected:
            factor = min(1.0, factor)
        return True, max(h * factor, h_abs) if clipped and not rejected else h * factor
    factor = SAFETY * norm ** (-1 / order) if math.isfinite(norm) else MIN_FACTOR
    return False, h * max(MIN_FACTOR, factor)


@njit(cache=True, error_model="numpy")
def integrate(
    breaks: NDArray[np.float64],
    segs: NDArray[np.int64],
    out_t: NDArray[np.float64],
    k0: int,
    k1: int,
    j: int,
    y: NDArray[np.float64],
    f: NDArray[np.float64],
    h_abs: float,
    rtol: float,
    atol: NDArray[np.float64],
    chain: tuple[Any, ...],
    Y: NDArray[np.float64],
    L: NDArray[np.float64],
    F: NDArray[np.float64],
    lengths: NDArray[np.float64],
    force: NDArray[np.float64],
) -> tuple[int, int, int, float, int]:
    """Dormand-Prince 5(4) from breakpoint ``k0`` to ``k1`` of ``breaks`` (s): on
    [breaks[k], breaks[k+1]] the controls' sample interval is ``segs[k]``. The state at the
    output times ``out_t`` (increasing, from the j-th on) goes to Y, the path lengths to L and
    the tendon forces to F: a step end's own, or inside a step the continuous extension and
    one evaluation there. ``y`` and ``f`` (the derivative at y, the first stage) are advanced
    in place, ``lengths``/``force`` hold those of the last evaluation; ``h_abs`` is the
    proposed step, 0 at the start (k0 = 0): then f, an output at breaks[0] and the initial
    step come first (one compiled entry point: numba compiles the whole chain into each).
    Returns (status, the breakpoint reached, the next output, the next proposed step,
    evaluations)."""
    n = y.size
    failure = chain[7][3]
    evaluations = 0
    if h_abs == 0.0:
        j, h_abs = _start(breaks, segs, out_t, j, y, f, rtol, atol, chain, Y, L, F, lengths, force)
        evaluations += 2
        if failure[0] >= 0:
            return PATH_FAILED, k0, j, h_abs, evaluations
    K = np.empty((7, n))
    y_new = np.empty(n)
    scale = np.empty(n)
    err = np.empty(n)
    y_out, f_out = np.empty(n), np.empty(n)
    for k in range(k0, k1):
        t, t_end, seg = breaks[k], breaks[k + 1], segs[k]
        while t < t_end:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            rejected = False
            while True:
                if not h_abs >= min_step:  # (also a NaN step from a non-finite start)
                    return STEP_TOO_SMALL, k, j, h_abs, evaluations
                clipped = t + h_abs >= t_end
                t_new = t_end if clipped else t + h_abs
                h = t_new - t
                K[0] = f
                for s in range(1, 6):
                    for i in range(n):
                        acc = 0.0
                        for r in range(s):
                            acc += _A[s, r] * K[r, i]
                        y_new[i] = y[i] + h * acc
                    derivative(t + _C[s] * h, y_new, seg, chain, K[s], lengths, force)
                    if failure[0] >= 0:
                        return PATH_FAILED, k, j, h_abs, evaluations
                for i in range(n):
                    acc = 0.0
                    for r in range(6):
                        acc += _B[r] * K[r, i]
                    y_new[i] = y[i] + h * acc
                derivative(t_new, y_new, seg, chain, K[6], lengths, force)
                evaluations += 6
                if failure[0] >= 0:
                    return PATH_FAILED, k, j, h_abs, evaluations
                for i in range(n):
                    acc = 0.0
                    for r in range(7):
                        acc += K[r, i] * _E[r]
                    err[i] = acc * h
                    scale[i] = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                norm = _rms(err, scale)
                accepted, h_abs = _next_step(norm, 5.0, h, h_abs, clipped, rejected)
                if accepted:
                    break
                rejected = True
            while j < out_t.size and out_t[j] <= t_new:
                if out_t[j] == t_new:
                    Y[j], L[j], F[j] = y_new, lengths, force
                else:
                    x = (out_t[j] - t) / h
                    for i in range(n):
                        acc = 0.0
                        for s in range(7):
                            p = _P[s]
                            acc += K[s, i] * (x * (p[0] + x * (p[1] + x * (p[2] + x * p[3]))))
                        y_out[i] = y[i] + h * acc
                    derivative(out_t[j], y_out, seg, chain, f_out, L[j], F[j])
                    evaluations += 1
                    if failure[0] >= 0:
                        return PATH_FAILED, k, j, h_abs, evaluations
                    Y[j] = y_out
                j += 1
            t = t_new
            y[:] = y_new
            f[:] = K[6]
    return OK, k1, j, h_abs, evaluations


@njit(cache=True, error_model="numpy")
def integrate_imex(
    breaks: NDArray[np.float64],
    segs: NDArray[np.int64],
    out_t: NDArray[np.float64],
    k0: int,
    k1: int,
    j: int,
    y: NDArray[np.float64],
    f: NDArray[np.float64],
    h_abs: float,
    rtol: float,
    atol: NDArray[np.float64],
    chain: tuple[Any, ...],
    Y: NDArray[np.float64],
    L: NDArray[np.float64],
    F: NDArray[np.float64],
    lengths: NDArray[np.float64],
    force: NDArray[np.float64],
) -> tuple[int, int, int, float, int]:
    """:func:`integrate` (the same arguments, returns and segments) with the additive
    Runge-Kutta scheme ARK3(2)4L[2]SA: explicit in (q, v, a), implicit in the fibre lengths,
    whose rates are stiff (a weakly activated fibre on its tendon relaxes in well under a
    millisecond). Stage s: X_s = x_n + h sum_r AE[s, r] g_r and Z_s = z_n + h sum_r AI[s, r]
    k_r + h gamma k_s (each muscle's own scalar equation, :func:`_implicit_fiber`, after the
    paths at X_s's q); the step ends at x_n + h sum b_r g_r and Z_4 (stiffly accurate); the
    error is h sum (b_r - bh_r) f_r in SciPy's RMS norm, the step factor safety err^(-1/3) in
    [0.2, 10]. A step within the tolerance ends with one evaluation at its end (the next
    step's first stage); a failed Newton iteration or a non-finite end rejects the step
    (factor 0.2). An output time inside a
    step takes the cubic Hermite interpolant of the step's ends and their derivatives (third
    order) and one evaluation there."""
    n = y.size
    P = chain[6]
    m = P.shape[0]
    ex = n - m  # the explicit states: q, v, a
    failure = chain[7][3]
    evaluations = 0
    if h_abs == 0.0:
        j, h_abs = _start(breaks, segs, out_t, j, y, f, rtol, atol, chain, Y, L, F, lengths, force)
        evaluations += 2
        if failure[0] >= 0:
            return PATH_FAILED, k0, j, h_abs, evaluations
    K = np.empty((4, n))
    ys, y_new, f_new = np.empty(n), np.empty(n), np.empty(n)
    base, tol = np.empty(m), np.empty(m)
    scale, err = np.empty(n), np.empty(n)
    y_out, f_out = np.empty(n), np.empty(n)
    none = np.empty(0)
    for k in range(k0, k1):
        t, t_end, seg = breaks[k], breaks[k + 1], segs[k]
        while t < t_end:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            rejected = False
            while True:
                if not h_abs >= min_step:
                    return STEP_TOO_SMALL, k, j, h_abs, evaluations
                clipped = t + h_abs >= t_end
                t_new = t_end if clipped else t + h_abs
                h = t_new - t
                K[0] = f
                for i in range(m):
                    tol[i] = NEWTON_FRACTION * (atol[ex + i] + rtol * abs(y[ex + i]))
                ys[ex:] = y[ex:]  # (the Newton iterations start from the last stage's Z)
                solved = True
                for s in range(1, 4):
                    for i in range(n):
                        acc = 0.0
                        for r in range(s):
                            acc += (_AE[s, r] if i < ex else _AI[s, r]) * K[r, i]
                        if i < ex:
                            ys[i] = y[i] + h * acc
                        else:
                            base[i - ex] = y[i] + h * acc
                    ok = _stage(
                        t + _CI[s] * h, ys, base, h * _GAMMA, tol, seg, chain, K[s], lengths,
                        force,
                    )  # fmt: skip
                    evaluations += 1
                    if failure[0] >= 0:
                        return PATH_FAILED, k, j, h_abs, evaluations
                    if not ok:
                        solved = False
                        break
                norm = np.inf
                if solved:
                    for i in range(n):
                        acc = e = 0.0
                        for r in range(4):
                            acc += _BI[r] * K[r, i]
                            e += (_BI[r] - _BH[r]) * K[r, i]
                        y_new[i] = y[i] + h * acc if i < ex else ys[i]
                        err[i] = h * e
                        scale[i] = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                    norm = _rms(err, scale)
                if norm < 1.0:  # the derivative at the end, also the next step's first stage
                    ok = _stage(t_new, y_new, none, 0.0, none, seg, chain, f_new, lengths, force)
                    evaluations += 1
                    if failure[0] >= 0:
                        return PATH_FAILED, k, j, h_abs, evaluations
                    if not ok:
                        norm = np.inf
                accepted, h_abs = _next_step(norm, 3.0, h, h_abs, clipped, rejected)
                if accepted:
                    break
                rejected = True
            while j < out_t.size and out_t[j] <= t_new:
                if out_t[j] == t_new:
                    Y[j], L[j], F[j] = y_new, lengths, force
                else:
                    x = (out_t[j] - t) / h
                    h00, h01 = (1.0 + 2.0 * x) * (1.0 - x) ** 2, x * x * (3.0 - 2.0 * x)
                    h10, h11 = x * (1.0 - x) ** 2, x * x * (x - 1.0)
                    for i in range(n):
                        y_out[i] = h00 * y[i] + h01 * y_new[i] + h * (h10 * f[i] + h11 * f_new[i])
                    derivative(out_t[j], y_out, seg, chain, f_out, L[j], F[j])
                    evaluations += 1
                    if failure[0] >= 0:
                        return PATH_FAILED, k, j, h_abs, evaluations
                    Y[j] = y_out
                j += 1
            t = t_new
            y[:] = y_new
            f[:] = f_new
    return OK, k1, j, h_abs, evaluations


def why_not(model: Model) -> str | None:
    """None when the compiled chain applies to ``model`` (Thelen 2003 muscles, a linear
    coupling or none, no moving path points and no conditional points on coupled
    coordinates), else what it does not apply to (for a message)."""
    kinds = sorted({m.kind for m in model.muscles or ()} - {"thelen2003"})
    if kinds:
        return f"{' and '.join(kinds)} muscles (only thelen2003)"
    if linear_coupling(model) is None:
        return "a nonlinear coupling of coordinates (only q_full = A q + b)"
    pk = _packing(model)
    if pk.moving or pk.conditions:
        return "moving path points or conditional points on coupled coordinates"
    try:
        tree.pack(model.pin)
    except UnsupportedFeatureError as e:
        return str(e)
    return None


def chain_arrays(
    model: Model,
    muscles: Sequence[Muscle],
    ct: NDArray[np.float64],
    U: NDArray[np.float64],
    torque_samples: NDArray[np.float64] | None,
    tidx: NDArray[np.intp],
) -> tuple[Any, ...]:
    """The ``chain`` argument of :func:`derivative`: (control times, excitation samples and
    slopes, torque samples, slopes and coordinates, muscle constants, geometry: the packed
    paths, the points' positions in their bodies, their (empty) derivatives, the failure
    record, the paths' working arrays (``path_packed.path_work``: one chain per thread), the
    packed tree, the path bodies' frames in it and the linear coupling A, b)."""
    coupling = linear_coupling(model)
    assert coupling is not None  # (the caller checks: why_not)
    pk = _packing(model)
    tr = tree.pack(model.pin)
    US = np.diff(U, axis=0) / np.diff(ct)[:, None]
    if torque_samples is None:
        TQ, TS = np.zeros((ct.size, 0)), np.zeros((ct.size - 1, 0))
    else:
        TQ = np.ascontiguousarray(torque_samples, dtype=float)
        TS = np.diff(TQ, axis=0) / np.diff(ct)[:, None]
    local = np.ascontiguousarray(pk.locations, dtype=float)
    geo = (
        pk.paths, local, np.zeros((0, 3, model.nv)), np.full(1, -1), np.zeros((2, 3)),
        path_work(pk.paths, len(pk.bodies), coupling[0].shape[1]),
        tr.ints, tr.reals, tr.gravity, tr.armature, *tr.frames(pk.bodies), *coupling,
    )  # fmt: skip
    return ct, U, US, TQ, TS, tidx.astype(np.int64), pack_muscles(muscles), geo


def run(
    model: Model,
    muscles: Sequence[Muscle],
    ct: NDArray[np.float64],
    U: NDArray[np.float64],
    torque_samples: NDArray[np.float64] | None,
    tidx: NDArray[np.intp],
    y0: NDArray[np.float64],
    out_t: NDArray[np.float64],
    t1: float,
    rtol: float,
    atol: NDArray[np.float64],
    progress: Callable[[float], object] | None,
    imex: bool = False,
) -> tuple[int, float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], int]:
    """Integrate from ct[0] to t1 with output at ``out_t`` (in [ct[0], t1]) by
    :func:`integrate` (Dormand-Prince 5(4)) or, with ``imex``, :func:`integrate_imex`:
    (status, the time reached, Y (k, y), path lengths (k, m), tendon forces (k, m),
    evaluations). A path wrap that cannot be computed raises its error (as the path evaluation
    does)."""
    from biomech.muscles.path import _failed

    # (contiguous arrays: numba compiles, and caches, one specialisation per array layout)
    ct, U, out_t = (np.ascontiguousarray(x, dtype=float) for x in (ct, U, out_t))
    args = chain_arrays(model, muscles, ct, U, torque_samples, tidx)
    failure, failure_ends = args[-1][3], args[-1][4]
    m = len(muscles)
    t0 = float(ct[0])
    breaks = np.concatenate([[t0], ct[(ct > t0) & (ct < t1)], [t1]])
    segs = np.clip(np.searchsorted(ct, breaks[:-1], side="right") - 1, 0, ct.size - 2)
    Y = np.empty((out_t.size, y0.size))
    L, F = np.empty((out_t.size, m)), np.empty((out_t.size, m))
    y, f = y0.astype(float).copy(), np.empty(y0.size)
    lengths, force = np.empty(m), np.empty(m)
    status, k, j, evaluations, h = OK, 0, 0, 0, 0.0
    while k < breaks.size - 1:
        k1 = min(k + CHUNK, breaks.size - 1)
        kernel = integrate_imex if imex else integrate
        with compiling("the forward simulation kernels", kernel):
            status, k, j, h, e = kernel(
                breaks, segs, out_t, k, k1, j, y, f, h, rtol, atol, args, Y, L, F, lengths, force
            )
        evaluations += e
        if progress is not None:
            progress(float(breaks[k]))
        if status != OK:
            break
    if status == PATH_FAILED:
        raise _failed(_packing(model), int(failure[0]), failure_ends)
    return status, float(breaks[k]) if status != OK else t1, Y, L, F, evaluations
