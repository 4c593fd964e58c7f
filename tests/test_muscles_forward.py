"""Forward simulation of muscle-driven motion (excitation -> activation -> force -> torques ->
motion) against OpenSim 4.6's Manager run in the test on the same model file, driven by the same
excitations from the same initial state, and Arm26 against OpenSim's CMC states."""

import re
import warnings
from pathlib import Path

import numpy as np
import opensim as osim
import pytest

import biomech.opensim as bo
from biomech.errors import InvalidInputError
from biomech.io.storage import read_storage
from biomech.muscles import path_lengths
from biomech.muscles.forward import (
    _Chain,
    _Excitations,
    check_controls,
    initial_fiber_lengths,
    simulate,
)
from biomech.muscles.path import PathError
from tests.osim_forward import manager_run
from tests.osim_muscle import osim_cwd  # noqa: F401  (fixture)
from tests.tolerances import (
    ACTIVATION_REL,
    CMC_ACTIVATION,
    CMC_REPLAY_FIBER_M,
    CMC_REPLAY_Q_RAD,
    DYNAMICS_REL,
    EQUILIBRIUM_REL,
    FORWARD_ACTIVATION,
    FORWARD_FIBER_M,
    FORWARD_FORCE_REL,
    FORWARD_JACOBIAN_REL,
    FORWARD_Q_RAD,
    FORWARD_REPLAY_ACTIVATION,
    FORWARD_REPLAY_Q_RAD,
    IMEX_REPLAY_ACTIVATION,
    IMEX_REPLAY_FIBER_M,
    IMEX_REPLAY_Q_RAD,
)

pytestmark = pytest.mark.usefixtures("osim_cwd")

DATA = Path(__file__).parent / "data" / "opensim"
#: the isometric unit: f_max (N), l_opt, l_slack (m), pennation (rad), path length (m)
UNIT = (800.0, 0.1, 0.2, 0.1, 0.305)
#: the excitation step: low, high, its time and rise (s), the end of the run (s)
STEP = (0.02, 1.0, 0.05, 0.001, 0.3)
#: the end of the Arm26 replay against OpenSim's Manager (s; CMC's run starts at 0.03 s)
ARM26_REPLAY_S = 0.2
#: the duration of the gait model's fall (s) and the range of its constant excitations (the
#: model is light: excitations of 0.6 turn its ankles at 7000 rad/s^2)
GAIT_FALL_S = 0.05
GAIT_EXCITATIONS = (0.02, 0.1)
#: the end of the Arm26 replay compared with CMC's states (s)
CMC_WINDOW_S = 0.33


def read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        return bo.read(path)


