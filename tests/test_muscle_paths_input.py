"""Bad muscles in .osim files and bad arguments: one-line errors naming what is wrong."""

import re
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import biomech
import biomech.opensim as bo
from biomech.errors import InvalidInputError
from biomech.muscles import generalized_forces, moment_arms, path_lengths, path_points
from biomech.muscles.path import Path as MusclePath
from biomech.muscles.path import PathError, PathPoint, PathWrap, WrapObject
from biomech.muscles.path_ellipsoid import EllipsoidError
from biomech.opensim import OpenSimError
from tests.osim_muscle import osim_cwd  # noqa: F401  (fixture)

DATA = Path(__file__).parent / "data" / "opensim"


def model_from(tmp_path, text, name="bad.osim"):
    path = tmp_path / name
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        return bo.read(path)


def gait_with(tmp_path, pattern, repl, count=1):
    text = (DATA / "gait10dof18musc.osim").read_text()
    new, n = re.subn(pattern, repl, text, count=count, flags=re.S)
    assert n == count
    return model_from(tmp_path, new)


def evaluate(model):
    return path_lengths(model, model.neutral())


def test_a_path_point_on_a_missing_body(tmp_path):
    model = gait_with(
        tmp_path,
        r'(<PathPoint name="vas_int_r-P1">.*?<socket_parent_frame>)/bodyset/femur_r',
        r"\1/bodyset/thigh",
    )
    with pytest.raises(
        OpenSimError,
        match=r"bad\.osim:\d+: <PathPoint name='vas_int_r-P1'>: is on frame '/bodyset/thigh', "
        "which is not a body or frame of the model",
    ):
        evaluate(model)


def test_a_path_with_one_point(tmp_path):
    model = gait_with(tmp_path, r'<PathPoint name="bifemsh_r-P[23]">.*?</PathPoint>', "", count=2)
    with pytest.raises(
        OpenSimError,
        match=r"<GeometryPath name='geometrypath'>: a path needs at least two points "
        r"\(origin and insertion\), it has 1",
    ):
        evaluate(model)


@pytest.mark.parametrize(
    ("tag", "value", "unit"),
    [
        ("max_isometric_force", "0", "N"),
        ("optimal_fiber_length", "-0.1", "m"),
        ("tendon_slack_length", "0", "m"),
    ],
)
def test_non_positive_muscle_parameters(tmp_path, tag, value, unit):
    model = gait_with(tmp_path, rf"<{tag}>[^<]*</{tag}>", f"<{tag}>{value}</{tag}>")
    with pytest.raises(
        OpenSimError,
        match=rf"bad\.osim:\d+: <Millard2012EquilibriumMuscle name='hamstrings_r'>/<{tag}>: "
        rf"{tag} must be positive \({unit}\), got {float(value)}",
    ):
        evaluate(model)


def test_an_unknown_path_element_names_its_line(tmp_path):
    model = gait_with(
        tmp_path,
        r'<PathPoint name="vas_int_r-P2">(.*?)</PathPoint>',
        r'<ViaPoint name="vas_int_r-P2">\1</ViaPoint>',
    )
    with pytest.raises(
        OpenSimError,
        match=r"bad\.osim:\d+: <ViaPoint name='vas_int_r-P2'>: is a path point this reader does "
        "not know; it reads PathPoint, ConditionalPathPoint, MovingPathPoint",
    ):
        evaluate(model)


def test_a_wrap_range_outside_the_path(tmp_path):
    text = (DATA / "arm26.osim").read_text()
    new, n = re.subn(r"<range>2 3</range>", "<range>2 12</range>", text, count=1)
    assert n == 1
    model = model_from(tmp_path, new)
    with pytest.raises(
        OpenSimError,
        match=r"bad\.osim:\d+: <PathWrap name='pathwrap'>/<range>: range 2 12 must be point "
        "numbers 1 to 9 in order",
    ):
        evaluate(model)


