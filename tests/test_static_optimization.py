"""Static optimisation (biomech.muscles.static_optimization) against OpenSim 4.6's
StaticOptimization analysis run here by its AnalyzeTool on the same files: the Gait10dof18musc
walk with its ground reactions and reserves (a short window), Arm26's elbow flexion (and its
shipped output, from an older OpenSim); the moment balance through a second engine; bad input."""

import os
import re
from pathlib import Path

import numpy as np
import pytest

import biomech.id as bid
import biomech.io as bio
from biomech.errors import BiomechError, InfeasibleError, InvalidInputError
from biomech.io.errors import ColumnError
from biomech.muscles import path
from biomech.muscles import static_optimization as so
from tests.tolerances import (
    SO_ACTIVATION_ABS,
    SO_ACTIVATION_P3_ABS,
    SO_BALANCE_REL,
    SO_F0_REL,
    SO_OBJECTIVE_ABS,
    SO_OBJECTIVE_REL,
    SO_OPENSIM_BALANCE,
    SO_SHIPPED_ARM26,
)

osim = pytest.importorskip("opensim")
osim.Logger.setLevelString("off")
bo = pytest.importorskip("biomech.opensim")

DATA = Path(__file__).parent / "data" / "recordings"
MODELS = Path(__file__).parent / "data" / "opensim"
#: the window of the walk solved by both (s): 13 frames, right stance and left swing
WINDOW = (0.6, 0.8)
#: reserve actuators of the walk: the pelvis residuals strong, the joints weak (N or N m)
RESERVE_FORCE = {"pelvis_tilt": 1000.0, "pelvis_tx": 1000.0, "pelvis_ty": 1000.0}
JOINT_RESERVE = 1.0
#: F_0 is read back as OpenSim's printed force / activation (8 decimals) where the activation
#: is at least this
PRINTED_ACTIVATION = 0.005


@pytest.fixture(autouse=True)
def in_tmp(tmp_path, monkeypatch):
    """OpenSim writes opensim.log into the working folder: keep it in tmp_path."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def write_reserves(folder: Path, coordinates) -> Path:
    """An OpenSim ForceSet file of CoordinateActuators, written by OpenSim."""
    fs = osim.ForceSet()
    for c in coordinates:
        a = osim.CoordinateActuator(c)
        a.setName(f"reserve_{c}")
        a.setOptimalForce(RESERVE_FORCE.get(c, JOINT_RESERVE))
        a.setMinControl(-np.inf)
        a.setMaxControl(np.inf)
        fs.cloneAndAppend(a)
    out = folder / "reserves.xml"
    fs.printToXML(str(out))
    return out


def opensim_so(folder, model, motion, t0, t1, exponent=2.0, grf=None, reserves=None):
    """(activations, forces) Tables of OpenSim's AnalyzeTool + StaticOptimization."""
    tool = osim.AnalyzeTool()
    tool.setName("so")
    tool.setModelFilename(str(model))
    tool.setCoordinatesFileName(str(motion))
    tool.setLowpassCutoffFrequency(6.0)
    if grf is not None:
        tool.setExternalLoadsFileName(str(grf))
    if reserves is not None:
        files = osim.ArrayStr()
        files.append(str(reserves))
        tool.setForceSetFiles(files)
        tool.setReplaceForceSet(False)
    tool.setInitialTime(t0)
    tool.setFinalTime(t1)
    tool.setResultsDir(str(folder / "opensim"))
    analysis = osim.StaticOptimization()
    analysis.setStartTime(t0)
    analysis.setEndTime(t1)
    analysis.setActivationExponent(exponent)
    tool.getAnalysisSet().cloneAndAppend(analysis)
    setup = folder / "setup.xml"
    tool.printToXML(str(setup))
    assert osim.AnalyzeTool(str(setup)).run()
    out = folder / "opensim"
    return (
        bio.read_storage(out / "so_StaticOptimization_activation.sto"),
        bio.read_storage(out / "so_StaticOptimization_force.sto"),
    )


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """The walk model, its motion and loads, the reserves file, and OpenSim's SO of WINDOW."""
    folder = tmp_path_factory.mktemp("so_walk")
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        model = bo.read(MODELS / "subject01.osim")
        coords, _ = bid.coordinates(model)
        reserves = write_reserves(folder, coords)
        theirs = opensim_so(
            folder,
            MODELS / "subject01.osim",
            DATA / "subject01_walk_IK.mot",
            *WINDOW,
            grf=DATA / "subject01_walk_grf.xml",
            reserves=reserves,
        )
    finally:
        os.chdir(cwd)
    motion = bio.read_storage(DATA / "subject01_walk_IK.mot")
    loads = bid.loads_from_external(bio.read_external_loads(DATA / "subject01_walk_grf.xml"))
    return model, motion, loads, so.read_reserves(reserves), theirs


