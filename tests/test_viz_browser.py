"""Exported pages in a real browser (headless Chromium through SwiftShader): the body is drawn
where the camera model says it is, two poses give different images, and the end of a writing
animation shows the pen trace along the projected pen path.

Chromium must be installed (``.ci/run`` installs Debian's package); without it these tests fail.
"""

import numpy as np
import pytest

import biomech
from biomech.viz import animation_html, pose_html
from biomech.viz.overlays import TRACE_RGB
from biomech.viz.scene import BACKGROUND_RGB, Scene
from tests.vizpage import DT, HEIGHT, WIDTH, commands, project, screenshot, writer_motion

pytestmark = [pytest.mark.browser, pytest.mark.slow]

#: a pixel differs from a colour when one channel is off by more than this (8-bit): the
#: background is flat (exactly one colour), shaded and antialiased colours vary more
BACKGROUND_TOL = 4
COLOUR_TOL = 40
#: rows of the page covered by meshcat's "Open Controls" bar
CONTROLS_ROWS = 20


def off_colour(img, rgb, tol=COLOUR_TOL):
    return np.max(np.abs(img.astype(float) - 255 * np.asarray(rgb)), axis=2) > tol


def bbox_mask(px):
    """Pixels inside the box of projected points (K, 2), clipped to the image."""
    mask = np.zeros((HEIGHT, WIDTH), bool)
    c0, r0 = np.clip(np.floor(px.min(axis=0)).astype(int), 0, [WIDTH, HEIGHT])
    c1, r1 = np.clip(np.ceil(px.max(axis=0)).astype(int), 0, [WIDTH, HEIGHT])
    mask[r0:r1, c0:c1] = True
    return mask


def polyline_distance(points, line):
    """Distance (K,) of 2-D points (K, 2) to a polyline (M, 2)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(np.einsum("kmi,mi->km", points[:, None, :] - a[None], ab)
                / np.maximum(np.einsum("mi,mi->m", ab, ab), 1e-12), 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


def test_body_is_drawn_where_it_is_and_two_poses_differ(tmp_path, rng):
    m = biomech.load("body")
    scene = Scene(m)
    q1 = m.neutral()
    q2 = m.random_q(rng)
    frame = np.vstack([scene.extent_points(q1), scene.extent_points(q2)])
    images, regions, centres = [], [], []
    for k, q in enumerate((q1, q2)):
        page = pose_html(m, q, tmp_path / f"pose{k}.html", frame_points=frame)
        cmds = commands(page.read_text())
        img = screenshot(page, tmp_path / f"pose{k}.png")
        assert img.shape == (HEIGHT, WIDTH, 3)
        images.append(img)
        regions.append(bbox_mask(project(scene.extent_points(q), cmds)))
        centres.append(project(np.array([T[:3, 3] for T in scene.placements(q).values()]), cmds))
    for img, region, px in zip(images, regions, centres):
        drawn = off_colour(img, BACKGROUND_RGB, BACKGROUND_TOL)
        drawn[:CONTROLS_ROWS] = False
        # enough of the body's box is painted, and it is painted where the model is
        assert drawn[region].sum() > 0.08 * region.sum() and drawn[region].sum() > 3000
        cols, rows = np.round(px).astype(int).T
        inside = (cols >= 0) & (cols < WIDTH) & (rows >= CONTROLS_ROWS) & (rows < HEIGHT)
        assert inside.mean() > 0.9
        assert drawn[rows[inside], cols[inside]].mean() > 0.9  # every segment's centre is painted
    changed = np.max(np.abs(images[0].astype(int) - images[1].astype(int)), axis=2) > BACKGROUND_TOL
    assert changed.sum() > 2000
    assert changed[regions[0] | regions[1]].sum() > 0.95 * changed.sum()  # only the body moved


def test_writing_animation_ends_showing_the_pen_trace(tmp_path):
    m = biomech.load("writer5")
    qs, pen = writer_motion(m)
    with_trace = animation_html(m, qs, DT, tmp_path / "trace.html", trace=pen)
    without = animation_html(m, qs, DT, tmp_path / "plain.html")
    img = screenshot(with_trace, tmp_path / "trace.png")
    plain = screenshot(without, tmp_path / "plain.png")
    ink = ~off_colour(img, TRACE_RGB)
    assert (~off_colour(plain, TRACE_RGB)).sum() == 0  # nothing else has the trace colour
    assert ink.sum() > 300
    # the ink lies along the projected pen path (the part not hidden behind the arm)
    px = project(pen, commands(with_trace.read_text()))
    rows, cols = np.nonzero(ink)
    assert np.mean(polyline_distance(np.c_[cols, rows], px) < 4) > 0.95
    # and it is the whole path, not its first chunks: most pen samples have ink next to them
    # (the others are hidden behind the arm)
    near = [np.min(np.hypot(cols - c, rows - r)) < 4 for c, r in px]
    assert np.mean(near) > 0.5
