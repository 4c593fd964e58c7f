"""OpenSim's scalar functions of one coordinate, evaluated the way OpenSim 4.6 evaluates them.

Each function returns its value and its first and second derivatives, ``(f, f', f'')``, for a
number or an array of numbers. These are the coupling functions q_full = phi(q) of a CustomJoint's
TransformAxis and of a CoordinateCouplerConstraint:

- ``Constant``: f = c.
- ``LinearFunction`` (coefficients ``m b``): f = m x + b.
- ``PolynomialFunction`` (coefficients highest power first, SimTK's ``Function::Polynomial``):
  f = sum_i c_i x^(n-1-i).
- ``SimmSpline`` (and ``NaturalCubicSpline``, which OpenSim 4.6 reads as a SimmSpline): SIMM's
  cubic spline through the knots (Forsythe, Malcolm & Moler's end conditions: the third
  derivatives at both ends are those of the cubics through the first and the last four knots);
  outside the knots it continues along the end tangent (f'' = 0 there).
- ``PiecewiseLinearFunction``: straight lines between the knots, continued along the end
  segments; f'' = 0.
- ``MultiplierFunction``: ``scale`` times another function.

Knot intervals follow OpenSim: an abscissa within ``ROUNDOFF`` of an end knot takes that knot's
value, slope and curvature, and knot spacings are floored at ``TINY_SPACING`` when the
coefficients are formed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: (f, f', f''): numbers for a number, arrays of its shape for an array
Values: TypeAlias = tuple[
    float | NDArray[np.float64], float | NDArray[np.float64], float | NDArray[np.float64]
]

#: OpenSim's ROUNDOFF_ERROR: an abscissa this close to an end knot is taken as that knot
ROUNDOFF = 2e-13
#: OpenSim's TINY_NUMBER: the smallest knot spacing used when forming spline coefficients
TINY_SPACING = 1e-7


@dataclass(frozen=True)
class Pieces:
    """A function as a table of cubics, for evaluating many functions at many abscissae in a
    few array operations (:class:`biomech.coupling.Coupling`). With s the number of ``knots``
    (K,) at or below x and dx = x - ``origin[s]``:

        f = scale (a0 + dx (a1 + dx (a2 + dx a3))),   a_i = ``a[i, s]`` ((4, K + 1)),

    and f', f'' from the same cubic; the numbers are those of :meth:`Function.eval` to the
    last bit, except where :meth:`Function.eval` takes OpenSim's scalar path (an abscissa on
    an interior knot or within ``ROUNDOFF`` of an end knot), which the caller does too."""

    knots: NDArray[np.float64]
    origin: NDArray[np.float64]
    a: NDArray[np.float64]
    scale: float = 1.0


class Function:
    """A scalar function of one coordinate: ``eval(x) -> (f, f', f'')``."""

    #: the OpenSim element name (for messages and sidecars)
    kind = "Function"

    def eval(self, x: ArrayLike) -> Values:
        raise NotImplementedError

    def pieces(self) -> Pieces | None:
        """The function as a :class:`Pieces` table, or None when it is not one (a polynomial
        of degree above 3, a composition)."""
        return None

    def params(self) -> dict[str, Any]:
        """The parameters that define the function (written to and read from sidecars)."""
        raise NotImplementedError

    def line(self) -> tuple[float, float] | None:
        """(slope, intercept) when the function is linear in x, f(x) = slope x + intercept,
        else None."""
        return None

    @property
    def is_identity(self) -> bool:
        return False


@dataclass(frozen=True)
class Constant(Function):
    value: float
    kind = "Constant"

    def eval(self, x: ArrayLike) -> Values:
        x = np.asarray(x, dtype=float)
        if x.ndim == 0:
            return self.value, 0.0, 0.0
        z = np.zeros_like(x)
        return z + self.value, z, z

    def params(self) -> dict[str, Any]:
        return {"value": self.value}

    def pieces(self) -> Pieces:
        return Pieces(np.zeros(0), np.zeros(1), np.array([[self.value], [0.0], [0.0], [0.0]]))

    def line(self) -> tuple[float, float]:
        return 0.0, self.value


@dataclass(frozen=True)
class Linear(Function):
    slope: float
    intercept: float
    kind = "LinearFunction"

    def eval(self, x: ArrayLike) -> Values:
        x = np.asarray(x, dtype=float)
        if x.ndim == 0:
            return self.slope * float(x) + self.intercept, self.slope, 0.0
        z = np.zeros_like(x)
        return self.slope * x + self.intercept, z + self.slope, z

    def params(self) -> dict[str, Any]:
        return {"coefficients": [self.slope, self.intercept]}

    def pieces(self) -> Pieces:
        a = np.array([[self.intercept], [self.slope], [0.0], [0.0]])
        return Pieces(np.zeros(0), np.zeros(1), a)

    def line(self) -> tuple[float, float]:
        return self.slope, self.intercept

    @property
    def is_identity(self) -> bool:
        return self.slope == 1.0 and self.intercept == 0.0


@dataclass(frozen=True)
class Polynomial(Function):
    coefficients: tuple[float, ...]  # highest power first
    kind = "PolynomialFunction"

    def eval(self, x: ArrayLike) -> Values:
        x = np.asarray(x, dtype=float)
        c = np.asarray(self.coefficients, dtype=float)
        d1 = np.polyder(c) if c.size > 1 else np.zeros(1)
        d2 = np.polyder(d1) if d1.size > 1 else np.zeros(1)
        return np.polyval(c, x), np.polyval(d1, x), np.polyval(d2, x)

    def params(self) -> dict[str, Any]:
        return {"coefficients": list(self.coefficients)}

    def line(self) -> tuple[float, float] | None:
        if len(self.coefficients) not in (1, 2):
            return None
        slope, intercept = (0.0, *self.coefficients)[-2:]
        return slope, intercept


@dataclass(frozen=True)
class Multiplier(Function):
    function: Function
    scale: float
    kind = "MultiplierFunction"

    def eval(self, x: ArrayLike) -> Values:
        f, d1, d2 = self.function.eval(x)
        s = self.scale
        return s * f, s * d1, s * d2

    def params(self) -> dict[str, Any]:
        return {"scale": self.scale, "function": to_dict(self.function)}

    def pieces(self) -> Pieces | None:
        inner = self.function.pieces()
        if inner is None or inner.scale != 1.0:  # s1 (s2 f) is not (s1 s2) f to the bit
            return None
        return Pieces(inner.knots, inner.origin, inner.a, self.scale)

    def line(self) -> tuple[float, float] | None:
        inner = self.function.line()
        return None if inner is None else (self.scale * inner[0], self.scale * inner[1])


class _Knots(Function):
    """Shared evaluation of the SimmSpline and the PiecewiseLinearFunction.

    One abscissa follows OpenSim's code path (:meth:`_scalar`). Arrays use a table of n + 1
    segments (the line before the first knot, the n - 1 knot intervals, the line after the last
    knot), each a cubic a0 + a1 dx + a2 dx^2 + a3 dx^3 about its origin, which gives the same
    numbers; the abscissae where OpenSim's path differs from the table (within ``ROUNDOFF`` of
    an end knot, or exactly on an interior knot, where its bisection picks the interval) are
    then taken through :meth:`_scalar`.
    """

    def __init__(
        self,
        x: ArrayLike,
        y: ArrayLike,
        b: NDArray[np.float64],
        c: NDArray[np.float64],
        d: NDArray[np.float64],
    ) -> None:
        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)
        self.knots, self.values = self.x.tolist(), self.y.tolist()
        self._bcd = (list(b), list(c), list(d))
        n = self.x.size
        zero = np.zeros(1)
        self._origin = np.r_[self.x[:1], self.x[:-1], self.x[-1:]]
        self._a = [
            np.r_[self.y[:1], self.y[:-1], self.y[-1:]],
            np.r_[b[:1], b[: n - 1], b[-1:]],
            np.r_[zero, c[: n - 1], zero],
            np.r_[zero, d[: n - 1], zero],
        ]

    def params(self) -> dict[str, Any]:
        return {"x": self.x.tolist(), "y": self.y.tolist()}

    def pieces(self) -> Pieces:
        return Pieces(self.x, self._origin, np.array(self._a))

    def __eq__(self, other: object) -> bool:
        return (
            type(self) is type(other)
            and np.array_equal(self.x, other.x)
            and np.array_equal(self.y, other.y)
        )

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.x.tobytes(), self.y.tobytes()))

    def _scalar(self, x: float) -> tuple[float, float, float]:
        """OpenSim's evaluation of one abscissa: end lines outside, the end knot's value,
        slope and curvature within ROUNDOFF of it, else the bisection's interval."""
        b, c, d = self._bcd
        kn, y = self.knots, self.values
        if x < kn[0]:
            return y[0] + (x - kn[0]) * b[0], b[0], 0.0
        if x > kn[-1]:
            return y[-1] + (x - kn[-1]) * b[-1], b[-1], 0.0
        if abs(x - kn[0]) <= ROUNDOFF:
            return y[0], b[0], 2.0 * c[0]
        if abs(x - kn[-1]) <= ROUNDOFF:
            return y[-1], b[-1], 2.0 * c[-1]
        i, j = 0, len(kn)
        while True:  # OpenSim's bisection
            k = (i + j) // 2
            if x < kn[k]:
                j = k
            elif x > kn[min(k + 1, len(kn) - 1)]:
                i = k
            else:
                k = min(k, len(kn) - 2)
                break
        dx = x - kn[k]
        return (
            y[k] + dx * (b[k] + dx * (c[k] + dx * d[k])),
            b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k]),
            2.0 * c[k] + 6.0 * dx * d[k],
        )

    def eval(self, x: ArrayLike) -> Values:
        x = np.asarray(x, dtype=float)
        if x.ndim == 0:
            return self._scalar(float(x))
        s = np.searchsorted(self.x, x, side="right")
        dx = x - self._origin[s]
        a0, a1, a2, a3 = (a[s] for a in self._a)
        f = a0 + dx * (a1 + dx * (a2 + dx * a3))
        d1 = a1 + dx * (2.0 * a2 + 3.0 * dx * a3)
        d2 = 2.0 * a2 + 6.0 * dx * a3
        kn = self.x
        fix = ((dx == 0) & (s >= 2)) | ((x >= kn[0]) & (x <= kn[0] + ROUNDOFF))
        fix |= (x <= kn[-1]) & (x >= kn[-1] - ROUNDOFF)
        if fix.any():
            for i in zip(*np.nonzero(fix), strict=True):
                f[i], d1[i], d2[i] = self._scalar(float(x[i]))
        return f, d1, d2