def compare(model, ours, theirs, reserves, motion, window, activation_tol=SO_ACTIVATION_ABS):
    """The checks shared by every comparison: times, columns, F_0, activations, objective,
    OpenSim's activations in biomech's balance, forces."""
    act, force = theirs
    mine = ours.activation_table()
    assert mine.labels == act.labels
    assert np.max(np.abs(ours.time - act.time)) <= 1e-7  # the same (padded, resampled) grid
    a_theirs = act.columns(ours.muscles)
    printed = a_theirs >= PRINTED_ACTIVATION  # force / activation to ~1e-6 relative
    f0 = force.columns(ours.muscles)[printed] / a_theirs[printed]
    f0_ours = ours.max_active_forces[printed]
    assert np.max(np.abs(f0_ours - f0) / np.maximum(f0, 1.0)) <= SO_F0_REL
    assert np.max(np.abs(mine.data - act.data)) <= activation_tol
    p = ours.exponent
    j_ours, j_theirs = (np.sum(np.abs(x) ** p, axis=1) for x in (mine.data, act.data))
    assert np.all(j_ours <= j_theirs * (1 + 1e-9))  # biomech's is the minimum
    assert np.all(j_theirs - j_ours <= SO_OBJECTIVE_REL * j_ours + SO_OBJECTIVE_ABS)
    kin = so.trial_kinematics(model, motion, 6.0, window)
    E = so._reserve_matrix(ours.coordinates, reserves, model.name)
    used = [[m.name for m in model.muscles].index(n) for n in ours.muscles]
    x_theirs = np.hstack([a_theirs, act.columns(ours.reserves)])
    for t in range(len(ours.time)):
        r = path.moment_arms(model, kin.q[t])[used]
        A = np.hstack([r.T * ours.max_active_forces[t], E])
        assert np.max(np.abs(A @ x_theirs[t] - ours.moments[t])) <= SO_OPENSIM_BALANCE
    scale = np.maximum(ours.max_active_forces, 1.0)
    err = np.abs(ours.forces - force.columns(ours.muscles)) / scale
    assert np.max(err) <= activation_tol


def test_walk_matches_opensim(walk):
    """The Gait10dof18musc walk with ground reactions and reserves, p = 2: the same F_0 and
    the same problem as OpenSim (its activations balance biomech's moments), biomech's
    objective the minimum and OpenSim's within its convergence of it."""
    model, motion, loads, reserves, theirs = walk
    ours = so.static_optimization(model, motion, loads, reserves, time_range=WINDOW)
    compare(model, ours, theirs, reserves, motion, WINDOW)


def test_walk_exponent_3_matches_opensim(walk, in_tmp):
    """p = 3 (scipy's SLSQP from the QP's solution) against OpenSim with activation_exponent 3."""
    model, motion, loads, reserves, _ = walk
    window = (0.6, 0.7)
    theirs = opensim_so(
        in_tmp,
        MODELS / "subject01.osim",
        DATA / "subject01_walk_IK.mot",
        *window,
        exponent=3.0,
        grf=DATA / "subject01_walk_grf.xml",
        reserves=write_reserves(in_tmp, bid.coordinates(model)[0]),
    )
    ours = so.static_optimization(model, motion, loads, reserves, 3.0, time_range=window)
    compare(model, ours, theirs, reserves, motion, window, SO_ACTIVATION_P3_ABS)


