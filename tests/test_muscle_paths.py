"""Muscle paths read from .osim files: lengths and moment arms against OpenSim 4.6 run in the
test on the same file, against finite differences of the lengths, and the generalized forces
through Pinocchio and through the covariant engine."""

import re
import warnings

import numpy as np
import opensim as osim
import pytest
from numba import njit

import biomech.opensim as bo
from biomech.muscles import (
    generalized_forces,
    length_jacobian,
    lengthening_speeds,
    moment_arms,
    path_lengths,
    path_packed,
)
from biomech.muscles.path import _current_paths, _inputs, _Kinematics, wrapped
from tests.osim_muscle import osim_cwd  # noqa: F401  (fixture)
from tests.tolerances import (
    MOMENT_ARM_M,
    MUSCLE_FORCES_REL,
    PATH_FD_M,
    PATH_FD_STEP,
    PATH_FD_WRAPPED_M,
    PATH_LENGTH_M,
)

pytestmark = pytest.mark.usefixtures("osim_cwd")

DATA = __import__("pathlib").Path(__file__).parent / "data" / "opensim"
MODELS = ("arm26", "gait10dof18musc", "subject01", "gait_spheres")
#: spheres added to Gait10dof18musc's femur_r: (muscle, radius m, quadrant, offset of the
#: centre from the muscle's longest segment's midpoint, m, in the femur's frame)
SPHERES = (
    ("hamstrings_r", 0.02, "all", (0.012, 0.0, 0.0)),
    ("bifemsh_r", 0.015, "-x", (0.01, 0.0, 0.005)),
    ("vasti_r", 0.012, "x", (-0.008, 0.0, 0.0)),
)
STATES = 8


def with_spheres(folder) -> str:
    """Gait10dof18musc with a WrapSphere per entry of SPHERES on femur_r, each centred near
    its muscle's longest straight segment at the default pose (so that the wrap engages over
    part of the coordinates' ranges), with a PathWrap of that muscle over it."""
    from biomech.coupling import frame_placement
    from biomech.muscles import path_points

    text = (DATA / "gait10dof18musc.osim").read_text()
    model = read(DATA / "gait10dof18musc.osim")
    q = model.neutral()
    X = frame_placement(model, q, "femur_r")
    points = dict(zip((m.name for m in model.muscles), path_points(model, q), strict=True))
    spheres = []
    for muscle, radius, quadrant, offset in SPHERES:
        p = points[muscle]
        k = int(np.argmax(np.linalg.norm(np.diff(p, axis=0), axis=1)))
        centre = X.rotation.T @ (0.5 * (p[k] + p[k + 1]) - X.translation) + offset
        spheres.append(
            f'<WrapSphere name="{muscle}_sphere"><active>true</active>'
            f"<xyz_body_rotation>0.1 -0.2 0.3</xyz_body_rotation>"
            f"<translation>{' '.join(repr(float(c)) for c in centre)}</translation>"
            f"<quadrant>{quadrant}</quadrant><radius>{radius}</radius></WrapSphere>"
        )
        text, n = re.subn(
            rf'(<Millard2012EquilibriumMuscle name="{muscle}">.*?<PathWrapSet>\s*)<objects />',
            rf'\1<objects><PathWrap name="{muscle}_wrap"><wrap_object>{muscle}_sphere'
            r"</wrap_object><method>hybrid</method><range>-1 -1</range></PathWrap></objects>",
            text,
            count=1,
            flags=re.S,
        )
        assert n == 1
    text, n = re.subn(
        r'(<Body name="femur_r">.*?<WrapObjectSet name="wrapobjectset">\s*)<objects />',
        lambda m: m.group(1) + "<objects>" + "".join(spheres) + "</objects>",
        text,
        count=1,
        flags=re.S,
    )
    assert n == 1
    path = folder / "gait_spheres.osim"
    path.write_text(text)
    return str(path)


def model_file(name: str, folder) -> str:
    """The model's file, the same for OpenSim and biomech."""
    if name == "gait_spheres":
        return with_spheres(folder)
    return str(DATA / f"{name}.osim")


