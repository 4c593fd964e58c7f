"""The wrap surfaces alone: OpenSim 4.6 on the same segment (a muscle between two points of one
body with a wrap object), and the shortest paths of plane geometry where they are exact."""

import itertools
import re

import numpy as np
import opensim as osim
import pytest
from numba import njit

from biomech.muscles import path_ellipsoid
from biomech.muscles import path_wrap as pw
from tests.osim_muscle import osim_cwd  # noqa: F401  (fixture)
from tests.tolerances import FEW_ULPS, PATH_LENGTH_M, WRAP_ELLIPSOID_SAMPLED_M, WRAP_GEODESIC_M

pytestmark = pytest.mark.usefixtures("osim_cwd")

R = 0.02
QUADRANTS = {"all": (0, 0), "x": (0, 1), "-y": (1, -1), "z": (2, 1)}


#: semi-axes of the test ellipsoid (m)
DIMS = (0.035, 0.02, 0.025)


def vec(x: float, y: float, z: float) -> np.ndarray:
    """A 3-vector of floats."""
    return np.array([x, y, z], dtype=float)


def opensim_length(kind, p1, p2, quadrant, two_wraps, method="hybrid", dims=DIMS):
    """OpenSim's path length from p1 to p2 over a wrap object of radius R (an ellipsoid: dims)
    at the body origin; ``two_wraps`` adds a second, distant wrap (OpenSim slides a cylinder's
    tangent points only on a path with more than one wrap)."""
    model = osim.Model()
    body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    model.addBody(body)
    model.addJoint(osim.WeldJoint("w", model.getGround(), body))
    if kind == "ellipsoid":
        wrap = osim.WrapEllipsoid()
        wrap.set_dimensions(osim.Vec3(*dims))
    else:
        wrap = osim.WrapCylinder() if kind == "cylinder" else osim.WrapSphere()
        wrap.set_radius(R)
    wrap.setName("surface")
    if kind == "cylinder":
        wrap.set_length(1.0)
    wrap.set_quadrant(quadrant)
    body.addWrapObject(wrap)
    muscle = osim.Thelen2003Muscle("m", 100.0, 0.1, 0.1, 0.0)
    muscle.addNewPathPoint("a", body, osim.Vec3(*p1))
    muscle.addNewPathPoint("b", body, osim.Vec3(*p2))
    muscle.updGeometryPath().addPathWrap(wrap)
    muscle.updGeometryPath().updWrapSet().get(0).set_method(method)
    if two_wraps:
        far = osim.WrapSphere()
        far.setName("far")
        far.set_radius(0.001)
        far.set_translation(osim.Vec3(5, 5, 5))
        body.addWrapObject(far)
        muscle.updGeometryPath().addPathWrap(far)
    model.addForce(muscle)
    state = model.initSystem()
    return muscle.getGeometryPath().getLength(state)


def ours(kind, p1, p2, quadrant, two_wraps, method="hybrid"):
    axis, sign = QUADRANTS[quadrant]
    if kind == "ellipsoid":
        code, r1, r2, length = path_ellipsoid.ellipsoid(p1, p2, DIMS, axis, sign, method)
    elif kind == "cylinder":
        code, r1, r2, length = pw.cylinder(p1, p2, R, 1.0, axis, sign, adjust=two_wraps)
    else:
        code, r1, r2, length = pw.sphere(p1, p2, R, axis, sign)
    if code in (pw.WRAPPED, pw.MANDATORY_WRAP):
        return np.linalg.norm(r1 - p1) + length + np.linalg.norm(p2 - r2), True
    return np.linalg.norm(p2 - p1), False


def segments(rng, n):
    """Segments that pass near the axis (so that most wrap): ends 1.5 to 5 radii away."""
    for _ in range(n):
        d1, d2 = rng.uniform(1.5 * R, 5 * R, 2)
        a1 = rng.uniform(0, 2 * np.pi)
        a2 = a1 + np.pi + rng.uniform(-0.8, 0.8)
        z1, z2 = rng.uniform(-2 * R, 2 * R, 2)
        yield (
            np.array([d1 * np.cos(a1), d1 * np.sin(a1), z1]),
            np.array([d2 * np.cos(a2), d2 * np.sin(a2), z2]),
        )