@pytest.mark.parametrize("kind", ["Thelen2003Muscle", "DeGrooteFregly2016Muscle"])
def test_walk_with_other_muscle_kinds_matches_opensim(walk, in_tmp, kind):
    """The walk model's muscles retyped (OpenSim's own SO test does the same to Arm26): Thelen
    2003 (the rigid-tendon force at a = 1 through its force-velocity inverse) and De Groote 2016
    (no cos(phi); minimum activation 0) with their default curves, against OpenSim."""
    _, motion, loads, reserves, _ = walk
    text = (MODELS / "subject01.osim").read_text().replace("Millard2012EquilibriumMuscle", kind)
    curves_ = (
        "ActiveForceLengthCurve|ForceVelocityCurve|FiberForceLengthCurve|TendonForceLengthCurve"
    )
    text = re.sub(rf'<({curves_}) name="[^"]*">.*?</\1>', "", text, flags=re.S)
    if kind.startswith("DeGroote"):  # it refuses an optimal_force
        text = text.replace("<optimal_force>1</optimal_force>", "")
    model_file = in_tmp / "retyped.osim"
    model_file.write_text(text)
    model = bo.read(model_file)
    window = (0.6, 0.7)
    theirs = opensim_so(
        in_tmp,
        model_file,
        DATA / "subject01_walk_IK.mot",
        *window,
        grf=DATA / "subject01_walk_grf.xml",
        reserves=write_reserves(in_tmp, bid.coordinates(model)[0]),
    )
    ours = so.static_optimization(model, motion, loads, reserves, time_range=window)
    assert {m.kind for m in model.muscles} == {"thelen2003" if "Thelen" in kind else "degroote2016"}
    compare(model, ours, theirs, reserves, motion, window)


def test_model_reserves_and_disabled_muscle_match_opensim(walk, in_tmp):
    """CoordinateActuators inside the model's ForceSet are reserves (use_model_force_set), and a
    muscle with appliesForce false takes no part and is not listed, as in OpenSim."""
    _, motion, loads, _, _ = walk
    text = (MODELS / "subject01.osim").read_text()
    coords = bid.coordinates(walk[0])[0]
    actuators = "".join(
        f'<CoordinateActuator name="res_{c}"><coordinate>{c}</coordinate><optimal_force>'
        f"{RESERVE_FORCE.get(c, 10.0)}</optimal_force><min_control>-Inf</min_control>"
        "<max_control>Inf</max_control></CoordinateActuator>"
        for c in coords
    )
    text = text.replace('<ForceSet name="forceset">\n\t\t\t<objects>',
                        '<ForceSet name="forceset">\n\t\t\t<objects>' + actuators)  # fmt: skip
    at = text.index('<Millard2012EquilibriumMuscle name="tib_ant_l">')
    text = text[:at] + text[at:].replace("<appliesForce>true", "<appliesForce>false", 1)
    model_file = in_tmp / "with_reserves.osim"
    model_file.write_text(text)
    with pytest.warns(bo.UnmodelledWarning, match="CoordinateActuator 'res_pelvis_tilt'"):
        model = bo.read(model_file)  # the skeleton's dynamics has no actuators; SO uses them
    window = (0.6, 0.7)
    theirs = opensim_so(
        in_tmp, model_file, DATA / "subject01_walk_IK.mot", *window,
        grf=DATA / "subject01_walk_grf.xml",
    )  # fmt: skip
    ours = so.static_optimization(model, motion, loads, time_range=window)
    assert "tib_ant_l" not in ours.muscles and len(ours.muscles) == 17
    assert ours.reserves == [f"res_{c}" for c in coords]
    own = so.reserves_from_elements(model.osim.forces, "with_reserves.osim")
    compare(model, ours, theirs, own, motion, window)


