"""biomech.coupling: q_full = phi(q) and the dynamics pulled back to the independent coordinates.

Second sources: Pinocchio's own mimic joints (a linear coupling, ``mimic=True``), central finite
differences of phi, J and M, and the equation of motion itself (tau = M qdd + C qd + g,
M_dot = C + C^T, forward dynamics inverts inverse dynamics).
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import biomech
import biomech.opensim
from biomech.coupling import CoupledModel, Coupling
from biomech.errors import InvalidInputError, JointLimitError
from biomech.opensim import functions as fn
from tests.tolerances import DYNAMICS_REL, FINITE_DIFF_REL, assert_close

DATA = Path(__file__).parent / "data"
MIMIC = DATA / "mimic3.urdf"  # j3 (prismatic) = 0.37 j2 + 0.05


@pytest.fixture(scope="module")
def mimic_pair():
    coupling = Coupling(
        ["j1", "j2"],
        ["j1", "j2", "j3"],
        [0, 1, 1],
        [fn.Linear(1.0, 0.0), fn.Linear(1.0, 0.0), fn.Linear(0.37, 0.05)],
        [-3.0, -3.0],
        [3.0, 3.0],
        [0.0, 0.0],
    )
    ours = CoupledModel(MIMIC, coupling)
    theirs = pin.buildModelFromUrdf(str(MIMIC), mimic=True)
    return ours, theirs, theirs.createData()


@pytest.fixture(scope="module")
def gait():
    return biomech.opensim.read(DATA / "opensim" / "gait10dof18musc.osim")


def test_linear_coupling_matches_pinocchio_mimic_joints(mimic_pair, rng):
    ours, pm, pd = mimic_pair
    assert pm.nq == ours.nq == 2
    for _ in range(10):
        q, v, a = rng.uniform(-2, 2, 2), rng.normal(size=2), rng.normal(size=2)
        M = pin.crba(pm, pd, q)
        assert_close(biomech.dynamics.mass_matrix(ours, q), np.triu(M) + np.triu(M, 1).T)
        assert_close(biomech.dynamics.inverse_dynamics(ours, q, v, a), pin.rnea(pm, pd, q, v, a))
        assert_close(biomech.dynamics.gravity(ours, q), pin.computeGeneralizedGravity(pm, pd, q))
        assert_close(
            biomech.dynamics.nonlinear_effects(ours, q, v), pin.nonLinearEffects(pm, pd, q, v)
        )


def test_jacobian_and_bias_are_the_derivatives_of_phi(gait, rng):
    c = gait.coupling
    h = 1e-6
    for _ in range(5):
        q, qd = gait.random_q(rng), rng.normal(size=gait.nq)
        f, J, qd_full, bias = c.state(q, qd)
        Jfd = np.column_stack(
            [(c.phi(q + h * e) - c.phi(q - h * e)) / (2 * h) for e in np.eye(gait.nq)]
        )
        assert_close(J, Jfd, FINITE_DIFF_REL, "J")
        assert_close(qd_full, J @ qd, DYNAMICS_REL, "qd_full")
        Jd_fd = (c.jacobian(q + h * qd) - c.jacobian(q - h * qd)) / (2 * h)
        assert_close(bias, Jd_fd @ qd, FINITE_DIFF_REL, "Jd qd")


def test_equation_of_motion_in_independent_coordinates(gait, rng):
    d = biomech.dynamics
    h = 1e-6
    for _ in range(5):
        q, v, a = gait.random_q(rng), rng.normal(size=gait.nv), rng.normal(size=gait.nv)
        M, C, g = d.mass_matrix(gait, q), d.coriolis(gait, q, v), d.gravity(gait, q)
        tau = d.inverse_dynamics(gait, q, v, a)
        assert_close(tau, M @ a + C @ v + g, DYNAMICS_REL, "tau = M a + C v + g")
        assert_close(d.nonlinear_effects(gait, q, v), C @ v + g, DYNAMICS_REL, "h")
        Mdot = (d.mass_matrix(gait, q + h * v) - d.mass_matrix(gait, q - h * v)) / (2 * h)
        assert_close(C + C.T, Mdot, FINITE_DIFF_REL, "M_dot = C + C^T")
        assert_close(d.forward_dynamics(gait, q, v, tau), a, DYNAMICS_REL, "forward(inverse)")
        # the full model's kinetic energy equals the independent one's
        f, J, vf, _ = gait.coupling.state(q, v)
        Mf = pin.crba(gait.pin, gait.data, f)
        Mf = np.triu(Mf) + np.triu(Mf, 1).T
        assert np.isclose(0.5 * vf @ Mf @ vf, 0.5 * v @ M @ v, rtol=DYNAMICS_REL)


def test_frame_jacobian_is_the_derivative_of_the_placement(gait, rng):
    q, v = gait.random_q(rng), rng.normal(size=gait.nv)
    h = 1e-6
    Jf = biomech.dynamics.frame_jacobian(gait, q, "tibia_r")
    p = [
        biomech.dynamics.frame_placement(gait, q + s * h * v, "tibia_r").translation
        for s in (1, -1)
    ]
    assert_close(Jf[:3] @ v, (p[0] - p[1]) / (2 * h), FINITE_DIFF_REL, "tibia origin velocity")


def test_batch_inverse_dynamics_equals_the_single_state_one(gait, rng):
    q = np.array([gait.random_q(rng) for _ in range(6)])
    v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
    batch = biomech.coupling.inverse_dynamics_batch(gait, q, v, a)
    for t in range(6):
        assert_close(batch[t], biomech.dynamics.inverse_dynamics(gait, q[t], v[t], a[t]))
    one = biomech.coupling.inverse_dynamics_batch(gait, q[:1], v[:1], a[:1])  # a single frame
    assert one.shape == (1, gait.nv)
    assert_close(one[0], batch[0])


def test_all_frames_at_once_give_the_single_frame_couplings_to_the_bit(rng):
    """Coupling.values over many frames (the functions as one table of cubics) against the
    single-state path (each function's OpenSim-order scalar evaluation), at random points,
    on the knots, within and just beyond ROUNDOFF of the end knots and outside them."""
    x = np.sort(rng.uniform(-2.0, 2.0, 9))
    y = rng.normal(size=9)
    spline = fn.SimmSpline(x, y)
    functions = [
        spline,
        fn.SimmSpline(x, rng.normal(size=9)),  # the same knots: one search for both
        fn.PiecewiseLinear(x[:5], y[:5]),
        fn.Multiplier(spline, 1.7),
        fn.Linear(0.3, -0.2),
        fn.Constant(0.4),
        fn.Polynomial((0.1, -0.2, 0.3, 0.5, 0.7)),  # not a table: evaluated on its own
        fn.Multiplier(fn.Multiplier(spline, 0.5), 3.0),  # nor this
    ]
    points = []
    for f in functions:
        kn = getattr(getattr(f, "function", f), "x", np.zeros(1))
        r = fn.ROUNDOFF
        special = np.r_[kn, kn[0] + r, kn[-1] - r, kn[0] + 2 * r, kn[-1] - 2 * r, kn[0] - r]
        points.append(np.r_[special, rng.uniform(-3.0, 3.0, 40 - special.size)])
    q = np.column_stack(points)
    n = len(functions)
    c = Coupling(
        [f"c{i}" for i in range(n)],
        [f"j{i}" for i in range(n)],
        range(n),
        functions,
        np.full(n, -3.0),
        np.full(n, 3.0),
        np.zeros(n),
    )
    assert len(c._table().rest) == 2
    batch = c.values(q)
    for t in range(q.shape[0]):
        for got, single in zip(batch, c.values(q[t]), strict=True):
            assert np.array_equal(got[t], single), (t, q[t], got[t], single)
    # any leading shape: (2, 20, n) gives the same numbers as (40, n)
    for got, flat in zip(c.values(q.reshape(2, -1, n)), batch, strict=True):
        assert np.array_equal(got.reshape(flat.shape), flat)


def test_bad_input_names_what_was_wrong(gait):
    with pytest.raises(InvalidInputError, match=r"must have shape \(10,\)"):
        biomech.dynamics.mass_matrix(gait, np.zeros(14))
    with pytest.raises(InvalidInputError, match="non-finite"):
        biomech.dynamics.gravity(gait, np.full(10, np.nan))
    q = gait.neutral()
    q[gait.joint_index("knee_angle_r")] = 1.0
    with pytest.raises(
        JointLimitError, match="exceeds the coordinate ranges: knee_angle_r = 1 not in"
    ):
        biomech.dynamics.gravity(gait, q, check_limits=True)
    with pytest.raises(InvalidInputError, match="one function and one index per full joint"):
        Coupling(["a"], ["x", "y"], [0], [fn.Linear(1, 0)], [0], [1], [0])


def test_urdf_mimic_joints_match_pinocchio_on_the_panda(rng):
    """example-robot-data's Panda: panda_finger_joint2 mimics panda_finger_joint1."""
    import importlib.metadata

    share = Path(
        importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    )
    urdf = share / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    ours = biomech.coupling.from_mimic_urdf(urdf)
    theirs = pin.buildModelFromUrdf(str(urdf), mimic=True)
    td = theirs.createData()
    assert ours.nq == theirs.nq == 8 and "panda_finger_joint2" not in ours.coordinate_names
    for _ in range(10):
        q, v, a = ours.random_q(rng), rng.normal(size=8), rng.normal(size=8)
        M = pin.crba(theirs, td, q)
        assert_close(biomech.dynamics.mass_matrix(ours, q), np.triu(M) + np.triu(M, 1).T)
        assert_close(
            biomech.dynamics.inverse_dynamics(ours, q, v, a), pin.rnea(theirs, td, q, v, a)
        )
        assert_close(
            biomech.dynamics.gravity(ours, q), pin.computeGeneralizedGravity(theirs, td, q)
        )


def test_from_mimic_urdf_gives_the_hand_built_coupling(mimic_pair, rng):
    ours, pm, pd = mimic_pair
    from_file = biomech.coupling.from_mimic_urdf(MIMIC)
    q = rng.uniform(-2, 2, 2)
    assert np.array_equal(from_file.coupling.phi(q), ours.coupling.phi(q))


def test_external_force_enters_by_virtual_work(gait, rng):
    """tau(fext) = tau - J_local^T f for a force f on a full joint's frame (J in local axes)."""
    d = biomech.dynamics
    q, v, a = gait.random_q(rng), rng.normal(size=gait.nv), rng.normal(size=gait.nv)
    f = pin.Force(rng.normal(size=3) * 100, rng.normal(size=3) * 10)
    joint = "knee_r_translation2"  # a coupled joint: its motion is a spline of the knee angle
    J = d.frame_jacobian(gait, q, joint, "local")
    expected = d.inverse_dynamics(gait, q, v, a) - J.T @ f.vector
    assert_close(d.inverse_dynamics(gait, q, v, a, fext={joint: f}), expected)
    tau = d.inverse_dynamics(gait, q, v, a, fext={joint: f})
    assert_close(d.forward_dynamics(gait, q, v, tau, fext={joint: f}), a)


def test_batch_state_is_the_single_frame_couplings_to_the_bit(rng):
    """The batch's first pass (every frame's q_full, qd_full, qdd_full, f') against the
    single-state couplings: a spline at random points, on its knots and within and just beyond
    ROUNDOFF of its end knots (OpenSim's scalar path), and a polynomial (not a table)."""
    x = np.sort(rng.uniform(-2.0, 2.0, 7))
    spline = fn.SimmSpline(x, rng.normal(size=7))
    r = fn.ROUNDOFF
    on = np.r_[x, x[0] + r, x[-1] - r, x[0] + 2 * r, x[-1] - 2 * r, x[0] - r]
    q2 = np.r_[on, rng.uniform(-3.0, 3.0, 20 - on.size)]
    for j3 in (spline, fn.Polynomial((0.1, -0.2, 0.3, 0.5))):
        coupling = Coupling(
            ["j1", "j2"], ["j1", "j2", "j3"], [0, 1, 1],
            [fn.Linear(1.0, 0.0), fn.Linear(1.0, 0.0), j3],
            [-3.0, -3.0], [3.0, 3.0], [0.0, 0.0],
        )  # fmt: skip
        model = CoupledModel(MIMIC, coupling)
        q = np.column_stack((rng.uniform(-3.0, 3.0, q2.size), q2))
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        qf, vf, af, d1 = biomech.coupling.batch(model).state(q, v, a)
        c = model.coupling
        for t in range(len(q)):
            f, g1, g2 = c.values(q[t])
            xd, xdd = v[t][c.index], a[t][c.index]
            assert np.array_equal(qf[t], f) and np.array_equal(d1[t], g1), (t, q[t])
            assert np.array_equal(vf[t], g1 * xd)
            assert np.array_equal(af[t], g1 * xdd + (g2 * xd) * xd)
        tau = biomech.coupling.inverse_dynamics_batch(model, q, v, a)
        for t in range(len(q)):
            assert_close(tau[t], biomech.dynamics.inverse_dynamics(model, q[t], v[t], a[t]))


def test_batch_reads_the_gravity_at_each_call(rng):
    model = biomech.opensim.read(DATA / "opensim" / "arm26.osim")
    q = np.array([model.random_q(rng) for _ in range(3)])
    v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
    biomech.coupling.inverse_dynamics_batch(model, q, v, a)  # packs the model
    model.pin.gravity = pin.Motion(np.array([1.0, -3.0, 2.0]), np.zeros(3))
    tau = biomech.coupling.inverse_dynamics_batch(model, q, v, a)
    for t in range(len(q)):
        assert_close(tau[t], biomech.dynamics.inverse_dynamics(model, q[t], v[t], a[t]))


def test_batch_bad_input_names_what_was_wrong(gait):
    q = np.zeros((4, gait.nq))
    with pytest.raises(
        InvalidInputError, match=r"the same shape \(T, 10\), got \(4, 10\), \(4, 9\)"
    ):
        biomech.coupling.inverse_dynamics_batch(gait, q, q[:, :9], q)
    v = q.copy()
    v[2, 3] = np.nan
    with pytest.raises(InvalidInputError, match="q, v, a have non-finite entries"):
        biomech.coupling.inverse_dynamics_batch(gait, q, v, q)
