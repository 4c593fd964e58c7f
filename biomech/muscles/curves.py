"""The dimensionless curves of Hill-type muscles, exactly as OpenSim 4.6 defines them.

Four curves per muscle kind, vectorised over numpy arrays:

- :func:`active_force_length` f_L(l~), l~ = l_M / l_opt (normalised fibre length);
- :func:`passive_force_length` f_PE(l~), same argument;
- :func:`force_velocity` f_V(v~), v~ = v_M / (v_max l_opt) (normalised fibre velocity, v_max in
  optimal fibre lengths per second, positive when the fibre lengthens);
- :func:`tendon_force_length` f_T(l~_T), l~_T = l_T / l_slack (normalised tendon length).

Kinds (``KINDS``) and the sources each follows:

- ``"thelen2003"``: Thelen (2003) J Biomech Eng 125:70-77 with OpenSim's ``Thelen2003Muscle``
  changes (the exact toe strain, linear extrapolation of the force-velocity relation).
- ``"degroote2016"``: De Groote, Kinney, Rao & Fregly (2016) Ann Biomed Eng 44:2922-2936
  (supplement) with OpenSim's ``DeGrooteFregly2016Muscle`` constants (b11, c2, c3, d1, d4
  re-solved so that the curves pass through their nominal points; passive curve zero at
  l~ = 0.2).
- ``"millard2012"``: Millard, Uchida, Seth & Delp (2013) J Biomech Eng 135:021005, the quintic
  Bézier curves of OpenSim's ``ActiveForceLengthCurve``, ``FiberForceLengthCurve``,
  ``ForceVelocityCurve`` and ``TendonForceLengthCurve`` built from their properties
  (:mod:`biomech.muscles.bezier`).

The constant set is OpenSim 4.6's default property values, listed per kind and curve in
``DEFAULTS`` under OpenSim's property names; every curve takes those names as keyword
arguments to override them (as a model file does, e.g. ``minimum_value=0`` for
Gait10dof18musc's active force-length curves). ``order=1`` returns the derivative with respect
to the curve's argument.

The Thelen 2003 formulas are scalar numba kernels (``thelen_active_force_length``,
``thelen_passive_force_length``, ``thelen_tendon_force_length``): the compiled forward chain
(:mod:`biomech.muscles.forward_compiled`) calls them directly, and the functions here evaluate
them over arrays (as numba ufuncs).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import cache, lru_cache
from math import exp
from types import MappingProxyType
from typing import Any, TypeAlias

import numpy as np
from numba import njit, vectorize
from numpy.typing import ArrayLike

from biomech.errors import InvalidInputError
from biomech.muscles.bezier import (
    ROOT_EPS,
    SmoothSegmentedFunction,
    corner_control_points,
    scale_curviness,
)

KINDS = ("thelen2003", "degroote2016", "millard2012")
CURVES = ("active_force_length", "passive_force_length", "force_velocity", "tendon_force_length")

# --- Thelen 2003 (OpenSim Thelen2003Muscle defaults; property name in brackets) -------------
#: tendon strain at one normalised force, e0_T [FmaxTendonStrain]
THELEN_FMAX_TENDON_STRAIN = 0.04
#: passive fibre strain at one normalised force, e0_M [FmaxMuscleStrain]
THELEN_FMAX_MUSCLE_STRAIN = 0.6
#: variance gamma of the Gaussian active force-length curve [KshapeActive]
THELEN_KSHAPE_ACTIVE = 0.45
#: exponential shape factor k_PE of the passive force-length curve [KshapePassive]
THELEN_KSHAPE_PASSIVE = 5.0
#: force-velocity shape factor A_f [Af]
THELEN_AF = 0.25
#: maximum normalised lengthening force F_len [Flen]
THELEN_FLEN = 1.4
#: fraction of F_len beyond which f_V is extrapolated linearly [fv_linear_extrap_threshold]
THELEN_FV_LINEAR_EXTRAP_THRESHOLD = 0.95
#: Thelen's tendon toe: exponential shape k_toe and normalised force F_toe at the end of the toe
THELEN_KTOE = 3.0
THELEN_FTOE = 0.33

# --- De Groote et al. 2016 (OpenSim DeGrooteFregly2016Muscle constants) ----------------------
#: active force-length: three Gaussian-like terms (b1i, b2i, b3i, b4i), i = 1..3
DEGROOTE_B = (
    (0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
    (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
    (0.1, 1.0, 0.353553390593274, 0.0),
)
#: passive force-length exponential shape factor
DEGROOTE_KPE = 4.0
#: passive force is zero at this normalised fibre length (OpenSim's minimum fibre length)
DEGROOTE_MIN_NORM_FIBER_LENGTH = 0.2
#: tendon force-length f_T = c1 exp(k_T (l~_T - c2)) - c3
DEGROOTE_C = (0.2, 1.0, 0.2)
#: force-velocity f_V = d1 ln(d2 v~ + d3 + sqrt((d2 v~ + d3)^2 + 1)) + d4
DEGROOTE_D = (-0.3211346127989808, -8.149, -0.374, 0.8825327733249912)

#: OpenSim property name -> value per curve (None: an optional property left out)
_Table: TypeAlias = dict[str, dict[str, float | None]]

_THELEN: _Table = {
    "active_force_length": {"KshapeActive": THELEN_KSHAPE_ACTIVE},
    "passive_force_length": {
        "FmaxMuscleStrain": THELEN_FMAX_MUSCLE_STRAIN,
        "KshapePassive": THELEN_KSHAPE_PASSIVE,
    },
    "force_velocity": {
        "Af": THELEN_AF,
        "Flen": THELEN_FLEN,
        "fv_linear_extrap_threshold": THELEN_FV_LINEAR_EXTRAP_THRESHOLD,
    },
    "tendon_force_length": {"FmaxTendonStrain": THELEN_FMAX_TENDON_STRAIN},
}
_DEGROOTE: _Table = {
    "active_force_length": {"active_force_width_scale": 1.0},
    "passive_force_length": {"passive_fiber_strain_at_one_norm_force": 0.6},
    "force_velocity": {},
    "tendon_force_length": {"tendon_strain_at_one_norm_force": 0.049},
}
# Millard: the optional property trios (None) take OpenSim's fitted values when all are None
_MILLARD: _Table = {
    "active_force_length": {
        "min_norm_active_fiber_length": 0.47 - 0.0259,
        "transition_norm_fiber_length": 0.73,
        "max_norm_active_fiber_length": 1.8123,
        "shallow_ascending_slope": 0.8616,
        "minimum_value": 0.1,
    },
    "passive_force_length": {
        "strain_at_zero_force": 0.0,
        "strain_at_one_norm_force": 0.7,
        "stiffness_at_low_force": None,
        "stiffness_at_one_norm_force": None,
        "curviness": None,
    },
    "force_velocity": {
        "concentric_slope_at_vmax": 0.0,
        "concentric_slope_near_vmax": 0.25,
        "isometric_slope": 5.0,
        "eccentric_slope_at_vmax": 0.0,
        "eccentric_slope_near_vmax": 0.15,
        "max_eccentric_velocity_force_multiplier": 1.4,
        "concentric_curviness": 0.6,
        "eccentric_curviness": 0.9,
    },
    "tendon_force_length": {
        "strain_at_one_norm_force": 0.049,
        "stiffness_at_one_norm_force": None,
        "norm_force_at_toe_end": None,
        "curviness": None,
    },
}
#: OpenSim 4.6 default properties: DEFAULTS[kind][curve] -> {property name: value}
DEFAULTS: Mapping[str, Mapping[str, Mapping[str, float | None]]] = MappingProxyType(
    {
        kind: MappingProxyType({c: MappingProxyType(p) for c, p in table.items()})
        for kind, table in zip(KINDS, (_THELEN, _DEGROOTE, _MILLARD))
    }
)


def _params(kind: str, curve: str, overrides: Mapping[str, float | None]) -> dict[str, Any]:
    if kind not in KINDS:
        raise InvalidInputError(f"unknown muscle kind {kind!r}; valid: {', '.join(KINDS)}")
    defaults = DEFAULTS[kind][curve]
    unknown = sorted(set(overrides) - set(defaults))
    if unknown:
        valid = ", ".join(defaults) or "none"
        raise InvalidInputError(
            f"{kind} {curve} has no property {', '.join(unknown)}; valid: {valid}"
        )
    p = {**defaults, **overrides}
    for name, value in p.items():
        if value is not None and not np.isfinite(value):
            raise InvalidInputError(f"{kind} {curve} property {name} must be finite, got {value}")
    return p


def _argument(x: ArrayLike, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{what} must be finite (got NaN or inf)")
    return a


def _order(order: int) -> int:
    if order not in (0, 1):
        raise InvalidInputError(f"order must be 0 (value) or 1 (derivative), got {order!r}")
    return order


# --- Millard 2012: the Bézier curves of OpenSim's SmoothSegmentedFunctionFactory -------------


#: a corner of a Bézier chain: (x0, y0, dydx0, x1, y1, dydx1)
_Corner: TypeAlias = tuple[float, float, float, float, float, float]


@lru_cache(maxsize=64)
def _millard_active(
    x0: float, x1: float, x3: float, ylow: float, dydx: float
) -> SmoothSegmentedFunction:
    """``createFiberActiveForceLengthCurve(x0, x1, x2 = 1, x3, ylow, dydx, curviness = 1)``."""
    x2, c = 1.0, scale_curviness(1.0)
    if not (x0 >= 0 and x1 > x0 + ROOT_EPS and x2 > x1 + ROOT_EPS and x3 > x2 + ROOT_EPS):
        raise InvalidInputError(
            "millard2012 active force-length needs 0 <= min_norm_active_fiber_length < "
            "transition_norm_fiber_length < 1 < max_norm_active_fiber_length"
        )
    if ylow < 0 or not 0 <= dydx < (1 - ylow) / (x2 - x1):
        raise InvalidInputError(
            "millard2012 active force-length needs minimum_value >= 0 and 0 <= "
            f"shallow_ascending_slope < {(1 - ylow) / (x2 - x1):g}"
        )
    dx = 0.05 * x2
    xs = x2 - dx
    y0, dydx0 = 0.0, 0.0
    y1 = 1 - dydx * (xs - x1)
    dydx01 = 1.25 * (y1 - y0) / (x1 - x0)
    x01, y01 = x0 + 0.5 * (x1 - x0), y0 + 0.5 * (y1 - y0)
    x1s, y1s = x1 + 0.5 * (xs - x1), y1 + 0.5 * (1 - y1)
    y2, y3 = 1.0, 0.0
    x23, y23 = (x2 + dx) + 0.5 * (x3 - (x2 + dx)), y2 + 0.5 * (y3 - y2)
    dydx23 = (y3 - y2) / ((x3 - dx) - (x2 + dx))
    corners = [
        (x0, ylow, dydx0, x01, y01, dydx01),
        (x01, y01, dydx01, x1s, y1s, dydx),
        (x1s, y1s, dydx, x2, y2, 0.0),
        (x2, y2, 0.0, x23, y23, dydx23),
        (x23, y23, dydx23, x3, ylow, 0.0),
    ]
    return _chain(corners, c, x0, x3, ylow, ylow, 0.0, 0.0)


@lru_cache(maxsize=64)
def _millard_force_velocity(
    fmax_e: float,
    dydx_c: float,
    dydx_near_c: float,
    dydx_iso: float,
    dydx_e: float,
    dydx_near_e: float,
    cc: float,
    ce: float,
) -> SmoothSegmentedFunction:
    """``createFiberForceVelocityCurve`` (concentric branch to v~ = -1, eccentric to +1)."""
    if not (
        fmax_e > 1
        and 0 <= dydx_c < 1
        and dydx_c < dydx_near_c <= 1
        and dydx_iso > 1
        and 0 <= dydx_e < fmax_e - 1
        and dydx_e <= dydx_near_e < fmax_e - 1
        and 0 <= cc <= 1
        and 0 <= ce <= 1
    ):
        raise InvalidInputError(
            "millard2012 force-velocity properties out of range: need "
            "max_eccentric_velocity_force_multiplier > 1, 0 <= concentric_slope_at_vmax < "
            "concentric_slope_near_vmax <= 1, isometric_slope > 1, 0 <= eccentric_slope_at_vmax"
            " <= eccentric_slope_near_vmax < max_eccentric_velocity_force_multiplier - 1, "
            "curvinesses in [0, 1]"
        )
    c_c, c_e = scale_curviness(cc), scale_curviness(ce)
    x_c, y_c, x_near_c = -1.0, 0.0, -0.9
    y_near_c = y_c + 0.5 * dydx_near_c * (x_near_c - x_c) + 0.5 * dydx_c * (x_near_c - x_c)
    x_e, y_e, x_near_e = 1.0, fmax_e, 0.9
    y_near_e = y_e + 0.5 * dydx_near_e * (x_near_e - x_e) + 0.5 * dydx_e * (x_near_e - x_e)
    pts = [
        corner_control_points(x_c, y_c, dydx_c, x_near_c, y_near_c, dydx_near_c, c_c),
        corner_control_points(x_near_c, y_near_c, dydx_near_c, 0.0, 1.0, dydx_iso, c_c),
        corner_control_points(0.0, 1.0, dydx_iso, x_near_e, y_near_e, dydx_near_e, c_e),
        corner_control_points(x_near_e, y_near_e, dydx_near_e, x_e, y_e, dydx_e, c_e),
    ]
    return SmoothSegmentedFunction(
        np.array([p[0] for p in pts]), np.array([p[1] for p in pts]),
        x_c, x_e, y_c, y_e, dydx_c, dydx_e,
    )  # fmt: skip


@lru_cache(maxsize=64)
def _millard_passive(
    e_zero: float, e_iso: float, k_low: float, k_iso: float, curviness: float
) -> SmoothSegmentedFunction:
    """``createFiberForceLengthCurve(eZero, eIso, kLow, kIso, curviness)``."""
    if not (e_iso > e_zero and k_iso > 1 / (e_iso - e_zero) and 0 < k_low < 1 / (e_iso - e_zero)):
        raise InvalidInputError(
            "millard2012 passive force-length needs strain_at_one_norm_force > "
            "strain_at_zero_force, stiffness_at_one_norm_force > 1/(strain difference) > "
            "stiffness_at_low_force > 0"
        )
    if not 0 <= curviness <= 1:
        raise InvalidInputError(f"millard2012 passive curviness {curviness} must be in [0, 1]")
    c = scale_curviness(curviness)
    x_zero, x_iso = 1 + e_zero, 1 + e_iso
    delta = min(0.1 * (1.0 / k_iso), 0.1 * (x_iso - x_zero))
    x_low = x_zero + delta
    x_foot = x_zero + 0.5 * (x_low - x_zero)
    y_low = k_low * (x_low - x_foot)
    corners = [(x_zero, 0.0, 0.0, x_low, y_low, k_low), (x_low, y_low, k_low, x_iso, 1.0, k_iso)]
    return _chain(corners, c, x_zero, x_iso, 0.0, 1.0, 0.0, k_iso)


@lru_cache(maxsize=64)
def _millard_tendon(
    e_iso: float, k_iso: float, f_toe: float, curviness: float
) -> SmoothSegmentedFunction:
    """``createTendonForceLengthCurve(eIso, kIso, fToe, curviness)``: toe region only; beyond
    the toe the linear continuation of slope kIso."""
    if not (e_iso > 0 and 0 < f_toe < 1 and k_iso > 1 / e_iso and 0 <= curviness <= 1):
        raise InvalidInputError(
            "millard2012 tendon force-length needs strain_at_one_norm_force > 0, "
            "0 < norm_force_at_toe_end < 1, stiffness_at_one_norm_force > 1/strain, "
            "curviness in [0, 1]"
        )
    c = scale_curviness(curviness)
    x_iso = 1.0 + e_iso
    x_toe = (f_toe - 1) / k_iso + x_iso
    x_foot = 1.0 + (x_toe - 1.0) / 10.0
    y_toe_mid = f_toe * 0.5
    x_toe_mid = (y_toe_mid - 1.0) / k_iso + x_iso
    dydx_toe_mid = y_toe_mid / (x_toe_mid - x_foot)
    x_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot)
    y_ctrl = dydx_toe_mid * (x_ctrl - x_foot)
    corners = [
        (1.0, 0.0, 0.0, x_ctrl, y_ctrl, dydx_toe_mid),
        (x_ctrl, y_ctrl, dydx_toe_mid, x_toe, f_toe, k_iso),
    ]
    return _chain(corners, c, 1.0, x_toe, 0.0, f_toe, 0.0, k_iso)


def _chain(
    corners: list[_Corner],
    c: float,
    x0: float,
    x1: float,
    y0: float,
    y1: float,
    dydx0: float,
    dydx1: float,
) -> SmoothSegmentedFunction:
    pts = [corner_control_points(*k, c) for k in corners]
    return SmoothSegmentedFunction(
        np.array([p[0] for p in pts]), np.array([p[1] for p in pts]), x0, x1, y0, y1, dydx0, dydx1
    )


def millard_curve(curve: str, **properties: float | None) -> SmoothSegmentedFunction:
    """The Bézier chain OpenSim builds for a Millard2012 ``curve`` (one of ``CURVES``) from its
    properties (defaults in ``DEFAULTS["millard2012"][curve]``)."""
    if curve not in CURVES:
        raise InvalidInputError(f"unknown curve {curve!r}; valid: {', '.join(CURVES)}")
    p = _params("millard2012", curve, properties)
    if curve == "active_force_length":
        return _millard_active(
            p["min_norm_active_fiber_length"], p["transition_norm_fiber_length"],
            p["max_norm_active_fiber_length"], p["minimum_value"], p["shallow_ascending_slope"],
        )  # fmt: skip
    if curve == "force_velocity":
        return _millard_force_velocity(
            p["max_eccentric_velocity_force_multiplier"], p["concentric_slope_at_vmax"],
            p["concentric_slope_near_vmax"], p["isometric_slope"], p["eccentric_slope_at_vmax"],
            p["eccentric_slope_near_vmax"], p["concentric_curviness"], p["eccentric_curviness"],
        )  # fmt: skip
    if curve == "passive_force_length":
        trio = (p["stiffness_at_low_force"], p["stiffness_at_one_norm_force"], p["curviness"])
        e0, e1 = p["strain_at_zero_force"], p["strain_at_one_norm_force"]
        k_low, k_iso, curv = _optional_trio(trio, (0.2, 2.0 / (e1 - e0), 0.75), curve)
        return _millard_passive(e0, e1, k_low, k_iso, curv)
    trio = (p["stiffness_at_one_norm_force"], p["norm_force_at_toe_end"], p["curviness"])
    e0 = p["strain_at_one_norm_force"]
    k_iso, f_toe, curv = _optional_trio(trio, (1.375 / e0, 2.0 / 3.0, 0.5), curve)
    return _millard_tendon(e0, k_iso, f_toe, curv)


def _optional_trio(
    trio: tuple[float | None, float | None, float | None],
    fitted: tuple[float, float, float],
    curve: str,
) -> tuple[float, float, float]:
    """OpenSim's rule: the three optional properties are all set, or all empty (fitted)."""
    a, b, c = trio
    if a is None and b is None and c is None:
        return fitted
    if a is None or b is None or c is None:
        raise InvalidInputError(
            f"millard2012 {curve}: the optional stiffness/curviness properties must all be set "
            "or all be left out"
        )
    return a, b, c


