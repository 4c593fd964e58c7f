"""The self-contained HTML animation of a writing run, drawn by :func:`biomech.viz.animation_html`
(meshcat, viewer JavaScript inlined, no network; extra ``viz``): the arm ``writer5`` moving along
the run, the pen trace revealed as it is written, and the prescribed letter as static strokes.

The trace is the pen tip's x, y drawn at height ``DRAW_Z`` above the writing plane (the arm's
segments, a few centimetres thick, would hide it at z = 0) and lifted by a further ``PEN_UP_Z``
while the pen moves between strokes, so that the pen-up moves are visible as such.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: height above the writing plane at which the letter and the trace are drawn, m
DRAW_Z = 0.045
#: extra height of the trace during pen-up moves, m
PEN_UP_Z = 0.004
#: radius of the drawn letter, m (the letter is about 13 mm tall)
LINE_RADIUS = 0.0006
#: the camera looks down on the table, slightly from the front
CAMERA_DIRECTION = (0.35, -0.2, 1.0)


def write_html(w, path: str | Path) -> Path:
    """Write the animation of run ``w`` (:class:`biomech.writing.Writing`) to ``path``."""
    from biomech.viz import Polyline, animation_html

    p = w.plan
    trace = np.c_[w.pen, DRAW_Z + np.where(p.pen_down, 0.0, PEN_UP_Z)]
    letter = [Polyline(np.c_[s, np.full(len(s), DRAW_Z - 0.0005)], rgb=(0.0, 0.0, 0.0), radius=LINE_RADIUS, name=f"letter{i}")
              for i, s in enumerate(p.path.strokes())]
    return animation_html(p.model, w.q, float(w.t[1] - w.t[0]), path, trace=trace, overlays=letter,
                          camera_direction=CAMERA_DIRECTION)