@pytest.mark.parametrize("kind", ["cylinder", "sphere"])
@pytest.mark.parametrize("quadrant", list(QUADRANTS))
@pytest.mark.parametrize("two_wraps", [False, True])
def test_wrap_lengths_match_opensim(kind, quadrant, two_wraps):
    rng = np.random.default_rng(17)
    hits = 0
    for p1, p2 in segments(rng, 12):
        length, wrapped = ours(kind, p1, p2, quadrant, two_wraps)
        hits += wrapped
        assert abs(length - opensim_length(kind, p1, p2, quadrant, two_wraps)) <= PATH_LENGTH_M
    assert hits >= 3  # the surface is in use in a fair share of the segments


def test_wraps_in_a_plane_are_the_shortest_path():
    """Ends in one plane normal to the cylinder's axis (or through the sphere's centre): the
    shortest path is tangent line, arc R theta, tangent line, theta = phi - acos(R/d1) -
    acos(R/d2). Out of that plane the cylinder's path is the helix of the unrolled surface,
    which OpenSim's tangent points reach within WRAP_GEODESIC_M."""
    for d1, d2, phi, h in [(0.05, 0.08, 2.5, 0.0), (0.1, 0.04, 2.8, 0.0), (0.05, 0.08, 2.5, 0.03)]:
        z = 0.01  # off the origin plane (exactly 0 is a degenerate case of OpenSim's slide)
        p1 = np.array([d1, 0.0, z])
        p2 = np.array([d2 * np.cos(phi), d2 * np.sin(phi), z + h])
        theta = phi - np.arccos(R / d1) - np.arccos(R / d2)
        flat = np.sqrt(d1**2 - R**2) + np.sqrt(d2**2 - R**2) + R * theta
        for two in (False, True):
            length, wrapped = ours("cylinder", p1, p2, "all", two)
            assert wrapped
            assert abs(length - np.hypot(flat, h)) <= (PATH_LENGTH_M if h == 0 else WRAP_GEODESIC_M)
        if h == 0:
            length, wrapped = ours("sphere", p1 - [0, 0, z], p2 - [0, 0, z], "all", False)
            assert wrapped and abs(length - flat) <= PATH_LENGTH_M


@njit
def cylinder_and_sphere_in_numba(segments, axis, sign, adjust):
    """A compiled caller of the cylinder and sphere kernels, as the path's compiled evaluation:
    per segment (code, r1, r2, length) of the cylinder and of the sphere in one row each."""
    out = np.empty((2, segments.shape[0], 8))
    for k in range(segments.shape[0]):
        p1, p2 = segments[k, 0], segments[k, 1]
        for i in range(2):
            if i == 0:
                code, r1, r2, length = pw.cylinder_kernel(p1, p2, R, 1.0, axis, sign, adjust)
            else:
                code, r1, r2, length = pw.sphere_kernel(p1, p2, R, axis, sign)
            out[i, k, 0], out[i, k, 1:4], out[i, k, 4:7], out[i, k, 7] = code, r1, r2, length
    return out


def test_the_kernels_run_inside_numba_as_the_wrappers():
    """Called from compiled code, the kernels give what ``cylinder`` and ``sphere`` give (the
    wrappers compared with OpenSim above) to the bit, zeros where the segment does not wrap."""
    rng = np.random.default_rng(5)
    ends = np.array([*segments(rng, 8), ([0.01, 0.0, 0.0], [-0.1, 0.0, 0.0])])
    codes = set()
    for axis, sign in QUADRANTS.values():
        for adjust in (False, True):
            rows = cylinder_and_sphere_in_numba(ends, axis, sign, adjust)
            for (p1, p2), cyl, sph in zip(ends, *rows, strict=True):
                theirs = (
                    pw.cylinder(p1, p2, R, 1.0, axis, sign, adjust),
                    pw.sphere(p1, p2, R, axis, sign),
                )
                for row, (code, r1, r2, length) in zip((cyl, sph), theirs, strict=True):
                    codes.add(code)
                    assert row[0] == code and row[7] == length
                    if code in (pw.WRAPPED, pw.MANDATORY_WRAP):
                        assert (row[1:4] == r1).all() and (row[4:7] == r2).all()
                    else:
                        assert r1 is None and r2 is None and not row[1:7].any()
    assert codes == {pw.NO_WRAP, pw.INSIDE_RADIUS, pw.WRAPPED, pw.MANDATORY_WRAP}