# --- Thelen 2003: scalar kernels -----------------------------------------------------------


@njit(cache=True)
def thelen_active_force_length(x: float, k: float, order: int) -> float:
    """f_L = exp(-(l~ - 1)^2 / KshapeActive) (order 0) or df_L/dl~ (order 1)."""
    f = math.exp(-((x - 1.0) ** 2) / k)
    return f if order == 0 else -2.0 * (x - 1.0) / k * f


@njit(cache=True)
def thelen_passive_force_length(x: float, kpe: float, e0: float, order: int) -> float:
    """f_PE = (exp(KshapePassive (l~ - 1) / FmaxMuscleStrain) - 1) / (exp(KshapePassive) - 1)
    for l~ > 1, else 0 (order 0), or df_PE/dl~ (order 1)."""
    if not x > 1.0:
        return 0.0
    e = math.exp(kpe * (x - 1.0) / e0)
    return (e - 1.0) / (math.exp(kpe) - 1.0) if order == 0 else kpe / e0 * e / (math.exp(kpe) - 1.0)


@njit(cache=True)
def thelen_tendon_force_length(x: float, e0: float, order: int) -> float:
    """Thelen's tendon f_T(l~_T) with FmaxTendonStrain e0 (order 0) or df_T/dl~_T (order 1):
    the exponential toe up to e_toe = 99 e0 e^3 / (166 e^3 - 67), linear above, zero slack."""
    e = x - 1.0
    if not e > 0.0:
        return 0.0
    t1 = math.exp(3.0)
    e_toe = 99.0 * e0 * t1 / (166.0 * t1 - 67.0)
    k_lin = 0.67 / (e0 - e_toe)
    g = THELEN_FTOE / (math.exp(THELEN_KTOE) - 1.0)
    if order == 0:
        if e > e_toe:
            return k_lin * (e - e_toe) + THELEN_FTOE
        return g * (math.exp(THELEN_KTOE * e / e_toe) - 1.0)
    if e > e_toe:
        return k_lin
    return g * THELEN_KTOE / e_toe * math.exp(THELEN_KTOE * e / e_toe)


