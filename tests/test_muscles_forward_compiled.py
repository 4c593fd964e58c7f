"""The compiled forward chain (biomech.muscles.forward_compiled): its derivative against the
Python chain's at random states, its integrator against SciPy's RK45 (the same scheme, error
norm and step control: the same steps), the "imex" integrator's tableau against the order
conditions and its implicit stages against the Python chain's fibre rates, and where they
apply. Their agreement with OpenSim's Manager is in test_muscles_forward.py (the isometric step
and the Arm26 replay)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from biomech.errors import InvalidInputError
from biomech.muscles import forward_compiled
from biomech.muscles.forward import (
    SPEED_SCALE,
    _Chain,
    _Excitations,
    check_controls,
    initial_fiber_lengths,
    simulate,
)
from biomech.muscles.path import _evaluate
from tests.osim_muscle import osim_cwd  # noqa: F401  (fixture)
from tests.test_muscles_forward import (
    arm26_file,
    cmc_run,
    computes_ellipsoids,
    isometric_file,
    read,
    step_excitation,
)
from tests.tolerances import (
    COMPILED_CHAIN_REL,
    COMPILED_RK45_REL,
    IMEX_STAGE_RESIDUAL,
    IMEX_TABLEAU,
)

pytestmark = pytest.mark.usefixtures("osim_cwd")


def cmc_chain(model):
    """Arm26 driven by CMC's excitations and reserve torques: (control times, the Python chain,
    the compiled chain's arrays, CMC's first coordinates and fibre lengths)."""
    controls, _, excitations, torques, (q0, _, _, l0) = cmc_run(model)
    tt, u = check_controls(model, controls.time, excitations)
    tidx = np.arange(model.nv)
    TQ = np.column_stack([torques[c] for c in model.coordinate_names])
    chain = _Chain(model, _Excitations(tt, u), _Excitations(tt, TQ), tidx)
    args = forward_compiled.chain_arrays(model, chain.muscles.muscles, tt, u, TQ, tidx)
    return tt, chain, args, q0, l0


@pytest.mark.parametrize("ellipsoids", [False, True])
def test_compiled_derivative_is_the_chain(ellipsoids, tmp_path):
    """Arm26 with CMC's excitations and reserve torques: at random states (activations also
    a little outside [0, 1], fibres off equilibrium) and times, the compiled derivative, path
    lengths and tendon forces equal the Python chain's."""
    if ellipsoids and not computes_ellipsoids():
        pytest.skip("biomech does not compute WrapEllipsoid")
    model = read(arm26_file(tmp_path, ellipsoids=ellipsoids))
    tt, chain, args, q0, l0 = cmc_chain(model)
    n, m = model.nv, chain.m
    rng = np.random.default_rng(7)
    for _ in range(6):
        q = q0 + rng.uniform(-0.2, 1.2, n)
        a = rng.uniform(-0.05, 1.05, m)
        y = np.concatenate([q, rng.normal(0, 2.0, n), a, l0 * rng.uniform(0.9, 1.1, m)])
        t = float(rng.uniform(tt[0], tt[-1]))
        seg = int(np.clip(np.searchsorted(tt, t, side="right") - 1, 0, tt.size - 2))
        out, lengths, force = np.empty(y.size), np.empty(m), np.empty(m)
        forward_compiled.derivative(t, y, seg, args, out, lengths, force)
        ref = chain(t, y)
        for block in (
            slice(0, n),
            slice(n, 2 * n),
            slice(2 * n, 2 * n + m),
            slice(2 * n + m, None),
        ):
            scale = np.abs(ref[block]).max()
            assert scale > 0
            np.testing.assert_allclose(
                out[block], ref[block], rtol=0, atol=COMPILED_CHAIN_REL * scale
            )
        l_ref = _evaluate(model, q, False)[0]
        np.testing.assert_allclose(lengths, l_ref, rtol=COMPILED_CHAIN_REL)
        F_ref = chain.muscles.fiber(l_ref, np.clip(a, 0.0, 1.0), y[2 * n + m :])[1]
        np.testing.assert_allclose(force, F_ref, rtol=COMPILED_CHAIN_REL, atol=1e-9)