def read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        return bo.read(path)


@pytest.fixture(params=MODELS)
def pair(request, tmp_path):
    path = model_file(request.param, tmp_path)
    model = read(path)
    om = osim.Model(path)
    state = om.initSystem()
    return request.param, model, om, state


def set_state(om, state, names, q, v=None):
    cs = om.getCoordinateSet()
    for i, n in enumerate(names):
        cs.get(n).setValue(state, float(q[i]), False)
        cs.get(n).setSpeedValue(state, 0.0 if v is None else float(v[i]))
    om.realizeVelocity(state)


def test_muscles_read(pair):
    name, model, om, _ = pair
    muscles = om.getMuscles()
    assert [m.name for m in model.muscles] == [
        muscles.get(i).getName() for i in range(muscles.getSize())
    ]
    kinds = {"Thelen2003Muscle": "thelen2003", "Millard2012EquilibriumMuscle": "millard2012"}
    for m in model.muscles:
        o = muscles.get(m.name)
        assert m.kind == kinds[o.getConcreteClassName()]
        assert m.f_max == o.getMaxIsometricForce()
        assert m.l_opt == o.getOptimalFiberLength()
        assert m.l_slack == o.getTendonSlackLength()
        assert m.pennation == o.getPennationAngleAtOptimalFiberLength()
        assert m.unit.v_max == o.getMaxContractionVelocity()


def test_lengths_and_moment_arms_match_opensim(pair):
    name, model, om, state = pair
    rng = np.random.default_rng(13)
    cs = om.getCoordinateSet()
    muscles = om.getMuscles()
    worst_l = worst_r = 0.0
    for _ in range(STATES):
        q = model.random_q(rng)
        set_state(om, state, model.coordinate_names, q)
        lengths, arms = path_lengths(model, q), moment_arms(model, q)
        for k, m in enumerate(model.muscles):
            path = muscles.get(m.name).getGeometryPath()
            worst_l = max(worst_l, abs(path.getLength(state) - lengths[k]))
            for i, c in enumerate(model.coordinate_names):
                worst_r = max(worst_r, abs(path.computeMomentArm(state, cs.get(c)) - arms[k, i]))
    if name == "gait_spheres":  # the spheres are in use in some of the states
        assert any(wrapped(model, model.random_q(rng)).any() for _ in range(10))
    if name == "arm26":  # and the ellipsoids (more poses in the test below)
        assert any(on_ellipsoid(model, model.random_q(rng)).any() for _ in range(10))
    assert worst_l <= PATH_LENGTH_M, f"{name}: path length off by {worst_l:.3e} m"
    assert worst_r <= MOMENT_ARM_M, f"{name}: moment arm off by {worst_r:.3e} m"


def test_lengthening_speed_matches_opensim(pair):
    """dl/dt = (dl/dq) v against OpenSim's getLengtheningSpeed; where OpenSim reads a tangent
    point away from where the path has it (TRIlong over three wraps), its speed sums the
    relative velocities of the latest points along the directions of the read ones, segment
    by segment including those on one body, which is not -r . v of its own moment arms: there
    biomech's speed is -r . v (the tension's power) with OpenSim's moment arms."""
    name, model, om, state = pair
    rng = np.random.default_rng(14)
    muscles, cs = om.getMuscles(), om.getCoordinateSet()
    for _ in range(4):
        q, v = model.random_q(rng), rng.uniform(-2, 2, model.nv)
        set_state(om, state, model.coordinate_names, q, v)
        ours = lengthening_speeds(model, q, v)
        for k, m in enumerate(model.muscles):
            path = muscles.get(m.name).getGeometryPath()
            if read_away(model, k, q):
                arms = [path.computeMomentArm(state, cs.get(c)) for c in model.coordinate_names]
                theirs = -np.dot(arms, v)
            else:
                theirs = path.getLengtheningSpeed(state)
            assert abs(ours[k] - theirs) <= MOMENT_ARM_M * np.max(np.abs(v)), m.name


