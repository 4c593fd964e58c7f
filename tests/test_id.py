"""Inverse dynamics of a trial (biomech.id) against OpenSim 4.6: its filter (Storage::pad and
lowpassIIR), its differentiating spline (GCVSplineSet), its InverseDynamicsSolver on the same
states and ground reactions, its InverseDynamicsTool end to end, and the shipped outputs."""

from pathlib import Path

import numpy as np
import pytest

import biomech.id as bid
import biomech.io as bio
from biomech.errors import BiomechError
from tests.tolerances import (
    FILTER_REL,
    ID_SOLVER_REL,
    PRINTED_8_DECIMALS,
    SHIPPED_WALK_ID,
    SPLINE_ID_REL,
    SPLINE_REL,
    assert_close,
)

DATA = Path(__file__).parent / "data" / "recordings"
MODELS = Path(__file__).parent / "data" / "opensim"
osim = pytest.importorskip("opensim")
osim.Logger.setLevelString("error")


@pytest.fixture(autouse=True)
def in_tmp(tmp_path, monkeypatch):
    """OpenSim writes opensim.log into the working folder: keep it in tmp_path."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def reader():
    """biomech.opensim (the .osim reader), or skip."""
    return pytest.importorskip("biomech.opensim")


def osim_columns(storage, labels):
    """(time (T,), values (T, k)) of a Storage's columns, all rows."""
    t = osim.ArrayDouble()
    storage.getTimeColumn(t)
    time = np.array([t.get(i) for i in range(t.getSize())])
    cols = []
    for label in labels:
        c = osim.ArrayDouble()
        storage.getDataColumn(label, c, float(time[0]))  # its default start time is 0
        cols.append([c.get(i) for i in range(c.getSize())])
    return time, np.array(cols).T