def through_ellipsoid(rng, n):
    """Segments through a random point inside the ellipsoid, in random directions, ends 5 to
    12 cm away (so that they cross it and wrap)."""
    for _ in range(n):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        c = rng.uniform(-0.5, 0.5, 3) * DIMS
        yield c + d * rng.uniform(0.05, 0.12), c - d * rng.uniform(0.05, 0.12)


@pytest.mark.parametrize("quadrant", list(QUADRANTS))
@pytest.mark.parametrize("method", path_ellipsoid.METHODS)
def test_ellipsoid_lengths_match_opensim(quadrant, method):
    """The plane methods, the quadrants and the far-side wrap, segment by segment."""
    rng = np.random.default_rng(18)
    hits = 0
    for p1, p2 in through_ellipsoid(rng, 10):
        length, wrapped = ours("ellipsoid", p1, p2, quadrant, False, method)
        hits += wrapped
        theirs = opensim_length("ellipsoid", p1, p2, quadrant, False, method)
        assert abs(length - theirs) <= PATH_LENGTH_M
    assert hits >= 5


def test_ellipsoid_misses_inside_and_in_line():
    """A segment that passes by, an end inside, ends in line with the centre: no wrap, the
    straight length, as OpenSim."""
    cases = [
        (([0.1, 0.05, 0.0], [-0.1, 0.05, 0.0]), pw.NO_WRAP),
        (([0.01, 0.0, 0.0], [-0.1, 0.0, 0.0]), pw.INSIDE_RADIUS),
        (([0.1, 0.0, 0.0], [0.2, 0.0, 0.0]), pw.NO_WRAP),
    ]
    for (p1, p2), code in cases:
        assert path_ellipsoid.ellipsoid(p1, p2, DIMS, 0, 0, "hybrid")[0] == code
        length, wrapped = ours("ellipsoid", np.array(p1), np.array(p2), "all", False)
        assert not wrapped
        assert abs(length - opensim_length("ellipsoid", p1, p2, "all", False)) <= PATH_LENGTH_M


def test_ellipsoid_of_equal_axes_is_the_shortest_path_in_a_plane_of_symmetry():
    """Equal semi-axes R, ends in the plane z = 0: the shortest path is tangent line, arc,
    tangent line (as for the sphere). OpenSim's ellipsoid reaches it within its tangent-point
    tolerance and the chords of its sampled arc (1 mm steps): WRAP_ELLIPSOID_SAMPLED_M."""
    for d1, d2, phi in [(0.05, 0.08, 2.5), (0.1, 0.04, 2.8), (0.06, 0.06, 3.0)]:
        p1 = np.array([d1, 0.0, 0.0])
        p2 = np.array([d2 * np.cos(phi), d2 * np.sin(phi), 0.0])
        theta = phi - np.arccos(R / d1) - np.arccos(R / d2)
        flat = np.sqrt(d1**2 - R**2) + np.sqrt(d2**2 - R**2) + R * theta
        for method in path_ellipsoid.METHODS:
            code, r1, r2, arc = path_ellipsoid.ellipsoid(p1, p2, (R, R, R), 0, 0, method)
            assert code == pw.MANDATORY_WRAP
            length = np.linalg.norm(r1 - p1) + arc + np.linalg.norm(p2 - r2)
            assert abs(length - flat) <= WRAP_ELLIPSOID_SAMPLED_M, method


def test_a_nearest_point_that_does_not_converge_is_an_error():
    """OpenSim's Newton iteration stops at |f| < 1e-9 of a degree-6 polynomial, out of reach
    for a point 1000 semi-axes away (OpenSim would then reuse a stale point); the wrap itself
    only asks for points within a few semi-axes of the surface, where it converges."""
    a = vec(1.4, 0.8, 0.8)
    path_ellipsoid._closest(a, a, (30.0, 50.0, 70.0))  # 100 semi-axes: converges
    with pytest.raises(path_ellipsoid.EllipsoidError, match="did not converge in 64 Newton"):
        path_ellipsoid._closest(a, a, (300.0, 500.0, 700.0))
    far, step = vec(300.0, 500.0, 700.0), vec(1.0, 1.0, 1.0)
    with pytest.raises(path_ellipsoid.EllipsoidError, match="did not converge in 64 Newton"):
        path_ellipsoid._fan(far, step, a, a)  # (the fan's chord points, all at once)