def test_moment_arms_are_minus_the_length_derivative(pair):
    """Central differences of l(q): the second source of the analytic derivative. Over a wrap
    surface OpenSim's tangent points are tangent only approximately (its cylinder: within
    0.1 degree after sliding, or not slid at all on a path with one wrap; its ellipsoid: within
    its iteration's residual, on a plane curve that is not a geodesic), so its length is not
    exactly the shortest and the moment arm (the tension's pull at the tangent points, which
    OpenSim's computeMomentArm gives and the test above matches) differs from -dl/dq: by up to
    PATH_FD_WRAPPED_M over cylinders and spheres, by up to 1.3e-2 m over Arm26's ellipsoids.
    There the second source is the derivative of the path length with its tangent points held
    in their bodies (the pull's definition), wherever OpenSim reads the tangent points where
    the path has them (see test_tangent_points_are_read_where_opensim_first_reads_them)."""
    name, model, _, _ = pair
    rng = np.random.default_rng(15)
    for _ in range(6):
        q = model.random_q(rng)
        fd = np.empty((len(model.muscles), model.nv))
        for i in range(model.nv):
            dq = np.zeros(model.nv)
            dq[i] = PATH_FD_STEP
            fd[:, i] = (path_lengths(model, q + dq) - path_lengths(model, q - dq)) / (
                2 * PATH_FD_STEP
            )
        J = length_jacobian(model, q)
        err = np.max(np.abs(J - fd), axis=1)
        on, ellipsoid = wrapped(model, q), on_ellipsoid(model, q)
        assert np.max(err[~on]) <= PATH_FD_M, f"{name}: dl/dq off by {np.max(err[~on]):.3e}"
        if (on & ~ellipsoid).any():
            assert np.max(err[on & ~ellipsoid]) <= PATH_FD_WRAPPED_M
        for k in np.flatnonzero(on):
            held = held_derivative(model, k, q)
            if held is not None:
                assert np.max(np.abs(J[k] - held)) <= PATH_FD_M, model.muscles[k].name


def on_ellipsoid(model, q):
    """(m,) bool: which muscles wrap over an ellipsoid at q."""
    return np.array(
        [
            any(w >= 0 and m.path.wraps[w].wrap.kind == "ellipsoid" for w in c.wrap)
            for m, c in zip(model.muscles, _current_paths(model, q), strict=True)
        ]
    )


def read_away(model, k, q):
    """Whether OpenSim reads a tangent point of muscle k at q away from where the path has it
    (see test_tangent_points_are_read_where_opensim_first_reads_them)."""
    c = _current_paths(model, q)[k]
    return not np.array_equal(c.p, c.latest)


def held_derivative(model, k, q):
    """Central differences of muscle k's length at q with its nodes (points and tangent points)
    held where they are in their bodies, or None where OpenSim reads a tangent point away from
    where the path has it (the pull is then not the derivative of any such length)."""
    if read_away(model, k, q):
        return None
    muscle = model.muscles[k]
    c = _current_paths(model, q)[k]

    def length(x):
        kin = _Kinematics(model, x, False)
        total, prev = 0.0, None
        for j in range(len(c.p)):
            local = c.local[j]
            if c.source[j] >= 0:
                local = muscle.path.points[c.source[j]].local(x, model.nv)[0]
            R, o, _ = kin.body(c.body[j])
            p = o + R @ local
            if prev is not None:
                same = c.wrap[j - 1] >= 0 and c.wrap[j - 1] == c.wrap[j]
                total += c.wrap_length[j] if same else np.linalg.norm(p - prev)
            prev = p
        return total

    out = np.empty(model.nv)
    for i in range(model.nv):
        dq = np.zeros(model.nv)
        dq[i] = PATH_FD_STEP
        out[i] = (length(q + dq) - length(q - dq)) / (2 * PATH_FD_STEP)
    return out