@cache
def _ufunc(kernel: Any) -> Any:
    """A numba kernel of scalars evaluated over broadcast arrays (a numba ufunc, compiled on
    first use and cached on disk)."""
    return vectorize(cache=True)(kernel.py_func)


# --- the four curves ----------------------------------------------------------------------


def active_force_length(
    kind: str, l: ArrayLike, *, order: int = 0, **properties: float
) -> np.ndarray:
    """Active force-length multiplier f_L(l~) (dimensionless) of normalised fibre length l~.

    - thelen2003: f_L = exp(-(l~ - 1)^2 / KshapeActive) (Thelen 2003, Gaussian, gamma = 0.45).
    - degroote2016: f_L = sum_i b1i exp(-(x - b2i)^2 / (2 (b3i + b4i x)^2)),
      x = (l~ - 1) / active_force_width_scale + 1 (De Groote et al. 2016, supplement).
    - millard2012: five quintic Bézier corners through (min_norm_active_fiber_length,
      minimum_value), a shallow ascending limb, the plateau (1, 1) and
      (max_norm_active_fiber_length, minimum_value), constant outside (Millard et al. 2013).

    Args:
        kind: one of ``KINDS``.
        l: normalised fibre length l_M / l_opt, any shape.
        order: 0 for f_L, 1 for df_L/dl~.
        **properties: OpenSim property overrides (``DEFAULTS[kind]["active_force_length"]``).
    """
    p = _params(kind, "active_force_length", properties)
    x = _argument(l, "normalised fibre length")
    _order(order)
    if kind == "thelen2003":
        return _ufunc(thelen_active_force_length)(x, float(p["KshapeActive"]), order)
    if kind == "degroote2016":
        scale = p["active_force_width_scale"]
        z = (x - 1.0) / scale + 1.0
        total = np.zeros_like(z)
        for b1, b2, b3, b4 in DEGROOTE_B:
            g = b1 * np.exp(-0.5 * (z - b2) ** 2 / (b3 + b4 * z) ** 2)
            total += g if order == 0 else g * (b2 - z) * (b3 + b2 * b4) / (b3 + b4 * z) ** 3
        return total if order == 0 else total / scale
    return millard_curve("active_force_length", **properties)(x, order)