def osim_filtered(name, cutoff=6.0):
    """OpenSim's InverseDynamicsTool steps on a motion file: pad by N // 2, lowpassIIR."""
    st = osim.Storage(str(DATA / name))
    st.pad(st.getSize() // 2)
    st.lowpassIIR(cutoff)
    return st


@pytest.mark.parametrize("name", ["arm26_InverseKinematics.mot", "subject01_walk_IK.mot"])
def test_filter_matches_opensim(name):
    table = bio.read_storage(DATA / name)
    grid, filtered = bid.lowpass(table.time, table.data, 6.0)
    t, ref = osim_columns(osim_filtered(name), table.labels)
    assert_close(grid, t, FILTER_REL, "padded, resampled time grid")
    assert_close(filtered, ref, FILTER_REL, "filtered coordinates")


def test_butterworth_is_scipys_and_halves_at_the_cutoff():
    """The coefficients are scipy.signal.butter's (bilinear transform with pre-warping); run
    forward and backward, a sine at the cut-off keeps half its amplitude and one at 1 Hz all."""
    from scipy.signal import butter

    dt, fc = 1 / 600, 6.0
    a, b = bid.butterworth_coefficients(dt, fc)
    num, den = butter(3, fc, fs=1 / dt)
    assert_close(a, num, FILTER_REL, "numerator")
    assert_close(b, den, FILTER_REL, "denominator")
    t = np.arange(0, 20, dt)
    mid = slice(len(t) // 4, 3 * len(t) // 4)
    for f, gain in ((fc, 0.5), (1.0, 1.0)):
        y = bid.butterworth(np.sin(2 * np.pi * f * t), dt, fc)
        exact = 1 / (1 + (np.tan(np.pi * f * dt) / np.tan(np.pi * fc * dt)) ** 6)
        assert abs(np.max(np.abs(y[mid])) - exact) < 1e-3
        assert abs(exact - gain) < 1e-3


def test_ground_reaction_spline_matches_opensims_cubic_gcvspline():
    """ExternalLoad.at (a compiled natural cubic spline) = OpenSim's GCVSplineSet(3, ...) (what
    its ExternalForce interpolates with) on the walk's 600 Hz ground reactions, and SciPy's
    natural interpolating cubic, between the samples and up to one sample step outside."""
    from scipy.interpolate import make_interp_spline

    st = osim.Storage(str(DATA / "subject01_walk_grf.mot"))
    table = bio.read_storage(DATA / "subject01_walk_grf.mot")
    columns = table.labels[:9]
    data = np.column_stack([table.column(c) for c in columns])
    load = bid.ExternalLoad("grf", "calcn_r", table.time, data[:, :3], data[:, 3:6], data[:, 6:9])
    step = table.time[1] - table.time[0]
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(table.time[0] - step, table.time[-1] + step, 200))
    ours = np.hstack(load.at(t))
    scipy_ = make_interp_spline(table.time, data, k=3, bc_type="natural", axis=0)(t)
    assert_close(ours, scipy_, SPLINE_REL, "natural cubic vs SciPy")
    splines = osim.GCVSplineSet(3, st)
    inside = t[(t >= table.time[0]) & (t <= table.time[-1])][::4]
    ref = np.array(
        [[splines.get(c).calcValue(osim.Vector(1, float(v))) for c in columns] for v in inside]
    )
    assert_close(np.hstack(load.at(inside)), ref, SPLINE_REL, "natural cubic vs GCVSpline(3)")


def test_spline_matches_gcvspline():
    st = osim_filtered("subject01_walk_IK.mot")
    table = bio.read_storage(DATA / "subject01_walk_IK.mot")
    grid, values = osim_columns(st, table.labels)
    splines = osim.GCVSplineSet(5, st)
    ours = bid.natural_quintic(grid, values)
    x = grid[40:-40:7]
    for d in (0, 1, 2):
        ref = np.array(
            [
                [
                    splines.get(n).calcValue(osim.Vector(1, float(v)))
                    if d == 0
                    else splines.get(n).calcDerivative(
                        osim.StdVectorInt([0] * d), osim.Vector(1, float(v))
                    )
                    for n in table.labels
                ]
                for v in x
            ]
        )
        assert_close(ours(x, d), ref, SPLINE_REL, f"derivative {d}")


def opensim_walk(grf: bool = True):
    """OpenSim's subject01 model with the walk's ground reactions, muscles off; its State and
    the mobility index of each coordinate."""
    model = osim.Model(str(MODELS / "subject01.osim"))
    forces = model.getForceSet()
    for i in range(forces.getSize()):
        forces.get(i).set_appliesForce(False)
    keep = [osim.Storage(str(DATA / "subject01_walk_grf.mot"))]
    if grf:
        for prefix, body in (("", "calcn_r"), ("1_", "calcn_l")):
            ef = osim.ExternalForce(
                keep[0],
                prefix + "ground_force_v",
                prefix + "ground_force_p",
                prefix + "ground_torque_",
                body,
                "ground",
                "ground",
            )
            ef.setName(body + "_reaction")
            model.addForce(ef)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    perm = []
    for c in coords:
        state.setU(osim.Vector(state.getNU(), 0.0))
        c.setSpeedValue(state, 1.0)
        u = np.array([state.getU().get(i) for i in range(state.getNU())])
        perm.append(int(np.flatnonzero(u)[0]))
    return model, state, coords, perm, keep


def test_id_matches_opensim_solver_on_its_own_states():
    """OpenSim's q, q_dot, q_ddot (its filter and GCVSpline) and ground reactions: biomech's
    inverse dynamics equals OpenSim's InverseDynamicsSolver to ID_SOLVER_REL."""
    model = reader().read(MODELS / "subject01.osim")
    om, state, coords, perm, _keep = opensim_walk()
    names = [c.getName() for c in coords]
    assert model.coordinate_names == names
    st = osim_filtered("subject01_walk_IK.mot")
    om.getSimbodyEngine().convertDegreesToRadians(st)
    splines = osim.GCVSplineSet(5, st)
    grid, _ = osim_columns(st, names)
    times = grid[(grid >= -1e-6) & (grid <= 2.5)][::3]

    def ev(name, d, x):
        f, v = splines.get(name), osim.Vector(1, float(x))
        return f.calcValue(v) if d == 0 else f.calcDerivative(osim.StdVectorInt([0] * d), v)

    q, qd, qdd = (np.array([[ev(n, d, x) for n in names] for x in times]) for d in (0, 1, 2))
    solver = osim.InverseDynamicsSolver(om)
    ref = []
    for k, x in enumerate(times):
        state.setTime(float(x))
        for j, c in enumerate(coords):
            c.setValue(state, float(q[k, j]), False)
        u, a = osim.Vector(len(names), 0.0), osim.Vector(len(names), 0.0)
        for j in range(len(names)):
            u.set(perm[j], float(qd[k, j]))
            a.set(perm[j], float(qdd[k, j]))
        state.setU(u)
        om.realizeVelocity(state)
        r = solver.solve(state, a)
        ref.append([r.get(perm[j]) for j in range(len(names))])
    loads = bid.loads_from_external(bio.read_external_loads(DATA / "subject01_walk_grf.xml"))
    tau = bid.inverse_dynamics(model, bid.Kinematics(times, names, q, qd, qdd), loads)
    assert_close(tau, np.array(ref), ID_SOLVER_REL, "walk ID with ground reactions")
    # and biomech's own filter and spline give the same states
    kin = bid.trial_kinematics(model, bio.read_storage(DATA / "subject01_walk_IK.mot"))
    idx = np.searchsorted(kin.time, times)
    assert_close(kin.time[idx], times, FILTER_REL, "ID times")
    for ours, theirs, what in ((kin.q, q, "q"), (kin.qd, qd, "qd"), (kin.qdd, qdd, "qdd")):
        assert_close(ours[idx], theirs, SPLINE_REL, what)


@pytest.mark.parametrize(
    "reference, cutoff",
    [("arm26_ID_filtered6Hz.sto", 6.0), ("arm26_ID_unfiltered.sto", None)],
)
def test_arm26_reproduces_opensim_output(reference, cutoff):
    model = reader().read(MODELS / "arm26.osim")
    result = bid.run(model, bio.read_storage(DATA / "arm26_InverseKinematics.mot"), [], cutoff)
    ref = bio.read_storage(DATA / reference)
    assert result.labels == ref.labels
    assert np.max(np.abs(result.time - ref.time)) <= PRINTED_8_DECIMALS
    assert np.max(np.abs(result.data - ref.data)) <= PRINTED_8_DECIMALS


def test_walk_reproduces_opensim_tool_and_output(in_tmp):
    """End to end on the walk: equal to OpenSim 4.6's InverseDynamicsTool run here on the same
    files (ID_SOLVER_REL), and to the shipped output within SHIPPED_WALK_ID (the shipped file
    differs from OpenSim 4.6 itself by 1.0e-4 N m)."""
    model = reader().read(MODELS / "subject01.osim")
    loads = bid.loads_from_external(bio.read_external_loads(DATA / "subject01_walk_grf.xml"))
    result = bid.run(model, bio.read_storage(DATA / "subject01_walk_IK.mot"), loads, 6.0)
    tool = osim.InverseDynamicsTool()
    tool.setModelFileName(str(MODELS / "subject01.osim"))
    tool.setCoordinatesFileName(str(DATA / "subject01_walk_IK.mot"))
    tool.setExternalLoadsFileName(str(DATA / "subject01_walk_grf.xml"))
    tool.setLowpassCutoffFrequency(6.0)
    tool.setStartTime(0.0)
    tool.setEndTime(2.5)
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    tool.setExcludedForces(excluded)
    tool.setResultsDir(str(in_tmp))
    tool.setOutputGenForceFileName("walk_ID.sto")
    assert tool.run()
    theirs = bio.read_storage(in_tmp / "walk_ID.sto")
    assert sorted(result.labels) == sorted(theirs.labels)  # 4.6 writes them in tree order
    assert np.max(np.abs(result.time - theirs.time)) <= PRINTED_8_DECIMALS
    theirs_data = theirs.columns(result.labels)
    # the tool prints 8 decimals: compare to that precision
    err = np.max(np.abs(result.data - theirs_data))
    assert err <= max(ID_SOLVER_REL * np.max(np.abs(theirs_data)), PRINTED_8_DECIMALS)
    shipped = bio.read_storage(DATA / "subject01_walk_ID.sto")
    assert np.max(np.abs(result.data - shipped.data)) <= SHIPPED_WALK_ID


def test_written_result_is_read_by_opensim(tmp_path):
    model = reader().read(MODELS / "arm26.osim")
    result = bid.run(model, bio.read_storage(DATA / "arm26_InverseKinematics.mot"))
    path = bio.write_storage(tmp_path / "id.sto", result)
    table = osim.TimeSeriesTable(str(path))
    assert list(table.getColumnLabels()) == result.labels
    assert_close(np.array(table.getMatrix().to_numpy()), result.data, 1e-15, "written ID")


def test_bad_trials():
    model = reader().read(MODELS / "subject01.osim")
    motion = bio.read_storage(DATA / "subject01_walk_IK.mot")
    short = bio.Table(motion.time[:8], motion.labels, motion.data[:8], in_degrees=True)
    with pytest.raises(bio.TrialError, match=r"8 samples; the quintic spline needs at least 12"):
        bid.run(model, short)
    loads = bid.loads_from_external(bio.read_external_loads(DATA / "subject01_walk_grf.xml"))
    loads[0].body = "calcn_x"
    with pytest.raises(bio.TrialError, match=r"'right' is applied to body 'calcn_x', which model"):
        bid.run(model, motion, loads)
    late = bid.ExternalLoad(
        "late", "calcn_r", [1.0, 1.1, 1.2, 1.3], np.ones((4, 3)), np.zeros((4, 3)), np.zeros((4, 3))
    )
    with pytest.raises(bio.TrialError, match=r"'late' is sampled over \[1, 1.3\] s but the trial"):
        bid.run(model, motion, [late])
    gap = motion.data.copy()
    gap[10, 4] = np.nan
    with pytest.raises(bio.TrialError, match=r"gaps \(NaN\) in knee_angle_r"):
        bid.run(model, bio.Table(motion.time, motion.labels, gap, in_degrees=True))
    partial = bio.Table(motion.time, motion.labels[:-1], motion.data[:, :-1], in_degrees=True)
    with pytest.raises(bio.ColumnError, match=r"no column for the coordinates lumbar_extension"):
        bid.run(model, partial)
    with pytest.raises(BiomechError, match=r"cut-off frequency must be in \(0, 30\) Hz"):
        bid.run(model, motion, cutoff=31.0)
    with pytest.raises(BiomechError, match=r"time range \(0, 3\) s must lie inside"):
        bid.run(model, motion, time_range=(0.0, 3.0))


@pytest.mark.parametrize("frame", ["ground", "calcn_r"])
def test_external_load_by_virtual_work(frame):
    """The load's share of the generalized forces is -(J_p^T F + J_w^T T) (virtual work of a
    force F at the body point p and a torque T), with the frame Jacobian of the body."""
    import biomech.dynamics as dyn

    model = reader().read(MODELS / "subject01.osim")
    rng = np.random.default_rng(4)
    q = model.random_q(rng)
    v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
    F, p, T = rng.normal(size=3) * 300, rng.normal(size=3) * 0.3, rng.normal(size=3) * 5
    load = bid.ExternalLoad("x", "calcn_r", [0.0], F, p, T, frame, frame)
    kin = bid.Kinematics(np.zeros(1), model.coordinate_names, q[None], v[None], a[None])
    with_load = bid.inverse_dynamics(model, kin, [load])[0]
    without = dyn.inverse_dynamics(model, q, v, a)
    J = dyn.frame_jacobian(model, q, "calcn_r", "local_world_aligned")
    X = dyn.frame_placement(model, q, "calcn_r")
    R, o = X.rotation, X.translation
    F_g, T_g = (R @ F, R @ T) if frame != "ground" else (F, T)
    p_g = R @ p + o if frame != "ground" else p
    r = p_g - o
    skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    J_p = J[:3] - skew @ J[3:]
    assert_close(with_load - without, -(J_p.T @ F_g + J[3:].T @ T_g), ID_SOLVER_REL, frame)


def test_biomech_model_trial_against_exact_derivatives(tmp_path):
    """A biomech model (arm7) on a motion written in degrees as a .mot: the pipeline without
    filter gives the generalized forces of the exact q, q_dot, q_ddot, to the spline's
    differentiation error (the first and last 10 samples, where the natural end conditions
    bend the spline, left out)."""
    import biomech
    import biomech.dynamics as dyn

    model = biomech.load("arm7")
    names, rotational = bid.coordinates(model)
    assert rotational.all()
    t = np.arange(0, 2.0, 1 / 200)
    k = np.arange(model.nv)
    w = 2 * np.pi * 1.0
    q = 0.3 * np.sin(w * t[:, None] + k) + 0.2
    qd = 0.3 * w * np.cos(w * t[:, None] + k)
    qdd = -0.3 * w * w * np.sin(w * t[:, None] + k)
    path = bio.write_storage(tmp_path / "arm.mot", bio.Table(t, names, np.degrees(q), "m", True))
    result = bid.run(model, bio.read_storage(path), cutoff=None)
    assert result.labels == [n + "_moment" for n in names]
    exact = np.array([dyn.inverse_dynamics(model, *x) for x in zip(q, qd, qdd)])
    inner = slice(10, -10)
    assert_close(result.data[inner], exact[inner], SPLINE_ID_REL, "arm7 ID from the spline")