def test_the_fan_is_one_nearest_point_per_chord_point():
    """The fan solves its chord points' nearest surface points all at once: the sum of their
    unit vectors is that of one scalar ``_closest`` per point, to the last bit (the same
    arithmetic, each point's own Newton steps), chords through the coordinate planes (points
    solved on an ellipse) included."""
    rng = np.random.default_rng(7)
    a = vec(1.1, 0.7, 1.3)
    chords = [(vec(-1.1, 0.0, 0.0), vec(1.1, 0.0, 0.0))]  # along the x axis
    chords.append((vec(-0.9, 0.3, 0.0), vec(0.8, -0.4, 0.0)))  # in z = 0
    for _ in range(20):
        ends = rng.normal(size=(2, 3))
        chords.append(tuple(vec(*(e / np.sqrt(np.sum((e / a) ** 2)))) for e in ends))
    for r1, r2 in chords:
        r1r2 = r2 - r1
        total = [0.0, 0.0, 0.0]
        for i in range(1, path_ellipsoid.FAN_SAMPLES - 1):
            tt = i / path_ellipsoid.FAN_SAMPLES
            sv = vec(*(r1[j] + tt * r1r2[j] for j in range(3)))
            blade = path_ellipsoid._normalize(path_ellipsoid._closest(a, a, sv) - sv)
            total = [total[j] + blade[j] for j in range(3)]
        assert tuple(path_ellipsoid._fan(r1, r1r2, a, a)) == tuple(total)


def test_a_surface_path_that_leaves_the_ellipsoid_is_an_error():
    """On this segment (quadrant -y) the centre point of OpenSim's surface path lies outside
    the ellipsoid, so a ray from it misses the surface: OpenSim's length is NaN, biomech's an
    error."""
    dims = (0.027367117255129296, 0.07054017537622068, 0.06931070328759283)
    p1 = np.array([-0.04779612859298414, 0.08207217604828246, -0.09304348402146462])
    p2 = np.array([0.022184959396526233, -0.038700862269685644, 0.132799377181292])
    with pytest.raises(path_ellipsoid.EllipsoidError, match="leaves the surface"):
        path_ellipsoid.ellipsoid(p1, p2, dims, 1, -1, "hybrid")
    assert np.isnan(opensim_length("ellipsoid", p1, p2, "-y", False, dims=dims))


@njit
def wrap_in_numba(segments, dims, axis, sign, method):
    """A compiled caller of the ellipsoid kernel, as the path's compiled evaluation: per
    segment (code, r1, r2, length) in one row."""
    out = np.empty((segments.shape[0], 8))
    for k in range(segments.shape[0]):
        code, r1, r2, length = path_ellipsoid.ellipsoid_kernel(
            segments[k, 0], segments[k, 1], dims, axis, sign, method
        )
        out[k, 0], out[k, 1:4], out[k, 4:7], out[k, 7] = code, r1, r2, length
    return out


def test_the_kernel_runs_inside_numba_as_the_wrapper():
    """Called from compiled code, the kernel gives what ``ellipsoid`` gives (the wrapper
    compared with OpenSim above) to the bit, zeros where the segment does not wrap, and the
    code of an error whose words ``ellipsoid_error`` gives as the wrapper raises them."""
    rng = np.random.default_rng(3)
    segments = [*through_ellipsoid(rng, 4), ([0.1, 0.05, 0.0], [-0.1, 0.05, 0.0])]
    segments.append(([0.01, 0.0, 0.0], [-0.1, 0.0, 0.0]))
    dims = np.array(DIMS)
    for method, name in enumerate(path_ellipsoid.METHODS):
        for axis, sign in QUADRANTS.values():
            rows = wrap_in_numba(np.array(segments), dims, axis, sign, method)
            for (p1, p2), row in zip(segments, rows):
                code, r1, r2, length = path_ellipsoid.ellipsoid(p1, p2, DIMS, axis, sign, name)
                assert row[0] == code
                if code == pw.MANDATORY_WRAP:
                    assert (row[1:4] == r1).all() and (row[4:7] == r2).all()
                    assert row[7] == length
                else:
                    assert r1 is None and r2 is None and not row[1:].any()
    dims = np.array([0.027367117255129296, 0.07054017537622068, 0.06931070328759283])
    p1 = np.array([-0.04779612859298414, 0.08207217604828246, -0.09304348402146462])
    p2 = np.array([0.022184959396526233, -0.038700862269685644, 0.132799377181292])
    row = wrap_in_numba(np.array([[p1, p2]]), dims, 1, -1, 0)[0]
    assert row[0] == path_ellipsoid.LEAVES_SURFACE
    error = path_ellipsoid.ellipsoid_error(int(row[0]), dims, row[1:4], row[4:7])
    with pytest.raises(path_ellipsoid.EllipsoidError) as raised:
        path_ellipsoid.ellipsoid(p1, p2, dims, 1, -1, "hybrid")
    assert str(raised.value) == str(error)
    a, far = (1.4, 0.8, 0.8), np.array([300.0, 500.0, 700.0])  # (as the test above)
    error = path_ellipsoid.ellipsoid_error(path_ellipsoid.NOT_CONVERGED, a, far, np.zeros(3))
    with pytest.raises(path_ellipsoid.EllipsoidError) as raised:
        path_ellipsoid._closest(a, a, far)
    assert str(raised.value) == str(error)