def passive_force_length(
    kind: str, l: ArrayLike, *, order: int = 0, **properties: float
) -> np.ndarray:
    """Passive (parallel elastic) force multiplier f_PE(l~) of normalised fibre length l~.

    - thelen2003: f_PE = (exp(KshapePassive (l~ - 1) / FmaxMuscleStrain) - 1)
      / (exp(KshapePassive) - 1) for l~ > 1, else 0 (Thelen 2003).
    - degroote2016: f_PE = (exp(k_PE (l~ - 1) / e0) - exp(k_PE (0.2 - 1) / e0))
      / (exp(k_PE) - exp(k_PE (0.2 - 1) / e0)), k_PE = 4, e0 =
      passive_fiber_strain_at_one_norm_force: the supplement's curve shifted by OpenSim to be
      zero at l~ = 0.2 (negative below it).
    - millard2012: two Bézier corners from (1 + strain_at_zero_force, 0) to
      (1 + strain_at_one_norm_force, 1), zero below and linear above (Millard et al. 2013).

    Args:
        kind: one of ``KINDS``.
        l: normalised fibre length l_M / l_opt, any shape.
        order: 0 for f_PE, 1 for df_PE/dl~.
        **properties: OpenSim property overrides (``DEFAULTS[kind]["passive_force_length"]``).
    """
    p = _params(kind, "passive_force_length", properties)
    x = _argument(l, "normalised fibre length")
    _order(order)
    if kind == "thelen2003":
        kpe, e0 = float(p["KshapePassive"]), float(p["FmaxMuscleStrain"])
        return _ufunc(thelen_passive_force_length)(x, kpe, e0, order)
    if kind == "degroote2016":
        e0 = p["passive_fiber_strain_at_one_norm_force"]
        offset = exp(DEGROOTE_KPE * (DEGROOTE_MIN_NORM_FIBER_LENGTH - 1.0) / e0)
        denom = exp(DEGROOTE_KPE) - offset
        e = np.exp(DEGROOTE_KPE * (x - 1.0) / e0)
        return (e - offset) / denom if order == 0 else DEGROOTE_KPE * e / (e0 * denom)
    return millard_curve("passive_force_length", **properties)(x, order)


