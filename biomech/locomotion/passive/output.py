"""Outputs of a passive gait: the gait-cycle table (CSV), the limit-cycle figure, a meshcat page.

All quantities are SI: time in s, angles in rad, rates in rad/s, positions in m in the slope frame
(x down the slope, z along the slope normal, origin at the stance foot of the step), energy in J.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from biomech.locomotion.passive.stride import Gait

#: CSV columns of :func:`gait_cycle`, with their units
COLUMNS = ("time_s", "theta_rad", "phi_rad", "thetad_rad_s", "phid_rad_s", "hip_x_m", "hip_z_m",
           "swing_foot_x_m", "swing_foot_z_m", "energy_J")


def gait_cycle(g: Gait, n: int = 201) -> np.ndarray:
    """One period of gait ``g`` sampled at ``n`` times, shape (n, len(COLUMNS)), SI units.

    theta = -q0, phi = q1 (Garcia's angles, see :mod:`biomech.locomotion.passive.walker`).
    The last row is the pre-impact state; the energy drops at the impact, which follows it.
    """
    w = g.walker
    t, y = g.step().sample(n)
    rows = np.empty((n, len(COLUMNS)))
    for i in range(n):
        q, v = y[i, :2], y[i, 2:]
        pts = w.points(q)
        rows[i] = (t[i], -q[0], q[1], -v[0], v[1], pts["hip_mass"][0], pts["hip_mass"][2],
                   pts["swing_foot"][0], pts["swing_foot"][2], w.energy(q, v))
    return rows


def _atomic(path: Path, write) -> None:
    """Write ``path`` whole or not at all (temp file in the same folder, then rename)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_csv(rows: np.ndarray, path: Path) -> None:
    """Write the gait-cycle table with a header line of named SI columns."""
    def write(f):
        text = io.StringIO()
        wr = csv.writer(text, lineterminator="\n")
        wr.writerow(COLUMNS)
        for r in rows:
            wr.writerow([repr(float(x)) for x in r])
        f.write(text.getvalue().encode())
    _atomic(path, write)


def limit_cycle_figure(g: Gait, rows: np.ndarray, path: Path) -> None:
    """Phase portraits of the stance and swing legs over one period, with the impact jumps (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    q_plus, v_plus = g.state()
    st = g.step()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.5))
    ax1.plot(rows[:, 1], rows[:, 3], "-", label="stance leg")
    ax1.plot(rows[:, 1] - rows[:, 2], rows[:, 3] - rows[:, 4], "-", label="swing leg")
    # absolute leg angles from the slope normal; at heel strike the angles stay, the rates
    # jump and the legs swap roles: old stance -> new swing, old swing -> new stance
    qm, vm = st.q_minus, st.v_minus
    ax1.plot([-qm[0], -(q_plus[0] + q_plus[1])], [-vm[0], -(v_plus[0] + v_plus[1])], "k:",
             label="heel strike (legs swap)")
    ax1.plot([-(qm[0] + qm[1]), -q_plus[0]], [-(vm[0] + vm[1]), -v_plus[0]], "k:")
    ax1.set_xlabel("leg angle from the slope normal (rad)")
    ax1.set_ylabel("leg angular rate (rad/s)")
    ax1.legend(fontsize=8)
    ax1.set_title(f"limit cycle, slope {g.walker.gamma:g} rad, step {g.period:.4g} s")
    ax2.plot(rows[:, 0], rows[:, 1], label="theta (stance)")
    ax2.plot(rows[:, 0], rows[:, 2], label="phi (swing - stance)")
    ax2.plot(rows[:, 0], rows[:, 8] / g.walker.p.l, label="swing foot height / l")
    ax2.axhline(0.0, color="k", lw=0.5)
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("rad (height: dimensionless)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _R_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def animation_html(g: Gait, path: Path, steps: int = 6, fps: int = 30) -> None:
    """Self-contained meshcat HTML page animating ``steps`` steps of gait ``g`` down the slope.

    The meshcat server subprocess is always stopped and its socket closed, also on failure.
    Needs the ``viz`` extra (meshcat).
    """
    import meshcat
    import meshcat.geometry as mg
    from meshcat.animation import Animation

    w = g.walker
    l = w.p.l
    R_world_slope = _R_y(w.gamma)
    n = max(2, int(round(g.period * fps)))
    _, y = g.step().sample(n)
    step_length = g.step_length
    with contextlib.redirect_stdout(io.StringIO()):   # meshcat prints its URL on stdout
        vis = meshcat.Visualizer()
    try:
        length = (steps + 2) * step_length + 2.0 * l
        vis["slope"].set_object(mg.Box([length, 0.6 * l, 0.01 * l]),
                                mg.MeshLambertMaterial(color=0x8f8f8f))
        vis["slope"].set_transform(_pose(R_world_slope, R_world_slope @ np.array(
            [0.5 * length - l, 0.0, -0.005 * l])))
        colors = (0x1f77b4, 0xff7f0e)
        for k in range(2):
            vis[f"leg{k}"].set_object(mg.Box([0.03 * l, 0.03 * l, l]),
                                      mg.MeshLambertMaterial(color=colors[k]))
        vis["hip"].set_object(mg.Sphere(0.06 * l), mg.MeshLambertMaterial(color=0xd62728))
        # side view: the camera target in the middle of the walk, the camera on the -y side
        # (meshcat's camera frame "rotated" is y-up: (X, Y, Z) there is (X, -Z, Y) in the world)
        mid = R_world_slope @ np.array([0.5 * steps * step_length, 0.0, 0.5 * l])
        vis["/Cameras/default"].set_transform(_pose(np.eye(3), mid))
        vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [0.0, 0.2 * l, max(2.5 * l, 1.2 * steps * step_length)])
        anim = Animation(default_framerate=fps)
        frame_no = 0
        for s in range(steps):
            foot = np.array([s * step_length, 0.0, 0.0])
            for i in range(n):
                q = y[i, :2]
                R_stance, R_swing = _R_y(q[0]), _R_y(q[0] + q[1])
                hip = foot + R_stance @ np.array([0.0, 0.0, l])
                legs = {s % 2: (R_stance, foot + 0.5 * (hip - foot)),
                        (s + 1) % 2: (R_swing, hip - R_swing @ np.array([0.0, 0.0, 0.5 * l]))}
                poses = {f"leg{k}": _pose(R_world_slope @ R, R_world_slope @ c)
                         for k, (R, c) in legs.items()}
                poses["hip"] = _pose(np.eye(3), R_world_slope @ hip)
                if frame_no == 0:                      # the still picture before playing
                    for name, T in poses.items():
                        vis[name].set_transform(T)
                with anim.at_frame(vis, frame_no) as frame:
                    for name, T in poses.items():
                        frame[name].set_transform(T)
                frame_no += 1
        vis.set_animation(anim, play=True, repetitions=1000)
        html = vis.static_html()
    finally:
        vis.window.zmq_socket.close(linger=0)
        proc = vis.window.server_proc
        proc.kill()
        proc.wait()
    _atomic(Path(path), lambda f: f.write(html.encode()))