def test_an_unknown_method_is_an_error():
    with pytest.raises(path_ellipsoid.EllipsoidError, match="method must be one of"):
        path_ellipsoid.ellipsoid([0.1, 0, 0], [-0.1, 0, 0], DIMS, 0, 0, "spiral")


def test_a_segment_of_no_length_does_not_wrap():
    """Two coincident path points outside a surface make a segment with no direction: no wrap
    (it divided by zero, a ZeroDivisionError out of the compiled kernels); inside the surface
    they are still INSIDE_RADIUS."""
    p = np.array([0.05, 0.01, 0.0])
    assert pw.cylinder(p, p, 0.02, 0.1, 0, 0, True) == (pw.NO_WRAP, None, None, 0.0)
    assert pw.cylinder(p, p, 0.02, 0.1, 0, 1, False)[0] == pw.NO_WRAP
    assert pw.sphere(p, p, 0.02, 0, 0) == (pw.NO_WRAP, None, None, 0.0)
    assert pw.sphere(p, p, 0.02, 1, -1)[0] == pw.NO_WRAP
    inside = np.array([0.01, 0.0, 0.0])
    assert pw.cylinder(inside, inside, 0.02, 0.1, 0, 0, True)[0] == pw.INSIDE_RADIUS
    assert pw.sphere(inside, inside, 0.02, 0, 0)[0] == pw.INSIDE_RADIUS


def test_the_tangent_point_solve_is_numpys_solve():
    """The tangent-point iteration's in-place 4 x 4 solve against numpy.linalg.solve (LAPACK):
    random, ill-conditioned (cond up to 1e12: two backward-stable solvers agree to cond x
    a few ulps) and zero-diagonal matrices (row exchanges); a diagonal that the damping made
    infinite gives numpy's zero step; a singular matrix, numpy's error, is reported (False)."""
    rng = np.random.default_rng(11)
    cases = []
    for log_cond in (0, 4, 8, 12):
        for _ in range(25):
            u, _r = np.linalg.qr(rng.normal(size=(4, 4)))
            v, _r = np.linalg.qr(rng.normal(size=(4, 4)))
            cases.append(u @ np.diag(np.logspace(0, -log_cond, 4)) @ v.T)
    for _ in range(25):
        m = rng.normal(size=(4, 4))
        m[np.diag_indices(4)] = 0.0
        cases.append(m)
    for m in cases:
        b = rng.normal(size=4)
        x = b.copy()
        assert path_ellipsoid._solve(m.copy(), x)
        expected = np.linalg.solve(m, b)
        bound = np.linalg.cond(m) * FEW_ULPS * np.linalg.norm(expected)
        assert np.linalg.norm(x - expected) <= bound
    j = rng.normal(size=(4, 4))
    m = j @ j.T
    m[np.diag_indices(4)] = np.inf
    b = rng.normal(size=4)
    x = b.copy()
    assert path_ellipsoid._solve(m.copy(), x)
    assert (x == np.linalg.solve(m, b)).all() and not x.any()
    singular = np.ones((4, 4))
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        np.linalg.solve(singular, b)
    assert not path_ellipsoid._solve(singular, b.copy())