def test_compiled_steps_are_scipys_rk45(tmp_path):
    """On one control interval (a constant excitation) the compiled integrator takes SciPy's
    RK45 steps: the same number of evaluations and the same final state, the same states at
    output times inside the steps (its dense output); the progress it reports rises to the
    end."""
    model = read(isometric_file("thelen2003", tmp_path, insertion=(0.0, 0.03, 0.0)))
    t, u = np.array([0.0, 0.08]), np.full(2, 0.4)
    l0 = initial_fiber_lengths(model, model.neutral(), u[:1])
    seen = []
    sim = simulate(
        model, t, {"unit": u}, times=t, rtol=1e-6, method="compiled", fiber_lengths=l0,
        progress=seen.append,
    )  # fmt: skip
    tt, U = check_controls(model, t, {"unit": u})
    chain = _Chain(model, _Excitations(tt, U), None, np.zeros(0, dtype=int))
    y0 = np.concatenate([model.neutral(), [0.0], u[:1], l0])
    scale = np.concatenate([[1.0], [SPEED_SCALE], [1.0], [model.muscles[0].unit.l_opt]])
    ref = solve_ivp(chain, (0.0, 0.08), y0, method="RK45", rtol=1e-6, atol=1e-6 * scale)
    assert ref.success and ref.t.size > 10  # many steps
    assert sim.evaluations == ref.nfev
    y1 = np.concatenate([sim.q[-1], sim.v[-1], sim.a[-1], sim.fiber_length[-1]])
    np.testing.assert_allclose(y1, ref.y[:, -1], rtol=COMPILED_RK45_REL)
    assert abs(sim.q[-1, 0]) > 0.01  # the lever turns
    assert seen and seen[-1] == 0.08 and np.all(np.diff(seen) > 0)
    # outputs inside the steps: RK45's dense output, plus one evaluation at each
    times = np.linspace(0.0, 0.08, 9)
    dense = simulate(
        model, t, {"unit": u}, times=times, rtol=1e-6, method="compiled", fiber_lengths=l0
    )
    ref = solve_ivp(
        chain, (0.0, 0.08), y0, method="RK45", rtol=1e-6, atol=1e-6 * scale, t_eval=times
    )
    assert dense.evaluations == ref.nfev + times.size - 2
    Y = np.column_stack([dense.q, dense.v, dense.a, dense.fiber_length])
    np.testing.assert_allclose(Y, ref.y.T, rtol=COMPILED_RK45_REL, atol=1e-12)
    l_ref = np.array([_evaluate(model, x, False)[0] for x in dense.q])
    np.testing.assert_allclose(dense.length, l_ref, rtol=COMPILED_CHAIN_REL)


def test_imex_tableau_meets_the_order_conditions():
    """ARK3(2)4L[2]SA: both tableaux consistent with the stage times, third order each and
    coupled (the conditions up to order 3 with the shared weights), the embedded weights second
    order, the implicit part stiffly accurate (its last row the weights) and L-stable: its
    stability function R(z) = 1 + z b^T (I - z A)^-1 1, the last stage of (I - z A)^-1 1 (stiffly
    accurate), is at most 1 in modulus on the imaginary axis and vanishes at infinity (as
    1/z)."""
    fc = forward_compiled
    b, bh, c = fc._BI, fc._BH, fc._CI
    for A in (fc._AE, fc._AI):
        np.testing.assert_allclose(A.sum(axis=1), c, atol=IMEX_TABLEAU)
        for weights, conditions in ((b, 3), (bh, 2)):
            assert abs(weights.sum() - 1.0) < IMEX_TABLEAU
            assert abs(weights @ c - 0.5) < IMEX_TABLEAU
            if conditions == 3:
                assert abs(b @ c**2 - 1 / 3) < IMEX_TABLEAU
                for A2 in (fc._AE, fc._AI):  # (the coupled conditions: b A^[nu] c)
                    assert abs(b @ A2 @ c - 1 / 6) < IMEX_TABLEAU
    assert np.all(np.triu(fc._AE) == 0.0)  # explicit
    assert np.all(np.triu(fc._AI, 1) == 0.0) and np.all(np.diag(fc._AI)[1:] == fc._GAMMA)
    np.testing.assert_array_equal(fc._AI[-1], b)
    assert abs(bh @ c**2 - 1 / 3) > 1e-3  # (the embedded pair is of lower order)

    def R(z):
        return np.linalg.solve(np.eye(4) - z * fc._AI, np.ones(4))[-1]

    z = -1.0
    assert abs(R(z) - (1.0 + z * b @ np.linalg.solve(np.eye(4) - z * fc._AI, np.ones(4)))) < 1e-15
    assert max(abs(R(1j * y)) for y in np.logspace(-3, 6, 200)) <= 1.0 + IMEX_TABLEAU
    assert abs(R(-1e4)) < 1e-3 and abs(R(-1e8)) < 1e-7