def test_an_unknown_muscle_class_keeps_the_skeleton(tmp_path):
    model = gait_with(
        tmp_path,
        r'<Millard2012EquilibriumMuscle name="hamstrings_r">(.*?)</Millard2012EquilibriumMuscle>',
        r'<Schutte1993Muscle_Deprecated name="hamstrings_r">\1</Schutte1993Muscle_Deprecated>',
    )
    assert model.nq == 10  # the skeleton reads
    with pytest.raises(OpenSimError, match="<Schutte1993Muscle_Deprecated name='hamstrings_r'>: "):
        evaluate(model)


def arm26_with(tmp_path, pattern, repl):
    text = (DATA / "arm26.osim").read_text()
    new, n = re.subn(pattern, repl, text, count=1, flags=re.S)
    assert n == 1
    return model_from(tmp_path, new)


def test_arm26_reads_and_evaluates_all_six_muscles_over_its_ellipsoids():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        model = bo.read(DATA / "arm26.osim")
    names = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
    assert [m.name for m in model.muscles] == names
    kinds = {w.wrap.kind for m in model.muscles for w in m.path.wraps}
    assert kinds == {"cylinder", "ellipsoid"}
    arms = moment_arms(model, model.neutral())
    assert arms.shape == (6, 2) and np.all(np.isfinite(arms))


def test_an_unknown_path_wrap_method(tmp_path):
    model = arm26_with(tmp_path, r"<method>hybrid</method>", "<method>spiral</method>")
    with pytest.raises(
        OpenSimError,
        match=r"bad\.osim:\d+: <PathWrap name='TRIlong-wrap-cylinder1'>/<method>: method "
        "'spiral' is not one of hybrid, midpoint, axial",
    ):
        evaluate(model)


def test_an_ellipsoid_with_a_zero_semi_axis(tmp_path):
    model = arm26_with(
        tmp_path,
        r"<dimensions>0.035000000000000003 0.02 0.02</dimensions>",
        "<dimensions>0.035 0 0.02</dimensions>",
    )
    with pytest.raises(
        OpenSimError,
        match=r"bad\.osim:\d+: <WrapEllipsoid name='TRIlonghh'>/<dimensions>: dimensions "
        r"\(the semi-axes, m\) must be positive, got 0.035 0 0.02",
    ):
        evaluate(model)


def test_a_wrap_surface_biomech_does_not_compute_is_named(tmp_path):
    """A WrapObject made in code with a kind the reader never gives (the reader refuses
    WrapTorus and any other element when it reads the file)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        model = bo.read(DATA / "arm26.osim")
    muscle = model.muscles[0]
    pw = muscle.path.wraps[1]
    torus = replace(pw, wrap=replace(pw.wrap, kind="torus"), where="here")
    path = replace(muscle.path, wraps=(muscle.path.wraps[0], torus, *muscle.path.wraps[2:]))
    model.muscles._muscles[0] = replace(muscle, path=path)
    with pytest.raises(PathError, match="here: wraps over WrapTorus 'TRIlonghh', which biomech"):
        path_lengths(model, [0.0, 1.0])


def test_an_ellipsoid_wrap_that_fails_is_the_ellipsoid_error():
    """A path over an ellipsoid on a segment where the surface path leaves the ellipsoid
    (OpenSim's length is NaN there; the segment of test_muscle_paths_wrap's
    test_a_surface_path_that_leaves_the_ellipsoid_is_an_error) raises the ellipsoid's own
    error from the compiled evaluation, for the lengths, the moment arms and the points."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        model = bo.read(DATA / "arm26.osim")
    muscle = model.muscles[4]  # BICshort: no wraps
    ends = (
        (-0.04779612859298414, 0.08207217604828246, -0.09304348402146462),
        (0.022184959396526233, -0.038700862269685644, 0.132799377181292),
    )
    points = tuple(PathPoint(f"P{i}", "base", np.array(p)) for i, p in enumerate(ends))
    dims = np.array((0.027367117255129296, 0.07054017537622068, 0.06931070328759283))
    surface = WrapObject("E", "ellipsoid", "base", np.eye(4), 1, -1, True, dimensions=dims)
    path = MusclePath(points, (PathWrap("E", surface, -1, -1, "here"),))
    model.muscles._muscles[4] = replace(muscle, path=path)
    q = [0.0, 1.0]
    for evaluate in (path_lengths, moment_arms, path_points):
        with pytest.raises(EllipsoidError, match="leaves the surface"):
            evaluate(model, q)


