"""First-order activation dynamics: neural excitation u(t) -> muscle activation a(t).

The block "excitation -> activation" of Fig. 5, in the two forms OpenSim 4.6 implements:

- ``"thelen2003"`` and ``"millard2012"`` (OpenSim's ``MuscleFirstOrderActivationDynamicModel``,
  Thelen 2003 after Winters 1995):

      da/dt = (u - a) / (tau_act (0.5 + 1.5 a))    if u > a,
      da/dt = (u - a) (0.5 + 1.5 a) / tau_deact    otherwise,

  with a clamped to [minimum_activation, 1] inside the rate, as OpenSim does.
- ``"degroote2016"`` (De Groote et al. 2016, supplement): the switch smoothed by a hyperbolic
  tangent, f = 0.5 tanh(b (u - a)),

      da/dt = [(f + 0.5) / (tau_act (0.5 + 1.5 a)) + (0.5 - f) (0.5 + 1.5 a) / tau_deact] (u - a),

  with OpenSim's smoothing b = 0.1 (``activation_dynamics_smoothing``; SymPy's
  ``physics.biomechanics`` uses 10, OpenSim recommends 10 but keeps the published 0.1).

Time constants (``ACTIVATION_DEFAULTS``, OpenSim 4.6 defaults): Thelen 2003 tau_act = 15 ms,
tau_deact = 50 ms (Thelen 2003, after Winters 1995); Millard 2012 10 ms / 40 ms (OpenSim's
``Millard2012EquilibriumMuscle``); De Groote 2016 15 ms / 60 ms (De Groote et al. 2016). These
lie in Zajac's (1989, Crit Rev Biomed Eng 17:359-411) range of 5-25 ms for activation and
deactivation slower than activation.

OpenSim 4.6's ``DeGrooteFregly2016Muscle`` reads its two time constants and b into function
statics on the first evaluation, so every later muscle of that class in the same process uses
the first muscle's constants; this module uses each call's own constants.

The two rates are scalar numba kernels (``thelen_rate``, ``degroote_rate``), called directly by
the compiled forward chain (:mod:`biomech.muscles.forward_compiled`) and over arrays here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from biomech.errors import InvalidInputError
from biomech.muscles.curves import _ufunc

ACTIVATION_KINDS = ("thelen2003", "millard2012", "degroote2016")
#: OpenSim 4.6 default activation properties per muscle kind (seconds, dimensionless)
ACTIVATION_DEFAULTS: Mapping[str, Mapping[str, float]] = MappingProxyType(
    {
        "thelen2003": MappingProxyType(
            {
                "activation_time_constant": 0.015,
                "deactivation_time_constant": 0.050,
                "minimum_activation": 0.01,
            }
        ),
        "millard2012": MappingProxyType(
            {
                "activation_time_constant": 0.010,
                "deactivation_time_constant": 0.040,
                "minimum_activation": 0.01,
            }
        ),
        "degroote2016": MappingProxyType(
            {
                "activation_time_constant": 0.015,
                "deactivation_time_constant": 0.060,
                "activation_dynamics_smoothing": 0.1,
            }
        ),
    }
)
#: Runge-Kutta steps per excitation sample interval: one step of 0.5 ms at 2 kHz sampling is
#: h / tau <= 0.1 for every kind, about 3e-4 from the converged activation on walking EMG
RK4_SUBSTEPS = 1


def _constants(kind: str, overrides: dict) -> dict:
    if kind not in ACTIVATION_KINDS:
        raise InvalidInputError(
            f"unknown activation kind {kind!r}; valid: {', '.join(ACTIVATION_KINDS)}"
        )
    defaults = ACTIVATION_DEFAULTS[kind]
    unknown = sorted(set(overrides) - set(defaults))
    if unknown:
        raise InvalidInputError(
            f"{kind} activation has no property {', '.join(unknown)}; valid: {', '.join(defaults)}"
        )
    p = {**defaults, **overrides}
    for name in ("activation_time_constant", "deactivation_time_constant"):
        if not (np.isfinite(p[name]) and p[name] > 0):
            raise InvalidInputError(f"{name} must be positive (seconds), got {p[name]}")
    if "minimum_activation" in p and not 0 <= p["minimum_activation"] < 1:
        raise InvalidInputError(
            f"minimum_activation must be in [0, 1), got {p['minimum_activation']}"
        )
    if "activation_dynamics_smoothing" in p and not p["activation_dynamics_smoothing"] > 0:
        raise InvalidInputError(
            "activation_dynamics_smoothing must be positive, got "
            f"{p['activation_dynamics_smoothing']}"
        )
    return p


def _unit_interval(x: ArrayLike, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(a)) or np.any((a < 0) | (a > 1)):
        bad = a[~(np.isfinite(a) & (a >= 0) & (a <= 1))].ravel()[0]
        raise InvalidInputError(f"{what} must be in [0, 1], got {bad}")
    return a


def activation_rate(
    kind: str, excitation: ArrayLike, activation: ArrayLike, **constants: float
) -> np.ndarray:
    """da/dt (1/s) for excitation u and activation a (both in [0, 1], broadcast together).

    Args:
        kind: one of ``ACTIVATION_KINDS`` (the muscle model whose activation dynamics to use).
        excitation: neural excitation u in [0, 1].
        activation: activation a in [0, 1].
        **constants: OpenSim property overrides (``ACTIVATION_DEFAULTS[kind]``): time constants
            in seconds, ``minimum_activation`` or ``activation_dynamics_smoothing``.
    """
    p = _constants(kind, constants)
    u = _unit_interval(excitation, "excitation")
    a = _unit_interval(activation, "activation")
    return _rate(kind, p, u, a)


@njit(cache=True)
def thelen_rate(u: float, a: float, tau_a: float, tau_d: float, minimum: float) -> float:
    """da/dt (1/s) of OpenSim's first-order model (Thelen 2003, Millard 2012) for excitation
    u and activation a (clamped to [``minimum``, 1]), time constants in seconds."""
    a = min(max(a, minimum), 1.0)
    z = 0.5 + 1.5 * a
    return (u - a) / (tau_a * z) if u > a else (u - a) * z / tau_d


@njit(cache=True)
def degroote_rate(u: float, a: float, tau_a: float, tau_d: float, b: float) -> float:
    """da/dt (1/s) of De Groote 2016's smoothed first-order model (smoothing b)."""
    z = 0.5 + 1.5 * a
    f = 0.5 * math.tanh(b * (u - a))
    return ((f + 0.5) / (tau_a * z) + (0.5 - f) * z / tau_d) * (u - a)