def test_imex_stage_solves_the_implicit_fibre_equation(tmp_path):
    """Arm26 with CMC's excitations: at random states and stage sizes (h gamma up to 5 ms, far
    beyond the explicit steps the stiff fibres allow) the implicit stage's fibre lengths solve
    Z = base + h gamma v_M(Z), with v_M the Python chain's fibre rate at the state with Z, and
    its other rates are the Python chain's."""
    model = read(arm26_file(tmp_path, ellipsoids=False))
    tt, chain, args, q0, l0 = cmc_chain(model)
    n, m = model.nv, chain.m
    rng = np.random.default_rng(11)
    for _ in range(6):
        q = q0 + rng.uniform(-0.2, 1.2, n)
        y = np.concatenate([q, rng.normal(0, 2.0, n), rng.uniform(0.0, 1.0, m), l0])
        base = l0 * rng.uniform(0.9, 1.1, m)
        hg = float(rng.uniform(1e-4, 5e-3))
        tol = np.full(m, 1e-12)
        t = float(rng.uniform(tt[0], tt[-1]))
        seg = int(np.clip(np.searchsorted(tt, t, side="right") - 1, 0, tt.size - 2))
        out, lengths, force = np.empty(y.size), np.empty(m), np.empty(m)
        assert forward_compiled._stage(t, y, base, hg, tol, seg, args, out, lengths, force)
        ref = chain(t, y)  # (y now holds the stage's Z)
        z, rate = y[2 * n + m :], ref[2 * n + m :]
        assert np.all(np.abs(z - base - hg * rate) <= IMEX_STAGE_RESIDUAL * tol + 1e-15)
        assert np.max(np.abs(z - base)) > 1e-4  # the fibres moved: a real solve
        scale = np.abs(ref).max()
        np.testing.assert_allclose(out, ref, rtol=0, atol=COMPILED_CHAIN_REL * scale)


def test_where_the_compiled_integrator_applies(tmp_path):
    """Millard 2012 muscles keep solve_ivp's chain (LSODA by default); asking for the compiled
    integrator there is a one-line error saying why."""
    model = read(isometric_file("millard2012", tmp_path))
    t, u = step_excitation()
    assert forward_compiled.why_not(model) == "millard2012 muscles (only thelen2003)"
    with pytest.raises(
        InvalidInputError, match=r"compiled integrator does not apply to millard2012 muscles"
    ):
        simulate(model, t, {"unit": u}, method="compiled")
    thelen = read(isometric_file("thelen2003", tmp_path))
    assert forward_compiled.why_not(thelen) is None
    assert simulate(thelen, t, {"unit": u}, t_end=0.01).method == "compiled"