def test_balance_through_pinocchio(walk):
    """Eq. 12-13 by a second route: the muscle tensions applied to the bodies along their paths
    and mapped to the coordinates by Pinocchio's inverse dynamics, plus the reserves, equal the
    generalized forces of the trial; also with the passive fibre forces."""
    model, motion, loads, reserves, _ = walk
    kin = so.trial_kinematics(model, motion, 6.0, WINDOW)
    E = so._reserve_matrix(bid.coordinates(model)[0], reserves, model.name)
    for passive in (False, True):
        ours = so.static_optimization(
            model, motion, loads, reserves, time_range=WINDOW, passive=passive
        )
        for t in (0, len(ours.time) - 1):
            Q = path.generalized_forces(model, kin.q[t], ours.forces[t], engine="pinocchio")
            Q += E @ ours.controls[t]
            tol = SO_BALANCE_REL * np.max(np.abs(ours.moments[t]))
            assert np.max(np.abs(Q - ours.moments[t])) <= tol
        if passive:
            lengths = np.array([path.path_lengths(model, q) for q in kin.q])
            fp = so.passive_forces(model, lengths)
            assert np.all(ours.forces >= fp - 1e-9) and np.max(fp) > 0
            assert np.allclose(ours.forces - fp, ours.activations * ours.max_active_forces)


def test_speeds_spline_gives_the_acceleration(walk):
    """q_ddot is the derivative of the quintic spline through q_dot (OpenSim's states store
    splined again), which differs from the first spline's second derivative."""
    model, motion, *_ = walk
    kin = so.trial_kinematics(model, motion, 6.0, WINDOW)
    first = bid.trial_kinematics(model, motion, 6.0, WINDOW)
    np.testing.assert_array_equal(kin.q, first.q)
    np.testing.assert_array_equal(kin.qd, first.qd)
    assert 0 < np.max(np.abs(kin.qdd - first.qdd)) < 0.05 * np.max(np.abs(first.qdd))


def test_arm26_matches_opensim_and_its_shipped_output(in_tmp):
    """Arm26 (6 Thelen 2003 muscles over wrap cylinders and ellipsoids, no reserves) over its
    elbow flexion: OpenSim 4.6 run here, and the shipped output of an older OpenSim whose
    muscles could go below 4.6's minimum activation 0.01."""
    model = bo.read(MODELS / "arm26.osim")
    motion = bio.read_storage(DATA / "arm26_InverseKinematics.mot")
    ours = so.static_optimization(model, motion)
    theirs = opensim_so(in_tmp, MODELS / "arm26.osim", DATA / "arm26_InverseKinematics.mot", 0, 1)
    compare(model, ours, theirs, [], motion, None)
    shipped = bio.read_storage(MODELS / "arm26_StaticOptimization_activation.sto")
    assert shipped.labels == ours.muscles and np.max(np.abs(shipped.time - ours.time)) <= 1e-7
    opensim_46 = np.max(np.abs(theirs[0].data - shipped.data))
    assert np.max(np.abs(ours.activation_table().data - shipped.data)) <= (
        opensim_46 + SO_SHIPPED_ARM26
    )
    assert np.min(shipped.data) < 0.01 <= np.min(ours.activations)  # the old minimum was 0


def test_infeasible_without_reserves_names_the_coordinates(walk):
    model, motion, loads, *_ = walk
    message = (
        r"infeasible at 7 of 7 frames.*pelvis_tx [+-][0-9.]+ N at"
        r".*lumbar_extension [+-][0-9.]+ N m at.*add reserve actuators"
    )
    with pytest.raises(InfeasibleError, match=message):
        so.static_optimization(model, motion, loads, time_range=(0.6, 0.7))
    weak = [so.Reserve(c, 1e-3, -1.0, 1.0) for c in bid.coordinates(model)[0]]
    with pytest.raises(InfeasibleError, match="add stronger reserves"):
        so.static_optimization(model, motion, loads, weak, time_range=(0.6, 0.7))