def test_bad_arguments(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bo.UnmodelledWarning)
        model = bo.read(DATA / "gait10dof18musc.osim")
    with pytest.raises(InvalidInputError, match="q of model .* must have shape"):
        moment_arms(model, np.zeros(3))
    with pytest.raises(InvalidInputError, match="forces must be 18 finite muscle tensions"):
        generalized_forces(model, model.neutral(), np.zeros(3))
    with pytest.raises(InvalidInputError, match="engine must be one of moment_arms, pinocchio"):
        generalized_forces(model, model.neutral(), np.zeros(18), engine="mujoco")
    with pytest.raises(InvalidInputError, match="has no muscles"):
        path_lengths(biomech.load("writer5"), np.zeros(5))


def arm_with(tmp_path, pattern, repl):
    text = (DATA / "arm26.osim").read_text()
    new, n = re.subn(pattern, repl, text, count=1)
    assert n == 1
    return model_from(tmp_path, new)


def test_a_wrap_object_without_a_name(tmp_path):
    model = arm_with(tmp_path, r'<WrapCylinder name="TRIlongglen">', "<WrapCylinder>")
    with pytest.raises(
        OpenSimError,
        match=r"^bad\.osim:131: <WrapObjectSet name='wrapobjectset'>/<WrapCylinder>: has no name$",
    ):
        len(model.muscles)


@pytest.mark.usefixtures("osim_cwd")
@pytest.mark.parametrize(
    "pattern, repl",
    [
        (r'<Thelen2003Muscle name="TRIlong">', "<Thelen2003Muscle>"),
        (r'<PathPoint name="TRIlong-P1">', "<PathPoint>"),
        (r'<PathWrap name="TRIlong-wrap-cylinder1">', "<PathWrap>"),
    ],
)
def test_unnamed_muscles_points_and_wraps_get_opensims_names(tmp_path, pattern, repl):
    import opensim as osim

    model = arm_with(tmp_path, pattern, repl)
    om = osim.Model(str(tmp_path / "bad.osim"))
    om.initSystem()
    theirs = om.getMuscles().get(0)
    path = theirs.getGeometryPath()
    ours = model.muscles[0]
    assert ours.name == theirs.getName()
    assert ours.path.points[0].name == path.getPathPointSet().get(0).getName()
    assert ours.path.wraps[0].name == path.getWrapSet().get(0).getName()


def test_bad_arguments_of_the_wrap_surfaces():
    """The cylinder and sphere of path_wrap called directly: end points that are not three
    numbers and quadrants that do not exist are one-line errors (the compiled kernels behind
    them would read past a short array)."""
    from biomech.muscles import path_wrap as pw

    p = [0.05, 0.0, 0.0]
    with pytest.raises(InvalidInputError, match=r"^p1 must be 3 numbers \(a point in m\), got sh"):
        pw.cylinder([0.05, 0.0], p, 0.02, 1.0, 0, 0, True)
    with pytest.raises(InvalidInputError, match=r"^p2 must be 3 numbers .*, got a str$"):
        pw.sphere(p, "0 0 1", 0.02, 0, 0)
    with pytest.raises(InvalidInputError, match="quadrant must be axis 0, 1 or 2 .* got axis 3"):
        pw.cylinder(p, p, 0.02, 1.0, 3, 1, True)
    with pytest.raises(InvalidInputError, match="sign -1, 0 .* or \\+1, got axis 1, sign 2$"):
        pw.sphere(p, p, 0.02, 1, 2)