def _rate(kind: str, p: dict, u: np.ndarray, a: np.ndarray) -> np.ndarray:
    tau_a, tau_d = p["activation_time_constant"], p["deactivation_time_constant"]
    if kind == "degroote2016":
        b = p["activation_dynamics_smoothing"]
        return np.asarray(_ufunc(degroote_rate)(u, a, tau_a, tau_d, b))
    return np.asarray(_ufunc(thelen_rate)(u, a, tau_a, tau_d, p["minimum_activation"]))


def integrate_activation(
    kind: str,
    t: ArrayLike,
    excitation: ArrayLike,
    a0: ArrayLike | None = None,
    *,
    substeps: int = RK4_SUBSTEPS,
    **constants: float,
) -> np.ndarray:
    """Activation a(t) at the sample times ``t`` (s) for the excitation samples ``excitation``
    (linear between samples; shape (n,) or (n, m) for m muscles), from a(t[0]) = ``a0``
    (default: the first excitation, i.e. starting at equilibrium).

    Classical fourth-order Runge-Kutta with ``substeps`` equal steps per sampling interval, so
    every step sees the exact (linear) excitation and no sample is stepped over; the global
    error falls as (h / tau)^4 with h the step and tau = 0.5 tau_act the fastest time scale.
    """
    p = _constants(kind, constants)
    t = np.asarray(t, dtype=float)
    u = _unit_interval(excitation, "excitation")
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
        raise InvalidInputError("t must be a 1-D increasing array of at least two times (s)")
    if u.shape[0] != t.size:
        raise InvalidInputError(f"excitation has {u.shape[0]} samples for {t.size} times")
    if int(substeps) != substeps or substeps < 1:
        raise InvalidInputError(f"substeps must be a positive integer, got {substeps}")
    cols = u.reshape(t.size, -1)
    a = np.empty_like(cols)
    a[0] = cols[0] if a0 is None else _unit_interval(np.broadcast_to(a0, cols[0].shape), "a0")

    def f(uu: np.ndarray, y: np.ndarray) -> np.ndarray:
        return _rate(kind, p, uu, np.clip(y, 0.0, 1.0))

    y = a[0].copy()
    for i in range(t.size - 1):
        h = (t[i + 1] - t[i]) / substeps
        du = (cols[i + 1] - cols[i]) / substeps
        for k in range(substeps):
            u0 = cols[i] + k * du
            k1 = f(u0, y)
            k2 = f(u0 + 0.5 * du, y + 0.5 * h * k1)
            k3 = f(u0 + 0.5 * du, y + 0.5 * h * k2)
            k4 = f(u0 + du, y + h * k3)
            y = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        a[i + 1] = np.clip(y, 0.0, 1.0)
    return a.reshape(u.shape)
