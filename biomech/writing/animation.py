"""A self-contained HTML animation (meshcat ``static_html``: viewer JavaScript inlined, no network)
of the arm writing, with the prescribed letter and the pen trace drawn in the plane.

The arm is drawn as boxes between consecutive joint origins (shoulder -> elbow -> wrist -> pen)
placed by Pinocchio's forward kinematics; meshcat is an optional dependency (extra ``viz``). This
small writer is the stand-in for ``biomech.viz`` until that module exists.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np
import pinocchio as pin

from biomech.errors import BiomechError

#: animation frame rate, frames per second of writing time
FPS = 30
#: at most this many frames (longer texts are sampled more coarsely)
MAX_FRAMES = 900
_WIDTH = {0: 0.03, 1: 0.025, 2: 0.012}
_COLOR = {0: 0xD9AD8C, 1: 0xD9AD8C, 2: 0xE0B090}


def _segment_transform(p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """4x4 pose of a box whose x axis runs from p0 to p1 (3,), centred between them."""
    d = p1 - p0
    L = float(np.linalg.norm(d))
    x = d / L if L > 0 else np.array([1.0, 0.0, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.c_[x, y, np.cross(x, y)]
    T[:3, 3] = (p0 + p1) / 2
    return T


def _points(w) -> np.ndarray:
    """Joint origins and pen (N, 4, 3) along the run."""
    m = w.plan.model
    pm, data, fid = m.pin, m.data, m.frame_id("pen")
    out = np.empty((len(w.q), 4, 3))
    for k, q in enumerate(w.q):
        pin.framesForwardKinematics(pm, data, q)
        out[k] = [data.oMi[1].translation, data.oMi[2].translation, data.oMi[3].translation, data.oMf[fid].translation]
    return out


def html(w) -> str:
    """The HTML text of the animation of run ``w`` (:class:`biomech.writing.Writing`)."""
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry as g
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise BiomechError("the HTML animation needs meshcat: pip install 'biomech[viz]'") from exc
    pts = _points(w)
    n = len(w.t)
    step = max(1, int(round(1.0 / (FPS * (w.t[1] - w.t[0])))), int(np.ceil(n / MAX_FRAMES)))
    frames = list(range(0, n, step)) + ([n - 1] if (n - 1) % step else [])
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its server URL
        vis = meshcat.Visualizer()
    try:
        vis.delete()
        for i in range(3):
            L = float(np.linalg.norm(pts[0, i + 1] - pts[0, i]))
            vis[f"arm/seg{i}"].set_object(g.Box([L, _WIDTH[i], _WIDTH[i]]), g.MeshLambertMaterial(color=_COLOR[i]))
        vis["arm/pen"].set_object(g.Sphere(0.004), g.MeshLambertMaterial(color=0x222222))
        p = w.plan
        z = 0.001
        for name, xy, color in (("letter", p.r_ref, 0x000000), ("trace", w.pen, 0xFF6600)):
            for j, idx in enumerate(np.split(np.arange(n), np.flatnonzero(np.diff(p.pen_down.astype(int))) + 1)):
                if p.pen_down[idx[0]] and len(idx) > 1:
                    P = np.c_[xy[idx], np.full(len(idx), z if name == "letter" else 2 * z)].T
                    vis[f"{name}/{j}"].set_object(g.Line(g.PointsGeometry(P), g.LineBasicMaterial(color=color, linewidth=2)))
        anim = meshcat.animation.Animation(default_framerate=FPS)
        for f, k in enumerate(frames):
            with anim.at_frame(vis, f) as frame:
                for i in range(3):
                    L = float(np.linalg.norm(pts[k, i + 1] - pts[k, i]))
                    T = _segment_transform(pts[k, i], pts[k, i + 1])
                    T[:3, 0] *= L / float(np.linalg.norm(pts[0, i + 1] - pts[0, i]))  # finger extension
                    frame[f"arm/seg{i}"].set_transform(T)
                T = np.eye(4)
                T[:3, 3] = pts[k, 3]
                frame["arm/pen"].set_transform(T)
        vis.set_animation(anim, play=True, repetitions=0)
        return vis.static_html()
    finally:
        proc = getattr(getattr(vis, "window", None), "server_proc", None)
        if proc is not None:
            proc.kill()
            proc.wait()


def write_html(w, path: str | Path) -> Path:
    """Write the animation of run ``w`` to ``path`` (one self-contained HTML file)."""
    path = Path(path)
    path.write_text(html(w), encoding="utf-8")
    return path