@pytest.mark.parametrize(
    ("p1", "p2", "method", "quadrant"),
    [
        ((-0.06, -0.06, -0.04), (0.0, 0.06, 0.04), "axial", "all"),
        ((0.0, 0.0, -0.06), (0.0, 0.0, 0.04), "midpoint", "all"),
        ((-0.06, -0.06, 0.0), (0.0, 0.06, 0.0), "axial", "all"),
        ((-0.06, -0.06, 0.0), (0.0, 0.06, 0.0), "hybrid", "-y"),
    ],
)  # fmt: skip
def test_a_segment_with_no_wrapping_plane_is_an_error(p1, p2, method, quadrant):
    """Segments of exact symmetry over an ellipsoid whose surface point c1 lies on the
    segment's line, so that no plane is spanned: OpenSim 4.6 fails there too (run in the test:
    its length is NaN, or its lapackInverse throws "Matrix is singular"). biomech says so in
    one line (it divided by zero or raised numpy's LinAlgError before)."""
    dims = (0.03, 0.02, 0.02)
    axis, sign = QUADRANTS[quadrant]
    with pytest.raises(path_ellipsoid.EllipsoidError, match="there is no wrapping plane") as err:
        path_ellipsoid.ellipsoid(p1, p2, dims, axis, sign, method)
    assert "\n" not in str(err.value) and "moving a path point slightly" in str(err.value)
    try:
        length = opensim_length("ellipsoid", p1, p2, quadrant, False, method, dims)
    except RuntimeError as e:
        assert "Matrix is singular" in str(e)
    else:
        assert np.isnan(length)


def test_a_singular_tangent_point_system_is_reported():
    """A tangent-point iteration whose first system is singular (the plane's normal, the point
    and the start all without an x component: a zero row) says so instead of raising, and its
    error names the segment."""
    ok, _ = path_ellipsoid._tangent_point(8.25, (0.0, 0.9, 0.5), (0.0, 3.0, 0.5), (1.0, 1.0, 1.0),
                                          (0.0, 0.0, 1.0), -0.5)  # fmt: skip
    assert not ok
    err = path_ellipsoid.ellipsoid_error(
        path_ellipsoid.SINGULAR, (0.03, 0.02, 0.02), np.array([0.0, 0.1, 0.0]), np.zeros(3)
    )
    assert re.fullmatch(
        r"the segment from \(0.0, 0.1, 0.0\) to \(0.0, 0.0, 0.0\) \(m, the ellipsoid's frame\) "
        r"over the ellipsoid \(0.03, 0.02, 0.02\) cannot be wrapped: the tangent-point "
        r"iteration meets a singular system \(OpenSim 4.6 fails there too\); moving a path "
        r"point slightly avoids this configuration",
        str(err),
    )


def test_every_segment_of_a_symmetric_grid_wraps_or_is_an_error():
    """Segments between the points of a grid symmetric about the ellipsoid's planes, every
    method and several quadrants: each wraps (finite tangent points and length) or is a one-line
    EllipsoidError, never another exception or a NaN."""
    dims = (0.03, 0.02, 0.02)
    grid = list(itertools.product((-0.06, 0.0, 0.06), repeat=3))
    errors = 0
    for p1, p2 in itertools.product(grid, grid):
        for method in path_ellipsoid.METHODS:
            for axis, sign in ((0, 0), (0, 1), (2, -1)):
                try:
                    code, r1, r2, length = path_ellipsoid.ellipsoid(
                        p1, p2, dims, axis, sign, method
                    )
                except path_ellipsoid.EllipsoidError:
                    errors += 1
                    continue
                assert np.isfinite(length) and length >= 0.0
                if r1 is not None:
                    assert np.isfinite(r1).all() and np.isfinite(r2).all()
    assert 0 < errors < 0.2 * len(grid) ** 2 * 9


def test_a_tangent_point_iteration_whose_damping_overflows_goes_on():
    """In a plane that misses the surface there is no tangent point: OpenSim's damping grows
    by 4 per rejected step until it is infinite, the steps are then zero, and the iteration
    runs out its steps and returns the best point it reached (finite, its residuals no larger
    than at the start), as with OpenSim's inverse."""
    a, vs = (1.0, 1.0, 1.0), (0.0, 0.0, 1.0)
    for height in (2.0, 1.2):
        p, start = (3.0, 0.1, height), (0.5, 0.1, height)
        pe = sum(x * x for x in p) - 1.0
        ok, x = path_ellipsoid._tangent_point(pe, start, p, a, vs, -height)
        assert ok and np.isfinite(x).all()
        d1 = -2.0 * sum(r * r for r in start)
        before = path_ellipsoid._residuals(*start, d1, a, p, vs, -height)[4]
        d1 = -2.0 * sum(r * r for r in x)
        assert path_ellipsoid._residuals(*x, d1, a, p, vs, -height)[4] <= before