@pytest.mark.parametrize("p", [0, -1, 0.5, np.nan, np.inf, "x"])
def test_bad_exponent(walk, p):
    model, motion, loads, reserves, _ = walk
    with pytest.raises(InvalidInputError, match="activation exponent must be"):
        so.static_optimization(model, motion, loads, reserves, p)


def test_bad_inputs(walk):
    model, motion, loads, reserves, _ = walk
    short = bio.Table(motion.time, motion.labels[1:], motion.data[:, 1:], in_degrees=True)
    with pytest.raises(ColumnError, match="has no column for the coordinates pelvis_tilt"):
        so.static_optimization(model, short, loads, reserves)
    with pytest.raises(InvalidInputError, match="acts on 'nosuch', which model"):
        so.static_optimization(model, motion, loads, [so.Reserve("nosuch", 1.0)])
    with pytest.raises(InvalidInputError, match="reserve names repeated: r"):
        so.static_optimization(model, motion, loads, [so.Reserve("pelvis_tx", 1.0, name="r")] * 2)
    with pytest.raises(InvalidInputError, match="optimal_force must be positive"):
        so.Reserve("pelvis_tx", 0.0)
    with pytest.raises(InvalidInputError, match="min_control 1 must be below max_control 0"):
        so.Reserve("pelvis_tx", 1.0, 1, 0)
    with pytest.raises(InvalidInputError, match="time range"):
        so.static_optimization(model, motion, loads, reserves, time_range=(2.0, 9.0))
    with pytest.raises(InvalidInputError, match="has no CoordinateActuator"):
        so.read_reserves(MODELS / "arm26.osim")
    with pytest.raises(BiomechError, match="cannot read actuator file nosuch.xml: no such file"):
        so.read_reserves("nosuch.xml")
    with pytest.raises(BiomechError, match="cannot read actuator file .*: no such file"):
        so.read_reserves(MODELS)  # a folder
    bad = Path("not_xml.xml")
    bad.write_text("time\t1\n")
    with pytest.raises(InvalidInputError, match="not an XML ForceSet file"):
        so.read_reserves(bad)
    assert issubclass(InfeasibleError, BiomechError)


def test_active_set_is_proxsuites_minimum():
    """The primal-dual active-set solution (from no start and from a wrong one) equals
    proxsuite's polished QP solution and satisfies the KKT conditions, on seeded random
    problems with bounds in force on both sides."""
    rng = np.random.default_rng(3)
    for _ in range(30):
        n, N = rng.integers(2, 8), rng.integers(10, 30)
        A = rng.normal(size=(n, N)) * rng.uniform(0.1, 100, size=N)
        lo, hi = np.full(N, 0.01), np.ones(N)
        lo[-n:], hi[-n:] = -np.inf, np.inf  # reserves
        b = A @ rng.uniform(0.0, 1.2, size=N)
        x_pd, ok = so.solve_frame(A, b, lo, hi)
        assert ok
        for start in (None, rng.uniform(-1, 2, size=N)):
            x = so._active_set(A, b, lo, hi, start)
            assert x is not None
            np.testing.assert_allclose(x, x_pd, atol=1e-10)
        x_qp = so._least_squares_qp(A, b, lo, hi)
        np.testing.assert_allclose(x_pd, x_qp, atol=1e-7)
        lam = np.linalg.lstsq(A[:, (x_pd > lo) & (x_pd < hi)].T,
                              2 * x_pd[(x_pd > lo) & (x_pd < hi)], rcond=None)[0]  # fmt: skip
        mu = 2 * x_pd - A.T @ lam
        assert np.all(mu[x_pd <= lo] >= -1e-8) and np.all(mu[x_pd >= hi] <= 1e-8)
        assert np.max(np.abs(A @ x_pd - b)) <= 1e-9 * (1 + np.max(np.abs(b)))