def force_velocity(
    kind: str, v: ArrayLike, *, activation: ArrayLike = 1.0, order: int = 0, **properties: float
) -> np.ndarray:
    """Force-velocity multiplier f_V(v~) of normalised fibre velocity v~ = v_M / (v_max l_opt).

    - thelen2003: Thelen 2003 eq. 6-7 solved for the force: with w = v~ / (0.25 + 0.75 a)
      (Thelen's maximum velocity falls with activation a), f_V = (1 + w) / (1 - w / Af) for
      -1 <= w <= 0, f_V = (w c Flen + Flen - 1) / (w c + Flen - 1), c = 2 + 2 / Af, for
      w > 0 up to f_V = fv_linear_extrap_threshold Flen, linear beyond it (OpenSim's
      extrapolation) and 0 below w = -1 (OpenSim's ``calcfvInv`` clamps at zero).
    - degroote2016: f_V = d1 ln(d2 v~ + d3 + sqrt((d2 v~ + d3)^2 + 1)) + d4 (De Groote et al.
      2016, supplement; d1, d4 re-solved by OpenSim so that f_V(-1) = 0 and f_V(0) = 1).
    - millard2012: four Bézier corners from (-1, 0) through (0, 1) to
      (1, max_eccentric_velocity_force_multiplier), linear outside (Millard et al. 2013).

    Args:
        kind: one of ``KINDS``.
        v: normalised fibre velocity (positive lengthening), any shape.
        activation: a in [0, 1]; only Thelen's relation depends on it (broadcast with v).
        order: 0 for f_V, 1 for df_V/dv~.
        **properties: OpenSim property overrides (``DEFAULTS[kind]["force_velocity"]``).
    """
    p = _params(kind, "force_velocity", properties)
    x = _argument(v, "normalised fibre velocity")
    _order(order)
    if kind == "thelen2003":
        a = _argument(activation, "activation")
        if np.any((a < 0) | (a > 1)):
            raise InvalidInputError("activation must be in [0, 1]")
        return _thelen_force_velocity(x / (0.25 + 0.75 * a), p, order, 0.25 + 0.75 * a)
    if kind == "degroote2016":
        d1, d2, d3, d4 = DEGROOTE_D
        t = d2 * x + d3
        root = np.sqrt(t * t + 1.0)
        return d1 * np.log(t + root) + d4 if order == 0 else d1 * d2 / root
    return millard_curve("force_velocity", **properties)(x, order)