def arm26_states(model, rng, want):
    """Seeded random Arm26 poses until ``want`` of them wrap TRIlong and ``want`` wrap BIClong
    over their ellipsoids (both muscles are counted on every pose)."""
    names = [m.name for m in model.muscles]
    tri, bic = names.index("TRIlong"), names.index("BIClong")
    counts = np.zeros(2, int)
    while counts.min() < want:
        q = model.random_q(rng)
        e = on_ellipsoid(model, q)
        if e[tri] or e[bic]:
            counts += e[tri], e[bic]
            yield q


def test_arm26_over_its_ellipsoids_matches_opensim():
    """Every Arm26 muscle at poses where TRIlong (over TRIlonghh, after the TRIlongglen
    cylinder) and BIClong (over BIClonghh) wrap on their ellipsoids."""
    model = read(DATA / "arm26.osim")
    om = osim.Model(str(DATA / "arm26.osim"))
    state = om.initSystem()
    cs, muscles = om.getCoordinateSet(), om.getMuscles()
    worst_l = worst_r = 0.0
    for q in arm26_states(model, np.random.default_rng(21), 12):
        set_state(om, state, model.coordinate_names, q)
        lengths, arms = path_lengths(model, q), moment_arms(model, q)
        for k, m in enumerate(model.muscles):
            path = muscles.get(m.name).getGeometryPath()
            worst_l = max(worst_l, abs(path.getLength(state) - lengths[k]))
            for i, c in enumerate(model.coordinate_names):
                worst_r = max(worst_r, abs(path.computeMomentArm(state, cs.get(c)) - arms[k, i]))
    assert worst_l <= PATH_LENGTH_M, f"path length off by {worst_l:.3e} m"
    assert worst_r <= MOMENT_ARM_M, f"moment arm off by {worst_r:.3e} m"


def test_the_order_of_evaluation_changes_no_answer():
    """OpenSim's ellipsoid starts from the previous wrap's result (PathWrap::getPreviousWrap)
    but overwrites all of it before use: OpenSim's lengths at a pose are the same whatever pose
    it evaluated before, and biomech's, pure functions of q, are identical in any order."""
    model = read(DATA / "arm26.osim")
    om = osim.Model(str(DATA / "arm26.osim"))
    state = om.initSystem()
    muscles = om.getMuscles()
    rng = np.random.default_rng(22)
    poses = list(arm26_states(model, rng, 4))

    def opensim(q):
        set_state(om, state, model.coordinate_names, q)
        return np.array([muscles.get(m.name).getLength(state) for m in model.muscles])

    first = [opensim(q) for q in poses]
    ours = [path_lengths(model, q) for q in poses]
    for i in rng.permutation(len(poses)):
        assert np.max(np.abs(opensim(poses[i]) - first[i])) <= PATH_LENGTH_M
        np.testing.assert_array_equal(path_lengths(model, poses[i]), ours[i])
        np.testing.assert_array_equal(path_lengths(model, poses[-1 - i]), ours[-1 - i])


def test_tangent_points_are_read_where_opensim_first_reads_them():
    """OpenSim caches each point's world position the first time an evaluation reads it
    (Point::getLocationInGround), so over TRIlong's three wraps a tangent point moved by a later
    pass keeps the position of the pass that first placed it, for the straight segments'
    lengths and the pull's directions (while the next wrap and the pull's point use the latest).
    The path at its latest positions misses OpenSim's length by millimetres there."""
    model = read(DATA / "arm26.osim")
    om = osim.Model(str(DATA / "arm26.osim"))
    state = om.initSystem()
    tri = [m.name for m in model.muscles].index("TRIlong")
    rng = np.random.default_rng(23)
    shifted = 0
    for q in arm26_states(model, rng, 6):
        set_state(om, state, model.coordinate_names, q)
        theirs = om.getMuscles().get("TRIlong").getLength(state)
        c = _current_paths(model, q)[tri]
        assert abs(path_lengths(model, q)[tri] - theirs) <= PATH_LENGTH_M
        at_latest = sum(
            c.wrap_length[j]
            if c.wrap[j] >= 0 and c.wrap[j] == c.wrap[j - 1]
            else np.linalg.norm(c.latest[j] - c.latest[j - 1])
            for j in range(1, len(c.p))
        )
        shifted += abs(at_latest - theirs) > 1e-3
    assert shifted >= 2