def coupled_file(folder) -> str:
    """Two pin joints in series, the second coupled to the first by a LinearFunction
    (q2 = 0.5 q1 + 0.2, a CoordinateCouplerConstraint), one Thelen 2003 muscle from the ground
    across both to the second body: a linear coupling with A != I and b != 0."""
    import opensim as osim

    model = osim.Model()
    model.setName("coupled")
    bodies = []
    parent = model.getGround()
    for k in range(2):
        body = osim.Body(f"link{k}", 1.0, osim.Vec3(0.1, 0, 0), osim.Inertia(0.01, 0.01, 0.01))
        model.addBody(body)
        at = osim.Vec3(0.0 if k == 0 else 0.2, 0, 0)
        joint = osim.PinJoint(f"pin{k}", parent, at, osim.Vec3(0), body, osim.Vec3(0),
                              osim.Vec3(0))  # fmt: skip
        joint.upd_coordinates(0).setName(f"q{k}")
        model.addJoint(joint)
        bodies.append(body)
        parent = body
    coupler = osim.CoordinateCouplerConstraint()
    coupler.setName("coupler")
    independent = osim.ArrayStr()
    independent.append("q0")
    coupler.setIndependentCoordinateNames(independent)
    coupler.setDependentCoordinateName("q1")
    coefficients = osim.ArrayDouble()
    coefficients.append(0.5)
    coefficients.append(0.2)
    coupler.setFunction(osim.LinearFunction(coefficients))
    model.addConstraint(coupler)
    muscle = osim.Thelen2003Muscle("unit", 300.0, 0.1, 0.15, 0.1)
    muscle.addNewPathPoint("origin", model.getGround(), osim.Vec3(0.05, 0.2, 0))
    muscle.addNewPathPoint("insertion", bodies[1], osim.Vec3(0.1, 0.02, 0))
    model.addForce(muscle)
    model.finalizeConnections()
    path = folder / "coupled.osim"
    model.printToXML(str(path))
    return str(path)


def test_a_linear_coupling_in_the_compiled_chain(tmp_path):
    """q_full = A q + b with A != I: the compiled derivative equals the Python chain's at random
    states, and the run follows OpenSim's Manager (the coupler as its constraint)."""
    from tests.osim_forward import manager_run
    from tests.tolerances import FORWARD_FIBER_M, FORWARD_Q_RAD

    path = coupled_file(tmp_path)
    model = read(path)
    A, b = forward_compiled.linear_coupling(model)
    np.testing.assert_array_equal(A, [[1.0], [0.5]])
    np.testing.assert_array_equal(b, [0.0, 0.2])
    t, u = np.array([0.0, 0.02, 0.1]), np.array([0.1, 0.8, 0.3])
    tt, U = check_controls(model, t, {"unit": u})
    chain = _Chain(model, _Excitations(tt, U), None, np.zeros(0, dtype=int))
    args = forward_compiled.chain_arrays(model, chain.muscles.muscles, tt, U, None, np.zeros(0))
    rng = np.random.default_rng(2)
    l0 = initial_fiber_lengths(model, model.neutral(), u[:1])
    for _ in range(4):
        y = np.array([rng.uniform(-0.5, 0.5), rng.normal(0, 2), rng.uniform(0, 1), l0[0]])
        ts = float(rng.uniform(0.0, 0.1))
        seg = int(ts >= 0.02)
        out, lengths, force = np.empty(4), np.empty(1), np.empty(1)
        forward_compiled.derivative(ts, y, seg, args, out, lengths, force)
        ref = chain(ts, y)
        np.testing.assert_allclose(out, ref, rtol=COMPILED_CHAIN_REL, atol=1e-12)
    times = np.linspace(0.0, 0.1, 11)
    sim = simulate(model, t, {"unit": u}, times=times, rtol=1e-9, fiber_lengths=l0)
    assert sim.method == "compiled"
    q0 = model.neutral()
    ref = manager_run(path, t, {"unit": u}, times, model.coordinate_names, q0, [0.0], u[:1], l0)
    assert np.ptp(ref.q) > 0.05  # the muscle turns the coupled pair
    np.testing.assert_allclose(sim.q, ref.q, rtol=0, atol=FORWARD_Q_RAD)
    np.testing.assert_allclose(sim.fiber_length, ref.fiber_length, rtol=0, atol=FORWARD_FIBER_M)