def _thelen_force_velocity(
    w: np.ndarray, p: Mapping[str, Any], order: int, k: np.ndarray
) -> np.ndarray:
    """Thelen's f_V as a function of w = v~ / (0.25 + 0.75 a); df_V/dv~ = (df_V/dw) / k."""
    af, flen, thr = p["Af"], p["Flen"], p["fv_linear_extrap_threshold"]
    if not (af > 0 and flen > 1 and thr > 1 / flen):
        raise InvalidInputError(
            f"thelen2003 force-velocity needs Af > 0, Flen > 1 and "
            f"fv_linear_extrap_threshold > 1/Flen; got Af={af}, Flen={flen}, threshold={thr}"
        )
    c = 2.0 + 2.0 / af
    f_thr = thr * flen
    w_thr = (f_thr - 1.0) * (flen - 1.0) / (c * (flen - f_thr))
    slope_thr = c * (flen - f_thr) ** 2 / (flen - 1.0) ** 2  # df/dw at the threshold
    w, k = np.broadcast_arrays(w, k)
    conc = np.clip(w, -1.0, 0.0)
    f_conc = (1.0 + conc) / (1.0 - conc / af)
    df_conc = (1.0 + f_conc / af) ** 2 / (1.0 + 1.0 / af)
    ecc = np.clip(w, 0.0, w_thr)
    f_ecc = (ecc * c * flen + flen - 1.0) / (ecc * c + flen - 1.0)
    df_ecc = c * (flen - f_ecc) ** 2 / (flen - 1.0) ** 2
    if order == 0:
        f = np.where(w <= 0, f_conc, f_ecc)
        f = np.where(w > w_thr, f_thr + slope_thr * (w - w_thr), f)
        return np.where(w < -1.0, 0.0, f)
    df = np.where(w <= 0, df_conc, df_ecc)
    df = np.where(w > w_thr, slope_thr, df)
    return np.where(w < -1.0, 0.0, df) / k