def isometric_file(kind: str, folder, insertion=(0.0, 0.0, 0.0)) -> str:
    """One muscle from the ground to a body on a pin joint, inserted on the joint's axis: the
    rotation does not change its length and its moment arm is zero, so it stays isometric
    (an ``insertion`` off the axis makes it a lever that the muscle turns)."""
    f_max, l_opt, l_slack, pennation, length = UNIT
    cls = {"thelen2003": osim.Thelen2003Muscle, "millard2012": osim.Millard2012EquilibriumMuscle}
    muscle = cls[kind]("unit", f_max, l_opt, l_slack, pennation)
    model = osim.Model()
    model.setName("isometric")
    model.setGravity(osim.Vec3(0))
    body = osim.Body("block", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    model.addBody(body)
    joint = osim.PinJoint(
        "pin", model.getGround(), osim.Vec3(length, 0, 0), osim.Vec3(0), body, osim.Vec3(0),
        osim.Vec3(0),
    )  # fmt: skip
    model.addJoint(joint)
    muscle.addNewPathPoint("origin", model.getGround(), osim.Vec3(0))
    muscle.addNewPathPoint("insertion", body, osim.Vec3(*insertion))
    model.addForce(muscle)
    model.finalizeConnections()
    path = folder / f"{'isometric' if not any(insertion) else 'lever'}_{kind}.osim"
    model.printToXML(str(path))
    return str(path)


def step_excitation():
    low, high, at, rise, end = STEP
    t = np.array([0.0, at, at + rise, end])
    return t, np.array([low, low, high, high])


@pytest.mark.parametrize(
    ("kind", "method"),
    [("thelen2003", "LSODA"), ("thelen2003", "BDF"), ("thelen2003", "Radau"),
     ("thelen2003", "compiled"), ("thelen2003", "imex"), ("millard2012", "LSODA")],
)  # fmt: skip
def test_isometric_step_matches_opensim_manager(kind, method, tmp_path):
    path = isometric_file(kind, tmp_path)
    model = read(path)
    t, u = step_excitation()
    times = np.linspace(0.0, STEP[-1], 61)
    sim = simulate(model, t, {"unit": u}, times=times, rtol=1e-9, method=method)
    # the initial fibre length is the compliant-tendon equilibrium, OpenSim's too
    om = osim.Model(path)
    state = om.initSystem()
    muscle = om.getMuscles().get("unit")
    muscle.setActivation(state, float(u[0]))
    om.equilibrateMuscles(state)
    l0 = initial_fiber_lengths(model, model.neutral(), u[:1])
    assert l0[0] == pytest.approx(muscle.getFiberLength(state), rel=EQUILIBRIUM_REL)
    assert sim.fiber_length[0, 0] == l0[0]
    ref = manager_run(path, t, {"unit": u}, times, model.coordinate_names, [0.0], [0.0], u[:1], l0)
    scale = np.max(np.abs(ref.force))
    assert scale > 0.5 * UNIT[0]  # the step activates the muscle
    np.testing.assert_allclose(sim.force, ref.force, rtol=0, atol=FORWARD_FORCE_REL * scale)
    np.testing.assert_allclose(sim.a, ref.a, rtol=0, atol=FORWARD_FORCE_REL)
    assert np.all(np.abs(sim.q) < 1e-12)  # isometric: the pin does not turn


def arm26_file(folder, ellipsoids: bool) -> str:
    """Arm26, without its PathWraps over WrapEllipsoids unless ``ellipsoids``: the same file
    for OpenSim and biomech."""
    text = (DATA / "arm26.osim").read_text()
    if not ellipsoids:
        names = re.findall(r'<WrapEllipsoid name="([^"]+)"', text)
        over = "|".join(map(re.escape, names))
        text = re.sub(
            rf'<PathWrap name="[^"]*">(?:(?!</PathWrap>).)*?<wrap_object>({over})</wrap_object>'
            r".*?</PathWrap>",
            "",
            text,
            flags=re.S,
        )
    path = folder / "arm26.osim"
    path.write_text(text)
    return str(path)


def cmc_run(model):
    """OpenSim's CMC run on Arm26: (controls, states, excitations {muscle: (T,)}, reserve
    torques {coordinate: (T,)} (optimal force 1 N m: the torque is the control), the initial
    q, v, a, fibre lengths)."""
    controls = read_storage(DATA / "arm26_controls.sto")
    states = read_storage(DATA / "arm26_states.sto")
    names, coords = model.muscles.names(), model.coordinate_names
    excitations = {k: controls.column(k) for k in names}
    torques = {c: controls.column(f"{c}_reserve") for c in coords}
    initial = (
        np.array([states.column(c)[0] for c in coords]),
        np.array([states.column(f"{c}_u")[0] for c in coords]),
        np.array([states.column(f"{k}.activation")[0] for k in names]),
        np.array([states.column(f"{k}.fiber_length")[0] for k in names]),
    )
    return controls, states, excitations, torques, initial


def test_arm26_replay_matches_opensim_manager(tmp_path):
    """Arm26 (its cylinders; the ellipsoid wraps left out) driven by CMC's excitations and
    reserve torques: biomech and OpenSim's Manager from the same initial state integrate the
    same equations, so they agree to their integrators' accuracy (accuracy 1e-9 against
    LSODA at rtol 1e-8, the compiled Dormand-Prince, the default here, at rtol 1e-9 and the
    compiled "imex" at rtol 1e-10)."""
    path = arm26_file(tmp_path, ellipsoids=False)
    model = read(path)
    controls, states, excitations, torques, (q0, v0, a0, l0) = cmc_run(model)
    times = states.time[states.time <= ARM26_REPLAY_S]
    ref = manager_run(
        path, controls.time, excitations, times, model.coordinate_names, q0, v0, a0, l0, torques
    )
    assert np.ptp(ref.q[:, 1]) > 0.05  # the elbow flexes
    for method, rtol in (("LSODA", 1e-8), (None, 1e-9), ("imex", 1e-10)):
        sim = simulate(
            model, controls.time, excitations, q0=q0, v0=v0, a0=a0, fiber_lengths=l0,
            t_end=times[-1], torques=torques, times=times, rtol=rtol, method=method,
        )  # fmt: skip
        assert sim.method == (method or "compiled")
        np.testing.assert_allclose(sim.q, ref.q, rtol=0, atol=FORWARD_Q_RAD)
        np.testing.assert_allclose(sim.a, ref.a, rtol=0, atol=FORWARD_ACTIVATION)
        np.testing.assert_allclose(sim.fiber_length, ref.fiber_length, rtol=0, atol=FORWARD_FIBER_M)
        scale = np.max(np.abs(ref.force))
        np.testing.assert_allclose(sim.force, ref.force, rtol=0, atol=FORWARD_FORCE_REL * scale)


def test_bad_controls_are_one_line_errors(tmp_path):
    model = read(isometric_file("thelen2003", tmp_path))
    t, u = step_excitation()
    with pytest.raises(
        InvalidInputError,
        match=r"excitations for 'BIC', which model .* lacks; its muscles are: unit",
    ):
        simulate(model, t, {"unit": u, "BIC": u})
    with pytest.raises(InvalidInputError, match=r"no excitation for muscle 'unit'"):
        simulate(model, t, {})
    with pytest.raises(
        InvalidInputError, match=r"excitation of 'unit' is 1.5 at t = 0.3 s; .* \[0, 1\]"
    ):
        simulate(model, t, {"unit": np.array([0.1, 0.1, 0.2, 1.5])})
    with pytest.raises(
        InvalidInputError, match=r"increase strictly, but t = 0.05 s follows t = 0.051 s"
    ):
        simulate(model, np.array([0.0, 0.051, 0.05, 0.3]), {"unit": u})
    with pytest.raises(InvalidInputError, match=r"t_end must be after .* not after the last 0.3 s"):
        simulate(model, t, {"unit": u}, t_end=0.5)
    with pytest.raises(InvalidInputError, match=r"torques for 'knee', which is not a coordinate"):
        simulate(model, t, {"unit": u}, torques={"knee": u})
    with pytest.raises(InvalidInputError, match=r"method must be one of LSODA"):
        simulate(model, t, {"unit": u}, method="Euler")


def test_unsupported_muscles_are_refused(tmp_path):
    path = isometric_file("millard2012", tmp_path)
    text = (
        Path(path).read_text().replace("Millard2012EquilibriumMuscle", "DeGrooteFregly2016Muscle")
    )
    text = re.sub(
        r"<(ActiveForceLength|ForceVelocity|FiberForceLength|TendonForceLength)Curve.*?</\1Curve>",
        "",
        text,
        flags=re.S,
    )
    (tmp_path / "degroote.osim").write_text(text)
    t, u = step_excitation()
    with pytest.raises(
        InvalidInputError, match=r"'unit' is a degroote2016 muscle; .* thelen2003 and millard2012"
    ):
        simulate(read(tmp_path / "degroote.osim"), t, {"unit": u})
    text = (
        Path(path)
        .read_text()
        .replace(
            '<Millard2012EquilibriumMuscle name="unit">',
            '<Millard2012EquilibriumMuscle name="unit">'
            "<ignore_tendon_compliance>true</ignore_tendon_compliance>",
        )
    )
    (tmp_path / "rigid.osim").write_text(text)
    with pytest.raises(InvalidInputError, match=r"'unit' sets ignore_tendon_compliance"):
        simulate(read(tmp_path / "rigid.osim"), t, {"unit": u})


def computes_ellipsoids() -> bool:
    """Whether biomech computes Arm26's paths over its WrapEllipsoids."""
    model = read(DATA / "arm26.osim")
    try:
        path_lengths(model, model.neutral())
    except PathError:
        return False
    return True


@pytest.mark.slow
@pytest.mark.skipif(not computes_ellipsoids(), reason="biomech does not compute WrapEllipsoid")
def test_arm26_replay_of_cmc_against_cmc_and_opensim_manager(tmp_path):
    """Arm26 with all its wraps replaying CMC's excitations and reserves from CMC's first state.

    CMC is closed-loop: it recomputed the excitations every 10 ms from the tracking error, so
    replaying them open loop drifts from CMC's states, and OpenSim 4.6's own Manager drifts the
    same way (at CMC's first state OpenSim 4.6 and biomech give the same tendon forces, 1-6 %
    from those CMC recorded with the OpenSim that made the tutorial's reference output). The
    tight second source is therefore the Manager run in the test; against CMC the bounds say how
    far the replay is: activations follow the excitations alone (within CMC_ACTIVATION), the
    elbow lags (within CMC_REPLAY_Q_RAD over the window) and the fibre lengths follow the motion.
    The "imex" integrator at its default tolerance follows the same Manager run in less than
    half the evaluations.
    """
    path = arm26_file(tmp_path, ellipsoids=True)
    model = read(path)
    controls, states, excitations, torques, (q0, v0, a0, l0) = cmc_run(model)
    times = states.time[states.time <= CMC_WINDOW_S]
    sim = simulate(
        model, controls.time, excitations, q0=q0, v0=v0, a0=a0, fiber_lengths=l0,
        t_end=times[-1], torques=torques, times=times,
    )  # fmt: skip
    assert sim.method == "compiled"  # at its default rtol
    ref = manager_run(
        path, controls.time, excitations, times, model.coordinate_names, q0, v0, a0, l0, torques
    )
    np.testing.assert_allclose(sim.q, ref.q, rtol=0, atol=FORWARD_REPLAY_Q_RAD)
    np.testing.assert_allclose(sim.a, ref.a, rtol=0, atol=FORWARD_REPLAY_ACTIVATION)
    np.testing.assert_allclose(sim.fiber_length, ref.fiber_length, rtol=0, atol=FORWARD_FIBER_M)
    imex = simulate(
        model, controls.time, excitations, q0=q0, v0=v0, a0=a0, fiber_lengths=l0,
        t_end=times[-1], torques=torques, times=times, method="imex",
    )  # fmt: skip
    assert imex.method == "imex" and imex.evaluations < 0.5 * sim.evaluations
    np.testing.assert_allclose(imex.q, ref.q, rtol=0, atol=IMEX_REPLAY_Q_RAD)
    np.testing.assert_allclose(imex.a, ref.a, rtol=0, atol=IMEX_REPLAY_ACTIVATION)
    np.testing.assert_allclose(
        imex.fiber_length, ref.fiber_length, rtol=0, atol=IMEX_REPLAY_FIBER_M
    )
    names, k = model.muscles.names(), len(times)
    cmc_q = np.column_stack([states.column(c)[:k] for c in model.coordinate_names])
    cmc_a = np.column_stack([states.column(f"{m}.activation")[:k] for m in names])
    cmc_l = np.column_stack([states.column(f"{m}.fiber_length")[:k] for m in names])
    np.testing.assert_allclose(sim.a, cmc_a, rtol=0, atol=CMC_ACTIVATION)
    np.testing.assert_allclose(sim.q, cmc_q, rtol=0, atol=CMC_REPLAY_Q_RAD)
    np.testing.assert_allclose(sim.fiber_length, cmc_l, rtol=0, atol=CMC_REPLAY_FIBER_M)
    assert cmc_q[-1, 1] - sim.q[-1, 1] > 0.1  # the replay lags CMC's elbow (0.27 rad): it drifts


def test_jacobian_is_the_derivative_of_the_chain(tmp_path):
    """The implicit methods' Jacobian (the muscle columns from each muscle's own differences,
    mapped through -M^-1 (dl/dq)^T) against central differences of the whole chain."""
    model = read(arm26_file(tmp_path, ellipsoids=False))
    controls, states, excitations, torques, (q0, v0, a0, l0) = cmc_run(model)
    tt, u = check_controls(model, controls.time, excitations)
    chain = _Chain(model, _Excitations(tt, u), None, np.zeros(0, dtype=int))
    rng = np.random.default_rng(5)
    for _ in range(3):
        q = q0 + rng.uniform(0.1, 0.8, 2)
        y = np.concatenate([q, rng.normal(0, 0.5, 2), rng.uniform(0.05, 0.9, 6), l0])
        t = float(rng.uniform(tt[0], tt[-1]))
        J = chain.jacobian(t, y)
        fd = np.empty_like(J)
        for j in range(y.size):
            h = 1e-6 * max(1.0, abs(y[j])) if j < 4 else 1e-6 * (1.0 if j < 10 else 0.01)
            e = np.zeros(y.size)
            e[j] = h
            fd[:, j] = (chain(t, y + e) - chain(t, y - e)) / (2 * h)
        scale = np.maximum(np.abs(fd).max(axis=1, keepdims=True), 1.0)
        np.testing.assert_allclose(J / scale, fd / scale, rtol=0, atol=FORWARD_JACOBIAN_REL)


def gait_thelen_file(folder) -> str:
    """Gait10dof18musc with its 18 Millard 2012 muscles turned into Thelen 2003 muscles of the
    same parameters (Thelen's fibre velocity is closed form, Millard's a Newton solve per
    evaluation): coupled knee, conditional and moving path points, a planar pelvis."""
    text = (DATA / "gait10dof18musc.osim").read_text()
    text = text.replace("Millard2012EquilibriumMuscle", "Thelen2003Muscle")
    text = re.sub(
        r"<(ActiveForceLength|ForceVelocity|FiberForceLength|TendonForceLength)Curve[ >].*?"
        r"</\1Curve>",
        "",
        text,
        flags=re.S,
    )
    path = folder / "gait_thelen.osim"
    path.write_text(text)
    return str(path)


def test_gait_model_falls_as_in_opensim_manager(tmp_path):
    """18 muscles at constant excitations on the 10-coordinate walker, falling from its default
    pose at rest for 0.05 s: the coupled knee, the moving and conditional path points and the
    pelvis's planar joint in the chain, against OpenSim's Manager from the same state, whose
    equilibrium fibre lengths are biomech's too."""
    path = gait_thelen_file(tmp_path)
    model = read(path)
    names = model.muscles.names()
    u0 = np.random.default_rng(11).uniform(*GAIT_EXCITATIONS, len(names))
    t = np.array([0.0, GAIT_FALL_S])
    excitations = {m: np.full(2, u) for m, u in zip(names, u0, strict=True)}
    q0, v0 = model.neutral(), np.zeros(model.nv)
    l0 = initial_fiber_lengths(model, q0, u0)
    om = osim.Model(path)
    state = om.initSystem()
    for m, u in zip(names, u0, strict=True):
        om.getMuscles().get(m).setActivation(state, float(u))
    om.equilibrateMuscles(state)
    ol = [om.getMuscles().get(m).getFiberLength(state) for m in names]
    np.testing.assert_allclose(l0, ol, rtol=EQUILIBRIUM_REL)
    times = np.linspace(0.0, GAIT_FALL_S, 11)
    sim = simulate(model, t, excitations, times=times, fiber_lengths=l0, rtol=1e-8)
    assert sim.method == "LSODA"  # the coupled knee is not linear: solve_ivp's chain
    ref = manager_run(path, t, excitations, times, model.coordinate_names, q0, v0, u0, l0)
    assert np.ptp(ref.q, axis=0).max() > 0.02  # it falls and the muscles turn the joints
    np.testing.assert_allclose(sim.q, ref.q, rtol=0, atol=FORWARD_Q_RAD)
    np.testing.assert_allclose(sim.a, ref.a, rtol=0, atol=FORWARD_ACTIVATION)
    np.testing.assert_allclose(sim.fiber_length, ref.fiber_length, rtol=0, atol=FORWARD_FIBER_M)
    scale = np.max(np.abs(ref.force))
    np.testing.assert_allclose(sim.force, ref.force, rtol=0, atol=FORWARD_FORCE_REL * scale)


@pytest.mark.parametrize("name", ["arm7", "leg2"])
def test_own_models_chain_is_the_public_routes(name):
    """On biomech's own models (muscle sidecars, no coupling) the state derivative is the
    composition of the public functions: Musculotendon's fibre velocity and tendon force,
    generalized_forces through Pinocchio's inverse dynamics with the segments' forces, and
    biomech.dynamics.forward_dynamics (ABA) of them, and activation_rate."""
    import biomech
    from biomech.dynamics import forward_dynamics
    from biomech.muscles import generalized_forces
    from biomech.muscles.activation import activation_rate

    model = biomech.load(name)
    muscles = list(model.muscles)
    rng = np.random.default_rng(3)
    q = model.neutral() + rng.uniform(-0.2, 0.2, model.nq)
    v = rng.normal(0, 0.5, model.nv)
    u, a = rng.uniform(0.05, 0.9, (2, len(muscles)))
    l_MT = path_lengths(model, q)
    l_M = np.array([m.unit.equilibrium(l, x)[0] for m, l, x in zip(muscles, l_MT, a, strict=True)])
    l_M *= rng.uniform(0.98, 1.02, len(muscles))  # off equilibrium: the fibres move
    excitations = {m.name: np.full(2, x) for m, x in zip(muscles, u, strict=True)}
    tt, U = check_controls(model, [0.0, 1.0], excitations)
    chain = _Chain(model, _Excitations(tt, U), None, np.zeros(0, dtype=int))
    f = chain(0.5, np.concatenate([q, v, a, l_M]))
    n, k = model.nv, len(muscles)
    F = np.array(
        [
            m.unit.tendon_force(l - x * m.unit.cos_pennation(x))
            for m, l, x in zip(muscles, l_MT, l_M, strict=True)
        ]
    )
    qdd = forward_dynamics(model, q, v, generalized_forces(model, q, F, engine="pinocchio"))
    vel = [m.unit.fiber_velocity(l, x, y) for m, l, x, y in zip(muscles, l_MT, a, l_M, strict=True)]
    rate = [activation_rate(m.kind, x, y) for m, x, y in zip(muscles, u, a, strict=True)]
    np.testing.assert_allclose(f[:n], v, rtol=0, atol=0)
    np.testing.assert_allclose(f[n : 2 * n], qdd, rtol=DYNAMICS_REL, atol=DYNAMICS_REL)
    np.testing.assert_allclose(f[2 * n : 2 * n + k], rate, rtol=ACTIVATION_REL)
    np.testing.assert_allclose(f[2 * n + k :], vel, rtol=0, atol=1e-12)
    assert np.max(np.abs(vel)) > 1e-3  # the fibres do move


def test_a_free_flyer_base_is_refused():
    import biomech

    model = biomech.load("leg2", floating=True)
    excitations = {m.name: np.full(2, 0.1) for m in model.muscles}
    with pytest.raises(InvalidInputError, match=r"free-flyer base \(nq 9 != nv 8\).*fixed base"):
        simulate(model, [0.0, 0.01], excitations)


def test_own_model_simulates_in_a_fresh_process(tmp_path):
    """In a process that has read no OpenSim file, the paths of biomech's own models no longer
    import biomech.coupling first (a circular import through biomech.opensim)."""
    import subprocess
    import sys

    code = (
        "import biomech, numpy as np\n"
        "from biomech.muscles import simulate\n"
        "m = biomech.load('leg2')\n"
        "s = simulate(m, [0.0, 0.002], {x.name: np.full(2, 0.1) for x in m.muscles}, rtol=1e-4)\n"
        "print(s.q.shape)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert run.returncode == 0, run.stderr[-400:]
    assert run.stdout.strip() == "(2, 2)"