@pytest.mark.parametrize("name", MODELS)
def test_generalized_forces_through_pinocchio_and_the_covariant_engine(name, tmp_path):
    """Q = -(dl/dq)^T F three ways: the moment arms, Pinocchio's inverse dynamics with the
    paths' forces on the bodies, the covariant engine's eq. 12 (their own kinematics)."""
    model = read(model_file(name, tmp_path))
    rng = np.random.default_rng(16)
    for _ in range(3):
        q = model.random_q(rng)
        F = rng.uniform(0, 1000, len(model.muscles))
        Q = generalized_forces(model, q, F)
        scale = np.max(np.abs(Q))
        for engine in ("pinocchio", "covariant"):
            other = generalized_forces(model, q, F, engine=engine)
            assert np.max(np.abs(other - Q)) <= MUSCLE_FORCES_REL * scale, engine


@njit
def evaluate_in_numba(paths, R, o, J, q, local, dlocal):
    """A compiled caller of the path kernel, as the compiled forward simulation."""
    return path_packed.lengths_and_jacobians(paths, R, o, J, q, local, dlocal)


@pytest.mark.parametrize("name", ("arm26", "gait10dof18musc"))
def test_the_path_kernel_runs_inside_numba_as_from_python(name, tmp_path):
    """Called from compiled code with the packing and the inputs biomech.muscles.path builds,
    the kernel gives the lengths and dl/dq that path_lengths and length_jacobian return (those
    compared with OpenSim above), to the bit."""
    model = read(model_file(name, tmp_path))
    rng = np.random.default_rng(24)
    for _ in range(2):
        q = model.random_q(rng)
        pk, args = _inputs(model, q, True)
        lengths, dl, failed, _ = evaluate_in_numba(pk.paths, *args)
        assert failed == -1
        np.testing.assert_array_equal(lengths, path_lengths(model, q))
        np.testing.assert_array_equal(dl, length_jacobian(model, q))


@njit
def evaluate_in_one_work(paths, work, poses, lengths, dls):
    """The compiled forward simulation's way: one ``path_work`` for every evaluation, each
    pose's (R, o, J, q, local, dlocal) in turn, its lengths and dl/dq into row i."""
    for i in range(len(poses)):
        R, o, J, q, local, dlocal = poses[i]
        l, dl, failed, _ = path_packed.lengths_and_jacobians_into(
            work, paths, R, o, J, q, local, dlocal
        )
        lengths[i] = l
        dls[i] = dl


def test_one_work_for_all_evaluations_carries_nothing_over():
    """Arm26's paths (wraps on and off between poses) evaluated one after the other in the same
    working arrays give, pose by pose, what path_lengths and length_jacobian give (compared
    with OpenSim above) to the bit; working arrays made for another model are refused."""
    model = read(DATA / "arm26.osim")
    rng = np.random.default_rng(25)
    qs = [model.random_q(rng) for _ in range(6)]
    inputs = [_inputs(model, q, True) for q in qs]
    pk, (R, o, J, x, local, dlocal) = inputs[0]
    m, n = len(pk.paths.muscle_points) - 1, J.shape[2]
    work = path_packed.path_work(pk.paths, R.shape[0], n)
    lengths, dls = np.empty((len(qs), m)), np.empty((len(qs), m, n))
    evaluate_in_one_work(pk.paths, work, tuple(args for _, args in inputs), lengths, dls)
    for q, l, dl in zip(qs, lengths, dls, strict=True):
        np.testing.assert_array_equal(l, path_lengths(model, q))
        np.testing.assert_array_equal(dl, length_jacobian(model, q))
    other = path_packed.path_work(pk.paths, R.shape[0], n + 1)
    with pytest.raises(ValueError, match="made for other paths, bodies or coordinates"):
        path_packed.lengths_and_jacobians_into(other, pk.paths, R, o, J, x, local, dlocal)
