"""biomech.opensim.functions vs OpenSim 4.6's own functions: value, first and second derivative
at random points inside and outside the knots, at the knots and within roundoff of the ends."""

import numpy as np
import opensim as osim
import pytest

from biomech.opensim import functions as fn
from tests.tolerances import (
    FEW_ULPS,
    FINITE_DIFF2_ABS,
    FINITE_DIFF2_REL,
    FINITE_DIFF_ABS,
    FINITE_DIFF_REL,
    OPENSIM_FUNCTION_REL,
)


def _osim_eval(f, x: float) -> np.ndarray:
    v = osim.Vector(1, float(x))
    one, two = osim.StdVectorInt(), osim.StdVectorInt()
    one.push_back(0)
    two.push_back(0)
    two.push_back(0)
    return np.array([f.calcValue(v), f.calcDerivative(one, v), f.calcDerivative(two, v)])


def _compare(ours: fn.Function, theirs, xs) -> None:
    got = np.array(ours.eval(np.asarray(xs, dtype=float))).T  # vectorised over xs
    for x, g in zip(xs, got, strict=True):
        ref = _osim_eval(theirs, x)
        scale = np.maximum(1.0, np.abs(ref))
        assert np.all(np.abs(g - ref) <= OPENSIM_FUNCTION_REL * scale), (x, g, ref)
        scalar = np.array([float(v) for v in ours.eval(float(x))])
        assert np.array_equal(scalar, g)


def _points(rng, x):
    return np.r_[
        rng.uniform(x[0] - 1.0, x[-1] + 1.0, 40), x, x[0] + 1e-14, x[-1] - 1e-14, x[0] - 1e-12
    ]


@pytest.mark.parametrize("n", [2, 3, 4, 5, 9, 14])
@pytest.mark.parametrize(
    "ours, theirs",
    [(fn.SimmSpline, osim.SimmSpline), (fn.PiecewiseLinear, osim.PiecewiseLinearFunction)],
)
def test_knot_functions_match_opensim(rng, n, ours, theirs):
    for _ in range(10):
        x = np.sort(rng.uniform(-2.0, 2.0, n))
        y = rng.normal(size=n)
        ref = theirs()
        for a, b in zip(x, y, strict=True):
            ref.addPoint(float(a), float(b))
        _compare(ours(x, y), ref, _points(rng, x))


def test_natural_cubic_spline_is_read_as_a_simm_spline():
    """OpenSim 4.6 registers NaturalCubicSpline as a SimmSpline, so the reader does too."""
    assert osim.OpenSimObject.newInstanceOfType("NaturalCubicSpline").getConcreteClassName() == (
        "SimmSpline"
    )


def test_linear_polynomial_constant_multiplier_match_opensim(rng):
    xs = rng.uniform(-3.0, 3.0, 30)
    m, b = rng.normal(size=2)
    _compare(fn.Linear(m, b), osim.LinearFunction(m, b), xs)
    for deg in range(0, 5):
        c = rng.normal(size=deg + 1)
        _compare(fn.Polynomial(tuple(c)), osim.PolynomialFunction(osim.Vector(list(c))), xs)
    _compare(fn.Constant(0.7), osim.Constant(0.7), xs)
    x = np.sort(rng.uniform(-2, 2, 6))
    y = rng.normal(size=6)
    spline = osim.SimmSpline()
    for a, v in zip(x, y, strict=True):
        spline.addPoint(float(a), float(v))
    multiplier = osim.MultiplierFunction()
    multiplier.setFunction(spline)
    spline.this.disown()  # the MultiplierFunction owns it now (else a double free at exit)
    multiplier.setScale(1.3)
    _compare(fn.Multiplier(fn.SimmSpline(x, y), 1.3), multiplier, xs)


def test_composed_function_is_the_chain_rule(rng):
    """outer(inner(x)) and its derivatives vs central differences of the value."""
    x = np.sort(rng.uniform(-2, 2, 7))
    f = fn.Composed(fn.SimmSpline(x, rng.normal(size=7)), fn.Polynomial((0.3, -0.2, 0.5)))
    xs = rng.uniform(-1.5, 1.5, 20)
    h = 1e-5
    v, d1, d2 = f.eval(xs)
    fp, fm = f.eval(xs + h)[0], f.eval(xs - h)[0]
    assert np.allclose(d1, (fp - fm) / (2 * h), rtol=FINITE_DIFF_REL, atol=FINITE_DIFF_ABS)
    d1p, d1m = f.eval(xs + h)[1], f.eval(xs - h)[1]
    assert np.allclose(d2, (d1p - d1m) / (2 * h), rtol=FINITE_DIFF2_REL, atol=FINITE_DIFF2_ABS)


def test_functions_round_trip_through_plain_data(rng):
    x = np.sort(rng.uniform(-2, 2, 5))
    y = rng.normal(size=5)
    for f in [
        fn.Constant(1.5),
        fn.Linear(2.0, -1.0),
        fn.Polynomial((1.0, 2.0, 3.0)),
        fn.SimmSpline(x, y),
        fn.PiecewiseLinear(x, y),
        fn.Multiplier(fn.SimmSpline(x, y), 0.5),
        fn.Composed(fn.SimmSpline(x, y), fn.Linear(0.5, 0.1)),
    ]:
        g = fn.from_dict(fn.to_dict(f))
        xs = rng.uniform(-3, 3, 10)
        assert np.array_equal(np.array(f.eval(xs)), np.array(g.eval(xs)))


def test_line_is_the_value_and_slope_of_the_linear_functions():
    """Function.line() (used to recognise a linear coupling, q_full = A q + b) agrees with each
    function's own eval at two abscissae, for the linear ones and their multiples and
    compositions; a curve and a quadratic are not lines."""
    lines = [
        fn.Constant(0.3),
        fn.Linear(-0.5, 0.2),
        fn.Polynomial((2.0, -1.0)),
        fn.Polynomial((0.7,)),
        fn.Multiplier(fn.Linear(1.5, -0.1), 0.4),
        fn.Composed(fn.Linear(2.0, 0.5), fn.Multiplier(fn.Constant(1.0), 3.0)),
    ]
    for f in lines:
        slope, intercept = f.line()
        for x in (-0.8, 1.3):
            value, d1, d2 = f.eval(x)
            assert abs(value - (slope * x + intercept)) <= FEW_ULPS and abs(d1 - slope) <= FEW_ULPS
            assert d2 == 0.0
    curve = fn.SimmSpline([0.0, 0.5, 1.0, 1.5], [0.0, 0.2, 0.1, 0.4])
    for f in (fn.Polynomial((1.0, 0.0, 0.0)), curve, fn.Composed(curve, fn.Linear(1.0, 0.0))):
        assert f.line() is None