def tendon_force_length(
    kind: str, l: ArrayLike, *, order: int = 0, **properties: float
) -> np.ndarray:
    """Tendon force multiplier f_T(l~_T) (force / f_max) of normalised tendon length
    l~_T = l_T / l_slack.

    - thelen2003: with strain e = l~_T - 1, e0 = FmaxTendonStrain, the toe ends at
      e_toe = 99 e0 e^3 / (166 e^3 - 67) (OpenSim's exact value of Thelen's 0.609 e0) and
      f_T = F_toe (exp(k_toe e / e_toe) - 1) / (exp(k_toe) - 1) for 0 < e <= e_toe,
      f_T = k_lin (e - e_toe) + F_toe above, k_lin = 0.67 / (e0 - e_toe), k_toe = 3,
      F_toe = 0.33, zero when slack (Thelen 2003).
    - degroote2016: f_T = c1 exp(k_T (l~_T - c2)) - c3, k_T = ln((1 + c3) / c1)
      / (1 + tendon_strain_at_one_norm_force - c2) (De Groote et al. 2016, supplement;
      c2 = 1, c3 = 0.2 in OpenSim so that f_T(1) = 0).
    - millard2012: two Bézier corners over the toe from (1, 0) to the end of the toe at
      norm_force_at_toe_end, linear with stiffness_at_one_norm_force beyond it, zero when slack
      (Millard et al. 2013).

    Args:
        kind: one of ``KINDS``.
        l: normalised tendon length l_T / l_slack, any shape.
        order: 0 for f_T, 1 for df_T/dl~_T.
        **properties: OpenSim property overrides (``DEFAULTS[kind]["tendon_force_length"]``).
    """
    p = _params(kind, "tendon_force_length", properties)
    x = _argument(l, "normalised tendon length")
    _order(order)
    if kind == "thelen2003":
        e0 = p["FmaxTendonStrain"]
        if not e0 > 0:
            raise InvalidInputError(f"thelen2003 FmaxTendonStrain must be positive, got {e0}")
        return _ufunc(thelen_tendon_force_length)(x, float(e0), order)
    if kind == "degroote2016":
        c1, c2, c3 = DEGROOTE_C
        strain = p["tendon_strain_at_one_norm_force"]
        if not strain > 0:
            raise InvalidInputError(
                f"degroote2016 tendon_strain_at_one_norm_force must be positive, got {strain}"
            )
        k_t = np.log((1.0 + c3) / c1) / (1.0 + strain - c2)
        e = np.exp(k_t * (x - c2))
        return c1 * e - c3 if order == 0 else c1 * k_t * e
    return millard_curve("tendon_force_length", **properties)(x, order)
