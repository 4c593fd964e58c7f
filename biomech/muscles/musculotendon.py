"""Hill-type musculotendon units: contractile and parallel elements in a pennated fibre, in series
with an elastic tendon (the muscle model of Fig. 5), as OpenSim 4.6's equilibrium muscles
compute them.

With normalised fibre length l~ = l_M / l_opt and velocity v~ = v_M / (v_max l_opt), the fibre
force is

    F_M = f_max (a f_L(l~) f_V(v~) + f_PE(l~) + beta v~)        (beta: fibre damping)

and the tendon force F_T = f_max f_T(l_T / l_slack) (curves in :mod:`biomech.muscles.curves`).
Pennation at constant fibre thickness (OpenSim's ``MuscleFixedWidthPennationModel``): the
parallelogram height h = l_opt sin(phi_opt) is constant, so sin(phi) = h / l_M, and the lengths
close as l_MT = l_M cos(phi) + l_T. The force the unit applies is the tendon force; at
equilibrium F_T = F_M cos(phi).

- Rigid tendon: l_T = l_slack, so l_M = sqrt((l_MT - l_slack)^2 + h^2), v_M = v_MT cos(phi),
  F = F_M cos(phi) (:meth:`Musculotendon.rigid_tendon_force`).
- Compliant tendon: the fibre length is a state; its derivative is the fibre velocity that
  balances F_T / cos(phi) = F_M (:meth:`Musculotendon.fiber_velocity`), and the initial fibre
  length is the static equilibrium F_T = F_M cos(phi) at v_M = 0
  (:meth:`Musculotendon.equilibrium`, OpenSim's ``equilibrateMuscles`` at zero lengthening
  speed).

As in OpenSim, activation enters the force clamped below at ``minimum_activation`` (0.01 for
Thelen 2003 and Millard 2012, 0 for De Groote 2016) and fibres are not shorter than the minimum
fibre length (the length at the maximum pennation angle acos(0.1), zero for a muscle without
pennation; Millard 2012 at least its active curve's minimum length, De Groote 2016 0.2 l_opt).

The pennation and Thelen 2003's compliant-tendon fibre velocity and tendon force are scalar
numba kernels (``cos_pennation_kernel``, ``thelen_fiber``), called directly by the compiled
forward chain (:mod:`biomech.muscles.forward_compiled`) and over arrays by the methods here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from math import acos, sin
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from biomech.errors import InvalidInputError
from biomech.muscles import curves

#: OpenSim's default maximum pennation angle (rad), acos(0.1)
MAX_PENNATION = acos(0.1)
#: OpenSim 4.6 default maximum contraction velocity (optimal fibre lengths per second)
V_MAX = 10.0
#: OpenSim 4.6 default fibre damping beta per kind (Thelen 2003 has none)
FIBER_DAMPING = {"thelen2003": 0.0, "degroote2016": 0.0, "millard2012": 0.1}
#: OpenSim 4.6 minimum activation inside the force computation per kind
MINIMUM_ACTIVATION = {"thelen2003": 0.01, "degroote2016": 0.0, "millard2012": 0.01}
#: Millard2012EquilibriumMuscle: a fibre damping below this is the undamped ("classic") model
MILLARD_MIN_DAMPING = 0.001
#: safeguarded Newton iterations of the equilibrium and velocity solves (bisection fallback)
MAX_ITERATIONS = 200
#: sin of the maximum pennation angle
_SIN_MAX_PENNATION = sin(MAX_PENNATION)


def _positive(name: str, value: float, unit: str) -> float:
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise InvalidInputError(f"{name} must be positive ({unit}), got {value}")
    return v


def _activation(a: ArrayLike) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    ok = np.isfinite(arr) & (arr >= 0) & (arr <= 1)
    if not np.all(ok):
        raise InvalidInputError(f"activation must be in [0, 1], got {arr[~ok].ravel()[0]}")
    return arr


def _finite(x: ArrayLike, what: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} must be finite (got NaN or inf)")
    return arr


@dataclass(frozen=True)
class Musculotendon:
    """One Hill-type musculotendon unit.

    Args:
        kind: curve set, one of ``curves.KINDS``.
        f_max: maximum isometric force (N).
        l_opt: optimal fibre length (m).
        l_slack: tendon slack length (m).
        pennation: pennation angle at the optimal fibre length (rad), in [0, pi/2).
        v_max: maximum contraction velocity (optimal fibre lengths per second).
        fiber_damping: beta, damping force per unit normalised velocity (normalised force);
            ``None`` takes OpenSim's default for the kind (``FIBER_DAMPING``).
        curve_properties: OpenSim property overrides per curve, e.g.
            ``{"active_force_length": {"minimum_value": 0.0}}``.
    """

    kind: str
    f_max: float
    l_opt: float
    l_slack: float
    pennation: float = 0.0
    v_max: float = V_MAX
    fiber_damping: float | None = None
    curve_properties: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    # the properties OpenSim uses per curve, with a compliant and with a rigid tendon
    _compliant_props: dict[str, dict[str, Any]] = field(init=False, repr=False, compare=False)
    _rigid_props: dict[str, dict[str, Any]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.kind not in curves.KINDS:
            raise InvalidInputError(
                f"unknown muscle kind {self.kind!r}; valid: {', '.join(curves.KINDS)}"
            )
        _positive("f_max", self.f_max, "N")
        _positive("l_opt", self.l_opt, "m")
        _positive("l_slack", self.l_slack, "m")
        _positive("v_max", self.v_max, "optimal fibre lengths per second")
        if not 0 <= self.pennation < np.pi / 2:
            raise InvalidInputError(
                f"pennation at optimal fibre length must be in [0, pi/2) rad, got {self.pennation}"
            )
        beta = FIBER_DAMPING[self.kind] if self.fiber_damping is None else self.fiber_damping
        if not (np.isfinite(beta) and beta >= 0) or (self.kind == "thelen2003" and beta != 0):
            raise InvalidInputError(
                f"fiber_damping must be >= 0 (and 0 for thelen2003), got {self.fiber_damping}"
            )
        object.__setattr__(self, "fiber_damping", float(beta))
        unknown = sorted(set(self.curve_properties) - set(curves.CURVES))
        if unknown:
            raise InvalidInputError(
                f"curve_properties has unknown curve {', '.join(unknown)}; "
                f"valid: {', '.join(curves.CURVES)}"
            )
        for rigid in (False, True):  # validates the property names and values once
            props = {c: _model_properties(self, c, rigid) for c in curves.CURVES}
            object.__setattr__(self, "_rigid_props" if rigid else "_compliant_props", props)
            for name in curves.CURVES:
                getattr(curves, name)(self.kind, 1.0, **props[name])

    @property
    def damping(self) -> float:
        """beta in use: ``fiber_damping``, or OpenSim's default for the kind."""
        return FIBER_DAMPING[self.kind] if self.fiber_damping is None else self.fiber_damping

    @property
    def thelen_constants(self) -> tuple[float, ...]:
        """The arguments of :func:`thelen_fiber` after (l_MT, a, l_M): f_max, l_opt, l_slack,
        h, the minimum fibre length, v_max and the Thelen 2003 curve properties KshapeActive,
        KshapePassive, FmaxMuscleStrain, Af, Flen, fv_linear_extrap_threshold,
        FmaxTendonStrain."""
        d = curves.DEFAULTS["thelen2003"]
        p = {k: {**d[k], **self._props(k)} for k in curves.CURVES}
        fl, fpe, fv, ft = (p[k] for k in curves.CURVES)
        return tuple(
            float(x)
            for x in (
                self.f_max, self.l_opt, self.l_slack, self.height, self.min_fiber_length,
                self.v_max, fl["KshapeActive"], fpe["KshapePassive"], fpe["FmaxMuscleStrain"],
                fv["Af"], fv["Flen"], fv["fv_linear_extrap_threshold"], ft["FmaxTendonStrain"],
            )
        )  # fmt: skip

    def _props(self, curve: str, rigid: bool = False) -> dict[str, Any]:
        return (self._rigid_props if rigid else self._compliant_props)[curve]

    # --- geometry -----------------------------------------------------------------------

    @property
    def height(self) -> float:
        """Parallelogram height h = l_opt sin(phi_opt) (m), constant fibre thickness."""
        return self.l_opt * sin(self.pennation)

    @property
    def min_fiber_length(self) -> float:
        """Shortest fibre length (m), as OpenSim clamps it."""
        pennated = self.height / sin(MAX_PENNATION) if self.pennation > 0 else 0.0
        if self.kind == "thelen2003":
            return pennated
        if self.kind == "millard2012":
            p: dict[str, Any] = {**curves.DEFAULTS["millard2012"]["active_force_length"]}
            p.update(self._props("active_force_length"))
            return max(
                np.finfo(float).eps, p["min_norm_active_fiber_length"] * self.l_opt, pennated
            )
        return max(0.2 * self.l_opt, pennated)  # De Groote: l~ >= 0.2

    def cos_pennation(self, l_M: ArrayLike) -> np.ndarray:
        """cos(phi) of fibre length l_M (m): sin(phi) = h / l_M, capped at the maximum angle."""
        l_M = np.asarray(l_M, dtype=float)
        if self.pennation == 0:
            return np.ones_like(l_M)
        return np.asarray(curves._ufunc(cos_pennation_kernel)(l_M, self.height))

    # --- forces ---------------------------------------------------------------------------

    def _a(self, a: ArrayLike) -> np.ndarray:
        return np.maximum(_activation(a), MINIMUM_ACTIVATION[self.kind])

    def fiber_force(
        self, a: ArrayLike, l_M: ArrayLike, v_M: ArrayLike = 0.0, *, rigid_tendon: bool = False
    ) -> np.ndarray:
        """Fibre force F_M = f_max (a f_L f_V + f_PE + beta v~) (N) along the fibre, for
        activation a, fibre length l_M (m) and fibre velocity v_M (m/s, lengthening > 0);
        ``rigid_tendon`` selects the curve properties OpenSim uses for that tendon model."""
        a = self._a(a)
        ln = _finite(l_M, "fibre length") / self.l_opt
        vn = _finite(v_M, "fibre velocity") / (self.v_max * self.l_opt)
        kw = self._rigid_props if rigid_tendon else self._compliant_props
        fl = curves.active_force_length(self.kind, ln, **kw["active_force_length"])
        fv = curves.force_velocity(self.kind, vn, activation=a, **kw["force_velocity"])
        fpe = curves.passive_force_length(self.kind, ln, **kw["passive_force_length"])
        return self.f_max * (a * fl * fv + fpe + self.damping * vn)

    def tendon_force(self, l_T: ArrayLike) -> np.ndarray:
        """Tendon force F_T = f_max f_T(l_T / l_slack) (N) of tendon length l_T (m)."""
        lt = _finite(l_T, "tendon length") / self.l_slack
        return self.f_max * curves.tendon_force_length(
            self.kind, lt, **self._props("tendon_force_length")
        )

    def rigid_tendon_force(
        self, l_MT: ArrayLike, a: ArrayLike, v_MT: ArrayLike = 0.0
    ) -> np.ndarray:
        """Force (N) of the unit with an inextensible tendon at musculotendon length l_MT (m),
        activation a and lengthening speed v_MT (m/s): max(F_M, 0) cos(phi) with l_T = l_slack
        (OpenSim saturates the fibre damping so that a rigid-tendon fibre only pulls)."""
        along = _finite(l_MT, "musculotendon length") - self.l_slack
        l_M = np.maximum(np.sqrt(along * along + self.height**2), self.min_fiber_length)
        c = self.cos_pennation(l_M)
        v_M = _finite(v_MT, "lengthening speed") * c
        return np.maximum(self.fiber_force(a, l_M, v_M, rigid_tendon=True), 0.0) * c

    # --- compliant tendon -----------------------------------------------------------------

    def _tendon_length(self, l_MT: np.ndarray, l_M: np.ndarray) -> np.ndarray:
        return l_MT - l_M * self.cos_pennation(l_M)

    def equilibrium(self, l_MT: ArrayLike, a: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Static equilibrium of the compliant-tendon unit: the fibre length l_M (m) with
        F_T(l_MT - l_M cos(phi)) = F_M(a, l_M, 0) cos(phi), and that force (N).

        The residual r(l_M) = F_M cos(phi) - F_T rises from negative at the shortest fibre
        (tendon stretched) to non-negative where the tendon falls slack; the root is found by
        Newton's method on r with dr/dl_M from the curves' derivatives, safeguarded by
        bisection, to machine precision. A fibre that would be shorter than its minimum length
        stays at it (then F_T < F_M cos(phi), as in OpenSim).
        """
        l_MT = _finite(l_MT, "musculotendon length")
        a = self._a(a)
        l_MT, a = np.broadcast_arrays(l_MT, a)
        h = self.height
        lo = lo0 = np.full(l_MT.shape, self.min_fiber_length)
        # the fibre length at which the tendon is exactly slack (along-tendon l_MT - l_slack)
        along = np.maximum(l_MT - self.l_slack, 0.0)
        hi = np.maximum(np.sqrt(along * along + h * h), lo)
        # where even the shortest fibre pulls harder than the tendon, the fibre stays at its
        # minimum length (OpenSim's "fibre at lower bound")
        at_minimum = self._residual(l_MT, a, lo)[0] >= 0
        l = 0.5 * (lo + hi)
        for _ in range(MAX_ITERATIONS):
            r, dr = self._residual(l_MT, a, l)
            lo = np.where(r < 0, l, lo)
            hi = np.where(r > 0, l, hi)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = l - r / dr
            bad = ~np.isfinite(step) | (step <= lo) | (step >= hi)
            new = np.where(bad, 0.5 * (lo + hi), step)
            if np.all((new == l) | (r == 0) | (hi - lo <= 4 * np.finfo(float).eps * hi)):
                l = new
                break
            l = new
        l = np.where(at_minimum, lo0, l)
        force = self.tendon_force(self._tendon_length(l_MT, l))
        return l, force

    def _residual(
        self, l_MT: np.ndarray, a: np.ndarray, l_M: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """r = F_M cos(phi) - F_T and dr/dl_M at zero fibre velocity."""
        kw = self._props
        ln = l_M / self.l_opt
        c = self.cos_pennation(l_M)
        fl = curves.active_force_length(self.kind, ln, **kw("active_force_length"))
        dfl = curves.active_force_length(self.kind, ln, order=1, **kw("active_force_length"))
        fpe = curves.passive_force_length(self.kind, ln, **kw("passive_force_length"))
        dfpe = curves.passive_force_length(self.kind, ln, order=1, **kw("passive_force_length"))
        fm = self.f_max * (a * fl + fpe)
        dfm = self.f_max * (a * dfl + dfpe) / self.l_opt
        # d(cos phi)/dl_M = h^2 / (l_M^3 cos phi); d(l_M cos phi)/dl_M = 1 / cos phi
        dc = self.height**2 / (l_M**3 * c) if self.pennation > 0 else 0.0
        lt = (l_MT - l_M * c) / self.l_slack
        ft = curves.tendon_force_length(self.kind, lt, **kw("tendon_force_length"))
        dft = curves.tendon_force_length(self.kind, lt, order=1, **kw("tendon_force_length"))
        r = fm * c - self.f_max * ft
        dr = dfm * c + fm * dc + self.f_max * dft / (self.l_slack * c)
        return r, dr

    def fiber_velocity(self, l_MT: ArrayLike, a: ArrayLike, l_M: ArrayLike) -> np.ndarray:
        """Fibre velocity v_M (m/s), the derivative of the compliant-tendon fibre-length state:
        the velocity at which the fibre force balances the tendon, F_M(a, l_M, v_M) =
        F_T(l_MT - l_M cos(phi)) / cos(phi), for musculotendon length l_MT (m), activation a
        and fibre length l_M (m).

        Thelen 2003: OpenSim's explicit eq. 6-7 with its linear extrapolation (the inverse of
        ``force_velocity``); De Groote 2016 without damping: its closed-form inverse f_V; with
        fibre damping (Millard 2012's default): the monotone balance solved by safeguarded
        Newton.
        """
        a = self._a(a)
        l_M = np.maximum(_finite(l_M, "fibre length"), self.min_fiber_length)
        l_MT, a, l_M = np.broadcast_arrays(_finite(l_MT, "musculotendon length"), a, l_M)
        if self.kind == "thelen2003":
            return np.asarray(
                curves._ufunc(thelen_fiber_velocity)(l_MT, a, l_M, *self.thelen_constants)
            )
        kw = self._props
        ln = l_M / self.l_opt
        c = self.cos_pennation(l_M)
        ft = self.tendon_force(self._tendon_length(l_MT, l_M)) / self.f_max
        fl = curves.active_force_length(self.kind, ln, **kw("active_force_length"))
        fpe = curves.passive_force_length(self.kind, ln, **kw("passive_force_length"))
        target = ft / c - fpe  # a f_L f_V + beta v~ must equal this
        if self.kind == "degroote2016" and self.damping == 0:
            # De Groote's f_V inverts in closed form: v~ = (sinh((f_V - d4) / d1) - d3) / d2
            d1, d2, d3, d4 = curves.DEGROOTE_D
            with np.errstate(divide="ignore", invalid="ignore"):
                vn = (np.sinh((target / (a * fl) - d4) / d1) - d3) / d2
            if not np.all(np.isfinite(vn)):
                raise InvalidInputError(
                    "no fibre velocity balances the tendon force (activation x active "
                    "force-length is zero for a muscle without fibre damping)"
                )
        else:
            vn = self._solve_velocity(a * fl, target)
        # a fibre at its minimum length does not shorten further (OpenSim's clamped state)
        vn = np.where((l_M <= self.min_fiber_length) & (vn < 0), 0.0, vn)
        return vn * self.v_max * self.l_opt

    def _solve_velocity(self, afl: np.ndarray, target: np.ndarray) -> np.ndarray:
        beta = self.damping
        props = self._props("force_velocity")

        def g(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            f = curves.force_velocity(self.kind, v, **props)
            df = curves.force_velocity(self.kind, v, order=1, **props)
            return afl * f + beta * v - target, afl * df + beta

        big = 2.0 + (np.abs(target) + 2.0 * afl) / max(beta, 1e-3)
        lo, hi = -big, big
        g_lo, g_hi = g(lo)[0], g(hi)[0]
        if np.any(g_lo > 0) or np.any(g_hi < 0):
            raise InvalidInputError(
                "no fibre velocity balances the tendon force (activation x active "
                "force-length too small for a muscle without fibre damping)"
            )
        v = np.zeros_like(target)
        for _ in range(MAX_ITERATIONS):
            r, dr = g(v)
            lo = np.where(r < 0, v, lo)
            hi = np.where(r > 0, v, hi)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = v - r / dr
            bad = ~np.isfinite(step) | (step <= lo) | (step >= hi)
            new = np.where(bad, 0.5 * (lo + hi), step)
            if np.all((new == v) | (r == 0)):
                break
            v = new
        return v


@njit(cache=True, error_model="numpy")
def cos_pennation_kernel(l_M: float, height: float) -> float:
    """cos(phi) of fibre length l_M (m) and parallelogram height h (m): sin(phi) = h / l_M,
    capped at the maximum pennation angle (1 when h = 0: no pennation)."""
    if height == 0.0:
        return 1.0
    s = min(height / max(l_M, 1e-300), _SIN_MAX_PENNATION)
    return math.sqrt(1.0 - s * s)


@njit(cache=True, error_model="numpy")
def _thelen_b(fm: float, afl: float, af: float, flen: float) -> tuple[float, float]:
    """Thelen's denominator b of eq. 6-7 at fibre force fm and its derivative db/dfm."""
    c = 2.0 + 2.0 / af
    if fm <= afl:
        return afl + fm / af, 1.0 / af
    return c * (afl * flen - fm) / (flen - 1.0), -c / (flen - 1.0)


@njit(cache=True, error_model="numpy")
def thelen_velocity(
    a: float, fal: float, active: float, af: float, flen: float, thr: float
) -> float:
    """Thelen 2003 eq. 6-7 as OpenSim's ``calcdlceN``: normalised fibre velocity from the
    active fibre force a f_L f_V = ``active`` (normalised), for activation a, active
    force-length ``fal`` and the force-velocity properties Af, Flen and
    fv_linear_extrap_threshold, linearly extrapolated below zero force and above
    ``fv_linear_extrap_threshold`` x Flen x a f_L."""
    afl = a * fal
    k = 0.25 + 0.75 * a
    asy_e = afl * flen * thr
    if active > 0 and active < asy_e:
        b = _thelen_b(active, afl, af, flen)[0]
        return k * (active - afl) / b
    fm0 = 0.0 if active <= 0 else asy_e
    b0, db0 = _thelen_b(fm0, afl, af, flen)
    v0 = k * (fm0 - afl) / b0
    slope = k / b0 - k * (fm0 - afl) / (b0 * b0) * db0
    return v0 + slope * (active - fm0)


@njit(cache=True, error_model="numpy")
def thelen_fiber(
    l_MT: float,
    a: float,
    l_M: float,
    f_max: float,
    l_opt: float,
    l_slack: float,
    height: float,
    min_length: float,
    v_max: float,
    k_active: float,
    k_passive: float,
    muscle_strain: float,
    af: float,
    flen: float,
    thr: float,
    tendon_strain: float,
) -> tuple[float, float]:
    """(fibre velocity v_M (m/s), tendon force F_T (N)) of a Thelen 2003 unit with a compliant
    tendon at musculotendon length l_MT (m), activation a (already clamped to the minimum
    activation) and fibre length l_M (m, held at ``min_length`` or above); the constants are
    :attr:`Musculotendon.thelen_constants`. v_M balances the fibre force with the tendon,
    a f_L f_V(v_M) = F_T / (f_max cos(phi)) - f_PE (:func:`thelen_velocity`); a fibre at its
    minimum length does not shorten further (OpenSim's clamped state)."""
    l_M = max(l_M, min_length)
    ln = l_M / l_opt
    c = cos_pennation_kernel(l_M, height)
    force = f_max * curves.thelen_tendon_force_length((l_MT - l_M * c) / l_slack, tendon_strain, 0)
    ft = force / f_max
    fl = curves.thelen_active_force_length(ln, k_active, 0)
    fpe = curves.thelen_passive_force_length(ln, k_passive, muscle_strain, 0)
    target = ft / c - fpe  # a f_L f_V must equal this
    vn = thelen_velocity(a, fl, target, af, flen, thr)
    if l_M <= min_length and vn < 0:
        vn = 0.0
    return vn * v_max * l_opt, force


@njit(cache=True, error_model="numpy")
def thelen_fiber_velocity(
    l_MT: float,
    a: float,
    l_M: float,
    f_max: float,
    l_opt: float,
    l_slack: float,
    height: float,
    min_length: float,
    v_max: float,
    k_active: float,
    k_passive: float,
    muscle_strain: float,
    af: float,
    flen: float,
    thr: float,
    tendon_strain: float,
) -> float:
    """The fibre velocity of :func:`thelen_fiber` (m/s)."""
    return thelen_fiber(
        l_MT, a, l_M, f_max, l_opt, l_slack, height, min_length, v_max, k_active, k_passive,
        muscle_strain, af, flen, thr, tendon_strain,
    )[0]  # fmt: skip


def _model_properties(unit: Musculotendon, curve: str, rigid: bool) -> dict[str, Any]:
    """The curve properties OpenSim 4.6 actually uses for a muscle in a model.

    ``Millard2012EquilibriumMuscle`` rewrites its curves when the model is finalised: with
    fibre damping (the default) or a rigid tendon, the active force-length minimum_value is
    set to 0 and the force-velocity slopes at +-v_max to 0; the undamped compliant ("classic
    Hill") model raises minimum_value to at least 0.1 and those slopes to at least half the
    slopes near v_max. Other kinds use their properties as given.
    """
    props = dict(unit.curve_properties.get(curve, {}))
    if unit.kind != "millard2012" or curve not in ("active_force_length", "force_velocity"):
        return props
    full: dict[str, Any] = {**curves.DEFAULTS["millard2012"][curve], **props}
    damped = rigid or unit.damping >= MILLARD_MIN_DAMPING
    if curve == "active_force_length":
        full["minimum_value"] = 0.0 if damped else max(full["minimum_value"], 0.1)
        return full
    for end in ("concentric", "eccentric"):
        at, near = f"{end}_slope_at_vmax", f"{end}_slope_near_vmax"
        full[at] = 0.0 if damped else max(full[at], 0.5 * full[near])
    return full