class SimmSpline(_Knots):
    """SIMM's natural-looking cubic spline (OpenSim ``SimmSpline``); see the module docstring."""

    kind = "SimmSpline"

    def __init__(self, x: ArrayLike, y: ArrayLike) -> None:
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        super().__init__(x, y, *_simm_coefficients(x, y))


def _simm_coefficients(
    x: NDArray[np.float64], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """b, c, d of f = y_k + b_k dx + c_k dx^2 + d_k dx^3 on [x_k, x_k+1] (SIMM's spline: a
    tridiagonal solve whose end rows match the third derivatives of the end cubics)."""
    n = x.size
    b, c, d = np.zeros(n), np.zeros(n), np.zeros(n)
    if n == 2:
        slope = (y[1] - y[0]) / max(TINY_SPACING, x[1] - x[0])
        b[:] = slope
        return b, c, d
    nm1, nm2 = n - 1, n - 2
    d[0] = max(TINY_SPACING, x[1] - x[0])
    c[1] = (y[1] - y[0]) / d[0]
    for i in range(1, nm1):
        d[i] = max(TINY_SPACING, x[i + 1] - x[i])
        b[i] = 2.0 * (d[i - 1] + d[i])
        c[i + 1] = (y[i + 1] - y[i]) / d[i]
        c[i] = c[i + 1] - c[i]
    b[0], b[nm1] = -d[0], -d[nm2]
    c[0] = c[nm1] = 0.0
    if n > 3:
        d31 = max(TINY_SPACING, x[3] - x[1])
        d20 = max(TINY_SPACING, x[2] - x[0])
        d1 = max(TINY_SPACING, x[nm1] - x[n - 3])
        d2 = max(TINY_SPACING, x[nm2] - x[n - 4])
        d30 = max(TINY_SPACING, x[3] - x[0])
        d3 = max(TINY_SPACING, x[nm1] - x[n - 4])
        c[0] = c[2] / d31 - c[1] / d20
        c[nm1] = c[nm2] / d1 - c[n - 3] / d2
        c[0] = c[0] * d[0] * d[0] / d30
        c[nm1] = -c[nm1] * d[nm2] * d[nm2] / d3
    for i in range(1, n):  # forward elimination
        t = d[i - 1] / b[i - 1]
        b[i] -= t * d[i - 1]
        c[i] -= t * c[i - 1]
    c[nm1] /= b[nm1]  # back substitution
    for i in range(nm2, -1, -1):
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
    b[nm1] = (y[nm1] - y[nm2]) / d[nm2] + d[nm2] * (c[nm2] + 2.0 * c[nm1])
    for i in range(nm1):
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
        d[i] = (c[i + 1] - c[i]) / d[i]
        c[i] *= 3.0
    c[nm1] *= 3.0
    d[nm1] = d[nm2]
    return b, c, d


class PiecewiseLinear(_Knots):
    """OpenSim ``PiecewiseLinearFunction``: lines between knots, end slopes continued."""

    kind = "PiecewiseLinearFunction"

    def __init__(self, x: ArrayLike, y: ArrayLike) -> None:
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        slopes = np.diff(y) / np.maximum(TINY_SPACING, np.diff(x))
        b = np.r_[slopes, slopes[-1:]]  # OpenSim: the last knot keeps the last slope
        zero = np.zeros(x.size)
        super().__init__(x, y, b, zero, zero)


@dataclass(frozen=True)
class Composed(Function):
    """outer(inner(x)): a TransformAxis function of a coordinate that is itself coupled."""

    outer: Function
    inner: Function
    kind = "Composed"

    def eval(self, x: ArrayLike) -> Values:
        g, g1, g2 = self.inner.eval(x)
        f, f1, f2 = self.outer.eval(g)
        return f, f1 * g1, f2 * g1 * g1 + f1 * g2

    def params(self) -> dict[str, Any]:
        return {"outer": to_dict(self.outer), "inner": to_dict(self.inner)}

    def line(self) -> tuple[float, float] | None:
        outer, inner = self.outer.line(), self.inner.line()
        if outer is None or inner is None:
            return None
        return outer[0] * inner[0], outer[0] * inner[1] + outer[1]


KINDS: dict[str, Callable[[dict[str, Any]], Function]] = {
    "Constant": lambda p: Constant(float(p["value"])),
    "LinearFunction": lambda p: Linear(*map(float, p["coefficients"])),
    "PolynomialFunction": lambda p: Polynomial(tuple(map(float, p["coefficients"]))),
    "SimmSpline": lambda p: SimmSpline(p["x"], p["y"]),
    "PiecewiseLinearFunction": lambda p: PiecewiseLinear(p["x"], p["y"]),
    "MultiplierFunction": lambda p: Multiplier(from_dict(p["function"]), float(p["scale"])),
    "Composed": lambda p: Composed(from_dict(p["outer"]), from_dict(p["inner"])),
}


def to_dict(f: Function) -> dict[str, Any]:
    """``{"kind": ..., parameters...}``: a function as plain data (for the sidecar files)."""
    return {"kind": f.kind, **f.params()}


def from_dict(p: dict[str, Any]) -> Function:
    """The inverse of :func:`to_dict`."""
    return KINDS[p["kind"]](p)
